//! The dynamic-extension algorithm (Descusse & Moog 1985; Nijmeijer & van der Schaft 1990,
//! ch. 8; Isidori 1995, §5.4): decoupling a square system whose decoupling matrix is singular
//! by static feedback plus integrators, generically for any system.

use std::fmt;

use lieflow_core::{ControlAffine, Domain, LieError, Scalar, Signature, majority};
use lieflow_core::{RankReport, numerical_rank_with_terms};
use nalgebra::{DMatrix, DVector};
use num_dual::linalg::LU;
use serde::Serialize;

use crate::decoupling::{NESTED_FEEDBACK_CAPACITY, decoupling_nested};
use crate::samples::{SingularSample, over_samples};
use crate::{
    AnalysisConfig, AnalysisError, DecouplingReport, Result, StaticDecoupling, decoupling,
    decoupling_matrix,
};

/// One step of the algorithm applied to a base system with relative degrees r and a decoupling
/// matrix A(x) of generic rank ρ < m, with pivot outputs I and pivot inputs J (|I| = |J| = ρ,
/// A_IJ generically invertible) and K the other inputs:
///
/// ```text
/// u_J = A_IJ(x)⁻¹ (w_I − b_I(x) − A_IK(x) w_K),    u_K = w_K,
/// ```
///
/// so that y_I^(r_I) = w_I while the other outputs see y_O^(r_O) = b′ + A_OJ A_IJ⁻¹ w_I (the
/// columns of the feedback that multiply w_K span the kernel of A). Each w_s that still appears
/// there gets an integrator, ξ_s = w_s, ξ̇_s = v_s: the extended state is (x, ξ) and the
/// extended inputs are v_s for the integrated slots and w_s for the others. This is the
/// paper's (36)–(43) for the robot (I = J = {1}: y₁ and μ₁, one integrator on w₁ = u₁).
///
/// The feedback is computed inside the generic evaluation (Taylor path, `num_dual::linalg`),
/// so the extended system is an ordinary [`ControlAffine`] system. Where A_IJ(x) is singular it
/// evaluates to NaN.
#[derive(Debug, Clone)]
pub struct ExtensionStep<B> {
    base: B,
    degrees: Vec<usize>,
    rows: Vec<usize>,
    columns: Vec<usize>,
    others: Vec<usize>,
    integrated: Vec<usize>,
    signature: Signature,
}

impl<B: ControlAffine> ExtensionStep<B> {
    /// The step with the given pivots and integrated slots (indices into 0..ρ); `step` numbers
    /// the names of the new states (`xi<step>_<slot>`) and `xi_half_width` sets their sampling
    /// box [−w, w].
    pub fn new(
        base: B,
        degrees: &[usize],
        rows: &[usize],
        columns: &[usize],
        integrated: &[usize],
        step: usize,
        xi_half_width: f64,
    ) -> Result<Self> {
        let s = base.signature();
        let (n, m, p) = (s.n(), s.m(), s.p());
        if p != m {
            return Err(AnalysisError::NotSquare {
                outputs: p,
                inputs: m,
            });
        }
        let rho = rows.len();
        let valid = |v: &[usize], bound: usize| {
            v.iter()
                .enumerate()
                .all(|(k, &i)| i < bound && !v[..k].contains(&i))
        };
        if columns.len() != rho || !valid(rows, p) || !valid(columns, m) || !valid(integrated, rho)
        {
            return Err(LieError::IndexOutOfRange {
                what: "pivot rows, columns or integrated slots",
                index: rho,
                count: m,
            }
            .into());
        }
        if degrees.len() != p || degrees.iter().any(|&r| r == 0 || r > n) {
            return Err(LieError::DimensionMismatch {
                what: "relative degrees (each in 1..=n)",
                expected: p,
                found: degrees.len(),
            }
            .into());
        }
        if let Some(&r) = degrees.iter().find(|&&r| r >= NESTED_FEEDBACK_CAPACITY) {
            return Err(LieError::OrderTooHigh {
                order: r,
                max: NESTED_FEEDBACK_CAPACITY - 1,
                path: "taylor (nested feedback)",
            }
            .into());
        }
        let others: Vec<usize> = (0..m).filter(|j| !columns.contains(j)).collect();
        let mut states: Vec<String> = s.states().to_vec();
        states.extend(integrated.iter().map(|q| format!("xi{step}_{}", q + 1)));
        let inputs: Vec<String> = (0..m).map(|k| format!("v{step}_{}", k + 1)).collect();
        let mut lo = s.domain().lo().to_vec();
        let mut hi = s.domain().hi().to_vec();
        lo.extend(integrated.iter().map(|_| -xi_half_width));
        hi.extend(integrated.iter().map(|_| xi_half_width));
        let signature = Signature::from_names(
            format!("{}+{}", s.name(), integrated.len()),
            states,
            inputs,
            s.outputs().to_vec(),
            Domain::new(lo, hi)?,
        )?;
        Ok(Self {
            degrees: degrees.to_vec(),
            rows: rows.to_vec(),
            columns: columns.to_vec(),
            others,
            integrated: integrated.to_vec(),
            base,
            signature,
        })
    }

