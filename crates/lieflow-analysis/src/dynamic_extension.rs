//! The dynamic-extension algorithm (Descusse & Moog 1985; Nijmeijer & van der Schaft 1990,
//! ch. 8; Isidori 1995, §5.4): decoupling a square system whose decoupling matrix is singular
//! by static feedback plus integrators, generically for any system. Each step is a graph →
//! graph composition ([`crate::extension_step`]), so the loop runs as many steps as the
//! system needs.

use std::fmt;

use lieflow_core::{ControlAffine, LieError, System, majority};
use lieflow_core::{RankReport, numerical_rank_with_terms};
use nalgebra::DMatrix;
use serde::Serialize;

use crate::decoupling::{decoupling_matrix_of, decoupling_of};
use crate::extension_step::{Compensator, Pivots, extension_step};
use crate::samples::{SingularSample, over_samples};
use crate::{AnalysisConfig, AnalysisError, DecouplingReport, Result, StaticDecoupling};

/// The pivots of one step and the slots that get an integrator.
struct Plan {
    rows: Vec<usize>,
    columns: Vec<usize>,
    integrated: Vec<usize>,
    /// The smallest rank margin of A_IJ over the samples, and where.
    weakest: Option<(f64, Vec<f64>)>,
}

/// The generic rank of the submatrices A[rows, columns] over the sampled matrices.
fn sub_rank(
    samples: &[(DMatrix<f64>, DMatrix<f64>)],
    rows: &[usize],
    columns: &[usize],
    config: &AnalysisConfig,
) -> Result<usize> {
    let ranks = samples
        .iter()
        .map(|(a, t)| {
            let pick = |m: &DMatrix<f64>| {
                DMatrix::from_fn(rows.len(), columns.len(), |r, c| m[(rows[r], columns[c])])
            };
            Ok(crate::decoupling::decoupling_rank(&pick(a), &pick(t), config)?.rank)
        })
        .collect::<Result<Vec<usize>>>()?;
    Ok(majority(&ranks))
}

/// Chooses pivot outputs and inputs greedily (in order, each raising the generic rank), and
/// the slots whose w still appears in the other outputs: C = A_OJ A_IJ⁻¹ generically ≠ 0,
/// by the zero test against the term sizes T of A carried through the product and the
/// inverse to first order, T_C = T_OJ |A_IJ⁻¹| + |A_OJ| |A_IJ⁻¹| T_IJ |A_IJ⁻¹|.
fn plan(system: &System, degrees: &[usize], config: &AnalysisConfig) -> Result<Plan> {
    let (m, p) = (system.signature().m(), system.signature().p());
    let evaluated = over_samples(system, config, |x| {
        let at = decoupling_matrix_of(system, degrees, x)?;
        Ok((at.a, at.terms))
    })?;
    let samples: Vec<(DMatrix<f64>, DMatrix<f64>)> =
        evaluated.values.iter().map(|(_, _, v)| v.clone()).collect();
    let all: Vec<usize> = (0..m).collect();
    let mut rows = Vec::new();
    for i in 0..p {
        let trial: Vec<usize> = rows.iter().copied().chain([i]).collect();
        if sub_rank(&samples, &trial, &all, config)? > rows.len() {
            rows = trial;
        }
    }
    let mut columns = Vec::new();
    for j in 0..m {
        let trial: Vec<usize> = columns.iter().copied().chain([j]).collect();
        if columns.len() < rows.len() && sub_rank(&samples, &rows, &trial, config)? > columns.len()
        {
            columns = trial;
        }
    }
    let others: Vec<usize> = (0..p).filter(|i| !rows.contains(i)).collect();
    let rho = rows.len();
    let mut votes = vec![0usize; rho];
    let mut weakest: Option<(f64, Vec<f64>)> = None;
    for ((_, x, _), (a, t)) in evaluated.values.iter().zip(&samples) {
        let a_ij = DMatrix::from_fn(rho, rho, |r, c| a[(rows[r], columns[c])]);
        let t_ij = DMatrix::from_fn(rho, rho, |r, c| t[(rows[r], columns[c])]);
        let report: RankReport = numerical_rank_with_terms(
            &a_ij.transpose(),
            &t_ij.transpose(),
            &vec![1.0; rho],
            config.rank_policy(),
        )?;
        if weakest.as_ref().is_none_or(|(w, _)| report.margin < *w) {
            weakest = Some((report.margin, x.clone()));
        }
        let Some(inverse) = a_ij.clone().try_inverse() else {
            continue;
        };
        let a_oj = DMatrix::from_fn(others.len(), rho, |r, c| a[(others[r], columns[c])]);
        let t_oj = DMatrix::from_fn(others.len(), rho, |r, c| t[(others[r], columns[c])]);
        let coupling = &a_oj * &inverse;
        let spread = inverse.abs();
        let coupling_terms = &t_oj * &spread + a_oj.abs() * &spread * &t_ij * &spread;
        for (s, vote) in votes.iter_mut().enumerate() {
            let appears = (0..others.len())
                .any(|r| !config.vanishes(coupling[(r, s)], coupling_terms[(r, s)]));
            if appears {
                *vote += 1;
            }
        }
    }
    let integrated = (0..rho).filter(|&s| 2 * votes[s] > samples.len()).collect();
    Ok(Plan {
        rows,
        columns,
        integrated,
        weakest,
    })
}

