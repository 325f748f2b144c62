//! The decoupling matrix A(x) = [L_gⱼ L_f^(rᵢ−1) hᵢ(x)] and b(x) = [L_f^rᵢ hᵢ(x)], so that
//! y⁽ʳ⁾ = b(x) + A(x) u, and its generic rank.

use std::fmt;

use lieflow_core::{ControlAffine, LieError, System, majority, numerical_rank_with_terms};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::relative_degree::{RelativeDegreeReport, input_reach_of, relative_degree_of};
use crate::samples::{SingularSample, over_samples};
use crate::{AnalysisConfig, AnalysisError, Result};

/// The decoupling matrix at a point:
///
/// ```math
/// y_i^{(r_i)} = b_i(x) + \sum_{j=1}^{m} A_{ij}(x)\, u_j, \qquad
/// A_{ij} = L_{g_j} L_f^{r_i-1} h_i, \quad b_i = L_f^{r_i} h_i .
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DecouplingAt {
    /// A(x) = [L_gⱼ L_f^(rᵢ−1) hᵢ(x)], p × m.
    pub a: DMatrix<f64>,
    /// b(x) = [L_f^rᵢ hᵢ(x)].
    pub b: DVector<f64>,
    /// The size of the terms behind each entry of A (the zero test's scale): at least
    /// Σₗ |∂ₗ(L_f^(rᵢ−1) hᵢ)| |gⱼₗ|, and at least the size carried through the whole derivative
    /// ([`InputReach::refine`](crate::InputReach::refine)), as the relative degree uses.
    pub terms: DMatrix<f64>,
}

/// A(x) and b(x) at a point for the relative degrees `degrees` (each ≥ 1), on the system's
/// runtime form ([`System::of`]).
pub fn decoupling_matrix(
    system: &impl ControlAffine,
    degrees: &[usize],
    x: &[f64],
) -> std::result::Result<DecouplingAt, LieError> {
    decoupling_matrix_of(&*System::of(system)?, degrees, x)
}

/// [`decoupling_matrix`] on the graph.
pub(crate) fn decoupling_matrix_of(
    system: &System,
    degrees: &[usize],
    x: &[f64],
) -> std::result::Result<DecouplingAt, LieError> {
    let signature = system.signature();
    let (m, p) = (signature.m(), signature.p());
    if degrees.len() != p {
        return Err(LieError::DimensionMismatch {
            what: "relative degrees",
            expected: p,
            found: degrees.len(),
        });
    }
    let r_max = degrees.iter().copied().max().unwrap_or(0);
    if let Some(&r) = degrees.iter().find(|&&r| r == 0) {
        return Err(LieError::IndexOutOfRange {
            what: "relative degree (must be >= 1)",
            index: r,
            count: signature.n(),
        });
    }
    let mut reach = input_reach_of(system, x, r_max)?;
    let mut orders: Vec<usize> = degrees.iter().map(|r| r - 1).collect();
    orders.sort_unstable();
    orders.dedup();
    for k in orders {
        reach.refine(system, x, k)?;
    }
    let lie = system.lie_derivatives(x, r_max)?;
    let mut a = DMatrix::zeros(p, m);
    let mut terms = DMatrix::zeros(p, m);
    let mut b = DVector::zeros(p);
    for (i, &r) in degrees.iter().enumerate() {
        a.row_mut(i).copy_from(&reach.values[r - 1].row(i));
        terms.row_mut(i).copy_from(&reach.terms[r - 1].row(i));
        b[i] = lie[(r, i)];
    }
    Ok(DecouplingAt { a, b, terms })
}

/// The decoupling matrix over samples: its generic rank and where it drops.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DecouplingReport {
    /// The relative degrees used (from [`relative_degree`](crate::relative_degree())).
    pub relative_degree: Vec<usize>,
    /// p × m.
    pub shape: (usize, usize),
    /// The rank of A(x) at most samples.
    pub generic_rank: usize,
    /// A is square and generically nonsingular: static feedback u = A⁻¹(v − b) decouples
    /// and linearizes the outputs (Isidori 1995, Prop. 5.3.1).
    pub static_decouplable: bool,
    /// Samples where the rank is below the generic rank (value: the rank there).
    pub singular_samples: Vec<SingularSample>,
    /// The smallest rank-decision margin (see [`lieflow_core::RankReport::margin`]) at the
    /// generic samples.
    pub min_margin: f64,
    /// Samples drawn.
    pub samples: usize,
    /// Samples skipped (model not finite).
    pub skipped: usize,
    /// The settings the verdict was decided with (samples, seed, tolerances).
    pub config: AnalysisConfig,
}