    /// The base system.
    pub fn base(&self) -> &B {
        &self.base
    }

    /// The base input u = α(x) + β(x) w̄ for the extended state z = (x, ξ) and the extended
    /// inputs, with w̄ₛ = ξ for integrated slots and the input itself for the others; `None`
    /// where A_IJ is singular.
    pub fn base_input<S: Scalar>(&self, z: &[S], inputs: &[S]) -> Option<Vec<S>> {
        let n = self.base.signature().n();
        let m = self.signature.m();
        let mut w = inputs.to_vec();
        for (q, &slot) in self.integrated.iter().enumerate() {
            w[slot] = z[n + q];
        }
        let (alpha, beta) = self.feedback(&z[..n])?;
        Some(
            (0..m)
                .map(|i| (0..m).fold(alpha[i], |acc, k| acc + beta[(i, k)] * w[k]))
                .collect(),
        )
    }

    /// α(x) (m) and β(x) (m × m) with u = α + β w.
    fn feedback<S: Scalar>(&self, x: &[S]) -> Option<(DVector<S>, DMatrix<S>)> {
        let m = self.signature.m();
        let rho = self.rows.len();
        let (a, b) = decoupling_nested(&self.base, &self.degrees, x);
        let a_ij = DMatrix::from_fn(rho, rho, |r, c| a[(self.rows[r], self.columns[c])]);
        let lu = LU::new(a_ij).ok()?;
        let mut alpha = DVector::<S>::zeros(m);
        let mut beta = DMatrix::<S>::zeros(m, m);
        let b_i = DVector::from_fn(rho, |r, _| b[self.rows[r]]);
        let alpha_j = lu.solve(&-b_i);
        for (c, &j) in self.columns.iter().enumerate() {
            alpha[j] = alpha_j[c];
        }
        for s in 0..rho {
            let e = DVector::from_fn(rho, |r, _| if r == s { S::one() } else { S::zero() });
            let col = lu.solve(&e);
            for (c, &j) in self.columns.iter().enumerate() {
                beta[(j, s)] = col[c];
            }
        }
        for (k, &uk) in self.others.iter().enumerate() {
            let a_ik = DVector::from_fn(rho, |r, _| a[(self.rows[r], uk)]);
            let col = lu.solve(&-a_ik);
            for (c, &j) in self.columns.iter().enumerate() {
                beta[(j, rho + k)] = col[c];
            }
            beta[(uk, rho + k)] = S::one();
        }
        Some((alpha, beta))
    }
}