/// What the algorithm found at one stage.
enum Stage {
    /// The decoupling matrix is generically nonsingular.
    Decoupled(DecouplingReport),
    /// Singular: another step is needed.
    Singular(DecouplingReport),
    /// An output that no input reaches: the system is not right-invertible.
    Unreachable(usize),
}

impl Stage {
    /// The stage a decoupling report decides.
    fn of(report: DecouplingReport) -> Self {
        if report.static_decouplable {
            Stage::Decoupled(report)
        } else {
            Stage::Singular(report)
        }
    }
}

fn stage(system: &System, config: &AnalysisConfig) -> Result<Stage> {
    match decoupling_of(system, config) {
        Ok((_, report)) => Ok(Stage::of(report)),
        Err(AnalysisError::NoRelativeDegree { output, .. }) => Ok(Stage::Unreachable(output)),
        Err(e) => Err(e),
    }
}

/// One step of the algorithm, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepReport {
    /// 1, 2, …
    pub step: usize,
    /// The relative degrees of the system the step starts from.
    pub relative_degree: Vec<usize>,
    /// The generic rank ρ of its decoupling matrix.
    pub decoupling_rank: usize,
    /// The pivot outputs I (linearized and decoupled by the step's feedback).
    pub pivot_outputs: Vec<String>,
    /// The pivot inputs J (solved for).
    pub pivot_inputs: Vec<String>,
    /// The integrators added, named after the pivot outputs whose w they integrate.
    pub integrators: Vec<String>,
    /// The smallest rank margin of A_IJ(x) over the samples and the sample where it occurs:
    /// the nearest approach to the singular set of the step's feedback.
    pub weakest_sample: Option<SingularSample>,
}

/// How the algorithm ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ExtensionOutcome {
    /// The (extended) system is statically decouplable.
    Decoupled,
    /// An output is reached by no input: not right-invertible.
    NotRightInvertible,
    /// Still singular after the steps allowed (n by default, the bound of the theory): not
    /// right-invertible; the decoupling rank reported is then the differential output rank.
    StepLimit,
}

/// The result of the dynamic-extension algorithm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicExtensionReport {
    /// The system's name.
    pub system: String,
    /// The steps taken.
    pub steps: Vec<StepReport>,
    /// How it ended.
    pub outcome: ExtensionOutcome,
    /// dim ξ, the number of integrators.
    pub integrators: usize,
    /// The relative degrees of the final (extended) system.
    pub relative_degree: Vec<usize>,
    /// Σ rᵢ = n + dim ξ: the extended closed loop is fully linearizable (no zero dynamics).
    pub fully_linearizable: bool,
    /// The generic rank of the final decoupling matrix: the differential output rank ρ* when
    /// the algorithm has run to its end (ρ* = m: right-invertible).
    pub differential_output_rank: usize,
    /// The final decoupling matrix over the samples of the extended state (x, ξ): its rank
    /// drops there are the singular set of the last step.
    pub final_decoupling: DecouplingReport,
    /// The settings.
    pub config: AnalysisConfig,
}

