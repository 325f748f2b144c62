//! The Lie derivatives and brackets of a control system at a point or at many points, on
//! either engine path.

use nalgebra::DMatrix;

use crate::compiled::{self, Checked};
use crate::map::{check_finite, check_point, check_value_at};
use crate::nested::{MaxNesting, Nesting};
use crate::scratch::with_zeros;
use crate::trace::Trace;
use crate::{ControlAffine, Drift, InputField, Output, Result, Scalar, SmoothMap};
use crate::{nested, taylor};
use num_dual::Dual;
use num_traits::Zero;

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
/// share one sweep ([`taylor::lie_derivatives_batch`]); on the nested path the computation is
/// recorded once and compiled, as in [`ad_sequence_batch`] (`==` the single-point values).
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
            let (n, p) = (system.signature().n(), h.dim_out());
            check_batch(points, n)?;
            path.check_order(order)?;
            let width = (order + 1) * p;
            let single = |x: &[f64], out: &mut [f64]| {
                let table = nested::lie_derivatives_nested(&f, &h, x, order)?;
                out.copy_from_slice(table.transpose().as_slice());
                Ok(())
            };
            let body = |x: &[Trace], results: &mut Vec<Trace>, checked: &mut Checked| {
                check_drift(&f, x, checked);
                results.resize(width, Trace::zero());
                MaxNesting::lie(&f, &h, order, x, results);
            };
            compiled::batch(n, width, points, body, single)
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

/// [`ad_sequence`] at many points: `points` holds N states one after the other (length N·n),
/// and block p of the result (length (order+1)·n·m) holds the tables at state p, entry k
/// column-major: value `k·n·m + j·n + i` is (ad_f^k gⱼ)ᵢ at state p. The values are those of
/// [`ad_sequence`] at each point (`==`: a zero may differ in sign), and a point where that
/// fails fails the batch with the error [`ad_sequence`] gives there.
///
/// On the nested path the nested-dual computation is recorded once, at the first point, and
/// compiled to a straight-line `f64` program: constants folded (with the exact zeros of the
/// dual parts: 0·a → 0 when a is finite, which the program checks), repeated operations
/// merged, what no result needs dropped. The program then runs on 32 points at a time, and a
/// point where a check fails, or a result is not finite, is recomputed alone. Recording and
/// compiling cost about a hundred single-point calls, so batches of fewer than 256 points go
/// point by point, as do the batches of a model that looks at its values (comparisons, `abs`,
/// `atan2`). On the Taylor path the points go one by one.
pub fn ad_sequence_batch<Sys: ControlAffine>(
    system: &Sys,
    points: &[f64],
    order: usize,
    path: Path,
) -> Result<Vec<f64>> {
    let signature = system.signature();
    let (n, m) = (signature.n(), signature.m());
    check_batch(points, n)?;
    path.check_order(order)?;
    let width = (order + 1) * n * m;
    let single = |x: &[f64], out: &mut [f64]| {
        let tables = ad_sequence(system, x, order, path)?;
        for (block, table) in out.chunks_mut((n * m).max(1)).zip(&tables) {
            block.copy_from_slice(table.as_slice());
        }
        Ok(())
    };
    match path {
        Path::Taylor => one_by_one(points, n, width, single),
        Path::Nested => {
            let fields = (0..m)
                .map(|j| InputField::new(system, j))
                .collect::<Result<Vec<_>>>()?;
            let f = Drift(system);
            let body = |x: &[Trace], results: &mut Vec<Trace>, checked: &mut Checked| {
                check_drift(&f, x, checked);
                results.resize(width, Trace::zero());
                let mut series = vec![Trace::zero(); (order + 1) * n];
                for (j, g) in fields.iter().enumerate() {
                    MaxNesting::ad(&f, g, order, x, &mut series);
                    for (k, block) in series.chunks(n).enumerate() {
                        results[k * n * m + j * n..][..n].copy_from_slice(block);
                    }
                }
            };
            compiled::batch(n, width, points, body, single)
        }
    }
}

/// [`mixed_lie_derivatives`] at many points: `points` holds N states one after the other
/// (length N·n), and block p of the result (length (order+1)·p·m) holds the tables at state
/// p, entry k row-major: value `k·p·m + i·m + j` is L_gⱼ L_f^k hᵢ at state p. The values are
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
    let signature = system.signature();
    let (n, p, m) = (signature.n(), signature.p(), signature.m());
    check_batch(points, n)?;
    path.check_order(order)?;
    let width = (order + 1) * p * m;
    let single = |x: &[f64], out: &mut [f64]| {
        let tables = mixed_lie_derivatives(system, x, order, path)?;
        for (block, table) in out.chunks_mut((p * m).max(1)).zip(&tables) {
            block.copy_from_slice(table.transpose().as_slice());
        }
        Ok(())
    };
    match path {
        Path::Taylor => one_by_one(points, n, width, single),
        Path::Nested => {
            let (f, h) = (Drift(system), Output(system));
            let body = |x: &[Trace], results: &mut Vec<Trace>, checked: &mut Checked| {
                check_drift(&f, x, checked);
                let mut g = vec![Trace::zero(); n * m];
                system.input_fields(x, &mut g);
                checked.extend_from_slice(&g);
                results.resize(width, Trace::zero());
                let mut seeded = vec![Dual::<Trace>::zero(); n];
                let mut values = vec![Dual::<Trace>::zero(); (order + 1) * p];
                for (j, gj) in g.chunks(n).enumerate() {
                    for ((s, &xi), &gi) in seeded.iter_mut().zip(x).zip(gj) {
                        *s = Dual::new(xi, gi);
                    }
                    MaxNesting::lie(&f, &h, order, &seeded, &mut values);
                    for (at, v) in values.iter().enumerate() {
                        results[at * m + j] = v.eps;
                    }
                }
            };
            compiled::batch(n, width, points, body, single)
        }
    }
}

/// Adds f(x) to the values a compiled batch checks: the single-point functions check the
/// drift first.
fn check_drift(f: &impl SmoothMap, x: &[Trace], checked: &mut Checked) {
    let mut fx = vec![Trace::zero(); x.len()];
    f.eval(x, &mut fx);
    checked.extend(fx);
}

/// Checks that `points` is a whole number of states of dimension n.
fn check_batch(points: &[f64], n: usize) -> Result<()> {
    if (n == 0 && !points.is_empty()) || !points.len().is_multiple_of(n.max(1)) {
        return Err(crate::LieError::DimensionMismatch {
            what: "batch of points",
            expected: n,
            found: points.len(),
        });
    }
    Ok(())
}

/// `width` results per point by `single` at each point of `points` in turn.
fn one_by_one(
    points: &[f64],
    n: usize,
    width: usize,
    mut single: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<Vec<f64>> {
    let mut out = vec![0.0; points.len() / n.max(1) * width];
    for (x, o) in points.chunks(n.max(1)).zip(out.chunks_mut(width.max(1))) {
        single(x, o)?;
    }
    Ok(out)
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
