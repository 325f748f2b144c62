//! Section 4.2: the dynamic feedback (36)–(45) for the centre point.

use lieflow_analysis::{AnalysisConfig, ExtensionOutcome, StructuralReport, decoupling_matrix};
use lieflow_core::ControlAffine;
use lieflow_models::RobotParams;

use crate::closed_loop::{ClosedLoopCheck, check_closed_loop};
use crate::deviation::{AGREES, relative_deviation};
use crate::{Claim, Figure, Result, Verdict};

/// How many samples of the extended state the closed loop y⁽³⁾ = v is checked at.
const CLOSED_LOOP_SAMPLES: usize = 16;

/// The dynamic-extension algorithm on (30) with y = (x₁, x₂): one integrator ξ on the first
/// input channel makes the decoupling matrix nonsingular, relative degrees (3, 3), and the
/// closed loop gives y⁽³⁾ = v (44)–(45): checked as A(z) = I and b(z) = 0 for the closed loop's
/// own decoupling matrix, to the engine's precision relative to the size of its terms (the
/// closed loop is a difference of terms much larger than 1). The compensator divides by
/// Q₄ = 2c²b(η₁ + η₂)/cos φ (40): det of the extended decoupling matrix is a constant times
/// Q₄, so the singular set is η₁ + η₂ = 0, and the feedback is unbounded as cos φ → 0. The
/// extension is the one of the centre point's structural report.
pub(crate) fn dynamic_feedback(
    params: &RobotParams,
    config: &AnalysisConfig,
    structure: &StructuralReport,
) -> Result<Claim> {
    let extension = structure.dynamic_extension.result()?;
    let report = &extension.report;
    let decoupled = report.outcome == ExtensionOutcome::Decoupled;
    let mut computed = vec![
        Figure::new("steps", report.steps.len()),
        Figure::new("integrators", report.integrators),
        Figure::new(
            "relative degrees after extension",
            report.relative_degree.clone(),
        ),
        Figure::new(
            "differential output rank ρ*",
            report.differential_output_rank,
        ),
        Figure::new(
            "samples where the final decoupling matrix is singular",
            report.final_decoupling.singular_samples.len(),
        ),
    ];
    let mut closed_loop_ok = false;
    let mut singular_set_ok = false;
    if decoupled {
        let closed = extension.closed_loop()?;
        let points = config.sampling().points(closed.signature().domain())?;
        let check = check_closed_loop(
            &closed,
            &report.relative_degree,
            &points[..points.len().min(CLOSED_LOOP_SAMPLES)],
        );
        let ClosedLoopCheck {
            identity_gap: a_gap,
            drift_gap: b_gap,
            largest_term,
            checked,
        } = check;
        // The singular set: det of the extended system's decoupling matrix against the
        // printed Q₄ = 2c²b(η₁ + η₂)/cos φ of (40); a constant ratio means the compensator is
        // singular exactly where η₁ + η₂ = 0 and unbounded where cos φ = 0.
        let (c, b) = (params.c(), params.b);
        let mut ratios = Vec::new();
        for z in points.iter().take(CLOSED_LOOP_SAMPLES) {
            let q4 = 2.0 * c * c * b * (z[4] + z[5]) / (c * (z[2] - z[3])).cos();
            let at = decoupling_matrix(&extension.extended, &report.relative_degree, z)?;
            ratios.push(at.a.determinant() / q4);
        }
        let ratio = ratios.first().copied().unwrap_or(f64::NAN);
        let ratio_gap = relative_deviation(ratios.iter().map(|&k| (k, ratio)));
        let singular = [0.1, -0.2, 0.3, 0.1, 0.7, -0.7, 0.2];
        let at_opposite = extension.compensator(&singular, &[0.0, 0.0])?.is_none();
        let tolerance = AGREES * largest_term.max(1.0);
        closed_loop_ok = checked > 0 && a_gap < tolerance && b_gap < tolerance;
        singular_set_ok = ratio.is_finite() && ratio != 0.0 && ratio_gap < AGREES && at_opposite;
        computed.extend([
            Figure::new("closed-loop samples checked", checked),
            Figure::new("closed loop: max |A(z) − I|", a_gap),
            Figure::new("closed loop: max |b(z)|", b_gap),
            Figure::new("largest term of the closed loop's A(z)", largest_term),
            Figure::new("det A_ext(z) / Q₄(z), Q₄ = 2c²b(η₁ + η₂)/cos φ", ratio),
            Figure::new("spread of det A_ext / Q₄: relative deviation", ratio_gap),
            Figure::new("compensator singular at η₁ + η₂ = 0", at_opposite),
        ]);
    }
    let reproduced = decoupled
        && report.integrators == 1
        && report.relative_degree == [3, 3]
        && report.differential_output_rank == 2
        && closed_loop_ok
        && singular_set_ok;
    Ok(Claim {
        id: "dynamic-feedback",
        section: "4.2",
        equations: "(36)–(45)",
        paper: "a dynamic feedback with one integrator ξ on the first input channel linearizes \
                and decouples the centre point: y₁⁽³⁾ = v₁, y₂⁽³⁾ = v₂; ρ* = 2, right- and \
                left-invertible",
        finding: format!(
            "the dynamic-extension algorithm stops after {} step(s) with {} integrator(s): \
             relative degrees {:?}, ρ* = {}; {}; {}",
            report.steps.len(),
            report.integrators,
            report.relative_degree,
            report.differential_output_rank,
            if closed_loop_ok {
                "the closed loop has y⁽³⁾ = v"
            } else {
                "the closed loop does NOT have y⁽³⁾ = v"
            },
            if singular_set_ok {
                "det of the extended decoupling matrix is a constant times Q₄ = \
                 2c²b(η₁ + η₂)/cos φ: singular where η₁ + η₂ = 0, unbounded as cos φ → 0"
            } else {
                "the singular set differs from the paper's Q₄ = 0"
            }
        ),
        computed,
        verdict: if reproduced {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        errata: vec![],
    })
}