/// The result of the algorithm: the report, the extended system and the compensator.
#[derive(Debug, Clone)]
pub struct DynamicExtension {
    /// The report.
    pub report: DynamicExtensionReport,
    /// The extended system (x, ξ) with inputs v, a runtime system composed step by step; when
    /// `report.outcome` is `Decoupled`, its decoupling matrix is generically nonsingular and
    /// [`crate::StaticDecoupling`] of it gives yᵢ^(rᵢ) = vᵢ.
    pub extended: System,
    /// The original input u = c(z) + d(z) v as nodes of the extended graph (`None` when no
    /// step was taken: u = v).
    compensator: Option<Compensator>,
}

/// A dynamic extension serializes as its report (the extended system is a graph).
impl Serialize for DynamicExtension {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        self.report.serialize(serializer)
    }
}

impl DynamicExtension {
    /// The original system's input for the extended state z = (x, ξ) and the extended
    /// inputs: the compensator's output map u = c(z) + d(z) v, composed through the steps.
    /// `None` where a step's feedback is singular.
    pub fn original_input(&self, z: &[f64], inputs: &[f64]) -> Result<Option<Vec<f64>>> {
        let s = self.extended.signature();
        if z.len() != s.n() || inputs.len() != s.m() {
            return Err(LieError::DimensionMismatch {
                what: "extended state and inputs",
                expected: s.n() + s.m(),
                found: z.len() + inputs.len(),
            }
            .into());
        }
        let Some(compensator) = &self.compensator else {
            return Ok(Some(inputs.to_vec()));
        };
        let nodes: Vec<_> = compensator
            .c
            .iter()
            .chain(&compensator.d)
            .copied()
            .collect();
        let values = match self.extended.eval_nodes(z, &nodes) {
            Ok(values) => values,
            Err(LieError::NonFinite { .. }) => return Ok(None),
            Err(e) => return Err(e.into()),
        };
        let m0 = compensator.c.len();
        let (c, d) = values.split_at(m0);
        Ok(Some(
            (0..m0)
                .map(|r| {
                    c[r] + (0..inputs.len())
                        .map(|k| d[k * m0 + r] * inputs[k])
                        .sum::<f64>()
                })
                .collect(),
        ))
    }

    /// The closed loop of the compensator: the extended system under its decoupling feedback,
    /// on the state (x, ξ) with inputs v, so that yᵢ^(rᵢ) = vᵢ. An error when the algorithm
    /// did not decouple the system.
    pub fn closed_loop(&self) -> Result<StaticDecoupling> {
        if self.report.outcome != ExtensionOutcome::Decoupled {
            return Err(AnalysisError::SingularDecoupling {
                rank: self.report.differential_output_rank,
                size: self.extended.signature().m(),
            });
        }
        StaticDecoupling::new(&self.extended, &self.report.relative_degree)
    }

    /// The compensator at the extended state z = (x, ξ) and the new inputs v:
    /// (ξ̇, u) with ξ̇ = a(x, ξ) + b(x, ξ) v and u = c(x, ξ) + d(x, ξ) v, the input of the
    /// original system. `None` where the compensator is singular.
    pub fn compensator(&self, z: &[f64], v: &[f64]) -> Result<Option<(Vec<f64>, Vec<f64>)>> {
        let closed = self.closed_loop()?;
        let n0 = self.extended.signature().n() - self.report.integrators;
        let m = v.len();
        if m != self.extended.signature().m() || z.len() != self.extended.signature().n() {
            return Err(LieError::DimensionMismatch {
                what: "extended state and inputs",
                expected: self.extended.signature().n(),
                found: z.len(),
            }
            .into());
        }
        let Some((alpha, beta)) = closed.feedback(z)? else {
            return Ok(None);
        };
        // The inputs of the extended system, then the original input and ξ̇.
        let w: Vec<f64> = (0..m)
            .map(|i| alpha[i] + (0..m).map(|k| beta[k * m + i] * v[k]).sum::<f64>())
            .collect();
        let Some(u) = self.original_input(z, &w)? else {
            return Ok(None);
        };
        let (rate, g, _) = match self.extended.fields_at(z) {
            Ok(fields) => fields,
            Err(LieError::NonFinite { .. }) => return Ok(None),
            Err(e) => return Err(e.into()),
        };
        let xi_rate = (n0..z.len())
            .map(|i| rate[i] + (0..m).map(|j| g[(i, j)] * w[j]).sum::<f64>())
            .collect();
        Ok(Some((xi_rate, u)))
    }
}

