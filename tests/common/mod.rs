//! Shared helpers of the integration tests.

#![allow(dead_code, reason = "each test binary uses a different subset")]

use lieflow::core::{ControlAffine, Domain, Result, Scalar, Signature};
use serde_json::Value;

/// The reference values derived by `tests/reference/derive_core.py` (SymPy, 40 digits).
pub fn core_reference() -> Value {
    let text = include_str!("../reference/core.json");
    serde_json::from_str(text).expect("tests/reference/core.json is valid JSON")
}

/// A JSON array of numbers as a vector.
pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// Normwise relative error max|a − r| / max|r|; for an all-zero reference, max|a| itself.
pub fn normwise_error(actual: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(actual.len(), reference.len(), "lengths differ");
    let diff = actual
        .iter()
        .zip(reference)
        .map(|(a, r)| (a - r).abs())
        .fold(0.0, f64::max);
    let scale = reference.iter().map(|r| r.abs()).fold(0.0, f64::max);
    if scale > 0.0 { diff / scale } else { diff }
}

/// Asserts the normwise relative error is at most `tol`, naming the quantity.
pub fn assert_close(actual: &[f64], reference: &[f64], tol: f64, what: &str) {
    let err = normwise_error(actual, reference);
    assert!(
        err <= tol,
        "{what}: error {err:.3e} > {tol:.0e}\n  actual    {actual:?}\n  reference {reference:?}"
    );
}

/// The synthetic "stress" system of the reference script: every elementary function a model
/// may use, so that each jet recurrence is checked against SymPy.
pub struct Stress(Signature);

impl Stress {
    pub fn new() -> Result<Self> {
        Ok(Self(Signature::new(
            "stress",
            &["x1", "x2", "x3"],
            &["u1", "u2"],
            &["y1", "y2"],
            Domain::cube(3, 1.0)?,
        )?))
    }
}

impl ControlAffine for Stress {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = x[1].sin() * x[2] + (x[0] * 0.3).exp();
        f[1] = x[0].tanh() - (x[2] * x[2] + 1.0).sqrt();
        f[2] = (x[0] * x[1]).atan() + (x[2].cos() + 2.0).ln();
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        g[0] = (x[1] * x[1] + 1.0).recip();
        g[1] = S::zero();
        g[2] = x[0].cos();
        g[3] = (x[2].sin() + 2.0).powf(1.5);
        g[4] = x[0] / (x[2] * x[2] + 1.0);
        g[5] = S::zero();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0] * x[1] + x[2].powi(3);
        y[1] = x[1].asinh() + x[2].atan2(x[0] + 2.0);
    }
}
