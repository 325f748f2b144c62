//! The explicit Runge–Kutta pair of Dormand & Prince (1980) of orders 5(4), with its
//! continuous extension of order 4 (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5–6).

use crate::Dynamics;
use crate::dense::Dense;
use crate::stepper::{Counters, Step, StepFailure, Tolerances, combine, rate};

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A21: f64 = 1.0 / 5.0;
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [
    19372.0 / 6561.0,
    -25360.0 / 2187.0,
    64448.0 / 6561.0,
    -212.0 / 729.0,
];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
/// The fifth-order weights (= the last stage row: first same as last).
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// b − b̂: the fifth-order weights minus the embedded fourth-order ones.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// The coefficients of the dense output's last term r₅.
const DENSE: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The order of the error estimate's exponent: h_new ∝ ‖e‖^(−1/5).
pub(crate) const ERROR_ORDER: f64 = 5.0;

/// One Dormand–Prince step: stages kᵢ = F(t + cᵢh, x + h Σⱼ aᵢⱼ kⱼ), x₁ = x + h Σ bᵢ kᵢ,
/// error e = h Σ (bᵢ − b̂ᵢ) kᵢ (k₇ = F(t + h, x₁)), dense output of order 4.
pub(crate) fn step<D: Dynamics>(
    d: &D,
    t: f64,
    x: &[f64],
    k1: &[f64],
    h: f64,
    tol: &Tolerances,
    counters: &mut Counters,
) -> Result<Step, StepFailure> {
    let k2 = rate(d, t + C[1] * h, &combine(x, h, &[(A21, k1)]), counters)?;
    let k3 = rate(
        d,
        t + C[2] * h,
        &combine(x, h, &[(A3[0], k1), (A3[1], &k2)]),
        counters,
    )?;
    let k4 = rate(
        d,
        t + C[3] * h,
        &combine(x, h, &[(A4[0], k1), (A4[1], &k2), (A4[2], &k3)]),
        counters,
    )?;
    let k5 = rate(
        d,
        t + C[4] * h,
        &combine(
            x,
            h,
            &[(A5[0], k1), (A5[1], &k2), (A5[2], &k3), (A5[3], &k4)],
        ),
        counters,
    )?;
    let k6 = rate(
        d,
        t + C[5] * h,
        &combine(
            x,
            h,
            &[
                (A6[0], k1),
                (A6[1], &k2),
                (A6[2], &k3),
                (A6[3], &k4),
                (A6[4], &k5),
            ],
        ),
        counters,
    )?;
    let x1 = combine(
        x,
        h,
        &[
            (B[0], k1),
            (B[2], &k3),
            (B[3], &k4),
            (B[4], &k5),
            (B[5], &k6),
        ],
    );
    let k7 = rate(d, t + h, &x1, counters)?;
    let ks: [&[f64]; 7] = [k1, &k2, &k3, &k4, &k5, &k6, &k7];
    let n = x.len();
    let weighted = |w: &[f64; 7]| -> Vec<f64> {
        (0..n)
            .map(|i| h * (0..7).fold(0.0, |acc, s| acc + w[s] * ks[s][i]))
            .collect()
    };
    let e = weighted(&E);
    let error = tol.norm(&e, x, &x1);
    let r2: Vec<f64> = (0..n).map(|i| x1[i] - x[i]).collect();
    let r3: Vec<f64> = (0..n).map(|i| h * k1[i] - r2[i]).collect();
    let r4: Vec<f64> = (0..n).map(|i| r2[i] - h * k7[i] - r3[i]).collect();
    let r5 = weighted(&DENSE);
    Ok(Step {
        dense: Dense::Dopri {
            t0: t,
            h,
            r: [x.to_vec(), r2, r3, r4, r5],
        },
        x: x1,
        f: k7,
        error: Some(error),
    })
}