/// The report of one step.
fn step_report(
    base: &System,
    degrees: &[usize],
    rank: usize,
    step: usize,
    plan: &Plan,
) -> StepReport {
    let s = base.signature();
    StepReport {
        step,
        relative_degree: degrees.to_vec(),
        decoupling_rank: rank,
        pivot_outputs: plan.rows.iter().map(|&i| s.outputs()[i].clone()).collect(),
        pivot_inputs: plan
            .columns
            .iter()
            .map(|&j| s.inputs()[j].clone())
            .collect(),
        integrators: plan
            .integrated
            .iter()
            .map(|&q| format!("w for {}", s.outputs()[plan.rows[q]]))
            .collect(),
        weakest_sample: plan.weakest.clone().map(|(value, point)| SingularSample {
            index: 0,
            point,
            value,
        }),
    }
}

/// The sampling box of the integrator states, [−1, 1].
const XI_HALF_WIDTH: f64 = 1.0;

/// The dynamic-extension algorithm on a square system with at most n steps (n the number of
/// states), the bound of the theory: see [`dynamic_extension_with_steps`].
pub fn dynamic_extension(
    system: &impl ControlAffine,
    config: &AnalysisConfig,
) -> Result<DynamicExtension> {
    dynamic_extension_with_steps(system, config, system.signature().n())
}

/// The dynamic-extension algorithm on a square system: repeat (relative degrees, decoupling
/// matrix of rank ρ < m, a regular static feedback decoupling ρ outputs, integrators on the
/// inputs that still reach the others) until the decoupling matrix is generically
/// nonsingular, an output is unreachable, or `max_steps` steps were taken. Each step composes
/// a new runtime [`System`] from the last one's graph, so the number of steps and the
/// relative degrees inside them are not bounded by types. A model that is not yet a runtime
/// system is recorded once ([`System::of`]).
pub fn dynamic_extension_with_steps(
    system: &impl ControlAffine,
    config: &AnalysisConfig,
    max_steps: usize,
) -> Result<DynamicExtension> {
    let current = System::of(system)?.into_owned();
    square(&current)?;
    let start = stage(&current, config)?;
    extend(current, start, config, max_steps)
}

/// The dynamic-extension algorithm (at most n steps, as [`dynamic_extension`]) on a square
/// system whose decoupling matrix is already decided: `decoupling` is the
/// [`crate::decoupling_from`] report of `system` with `config`, and the algorithm starts from
/// its relative degrees and generic rank instead of computing them again.
pub fn dynamic_extension_from(
    system: &impl ControlAffine,
    decoupling: &DecouplingReport,
    config: &AnalysisConfig,
) -> Result<DynamicExtension> {
    let current = System::of(system)?.into_owned();
    square(&current)?;
    let s = current.signature();
    if decoupling.shape != (s.p(), s.m()) || decoupling.relative_degree.len() != s.p() {
        return Err(LieError::DimensionMismatch {
            what: "decoupling report (outputs)",
            expected: s.p(),
            found: decoupling.relative_degree.len(),
        }
        .into());
    }
    let start = Stage::of(decoupling.clone());
    let n = s.n();
    extend(current, start, config, n)
}

/// p = m, or [`AnalysisError::NotSquare`].
fn square(system: &System) -> Result<()> {
    let s = system.signature();
    if s.p() != s.m() {
        return Err(AnalysisError::NotSquare {
            outputs: s.p(),
            inputs: s.m(),
        });
    }
    Ok(())
}

