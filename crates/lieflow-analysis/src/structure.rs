//! The structural report: every structural analysis of a system decided once, each result
//! passed on to the analyses that build on it — the relative degrees to the decoupling
//! matrix, the decoupling matrix to the dynamic extension and the normal form, both to the
//! zero dynamics.

use std::fmt;

use lieflow_core::{AccessibilityReport, Algebra, ControlAffine, System, accessibility};
use serde::Serialize;

use crate::samples::check_sample_budget;
use crate::{
    AnalysisConfig, AnalysisError, DecouplingReport, DynamicExtension, ExtensionOutcome,
    InputStateReport, NormalFormReport, Part, RelativeDegreeReport, Result,
    automatic_normal_coordinates, decoupling_from, dynamic_extension_from,
    input_state_linearizability, relative_degree,
};

/// The feedback that decouples the outputs, as the zero dynamics are taken under it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Decoupler {
    /// The static feedback u = A(x)⁻¹(v − b(x)): the decoupling matrix is nonsingular.
    Static,
    /// The dynamic extension's compensator, with this many integrators.
    DynamicExtension {
        /// dim ξ.
        integrators: usize,
    },
}

/// The zero dynamics of the decoupled system: the motion that keeps every output at zero.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZeroDynamics {
    /// The feedback that decouples the outputs.
    pub decoupled_by: Decoupler,
    /// The states of the decoupled system: n, or n + dim ξ after a dynamic extension.
    pub states: usize,
    /// The relative degrees of the decoupled system.
    pub relative_degree: Vec<usize>,
    /// The dimension of the zero dynamics, `states` − Σ rᵢ (0: the decoupled system is
    /// fully linearized, nothing is left unobserved by the outputs).
    pub dimension: usize,
}

/// The structure of a system — accessibility, the input-state test, relative degrees,
/// decoupling, the dynamic extension, the normal form and the zero dynamics — each analysis
/// decided once by [`structural_report`]. Each part is a [`Part`]: an analysis that fails (or
/// builds on one that failed) is [`Part::Failed`] and leaves the others decided.
#[derive(Debug, Clone, Serialize)]
pub struct StructuralReport {
    /// The system's name.
    pub system: String,
    /// States.
    pub n: usize,
    /// Inputs.
    pub m: usize,
    /// Outputs.
    pub p: usize,
    /// The accessibility rank condition, rank Lie{f, g₁, …, g_m} = n.
    pub accessibility: Part<AccessibilityReport>,
    /// The input-state test on D₁ ⊂ … ⊂ Dₙ, Dⱼ = span{ad_f^k gᵢ : k < j}.
    pub input_state: Part<InputStateReport>,
    /// The relative degrees rᵢ: the first k with L_g L_f^(k−1) hᵢ ≢ 0.
    pub relative_degree: Part<RelativeDegreeReport>,
    /// The decoupling matrix A = [L_gⱼ L_f^(rᵢ−1) hᵢ] for those relative degrees; not
    /// applicable when an output has none.
    pub decoupling: Part<DecouplingReport>,
    /// The dynamic extension, run when the system is square and its decoupling matrix
    /// singular; not applicable otherwise. It serializes as its report.
    pub dynamic_extension: Part<DynamicExtension>,
    /// The normal-form coordinates (ξ, η) for the relative degrees, η chosen among the
    /// states; applicable when the decoupling matrix has full row rank p, so that the
    /// differentials of the L_f^k hᵢ (k < rᵢ) are independent (Isidori 1995, Lemma 5.1.1).
    pub normal_form: Part<NormalFormReport>,
    /// The zero dynamics under the feedback that decouples the outputs; not applicable when
    /// no feedback does.
    pub zero_dynamics: Part<ZeroDynamics>,
    /// The settings every part was decided with.
    pub config: AnalysisConfig,
}

impl StructuralReport {
    /// The parts that failed, by name, in the order of the report.
    pub fn failures(&self) -> Vec<(&'static str, &AnalysisError)> {
        [
            ("accessibility", self.accessibility.failure()),
            ("input-state test", self.input_state.failure()),
            ("relative degrees", self.relative_degree.failure()),
            ("decoupling matrix", self.decoupling.failure()),
            ("dynamic extension", self.dynamic_extension.failure()),
            ("normal form", self.normal_form.failure()),
            ("zero dynamics", self.zero_dynamics.failure()),
        ]
        .into_iter()
        .filter_map(|(name, e)| e.map(|e| (name, e)))
        .collect()
    }

    /// The most samples that any decided analysis of the system itself skipped because the
    /// model (or a bracket of its fields) is not finite there.
    pub fn skipped_samples(&self) -> usize {
        [
            self.accessibility
                .decided()
                .map(|a| a.closure.skipped.len()),
            self.input_state.decided().map(|r| r.skipped),
            self.relative_degree.decided().map(|r| r.skipped),
            self.decoupling.decided().map(|r| r.skipped),
            self.normal_form.decided().map(|r| r.skipped),
        ]
        .into_iter()
        .flatten()
        .max()
        .unwrap_or(0)
    }

