//! Jacobians ∂φ/∂x of smooth maps, exact by one dual level per column.

use nalgebra::DMatrix;
use num_dual::Dual64;

use crate::map::{check_finite, check_point};
use crate::{Result, SmoothMap};

/// The Jacobian matrix J(x) = ∂φ/∂x (x) (p × n): column l is d/dε φ(x + ε e_l). A map whose
/// value or derivative is not finite at x gives [`LieError::NonFinite`](crate::LieError).
pub fn jacobian(map: &impl SmoothMap, x: &[f64]) -> Result<DMatrix<f64>> {
    let (n, p) = (map.dim_in(), map.dim_out());
    check_point(x, n)?;
    let mut jac = DMatrix::zeros(p, n);
    let mut out = vec![Dual64::from(0.0); p];
    for l in 0..n {
        let seeded: Vec<Dual64> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| Dual64::new(v, if i == l { 1.0 } else { 0.0 }))
            .collect();
        map.eval(&seeded, &mut out);
        // The values too: log(x) at x < 0 has the finite derivative 1/x and the value NaN,
        // and a Jacobian where the map is not defined is no answer.
        let values: Vec<f64> = out.iter().map(|v| v.re).collect();
        check_finite(&values, "map value (Jacobian)", x)?;
        let column: Vec<f64> = out.iter().map(|v| v.eps).collect();
        check_finite(&column, "Jacobian", x)?;
        jac.column_mut(l).copy_from_slice(&column);
    }
    Ok(jac)
}
