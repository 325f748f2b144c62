//! Smooth maps and vector fields: the objects every operation of the engine takes.

use crate::{LieError, Result, Scalar};

/// A smooth map φ: ℝⁿ → ℝᵖ whose evaluation is generic over the [`Scalar`] type.
///
/// A **vector field** is a `SmoothMap` with `dim_in() == dim_out()`; an output map y = h(x) is
/// a `SmoothMap` too. Because `eval` is generic, the engine can run it on dual numbers and Taylor
/// jets, and every map it derives (a Lie derivative, a Lie bracket) is again a `SmoothMap`, so
/// derived objects nest without limit.
///
/// `eval` may assume `x.len() == dim_in()` and `out.len() == dim_out()`: the engine checks the
/// lengths before it calls it.
pub trait SmoothMap {
    /// n, the dimension of the domain.
    fn dim_in(&self) -> usize;
    /// p, the dimension of the image.
    fn dim_out(&self) -> usize;
    /// Writes φ(x) into `out`.
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]);
}

impl<M: SmoothMap + ?Sized> SmoothMap for &M {
    fn dim_in(&self) -> usize {
        (**self).dim_in()
    }
    fn dim_out(&self) -> usize {
        (**self).dim_out()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        (**self).eval(x, out);
    }
}

/// Checks that `map` is a vector field (ℝⁿ → ℝⁿ) and returns n.
pub fn vector_field_dim(map: &impl SmoothMap, what: &'static str) -> Result<usize> {
    if map.dim_in() == map.dim_out() {
        Ok(map.dim_in())
    } else {
        Err(LieError::NotAVectorField {
            what,
            dim_in: map.dim_in(),
            dim_out: map.dim_out(),
        })
    }
}

/// Checks that `field` is a vector field on ℝⁿ and that `map` is defined on the same ℝⁿ;
/// returns n. `what` names the field in the error.
pub fn check_field_and_map(
    field: &impl SmoothMap,
    map: &impl SmoothMap,
    what: &'static str,
) -> Result<usize> {
    let n = vector_field_dim(field, what)?;
    if map.dim_in() != n {
        return Err(LieError::DimensionMismatch {
            what: "domain of the differentiated map",
            expected: n,
            found: map.dim_in(),
        });
    }
    Ok(n)
}

/// The most memory the table of one call may take, 8 GiB: orders have no limit but this one
/// (a table takes (order + 1)·(8·values per order + 64) bytes, the 64 for the matrix of each
/// order), so that an absurd order is an error, not an allocation that ends the process.
pub const MAX_TABLE_BYTES: usize = 1 << 33;

/// Checks that a table of orders 0..=`order` with `per_order` values each fits
/// [`MAX_TABLE_BYTES`].
pub(crate) fn check_table(order: usize, per_order: usize) -> Result<()> {
    let max = (MAX_TABLE_BYTES / (8 * per_order + 64)).saturating_sub(1);
    if order > max {
        return Err(LieError::OrderTooHigh { order, max });
    }
    Ok(())
}

/// Checks that a point has `n` components, all finite.
pub fn check_point(x: &[f64], n: usize) -> Result<()> {
    if x.len() != n {
        return Err(LieError::DimensionMismatch {
            what: "point",
            expected: n,
            found: x.len(),
        });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(LieError::NonFinitePoint {
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

/// Checks that every value the model returned is finite.
pub fn check_finite(values: &[f64], quantity: &'static str, x: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(LieError::NonFinite {
            quantity,
            point: x.to_vec(),
        })
    }
}

/// Evaluates `map` at a plain `f64` point, with the dimension and finiteness checks.
pub fn eval_at(map: &impl SmoothMap, x: &[f64]) -> Result<Vec<f64>> {
    check_point(x, map.dim_in())?;
    let mut out = vec![0.0; map.dim_out()];
    map.eval(x, &mut out);
    check_finite(&out, "map value", x)?;
    Ok(out)
}
