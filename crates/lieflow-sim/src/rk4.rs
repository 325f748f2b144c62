//! The classical Runge–Kutta method of order 4 (Kutta 1901), fixed step.

use crate::Dynamics;
use crate::dense::Dense;
use crate::stepper::{Counters, Step, StepFailure, combine, rate};

/// One step of the classical RK4:
///
/// ```text
/// k₁ = F(t, x),  k₂ = F(t + h/2, x + h/2 k₁),  k₃ = F(t + h/2, x + h/2 k₂),  k₄ = F(t + h, x + h k₃),
/// x₁ = x + h/6 (k₁ + 2k₂ + 2k₃ + k₄),
/// ```
///
/// with the cubic Hermite interpolant as dense output (F(t + h, x₁) is the next step's k₁).
pub(crate) fn step<D: Dynamics>(
    d: &D,
    t: f64,
    x: &[f64],
    k1: &[f64],
    h: f64,
    counters: &mut Counters,
) -> Result<Step, StepFailure> {
    let k2 = rate(d, t + 0.5 * h, &combine(x, h, &[(0.5, k1)]), counters)?;
    let k3 = rate(d, t + 0.5 * h, &combine(x, h, &[(0.5, &k2)]), counters)?;
    let k4 = rate(d, t + h, &combine(x, h, &[(1.0, &k3)]), counters)?;
    let sixth = 1.0 / 6.0;
    let x1 = combine(
        x,
        h,
        &[
            (sixth, k1),
            (2.0 * sixth, &k2),
            (2.0 * sixth, &k3),
            (sixth, &k4),
        ],
    );
    let f1 = rate(d, t + h, &x1, counters)?;
    Ok(Step {
        dense: Dense::Hermite {
            t0: t,
            h,
            ends: [x.to_vec(), k1.to_vec(), x1.clone(), f1.clone()],
        },
        x: x1,
        f: f1,
        error: None,
    })
}
