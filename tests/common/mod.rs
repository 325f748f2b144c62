//! Shared helpers of the integration tests.

#![allow(dead_code)] // each test binary uses a different subset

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
