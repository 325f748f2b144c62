//! The Lie derivatives and brackets of a control system at a point or at many points, on
//! either engine path.

use nalgebra::DMatrix;

use crate::compiled_batch::{Table, batch_of};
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
/// k = 0..=order, the entries of [`lie_derivatives`] there. The computation is recorded once
/// and compiled, as in [`ad_sequence_batch`] (`==` the single-point values): on the Taylor path
/// from order 1 on, the coefficient sweep itself ([`crate::CompiledBatch`]); a model that
/// looks at a value goes through the sweep of [`taylor::lie_derivatives_batch`] instead, and
/// a Taylor batch of order 0 point by point.
pub fn lie_derivatives_batch<Sys: ControlAffine>(
    system: &Sys,
    points: &[f64],
    order: usize,
    path: Path,
) -> Result<Vec<f64>> {
    batch_of(system, Table::Lie, order, path, points)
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
                Ok::<(), crate::LieError>(())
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

/// [`ad_sequence`] at many points: `points` holds N states one after the other (length N·n),
/// and block s of the result (length (order+1)·n·m) holds the tables at state s, entry k
/// column-major: value `k·n·m + j·n + i` of the block is (ad_f^k gⱼ)ᵢ at state s. The values are those of
/// [`ad_sequence`] at each point (`==`: a zero may differ in sign), and a point where that
/// fails fails the batch with the error [`ad_sequence`] gives there.
///
/// On the nested path the nested-dual computation is recorded once, at the first point, and
/// compiled to a straight-line `f64` program: constants folded (with the exact zeros of the
/// dual parts: 0·a → 0 when a is finite, which the program checks), repeated operations
/// merged, what no result needs dropped. The program then runs on 64 points at a time (128 for a
/// long program), and a
/// point where a check fails, or a result is not finite, is recomputed alone. Recording and
/// compiling cost 40–150 single-point calls, so batches of fewer than 256 points go
/// point by point, as do the batches of a model that looks at its values (comparisons, `abs`,
/// `atan2`). On the Taylor path the points go one by one.
pub fn ad_sequence_batch<Sys: ControlAffine>(
    system: &Sys,
    points: &[f64],
    order: usize,
    path: Path,
) -> Result<Vec<f64>> {
    batch_of(system, Table::Ad, order, path, points)
}

/// [`mixed_lie_derivatives`] at many points: `points` holds N states one after the other
/// (length N·n), and block s of the result (length (order+1)·p·m) holds the tables at state
/// s, entry k row-major: value `k·p·m + i·m + j` of the block is L_gⱼ L_f^k hᵢ at state s. The values are
/// those of [`mixed_lie_derivatives`] at each point (`==`: a zero may differ in sign), and a
/// point where that fails fails the batch with the error [`mixed_lie_derivatives`] gives
/// there.
///
/// On the nested path the computation is recorded once and compiled, as in
/// [`ad_sequence_batch`]; on the Taylor path the points go one by one.
pub fn mixed_lie_derivatives_batch<Sys: ControlAffine>(
    system: &Sys,
    points: &[f64],
    order: usize,
    path: Path,
) -> Result<Vec<f64>> {
    batch_of(system, Table::Mixed, order, path, points)
}

impl Path {
    /// The largest order this path computes.
    pub fn max_order(self) -> usize {
        match self {
            Path::Taylor => taylor::TAYLOR_MAX_ORDER,
            Path::Nested => nested::NESTED_MAX_ORDER,
        }
    }

    pub(crate) fn check_order(self, order: usize) -> Result<()> {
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