/// The loop of the algorithm from the stage `start` of `current`, at most `max_steps` steps.
fn extend(
    mut current: System,
    start: Stage,
    config: &AnalysisConfig,
    max_steps: usize,
) -> Result<DynamicExtension> {
    let s = current.signature();
    let n0 = s.n();
    let name = s.name().to_string();
    let finish = |extended: System,
                  compensator: Option<Compensator>,
                  steps: Vec<StepReport>,
                  outcome,
                  report: DecouplingReport| {
        let n = extended.signature().n();
        let degrees = report.relative_degree.clone();
        let total: usize = degrees.iter().sum();
        DynamicExtension {
            report: DynamicExtensionReport {
                system: name.clone(),
                steps,
                outcome,
                integrators: n - n0,
                fully_linearizable: outcome == ExtensionOutcome::Decoupled && total == n,
                relative_degree: degrees,
                differential_output_rank: report.generic_rank,
                final_decoupling: report,
                config: *config,
            },
            extended,
            compensator,
        }
    };
    let mut compensator: Option<Compensator> = None;
    let mut steps = Vec::new();
    let mut report = match start {
        Stage::Decoupled(r) => {
            return Ok(finish(current, None, steps, ExtensionOutcome::Decoupled, r));
        }
        Stage::Singular(r) => r,
        Stage::Unreachable(i) => return Err(unreachable_output(&current, i)),
    };
    for step in 1..=max_steps {
        let degrees = &report.relative_degree;
        let plan = plan(&current, degrees, config)?;
        if plan.rows.is_empty() {
            return Err(AnalysisError::NoPivot {
                step,
                rank: report.generic_rank,
            });
        }
        steps.push(step_report(
            &current,
            degrees,
            report.generic_rank,
            step,
            &plan,
        ));
        let pivots = Pivots {
            rows: plan.rows,
            columns: plan.columns,
            integrated: plan.integrated,
        };
        let (next, carried) = extension_step(
            &current,
            degrees,
            &pivots,
            step,
            compensator.as_ref(),
            XI_HALF_WIDTH,
        )?;
        compensator = Some(carried);
        match stage(&next, config)? {
            Stage::Decoupled(r) => {
                return Ok(finish(
                    next,
                    compensator,
                    steps,
                    ExtensionOutcome::Decoupled,
                    r,
                ));
            }
            Stage::Singular(r) => {
                report = r;
                current = next;
            }
            Stage::Unreachable(_) => {
                return Ok(finish(
                    next,
                    compensator,
                    steps,
                    ExtensionOutcome::NotRightInvertible,
                    report,
                ));
            }
        }
    }
    Ok(finish(
        current,
        compensator,
        steps,
        ExtensionOutcome::StepLimit,
        report,
    ))
}

fn unreachable_output(system: &System, output: usize) -> AnalysisError {
    AnalysisError::NoRelativeDegree {
        output,
        name: system
            .signature()
            .outputs()
            .get(output)
            .cloned()
            .unwrap_or_default(),
    }
}

impl fmt::Display for DynamicExtensionReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "dynamic extension of {}:", self.system)?;
        for s in &self.steps {
            writeln!(
                f,
                "  step {}: relative degrees {:?}, decoupling rank {}; decouple {} with {}; integrators on {}",
                s.step,
                s.relative_degree,
                s.decoupling_rank,
                s.pivot_outputs.join(", "),
                s.pivot_inputs.join(", "),
                if s.integrators.is_empty() {
                    "nothing".to_string()
                } else {
                    s.integrators.join(", ")
                }
            )?;
        }
        writeln!(
            f,
            "  {:?} with {} integrator(s): relative degrees {:?} (sum {}), differential output rank {}, {}",
            self.outcome,
            self.integrators,
            self.relative_degree,
            self.relative_degree.iter().sum::<usize>(),
            self.differential_output_rank,
            if self.fully_linearizable {
                "fully linearizable"
            } else {
                "not fully linearizable"
            }
        )
    }
}
