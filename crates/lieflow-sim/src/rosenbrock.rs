//! The linearly implicit Rosenbrock pair of orders 2(3) of Shampine & Reichelt, *The MATLAB
//! ODE suite* (SIAM J. Sci. Comput. 18(1), 1997) — `ode23s` — for stiff systems, with the
//! Jacobian ∂F/∂(x, t) taken exactly by dual numbers.

use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

use crate::Dynamics;
use crate::dense::Dense;
use crate::stepper::{Counters, Step, StepFailure, Tolerances, combine, rate};

/// d = 1/(2 + √2): W = I − h d J. The method is L-stable.
pub(crate) const D: f64 = 0.292_893_218_813_452_4;
/// e₃₂ = 6 + √2.
const E32: f64 = 7.414_213_562_373_095;

/// The exponent of the step-size control: the error estimate is O(h³).
pub(crate) const ERROR_ORDER: f64 = 3.0;

/// J = ∂F/∂x and T = ∂F/∂t at (t, x), one dual evaluation per column.
fn jacobian<Dy: Dynamics>(
    d: &Dy,
    t: f64,
    x: &[f64],
    counters: &mut Counters,
) -> Result<(DMatrix<f64>, DVector<f64>), StepFailure> {
    let n = x.len();
    let mut j = DMatrix::zeros(n, n);
    let mut time = DVector::zeros(n);
    let mut dx = vec![Dual64::from(0.0); n];
    counters.jacobians += 1;
    for col in 0..=n {
        let xs: Vec<Dual64> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| Dual64::new(v, if i == col { 1.0 } else { 0.0 }))
            .collect();
        let ts = Dual64::new(t, if col == n { 1.0 } else { 0.0 });
        d.rate(ts, &xs, &mut dx).map_err(StepFailure::Singular)?;
        for (i, v) in dx.iter().enumerate() {
            if !v.eps.is_finite() {
                return Err(StepFailure::NonFinite);
            }
            if col < n {
                j[(i, col)] = v.eps;
            } else {
                time[i] = v.eps;
            }
        }
    }
    Ok((j, time))
}

/// One step of the modified Rosenbrock pair (F₀ = F(t, x), J = ∂F/∂x, T = ∂F/∂t, W = I − h d J):
///
/// ```text
/// k₁ = W⁻¹ (F₀ + h d T),
/// F₁ = F(t + h/2, x + h/2 k₁),          k₂ = W⁻¹ (F₁ − k₁) + k₁,
/// x₁ = x + h k₂,   F₂ = F(t + h, x₁),   k₃ = W⁻¹ (F₂ − e₃₂ (k₂ − F₁) − 2 (k₁ − F₀) + h d T),
/// error = h/6 (k₁ − 2 k₂ + k₃).
/// ```
///
/// x₁ is of order 2 (for any W, a W-method), the estimate of order 3.
pub(crate) fn step<Dy: Dynamics>(
    d: &Dy,
    t: f64,
    x: &[f64],
    f0: &[f64],
    h: f64,
    tol: &Tolerances,
    counters: &mut Counters,
) -> Result<Step, StepFailure> {
    let n = x.len();
    let (j, time) = jacobian(d, t, x, counters)?;
    let w = DMatrix::identity(n, n) - j * (h * D);
    let lu = w.lu();
    let solve = |rhs: Vec<f64>| -> Result<Vec<f64>, StepFailure> {
        lu.solve(&DVector::from_vec(rhs))
            .map(|v| v.as_slice().to_vec())
            .ok_or(StepFailure::SingularIteration)
    };
    let hdt: Vec<f64> = time.iter().map(|v| h * D * v).collect();
    let k1 = solve((0..n).map(|i| f0[i] + hdt[i]).collect())?;
    let f1 = rate(d, t + 0.5 * h, &combine(x, h, &[(0.5, &k1)]), counters)?;
    let mut k2 = solve((0..n).map(|i| f1[i] - k1[i]).collect())?;
    for (a, b) in k2.iter_mut().zip(&k1) {
        *a += b;
    }
    let x1 = combine(x, h, &[(1.0, &k2)]);
    let f2 = rate(d, t + h, &x1, counters)?;
    let k3 = solve(
        (0..n)
            .map(|i| f2[i] - E32 * (k2[i] - f1[i]) - 2.0 * (k1[i] - f0[i]) + hdt[i])
            .collect(),
    )?;
    let e: Vec<f64> = (0..n)
        .map(|i| h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i]))
        .collect();
    let error = tol.norm(&e, x, &x1);
    Ok(Step {
        dense: Dense::Rosenbrock {
            t0: t,
            h,
            parts: [x.to_vec(), k1, k2],
        },
        x: x1,
        f: f2,
        error: Some(error),
    })
}