impl<B: ControlAffine> ControlAffine for ExtensionStep<B> {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, z: &[S], out: &mut [S]) {
        let bs = self.base.signature();
        let (n, m) = (bs.n(), bs.m());
        let Some(u) = self.base_input(z, &vec![S::zero(); m]) else {
            return out.fill(S::from(f64::NAN));
        };
        let mut g = vec![S::zero(); n * m];
        self.base.drift(&z[..n], &mut out[..n]);
        self.base.input_fields(&z[..n], &mut g);
        for (j, &uj) in u.iter().enumerate() {
            for i in 0..n {
                out[i] += g[j * n + i] * uj;
            }
        }
        out[n..].fill(S::zero());
    }

    fn input_fields<S: Scalar>(&self, z: &[S], out: &mut [S]) {
        let bs = self.base.signature();
        let (n, m) = (bs.n(), bs.m());
        let total = self.signature.n();
        out.fill(S::zero());
        let Some((_, beta)) = self.feedback(&z[..n]) else {
            return out.fill(S::from(f64::NAN));
        };
        let mut g = vec![S::zero(); n * m];
        self.base.input_fields(&z[..n], &mut g);
        for slot in 0..m {
            let column = &mut out[slot * total..(slot + 1) * total];
            if let Some(q) = self.integrated.iter().position(|&s| s == slot) {
                column[n + q] = S::one();
            } else {
                for i in 0..n {
                    column[i] =
                        (0..m).fold(S::zero(), |acc, j| acc + g[j * n + i] * beta[(j, slot)]);
                }
            }
        }
    }

    fn output<S: Scalar>(&self, z: &[S], y: &mut [S]) {
        let n = self.base.signature().n();
        self.base.output(&z[..n], y);
    }
}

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
/// the slots whose w still appears in the other outputs: C = A_OJ A_IJ⁻¹ generically ≠ 0.
fn plan<B: ControlAffine>(system: &B, degrees: &[usize], config: &AnalysisConfig) -> Result<Plan> {
    let (m, p) = (system.signature().m(), system.signature().p());
    let evaluated = over_samples(system, config, |x| {
        let at = decoupling_matrix(system, degrees, x)?;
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
        for (s, vote) in votes.iter_mut().enumerate() {
            let appears = others.iter().any(|&o| {
                let (value, terms) = (0..rho).fold((0.0, 0.0), |(v, t), c| {
                    let term = a[(o, columns[c])] * inverse[(c, s)];
                    (v + term, t + term.abs())
                });
                !config.vanishes(value, terms)
            });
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
    Decoupled(Vec<usize>, DecouplingReport),
    /// Singular: another step is needed.
    Singular(Vec<usize>, DecouplingReport),
    /// An output that no input reaches: the system is not right-invertible.
    Unreachable(usize),
}

fn stage<B: ControlAffine>(system: &B, config: &AnalysisConfig) -> Result<Stage> {
    match decoupling(system, config) {
        Ok((degrees, report)) => {
            let degrees = degrees.vector.unwrap_or_default();
            Ok(if report.static_decouplable {
                Stage::Decoupled(degrees, report)
            } else {
                Stage::Singular(degrees, report)
            })
        }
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
    /// Still singular after [`MAX_EXTENSION_STEPS`] steps: either not right-invertible (the
    /// decoupling rank reported is then the differential output rank) or in need of more steps
    /// than this implementation unrolls.
    StepLimit,
}

/// The number of steps the implementation unrolls (each step nests the system's type once).
pub const MAX_EXTENSION_STEPS: usize = 2;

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

/// The extended system: the original one with 0 to [`MAX_EXTENSION_STEPS`] steps on top.
#[derive(Debug, Clone)]
pub enum Extended<'a, Sys> {
    /// No step was needed.
    Static(&'a Sys),
    /// One step.
    One(Box<ExtensionStep<&'a Sys>>),
    /// Two steps.
    Two(Box<ExtensionStep<ExtensionStep<&'a Sys>>>),
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            Extended::Static($s) => $body,
            Extended::One($s) => $body,
            Extended::Two($s) => $body,
        }
    };
}

impl<Sys: ControlAffine> ControlAffine for Extended<'_, Sys> {
    fn signature(&self) -> &Signature {
        dispatch!(self, s => s.signature())
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        dispatch!(self, s => s.drift(x, f))
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        dispatch!(self, s => s.input_fields(x, g))
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        dispatch!(self, s => s.output(x, y))
    }
}

impl<Sys: ControlAffine> Extended<'_, Sys> {
    /// The original system's input u for the extended state z = (x, ξ) and the extended
    /// inputs: the compensator's output map u = c(x, ξ) + d(x, ξ) v, step by step. `None`
    /// where a step's feedback is singular.
    pub fn original_input(&self, z: &[f64], inputs: &[f64]) -> Option<Vec<f64>> {
        match self {
            Extended::Static(_) => Some(inputs.to_vec()),
            Extended::One(s1) => s1.base_input(z, inputs),
            Extended::Two(s2) => {
                let u1 = s2.base_input(z, inputs)?;
                s2.base().base_input(&z[..s2.base().signature().n()], &u1)
            }
        }
    }
}

/// The algorithm's result: the report and the extended system.
#[derive(Debug, Clone)]
pub struct DynamicExtension<'a, Sys> {
    /// The report.
    pub report: DynamicExtensionReport,
    /// The extended system (x, ξ) with inputs v; when `report.outcome` is `Decoupled`, its
    /// decoupling matrix is generically nonsingular and [`crate::StaticDecoupling`] of it gives
    /// yᵢ^(rᵢ) = vᵢ.
    pub extended: Extended<'a, Sys>,
}

impl<'a, Sys: ControlAffine> DynamicExtension<'a, Sys> {
    /// The closed loop of the compensator: the extended system under its decoupling feedback,
    /// on the state (x, ξ) with inputs v, so that yᵢ^(rᵢ) = vᵢ. An error when the algorithm
    /// did not decouple the system.
    pub fn closed_loop(&self) -> Result<StaticDecoupling<'_, Extended<'a, Sys>>> {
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
        let Some((alpha, beta)) = closed.feedback(z) else {
            return Ok(None);
        };
        let m = v.len();
        if m != self.extended.signature().m() || z.len() != self.extended.signature().n() {
            return Err(LieError::DimensionMismatch {
                what: "extended state and inputs",
                expected: self.extended.signature().n(),
                found: z.len(),
            }
            .into());
        }
        // The inputs of the extended system, then the original input and ξ̇.
        let w: Vec<f64> = (0..m)
            .map(|i| alpha[i] + (0..m).map(|k| beta[k * m + i] * v[k]).sum::<f64>())
            .collect();
        let Some(u) = self.extended.original_input(z, &w) else {
            return Ok(None);
        };
        let mut rate = vec![0.0; z.len()];
        self.extended.drift(z, &mut rate);
        let mut g = vec![0.0; z.len() * m];
        self.extended.input_fields(z, &mut g);
        let xi_rate = (n0..z.len())
            .map(|i| rate[i] + (0..m).map(|j| g[j * z.len() + i] * w[j]).sum::<f64>())
            .collect();
        Ok(Some((xi_rate, u)))
    }
}

/// Builds the next step on `base` and reports it.
fn next_step<B: ControlAffine>(
    base: B,
    degrees: &[usize],
    rank: usize,
    step: usize,
    config: &AnalysisConfig,
) -> Result<(ExtensionStep<B>, StepReport)> {
    let plan = plan(&base, degrees, config)?;
    let s = base.signature();
    let report = StepReport {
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
    };
    let extended = ExtensionStep::new(
        base,
        degrees,
        &plan.rows,
        &plan.columns,
        &plan.integrated,
        step,
        XI_HALF_WIDTH,
    )?;
    Ok((extended, report))
}

/// The sampling box of the integrator states, [−1, 1].
const XI_HALF_WIDTH: f64 = 1.0;

/// The dynamic-extension algorithm on a square system: repeat (relative degrees, decoupling
/// matrix of rank ρ < m, a regular static feedback decoupling ρ outputs, integrators on the
/// inputs that still reach the others) until the decoupling matrix is generically
/// nonsingular, an output is unreachable, or [`MAX_EXTENSION_STEPS`] steps were taken.
pub fn dynamic_extension<'a, Sys: ControlAffine>(
    system: &'a Sys,
    config: &AnalysisConfig,
) -> Result<DynamicExtension<'a, Sys>> {
    let s = system.signature();
    if s.p() != s.m() {
        return Err(AnalysisError::NotSquare {
            outputs: s.p(),
            inputs: s.m(),
        });
    }
    let n0 = s.n();
    let mut steps = Vec::new();
    let finish = |extended: Extended<'a, Sys>,
                  steps: Vec<StepReport>,
                  outcome,
                  degrees: Vec<usize>,
                  report: DecouplingReport| {
        let n = extended.signature().n();
        let total: usize = degrees.iter().sum();
        DynamicExtension {
            report: DynamicExtensionReport {
                system: system.signature().name().to_string(),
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
        }
    };
    let (d0, r0) = match stage(system, config)? {
        Stage::Decoupled(d, r) => {
            return Ok(finish(
                Extended::Static(system),
                steps,
                ExtensionOutcome::Decoupled,
                d,
                r,
            ));
        }
        Stage::Singular(d, r) => (d, r),
        Stage::Unreachable(i) => return Err(unreachable_output(system, i)),
    };
    let (s1, rep) = next_step(system, &d0, r0.generic_rank, 1, config)?;
    steps.push(rep);
    let (d1, r1) = match stage(&s1, config)? {
        Stage::Decoupled(d, r) => {
            return Ok(finish(
                Extended::One(Box::new(s1)),
                steps,
                ExtensionOutcome::Decoupled,
                d,
                r,
            ));
        }
        Stage::Singular(d, r) => (d, r),
        Stage::Unreachable(_) => {
            return Ok(finish(
                Extended::One(Box::new(s1)),
                steps,
                ExtensionOutcome::NotRightInvertible,
                d0,
                r0,
            ));
        }
    };
    let (s2, rep) = next_step(s1, &d1, r1.generic_rank, 2, config)?;
    steps.push(rep);
    Ok(match stage(&s2, config)? {
        Stage::Decoupled(d, r) => finish(
            Extended::Two(Box::new(s2)),
            steps,
            ExtensionOutcome::Decoupled,
            d,
            r,
        ),
        Stage::Singular(d, r) => finish(
            Extended::Two(Box::new(s2)),
            steps,
            ExtensionOutcome::StepLimit,
            d,
            r,
        ),
        Stage::Unreachable(_) => finish(
            Extended::Two(Box::new(s2)),
            steps,
            ExtensionOutcome::NotRightInvertible,
            d1,
            r1,
        ),
    })
}

fn unreachable_output<Sys: ControlAffine>(system: &Sys, output: usize) -> AnalysisError {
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
