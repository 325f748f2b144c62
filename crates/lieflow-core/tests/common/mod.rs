//! Model code shared by the engine's integration tests.

use lieflow_core::Scalar;

/// Terms of the test models on ℝ³ (`recorded_models`'s `Everything`,
/// `compiled_batch`'s `Model`): trigonometric and hyperbolic, exponential,
/// logarithmic, and power functions of the states.
pub fn elementary_terms<S: Scalar>(a: S, b: S, c: S) -> [S; 4] {
    let s = (a * 0.7).sin() + b.cos() * a.tan() - (c * 0.3).tanh() + b.sinh() * 0.1;
    let e = (a - b).exp() * 0.2 + c.exp2() * 0.1 - (b * 0.5).exp_m1();
    let l = (c * c + 1.5).ln() + (a * a + 2.0).log(3.0) + (b * b + 1.0).log2()
        - (c * c + 1.0).log10()
        + (a * 0.5).ln_1p();
    let r = (a * a + 1.0).sqrt() + (b * b + 2.0).cbrt() + (c * c + 1.0).powf(-1.5)
        - (a * 0.5).powi(3)
        + (b * b + 1.0).powi(-2);
    [s, e, l, r]
}

/// Asserts that `batch` equals `single` to round-off, point by point (`width` values each):
/// max |b − s| ≤ 1e-11·(1 + max |s|) over the point's table, the contract of a compiled table
/// (the forward-mode route sums the same terms in another order than the single-point Taylor
/// sweep). Names the first entry that differs.
#[allow(
    dead_code,
    reason = "used by the batch tests, not by every test binary that shares this module"
)]
pub fn assert_close(batch: &[f64], single: &[f64], width: usize, what: &str) {
    assert_eq!(batch.len(), single.len(), "{what}: length");
    for (p, (b, s)) in batch
        .chunks(width.max(1))
        .zip(single.chunks(width.max(1)))
        .enumerate()
    {
        let scale = 1.0 + s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (b, s)) in b.iter().zip(s).enumerate() {
            assert!(
                (b - s).abs() <= 1e-11 * scale,
                "{what}: point {p}, entry {i} is {b:e} in the batch, {s:e} alone"
            );
        }
    }
}
