//! Relative degrees: the first order k at which an input reaches an output,
//! L_g L_f^(k−1) hᵢ ≢ 0.

use std::fmt;

use lieflow_core::{ControlAffine, LieError, System};
use nalgebra::DMatrix;
use serde::Serialize;

use crate::samples::{SingularSample, over_samples};
use crate::{AnalysisConfig, Result};

/// L_gⱼ L_f^k hᵢ(x) for k < K at one point, with the size of the terms behind each entry.
#[derive(Debug, Clone, PartialEq)]
pub struct InputReach {
    /// `values[k]` is the p × m matrix [L_gⱼ L_f^k hᵢ(x)].
    pub values: Vec<DMatrix<f64>>,
    /// `terms[k][(i, j)]`: the scale of the zero test, at least Σₗ |∂ₗ(L_f^k hᵢ)| |gⱼₗ| (the
    /// terms of the last product), and, once the order is [refined](InputReach::refine), at
    /// least the size of the terms carried through the whole derivative
    /// ([`System::mixed_lie_term_sizes`]), which sees cancellations inside ∂ₗ(L_f^k hᵢ) too.
    pub terms: Vec<DMatrix<f64>>,
}

impl InputReach {
    /// Raises the term sizes of order k to those carried through the derivative,
    /// [`System::mixed_lie_term_sizes`], where they are larger. Where those sizes are not
    /// finite the terms of the last product are kept.
    pub fn refine(
        &mut self,
        system: &System,
        x: &[f64],
        k: usize,
    ) -> std::result::Result<(), LieError> {
        match system.mixed_lie_term_sizes(x, k) {
            Ok(sizes) => {
                self.terms[k] = self.terms[k].zip_map(&sizes, f64::max);
                Ok(())
            }
            Err(LieError::NonFinite { .. }) => Ok(()),
            Err(e) => Err(e),
        }
    }

    /// The zero-test ratio of entry (i, j) at order k: |L_gⱼ L_f^k hᵢ| / `terms[k][(i, j)]`
    /// (0 for an exact zero). It does not depend on the units of states, inputs or time.
    pub fn entry_ratio(&self, k: usize, i: usize, j: usize) -> f64 {
        let terms = self.terms[k][(i, j)];
        if terms > 0.0 {
            self.values[k][(i, j)].abs() / terms
        } else {
            0.0
        }
    }

    /// The zero-test ratio of row i at order k: the largest over the inputs.
    pub fn ratio(&self, k: usize, i: usize) -> f64 {
        (0..self.values[k].ncols())
            .map(|j| self.entry_ratio(k, i, j))
            .fold(0.0, f64::max)
    }
}

/// L_gⱼ L_f^k hᵢ(x) for k = 0..orders−1 as ∇(L_f^k hᵢ) · gⱼ, with the term sizes of every
/// order [refined](InputReach::refine), on the system's runtime form ([`System::of`]).
pub fn input_reach(
    system: &impl ControlAffine,
    x: &[f64],
    orders: usize,
) -> std::result::Result<InputReach, LieError> {
    let system = System::of(system)?;
    let mut reach = input_reach_of(&system, x, orders)?;
    for k in 0..orders {
        reach.refine(&system, x, k)?;
    }
    Ok(reach)
}

/// [`input_reach`] on the graph, with the terms of the last product only: the gradients of
/// L_f^k h by Taylor propagation, at any order.
pub(crate) fn input_reach_of(
    system: &System,
    x: &[f64],
    orders: usize,
) -> std::result::Result<InputReach, LieError> {
    let n = system.signature().n();
    if orders == 0 {
        return Ok(InputReach {
            values: Vec::new(),
            terms: Vec::new(),
        });
    }
    // Only the states that some gⱼ(x) moves enter ∇(L_f^k hᵢ)·gⱼ and its terms.
    let (_, g, _) = system.fields_at(x)?;
    let moved: Vec<usize> = (0..n)
        .filter(|&l| g.row(l).iter().any(|v| *v != 0.0))
        .collect();
    let g = g.select_rows(&moved);
    let gradients = system.lie_gradients(x, orders, &moved)?;
    Ok(InputReach {
        values: gradients.iter().map(|rows| rows * &g).collect(),
        terms: gradients.iter().map(|rows| rows.abs() * g.abs()).collect(),
    })
}

/// The relative degree of one output and the evidence.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputDegree {
    /// The output's name.
    pub output: String,
    /// The generic relative degree rᵢ (L_g L_f^(r−1) hᵢ ≢ 0, L_g L_f^k hᵢ ≡ 0 for k < r − 1),
    /// or `None` when no input reaches the output (all orders below n vanish identically).
    pub relative_degree: Option<usize>,
    /// The samples where L_g L_f^(r−1) hᵢ vanishes although not identically: the relative
    /// degree is not defined there (e.g. x₁ x₄ = 0 for the ball and beam).
    pub not_well_defined: Vec<SingularSample>,
    /// How far the decision "L_g L_f^(r−1) hᵢ is not zero" clears the zero test at the other
    /// samples: the smallest zero-test ratio divided by the threshold (10⁶: six orders of
    /// magnitude to spare).
    pub margin: f64,
}