    /// The decoupling matrix that decides whether a feedback decouples: the extended
    /// system's after a dynamic extension, the system's own otherwise.
    pub fn decisive_decoupling(&self) -> Part<&DecouplingReport> {
        match &self.dynamic_extension {
            Part::Decided(e) => Part::Decided(&e.report.final_decoupling),
            Part::Failed(e) => Part::Failed(e.clone()),
            Part::NotApplicable { .. } => self.decoupling.map(|d| d),
        }
    }
}

/// Runs `next` on the decided value of `needed`; a part that needs one that failed fails
/// with its error, one that needs a part that does not apply does not apply either.
fn after<T, U>(needed: &Part<T>, part: &'static str, next: impl FnOnce(&T) -> Part<U>) -> Part<U> {
    match needed {
        Part::Decided(value) => next(value),
        Part::NotApplicable { reason, .. } => Part::not_applicable(part, reason.clone()),
        Part::Failed(e) => Part::Failed(e.clone()),
    }
}

/// The structural report of `system` with the samples and tolerances of `config`, each
/// analysis run once:
///
/// 1. accessibility, rank Lie{f, g₁, …, g_m} = n ([`lieflow_core::accessibility`]);
/// 2. the input-state test ([`input_state_linearizability`]);
/// 3. the relative degrees rᵢ = min{k : L_g L_f^(k−1) hᵢ ≢ 0} ([`relative_degree`]);
/// 4. from them, the decoupling matrix A = [L_gⱼ L_f^(rᵢ−1) hᵢ] ([`decoupling_from`]);
/// 5. from it, when the system is square and A generically singular, the dynamic extension
///    ([`dynamic_extension_from`]);
/// 6. from the relative degrees, when A has full row rank, the normal form
///    z = (hᵢ, …, L_f^(rᵢ−1) hᵢ, η) ([`automatic_normal_coordinates`]);
/// 7. the zero dynamics under the feedback that decouples, of dimension n + dim ξ − Σ rᵢ.
///
/// A failing analysis is a [`Part::Failed`] and takes only the parts built on it along. The
/// error is the one that fails every part alike: the samples cannot be drawn from the
/// system's domain.
pub fn structural_report(
    system: &impl ControlAffine,
    config: &AnalysisConfig,
) -> Result<StructuralReport> {
    structural_report_of(&*System::of(system)?, config)
}

/// [`structural_report`] on the runtime form.
fn structural_report_of(system: &System, config: &AnalysisConfig) -> Result<StructuralReport> {
    check_sample_budget(system.signature(), config)?;
    config.sampling().points(system.signature().domain())?;
    let (accessibility, input_state) = state_parts(system, config);
    Ok(with_output(system, config, accessibility, input_state))
}

/// The structural report of `system` with the parts that depend on f and g alone —
/// accessibility and the input-state test — taken from `other`, the report of a system with
/// the same drift and input fields (the same model with another output, e.g. the robot's
/// centre point and look-ahead point): only the parts that depend on the output h are
/// computed. **The fields are not compared**: that they are the same is the caller's promise.
/// When `other` has other dimensions n, m or was decided with another `config`, nothing is
/// taken from it and this is [`structural_report`].
pub fn structural_report_for_output(
    system: &impl ControlAffine,
    config: &AnalysisConfig,
    other: &StructuralReport,
) -> Result<StructuralReport> {
    let system = &*System::of(system)?;
    let s = system.signature();
    if (other.n, other.m, &other.config) != (s.n(), s.m(), config) {
        return structural_report_of(system, config);
    }
    check_sample_budget(s, config)?;
    config.sampling().points(s.domain())?;
    Ok(with_output(
        system,
        config,
        other.accessibility.clone(),
        other.input_state.clone(),
    ))
}

/// Accessibility and the input-state test: the parts that depend on f and g alone.
fn state_parts(
    system: &System,
    config: &AnalysisConfig,
) -> (Part<AccessibilityReport>, Part<InputStateReport>) {
    let accessibility = Part::from_result(
        accessibility(
            system,
            Algebra::WithDrift,
            config.sampling(),
            config.rank_policy(),
        )
        .map_err(AnalysisError::from),
    );
    (
        accessibility,
        Part::from_result(input_state_linearizability(system, config)),
    )
}

