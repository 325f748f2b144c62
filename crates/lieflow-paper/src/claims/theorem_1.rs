//! Section 3: Theorem 1 and Corollary 1, the robot is not input-state linearizable.

use lieflow_analysis::{
    AnalysisConfig, InputStateReport, StructuralReport, input_state_linearizability,
};
use lieflow_core::{Algebra, ControlAffine, accessibility};
use lieflow_models::{ReducedRobot, RobotDynamics, RobotOutput, RobotParams};

use crate::{Claim, Figure, Result, Verdict};

/// The distribution dimensions dim D₁ … dim Dₙ of a report.
fn dimensions(report: &InputStateReport) -> Vec<usize> {
    report.distributions.iter().map(|d| d.dim).collect()
}

/// The claim for one system from its input-state test `report`: Dⱼ = span{ad_f^k g : k < j};
/// linearizable iff dim Dₙ = n and D₁ … D_(n−1) are involutive. The paper's proof:
/// D₂ = span{g, ad_f g} ⊇ span S is not involutive. Strong accessibility (rank 6) shows the
/// failure is not for want of controllability.
fn claim(
    system: &impl ControlAffine,
    report: &InputStateReport,
    config: &AnalysisConfig,
    id: &'static str,
    equations: &'static str,
    paper: &'static str,
) -> Result<Claim> {
    let strong = accessibility(
        system,
        Algebra::Strong,
        config.sampling(),
        config.rank_policy(),
    )?;
    let reproduced = !report.linearizable && report.first_non_involutive == Some(2);
    Ok(Claim {
        id,
        section: "3",
        equations,
        paper,
        finding: format!(
            "not input-state linearizable: D{} is not involutive (controllability indices \
             {:?}); the system is strongly accessible (rank {} of {})",
            report
                .first_non_involutive
                .map_or_else(|| "?".to_string(), |j| j.to_string()),
            report.controllability_indices,
            strong.rank,
            strong.n
        ),
        computed: vec![
            Figure::new("samples", report.samples),
            Figure::new("dim D₁ … Dₙ", dimensions(report)),
            Figure::new(
                "first non-involutive Dⱼ",
                report.first_non_involutive.map_or(0, |j| j),
            ),
            Figure::new(
                "controllability indices",
                report.controllability_indices.clone(),
            ),
            Figure::new("linearizable", report.linearizable),
            Figure::new("strong accessibility rank", strong.rank),
        ],
        verdict: if reproduced {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        errata: vec![],
    })
}

/// Theorem 1 on the reduced system (30) `reduced`, its input-state test taken from its
/// structural report.
pub(crate) fn theorem_1(
    reduced: &ReducedRobot,
    structure: &StructuralReport,
    config: &AnalysisConfig,
) -> Result<Claim> {
    claim(
        reduced,
        structure.input_state.result()?,
        config,
        "theorem-1",
        "(30)",
        "system (30) is not input-state linearizable: D₂ = span{g¹, ad_f¹ g¹} contains \
         span S, which is not involutive",
    )
}

/// Corollary 1 on the full dynamics (28).
pub(crate) fn corollary_1(params: &RobotParams, config: &AnalysisConfig) -> Result<Claim> {
    let dynamics = RobotDynamics::new(*params, RobotOutput::Center)?;
    claim(
        &dynamics,
        &input_state_linearizability(&dynamics, config)?,
        config,
        "corollary-1",
        "(28)",
        "system (28) is not input-state linearizable either",
    )
}