/// Relative degrees of all outputs, decided over samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RelativeDegreeReport {
    /// The system's name.
    pub system: String,
    /// One entry per output.
    pub outputs: Vec<OutputDegree>,
    /// The vector relative degree (r₁, …, r_p) when every output has one.
    pub vector: Option<Vec<usize>>,
    /// Samples drawn.
    pub samples: usize,
    /// Samples skipped (model not finite there).
    pub skipped: usize,
    /// The settings.
    pub config: AnalysisConfig,
}

/// The relative degree of every output of `system` (Isidori 1995, §1.2 and §5.1):
///
/// ```math
/// r_i = \min \lbrace k \ge 1 : L_{g_j} L_f^{k-1} h_i \not\equiv 0 \text{ for some } j \rbrace,
/// ```
///
/// decided with the zero test of [`AnalysisConfig`] at every sample, against the size of the
/// terms carried through the derivative ([`InputReach::refine`]), so that an entry whose
/// terms cancel identically is zero however the cancellation happens; orders up to $n$ are
/// examined.
pub fn relative_degree(
    system: &impl ControlAffine,
    config: &AnalysisConfig,
) -> Result<RelativeDegreeReport> {
    relative_degree_of(&*System::of(system)?, config)
}

/// [`relative_degree`] on the runtime form.
pub(crate) fn relative_degree_of(
    system: &System,
    config: &AnalysisConfig,
) -> Result<RelativeDegreeReport> {
    let signature = system.signature();
    let (n, p) = (signature.n(), signature.p());
    let mut evaluated = over_samples(system, config, |x| input_reach_of(system, x, n))?;
    // The orders refined so far (the same at every sample).
    let mut refined = vec![false; n];
    let mut outputs = Vec::with_capacity(p);
    for i in 0..p {
        let mut degree = None;
        for (k, refined) in refined.iter_mut().enumerate() {
            // Term sizes only make ratios smaller: refine an order only where the last
            // product's terms alone call an entry nonzero.
            let candidate = evaluated
                .values
                .iter()
                .any(|(_, _, reach)| !config.vanishes(reach.ratio(k, i), 1.0));
            if !candidate {
                continue;
            }
            if !*refined {
                for (_, x, reach) in &mut evaluated.values {
                    reach.refine(system, x, k)?;
                }
                *refined = true;
            }
            if evaluated
                .values
                .iter()
                .any(|(_, _, reach)| !config.vanishes(reach.ratio(k, i), 1.0))
            {
                degree = Some(k);
                break;
            }
        }
        let mut not_well_defined = Vec::new();
        let mut margin = f64::INFINITY;
        if let Some(k) = degree {
            for (index, x, reach) in &evaluated.values {
                let ratio = reach.ratio(k, i);
                if config.vanishes(ratio, 1.0) {
                    not_well_defined.push(SingularSample {
                        index: *index,
                        point: x.clone(),
                        value: ratio,
                    });
                } else {
                    margin = margin.min(ratio / config.zero_rtol());
                }
            }
        }
        outputs.push(OutputDegree {
            output: signature.outputs()[i].clone(),
            relative_degree: degree.map(|k| k + 1),
            not_well_defined,
            margin,
        });
    }
    let vector = outputs.iter().map(|o| o.relative_degree).collect();
    Ok(RelativeDegreeReport {
        system: signature.name().to_string(),
        outputs,
        vector,
        samples: evaluated.total,
        skipped: evaluated.skipped,
        config: *config,
    })
}

impl fmt::Display for RelativeDegreeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "relative degrees of {} ({} samples, {} skipped, zero test {:.0e}):",
            self.system,
            self.samples,
            self.skipped,
            self.config.zero_rtol()
        )?;
        for o in &self.outputs {
            match o.relative_degree {
                Some(r) => write!(f, "  {}: r = {r} (margin {:.2e})", o.output, o.margin)?,
                None => write!(f, "  {}: no input reaches it", o.output)?,
            }
            if o.not_well_defined.is_empty() {
                writeln!(f)?;
            } else {
                writeln!(f, ", not defined at {} samples", o.not_well_defined.len())?;
            }
        }
        match &self.vector {
            Some(v) => writeln!(
                f,
                "  vector relative degree {v:?}, sum {}",
                v.iter().sum::<usize>()
            ),
            None => writeln!(f, "  no vector relative degree"),
        }
    }
}