/// The report from the parts of f and g, with the parts that depend on the output computed
/// once each, in order.
fn with_output(
    system: &System,
    config: &AnalysisConfig,
    accessibility: Part<AccessibilityReport>,
    input_state: Part<InputStateReport>,
) -> StructuralReport {
    let s = system.signature();
    let (n, m, p) = (s.n(), s.m(), s.p());
    let relative_degree = Part::from_result(relative_degree(system, config));
    let decoupling = after(
        &relative_degree,
        "decoupling matrix",
        |degrees| match degrees.outputs.iter().find(|o| o.relative_degree.is_none()) {
            Some(o) => Part::not_applicable(
                "decoupling matrix",
                format!(
                    "output {} has no relative degree: no input reaches it",
                    o.output
                ),
            ),
            None => Part::from_result(decoupling_from(system, degrees, config)),
        },
    );
    let dynamic_extension = after(&decoupling, "dynamic extension", |d| {
        if d.static_decouplable {
            Part::not_applicable("dynamic extension", "static feedback decouples the outputs")
        } else if p != m {
            Part::not_applicable(
                "dynamic extension",
                format!("the system is not square: {p} outputs, {m} inputs"),
            )
        } else {
            Part::from_result(dynamic_extension_from(system, d, config))
        }
    });
    let normal_form = after(&decoupling, "normal form", |d| {
        if d.generic_rank < p {
            Part::not_applicable(
                "normal form",
                format!(
                    "the decoupling matrix has generic rank {} < {p}: the L_f^k hᵢ are not \
                     independent coordinates",
                    d.generic_rank
                ),
            )
        } else {
            Part::from_result(
                automatic_normal_coordinates(system, &d.relative_degree, config)
                    .map(|(_, report)| report),
            )
        }
    });
    let zero_dynamics = after(&decoupling, "zero dynamics", |d| {
        if d.static_decouplable {
            return zero_dynamics_of(Decoupler::Static, n, &d.relative_degree);
        }
        after(&dynamic_extension, "zero dynamics", |e| {
            let report = &e.report;
            if report.outcome == ExtensionOutcome::Decoupled {
                zero_dynamics_of(
                    Decoupler::DynamicExtension {
                        integrators: report.integrators,
                    },
                    n + report.integrators,
                    &report.relative_degree,
                )
            } else {
                Part::not_applicable(
                    "zero dynamics",
                    format!(
                        "the dynamic extension ends {:?}: no feedback decouples the outputs",
                        report.outcome
                    ),
                )
            }
        })
    });
    StructuralReport {
        system: s.name().to_string(),
        n,
        m,
        p,
        accessibility,
        input_state,
        relative_degree,
        decoupling,
        dynamic_extension,
        normal_form,
        zero_dynamics,
        config: *config,
    }
}

/// The zero dynamics of a decoupled system with `states` states and relative degrees
/// `degrees`: dimension `states` − Σ rᵢ.
fn zero_dynamics_of(
    decoupled_by: Decoupler,
    states: usize,
    degrees: &[usize],
) -> Part<ZeroDynamics> {
    let total: usize = degrees.iter().sum();
    match states.checked_sub(total) {
        Some(dimension) => Part::Decided(ZeroDynamics {
            decoupled_by,
            states,
            relative_degree: degrees.to_vec(),
            dimension,
        }),
        None => Part::not_applicable(
            "zero dynamics",
            format!("Σ rᵢ = {total} exceeds the {states} states"),
        ),
    }
}

/// Writes a part: its own display when decided, the reason or the error otherwise.
fn part<T>(
    f: &mut fmt::Formatter<'_>,
    name: &str,
    part: &Part<T>,
    decided: impl FnOnce(&mut fmt::Formatter<'_>, &T) -> fmt::Result,
) -> fmt::Result {
    match part {
        Part::Decided(value) => decided(f, value),
        Part::NotApplicable { reason, .. } => writeln!(f, "{name}: not applicable ({reason})"),
        Part::Failed(e) => writeln!(f, "{name}: FAILED: {e}"),
    }
}

impl fmt::Display for StructuralReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "structure of {} (n = {}, m = {}, p = {}; {} samples, seed {}):",
            self.system,
            self.n,
            self.m,
            self.p,
            self.config.sampling().count(),
            self.config.sampling().seed()
        )?;
        part(f, "accessibility", &self.accessibility, |f, a| {
            writeln!(
                f,
                "accessibility: rank {} of {} ({})",
                a.rank,
                a.n,
                if a.accessible {
                    "accessible"
                } else {
                    "not accessible"
                }
            )
        })?;
        part(f, "input-state test", &self.input_state, |f, r| {
            write!(f, "{r}")
        })?;
        part(f, "relative degrees", &self.relative_degree, |f, r| {
            write!(f, "{r}")
        })?;
        part(f, "decoupling matrix", &self.decoupling, |f, r| {
            write!(f, "{r}")
        })?;
        part(f, "dynamic extension", &self.dynamic_extension, |f, e| {
            write!(f, "{}", e.report)
        })?;
        part(f, "normal form", &self.normal_form, |f, r| write!(f, "{r}"))?;
        part(f, "zero dynamics", &self.zero_dynamics, |f, z| {
            writeln!(
                f,
                "zero dynamics: dimension {} = {} states − Σ rᵢ {:?}, {}",
                z.dimension,
                z.states,
                z.relative_degree,
                match z.decoupled_by {
                    Decoupler::Static => "under static decoupling".to_string(),
                    Decoupler::DynamicExtension { integrators } =>
                        format!("under the dynamic extension with {integrators} integrator(s)"),
                }
            )
        })
    }
}
