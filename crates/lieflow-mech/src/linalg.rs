//! Small matrix helpers: the model's matrices as nalgebra values, and the conditioning checks
//! of the checked (f64) evaluations.

use lieflow_core::Scalar;
use nalgebra::DMatrix;

use crate::{MechError, MechanicalSystem, Result};

/// E(q) as an n × m matrix.
pub(crate) fn input_matrix<Sys: MechanicalSystem + ?Sized, S: Scalar>(
    system: &Sys,
    q: &[S],
) -> DMatrix<S> {
    let (n, m) = (system.signature().n(), system.signature().m());
    let mut e = vec![S::zero(); n * m];
    system.input_matrix(q, &mut e);
    DMatrix::from_vec(n, m, e)
}

/// A(q) as a k × n matrix.
pub(crate) fn constraint_matrix<Sys: MechanicalSystem + ?Sized, S: Scalar>(
    system: &Sys,
    q: &[S],
) -> DMatrix<S> {
    let (n, k) = (system.signature().n(), system.signature().k());
    let mut a = vec![S::zero(); k * n];
    system.constraint_matrix(q, &mut a);
    DMatrix::from_row_slice(k, n, &a)
}

/// σ_min / σ_max of a matrix (1 for an empty one, 0 for a zero one).
pub(crate) fn conditioning(m: &DMatrix<f64>) -> f64 {
    if m.is_empty() {
        return 1.0;
    }
    let sv = m.clone().svd(false, false).singular_values;
    let max = sv.max();
    if max > 0.0 { sv.min() / max } else { 0.0 }
}

/// The largest singular value (0 for an empty matrix).
pub(crate) fn largest_singular_value(m: &DMatrix<f64>) -> f64 {
    if m.is_empty() {
        return 0.0;
    }
    m.clone().svd(false, false).singular_values.max()
}

/// The smallest singular value (0 for an empty matrix).
pub(crate) fn smallest_singular_value(m: &DMatrix<f64>) -> f64 {
    if m.is_empty() {
        return 0.0;
    }
    m.clone().svd(false, false).singular_values.min()
}

/// The numerical rank: #{σᵢ > tol · σ_max}.
pub(crate) fn rank(m: &DMatrix<f64>, tol: f64) -> usize {
    if m.is_empty() {
        return 0;
    }
    let sv = m.clone().svd(false, false).singular_values;
    let max = sv.max();
    sv.iter().filter(|&&s| s > tol * max && s > 0.0).count()
}

/// Checks the length and finiteness of a point.
pub(crate) fn check_point(x: &[f64], n: usize, what: &'static str) -> Result<()> {
    if x.len() != n {
        return Err(MechError::DimensionMismatch {
            what,
            expected: n,
            found: x.len(),
        });
    }
    check_finite(x, what, x)
}

/// Checks that every value is finite.
pub(crate) fn check_finite(values: &[f64], quantity: &'static str, point: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(MechError::NonFinite {
            quantity,
            point: point.to_vec(),
        })
    }
}

/// Checks a tolerance in (0, 1).
pub(crate) fn check_tolerance(tol: f64) -> Result<()> {
    if tol > 0.0 && tol < 1.0 {
        Ok(())
    } else {
        Err(MechError::InvalidTolerance { value: tol })
    }
}
