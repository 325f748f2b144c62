//! The Lie derivatives and brackets of any control system at a point or at many points: the
//! model in its runtime form ([`System`]) and the graph's functions there.

use std::borrow::Cow;

use nalgebra::DMatrix;

use crate::{ControlAffine, Result, System};

/// The runtime form of `model` that holds at x: a [`System`] itself (recorded again at x if
/// it branched the other way there), any other model recorded at x.
fn system_at<'a, Sys: ControlAffine + ?Sized>(
    model: &'a Sys,
    x: &[f64],
) -> Result<Cow<'a, System>> {
    match model.as_system() {
        Some(system) => system.at(x),
        None => System::recorded_at(model, x).map(Cow::Owned),
    }
}

/// L_f^k h(x) for k = 0..=order: row k, column i is L_f^k hᵢ(x), with
/// L_f^0 h = h and L_f^{k+1} h = (∂L_f^k h/∂x)·f, by Taylor propagation along the flow of f
/// ([`System::lie_derivatives`]), any order. A model that is not a [`System`] is recorded at
/// x first; to evaluate many points, record it once ([`System::record`]) or use
/// [`lie_derivatives_batch`].
pub fn lie_derivatives<Sys: ControlAffine + ?Sized>(
    system: &Sys,
    x: &[f64],
    order: usize,
) -> Result<DMatrix<f64>> {
    system_at(system, x)?.lie_derivatives(x, order)
}

/// L_gⱼ L_f^k hᵢ(x) for k = 0..=order: entry k of the result is the p × m matrix
/// `[L_gⱼ L_f^k hᵢ]` = (∂L_f^k h/∂x)·g — at k = rᵢ − 1 row i of the decoupling matrix
/// ([`System::mixed_lie_derivatives`]).
pub fn mixed_lie_derivatives<Sys: ControlAffine + ?Sized>(
    system: &Sys,
    x: &[f64],
    order: usize,
) -> Result<Vec<DMatrix<f64>>> {
    system_at(system, x)?.mixed_lie_derivatives(x, order)
}

/// ad_f^k gⱼ(x) for k = 0..=order, with ad_f^0 g = g and
/// ad_f^{k+1} g = [f, ad_f^k g] = (∂ad_f^k g/∂x)·f − (∂f/∂x)·ad_f^k g: entry k is the n × m
/// matrix whose column j is ad_f^k gⱼ(x) ([`System::ad`]).
pub fn ad_sequence<Sys: ControlAffine + ?Sized>(
    system: &Sys,
    x: &[f64],
    order: usize,
) -> Result<Vec<DMatrix<f64>>> {
    system_at(system, x)?.ad(x, order)
}

/// [`lie_derivatives`] at many points: `points` holds N states one after the other (length
/// N·n), and block s of the result (length (order+1)·p, row-major `[k][i]`) is L_f^k hᵢ at
/// state s. The model is recorded once and the table compiled from its graph
/// ([`crate::GraphBatch`], from 256 points on); a model whose recording branched or read a
/// value goes point by point, recorded at each. A point that fails fails the batch with the
/// error [`lie_derivatives`] gives there.
pub fn lie_derivatives_batch<Sys: ControlAffine + ?Sized>(
    system: &Sys,
    points: &[f64],
    order: usize,
) -> Result<Vec<f64>> {
    batch(system, points, |s, xs| s.lie_derivatives_batch(xs, order))
}

/// [`mixed_lie_derivatives`] at many points: block s of the result (length (order+1)·p·m)
/// holds the tables at state s, value `(k·p + i)·m + j` is L_gⱼ L_f^k hᵢ (see
/// [`lie_derivatives_batch`]).
pub fn mixed_lie_derivatives_batch<Sys: ControlAffine + ?Sized>(
    system: &Sys,
    points: &[f64],
    order: usize,
) -> Result<Vec<f64>> {
    batch(system, points, |s, xs| {
        s.mixed_lie_derivatives_batch(xs, order)
    })
}

/// [`ad_sequence`] at many points: block s of the result (length (order+1)·n·m) holds the
/// tables at state s, column by column: value `(k·m + j)·n + l` is component l of
/// ad_f^k gⱼ (see [`lie_derivatives_batch`]).
pub fn ad_sequence_batch<Sys: ControlAffine + ?Sized>(
    system: &Sys,
    points: &[f64],
    order: usize,
) -> Result<Vec<f64>> {
    batch(system, points, |s, xs| s.ad_batch(xs, order))
}

/// `table` of the model's runtime form at all `points`: on one recording where it holds
/// everywhere, otherwise on a recording at each point.
fn batch<Sys: ControlAffine + ?Sized>(
    model: &Sys,
    points: &[f64],
    table: impl Fn(&System, &[f64]) -> Result<Vec<f64>>,
) -> Result<Vec<f64>> {
    let recorded = System::of(model)?;
    if recorded.holds_everywhere() || model.as_system().is_some() {
        return table(&recorded, points);
    }
    let n = model.signature().n();
    crate::batch::check_batch(points, n)?;
    let mut out = Vec::new();
    for x in points.chunks(n.max(1)) {
        out.extend(table(&System::recorded_at(model, x)?, x)?);
    }
    Ok(out)
}
