//! The Lie derivatives and brackets of a control system at a point, on either engine path.

use nalgebra::DMatrix;

use crate::map::{check_finite, check_point, check_value_at};
use crate::scratch::with_zeros;
use crate::{ControlAffine, Drift, InputField, Output, Result, Scalar, SmoothMap};
use crate::{nested, taylor};

/// Which engine computes derivatives of order k.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Path {
    /// Taylor jets of the flow: cost polynomial in k, orders up to
    /// [`taylor::TAYLOR_MAX_ORDER`].
    #[default]
    Taylor,
    /// One dual level per order: cost ~2ᵏ, orders up to [`nested::NESTED_MAX_ORDER`].
    Nested,
}

/// L_f^k h(x) for k = 0..=order: row k, column i is L_f^k hᵢ(x).
pub fn lie_derivatives<Sys: ControlAffine>(
    system: &Sys,
    x: &[f64],
    order: usize,
    path: Path,
) -> Result<DMatrix<f64>> {
    let (f, h) = (Drift(system), Output(system));
    match path {
        Path::Taylor => taylor::lie_derivatives(&f, &h, x, order),
        Path::Nested => nested::lie_derivatives_nested(&f, &h, x, order),
    }
}

/// L_f^k h at many points: `points` holds N states one after the other (length N·n), and
/// block j of the result (length (order+1)·p, row-major `[k][i]`) is L_f^k hᵢ at state j for
/// k = 0..=order, the entries of [`lie_derivatives`] there. On the Taylor path groups of points
/// share one sweep ([`taylor::lie_derivatives_batch`]); on the nested path the points go one
/// by one.
pub fn lie_derivatives_batch<Sys: ControlAffine>(
    system: &Sys,
    points: &[f64],
    order: usize,
    path: Path,
) -> Result<Vec<f64>> {
    let (f, h) = (Drift(system), Output(system));
    match path {
        Path::Taylor => taylor::lie_derivatives_batch(&f, &h, points, order),
        Path::Nested => {
            let n = system.signature().n();
            if n == 0 || !points.len().is_multiple_of(n) {
                return Err(crate::LieError::DimensionMismatch {
                    what: "batch of points",
                    expected: n,
                    found: points.len(),
                });
            }
            let mut out = Vec::with_capacity(points.len() / n * (order + 1) * h.dim_out());
            for x in points.chunks(n) {
                let table = nested::lie_derivatives_nested(&f, &h, x, order)?;
                out.extend_from_slice(table.transpose().as_slice());
            }
            Ok(out)
        }
    }
}

/// L_gⱼ L_f^k hᵢ(x) for k = 0..=order: entry k of the result is the p × m matrix
/// `[L_gⱼ L_f^k hᵢ]` — at k = rᵢ − 1 row i of the decoupling matrix.
pub fn mixed_lie_derivatives<Sys: ControlAffine>(
    system: &Sys,
    x: &[f64],
    order: usize,
    path: Path,
) -> Result<Vec<DMatrix<f64>>> {
    let signature = system.signature();
    let (p, m) = (signature.p(), signature.m());
    check_point(x, signature.n())?;
    path.check_order(order)?;
    let (f, h) = (Drift(system), Output(system));
    let mut tables = vec![DMatrix::zeros(p, m); order + 1];
    match path {
        Path::Taylor => {
            for j in 0..m {
                let g = InputField::new(system, j)?;
                // Row k, column i: L_gⱼ L_f^k hᵢ(x).
                let column = taylor::mixed_lie_derivatives(&f, &g, &h, x, order)?;
                for (k, table) in tables.iter_mut().enumerate() {
                    for i in 0..p {
                        table[(i, j)] = column[(k, i)];
                    }
                }
            }
        }
        Path::Nested => {
            // One check of the drift and one evaluation of the fields for all m inputs.
            check_value_at(&f, x, "drift")?;
            let n = x.len();
            with_zeros(n * m, |g: &mut [f64]| {
                system.input_fields(x, g);
                for (j, gj) in g.chunks(n.max(1)).take(m).enumerate() {
                    check_finite(gj, "input field", x)?;
                    let put = |k: usize, i: usize, v: f64| tables[k][(i, j)] = v;
                    nested::mixed_series_into(&f, &h, x, gj, order, put)?;
                }
                Ok(())
            })?;
        }
    }
    Ok(tables)
}

/// ad_f^k gⱼ(x) for k = 0..=order: entry k is the n × m matrix whose column j is ad_f^k gⱼ(x).
pub fn ad_sequence<Sys: ControlAffine>(
    system: &Sys,
    x: &[f64],
    order: usize,
    path: Path,
) -> Result<Vec<DMatrix<f64>>> {
    let signature = system.signature();
    let (n, m) = (signature.n(), signature.m());
    check_point(x, n)?;
    path.check_order(order)?;
    if n == 0 {
        return Ok(vec![DMatrix::zeros(0, m); order + 1]);
    }
    let f = Drift(system);
    match path {
        Path::Taylor => taylor::ad_stacked(&f, &StackedInputFields(system), x, order),
        Path::Nested => {
            let mut tables = vec![DMatrix::zeros(n, m); order + 1];
            for j in 0..m {
                let column = nested::ad_nested(&f, &InputField::new(system, j)?, x, order)?;
                for (k, table) in tables.iter_mut().enumerate() {
                    table.column_mut(j).copy_from(&column.column(k));
                }
            }
            Ok(tables)
        }
    }
}

impl Path {
    /// The largest order this path computes.
    pub fn max_order(self) -> usize {
        match self {
            Path::Taylor => taylor::TAYLOR_MAX_ORDER,
            Path::Nested => nested::NESTED_MAX_ORDER,
        }
    }

    fn check_order(self, order: usize) -> Result<()> {
        let path = match self {
            Path::Taylor => "taylor",
            Path::Nested => "nested",
        };
        crate::map::check_order(order, self.max_order(), path)
    }
}

/// All input fields of a system stacked into one map ℝⁿ → ℝⁿᵐ (column-major), so the Taylor
/// path shares the flow and its Jacobian among them.
struct StackedInputFields<'a, Sys>(&'a Sys);

impl<Sys: ControlAffine> SmoothMap for StackedInputFields<'_, Sys> {
    fn dim_in(&self) -> usize {
        self.0.signature().n()
    }
    fn dim_out(&self) -> usize {
        self.0.signature().n() * self.0.signature().m()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        self.0.input_fields(x, out);
    }
}