/// The rank of A(x) with unit-free scaling: each row is divided by the largest size of its
/// terms, entries that pass the zero test count as zero, each row is then normalised.
pub(crate) fn decoupling_rank(
    a: &DMatrix<f64>,
    terms: &DMatrix<f64>,
    config: &AnalysisConfig,
) -> std::result::Result<lieflow_core::RankReport, LieError> {
    let (p, m) = a.shape();
    let row_scales: Vec<f64> = (0..p)
        .map(|i| {
            let s = terms.row(i).amax();
            if s > 0.0 { s } else { 1.0 }
        })
        .collect();
    // The rows of A (the outputs' covectors) become the columns of the vectors ranked.
    let covectors = DMatrix::from_fn(m, p, |j, i| a[(i, j)] / row_scales[i]);
    let sizes = DMatrix::from_fn(m, p, |j, i| terms[(i, j)] / row_scales[i]);
    numerical_rank_with_terms(&covectors, &sizes, &vec![1.0; m], config.rank_policy())
}

/// The decoupling matrix of `system` over its samples, using its relative degrees: the
/// relative degrees by [`relative_degree`](crate::relative_degree()), then [`decoupling_from`] them.
pub fn decoupling(
    system: &impl ControlAffine,
    config: &AnalysisConfig,
) -> Result<(RelativeDegreeReport, DecouplingReport)> {
    decoupling_of(&*System::of(system)?, config)
}

/// [`decoupling`] on the runtime form.
pub(crate) fn decoupling_of(
    system: &System,
    config: &AnalysisConfig,
) -> Result<(RelativeDegreeReport, DecouplingReport)> {
    let degrees_report = relative_degree_of(system, config)?;
    let report = decoupling_from_of(system, &degrees_report, config)?;
    Ok((degrees_report, report))
}

/// The decoupling matrix A(x) = [L_gⱼ L_f^(rᵢ−1) hᵢ(x)] of `system` over its samples, for the
/// relative degrees already decided in `degrees` (a [`relative_degree`](crate::relative_degree()) report of the same
/// system, decided with `config`): its generic rank and the samples where it drops. An
/// output without relative degree is [`AnalysisError::NoRelativeDegree`].
pub fn decoupling_from(
    system: &impl ControlAffine,
    degrees: &RelativeDegreeReport,
    config: &AnalysisConfig,
) -> Result<DecouplingReport> {
    decoupling_from_of(&*System::of(system)?, degrees, config)
}

/// [`decoupling_from`] on the runtime form.
pub(crate) fn decoupling_from_of(
    system: &System,
    degrees: &RelativeDegreeReport,
    config: &AnalysisConfig,
) -> Result<DecouplingReport> {
    let (p, m) = (system.signature().p(), system.signature().m());
    if degrees.outputs.len() != p {
        return Err(LieError::DimensionMismatch {
            what: "relative degrees",
            expected: p,
            found: degrees.outputs.len(),
        }
        .into());
    }
    let degrees = match &degrees.vector {
        Some(v) => v.clone(),
        None => {
            let output = degrees
                .outputs
                .iter()
                .position(|o| o.relative_degree.is_none())
                .unwrap_or(0);
            return Err(AnalysisError::NoRelativeDegree {
                output,
                name: system.signature().outputs()[output].clone(),
            });
        }
    };
    let evaluated = over_samples(system, config, |x| {
        let at = decoupling_matrix_of(system, &degrees, x)?;
        decoupling_rank(&at.a, &at.terms, config)
    })?;
    let ranks: Vec<usize> = evaluated.values.iter().map(|(_, _, r)| r.rank).collect();
    let generic_rank = majority(&ranks);
    let mut singular_samples = Vec::new();
    let mut min_margin = f64::INFINITY;
    for (index, x, report) in &evaluated.values {
        if report.rank < generic_rank {
            singular_samples.push(SingularSample {
                index: *index,
                point: x.clone(),
                value: report.rank as f64,
            });
        } else {
            min_margin = min_margin.min(report.margin);
        }
    }
    Ok(DecouplingReport {
        relative_degree: degrees,
        shape: (p, m),
        generic_rank,
        static_decouplable: p == m && generic_rank == m,
        singular_samples,
        min_margin,
        samples: evaluated.total,
        skipped: evaluated.skipped,
        config: *config,
    })
}

impl fmt::Display for DecouplingReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "decoupling matrix ({}x{}, relative degrees {:?}): generic rank {}, {}",
            self.shape.0,
            self.shape.1,
            self.relative_degree,
            self.generic_rank,
            if self.static_decouplable {
                "nonsingular: static feedback decouples the outputs"
            } else {
                "singular: no static decoupling"
            }
        )?;
        writeln!(
            f,
            "  rank drops at {} of {} samples ({} skipped); smallest margin {:.2e}",
            self.singular_samples.len(),
            self.samples,
            self.skipped,
            self.min_margin
        )
    }
}
