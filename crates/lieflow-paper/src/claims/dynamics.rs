//! Sections 2.2–2.3: the dynamics (15)–(29), derived by the Lagrangian pipeline.

use lieflow_analysis::AnalysisConfig;
use lieflow_core::ControlAffine;
use lieflow_mech::mass_matrix;
use lieflow_models::{RobotDynamics, RobotOutput, RobotParams, RobotPipeline};

use crate::deviation::{AGREES, relative_deviation};
use crate::{Claim, Figure, Result, Verdict};

/// The robot through `lieflow-mech`: K of the body and wheels from Figure 1, the constraints
/// (5), the classification by Δ*, the elimination of the holonomic one, M = ∂²K/∂q̇², V, and
/// the state-space form (28). Compares M with the printed (21),
///
/// ```text
/// M = [[m, 0, −a sin φ, a sin φ], [0, m, a cos φ, −a cos φ],
///      [−a sin φ, a cos φ, Ic² + I_w, −Ic²], [a sin φ, −a cos φ, −Ic², Ic² + I_w]],
/// ```
///
/// m = m_c + 2m_w, I = I_c + 2m_w b² + 2I_m, with a = m_c d as printed and a = m_c d c as
/// corrected, and f, g of (28) with the hand-written [`RobotDynamics`] (itself checked
/// against SymPy in `tests/reference/`).
pub(crate) fn dynamics(params: &RobotParams, config: &AnalysisConfig) -> Result<Claim> {
    let pipeline = RobotPipeline::new(*params)?;
    let classification = pipeline.classification();
    let derived = pipeline.dynamics(RobotOutput::Center)?;
    let hand = RobotDynamics::new(*params, RobotOutput::Center)?;
    let points = config.sampling().points(hand.signature().domain())?;
    let c = params.c();
    let m = params.m_c + 2.0 * params.m_w;
    let inertia = params.i_c + 2.0 * params.m_w * params.b * params.b + 2.0 * params.i_m;
    let (mut printed, mut corrected, mut fg) = (Vec::new(), Vec::new(), Vec::new());
    for x in &points {
        let mass = mass_matrix(pipeline.leaf(), &x[..4]);
        let (sin, cos) = (c * (x[2] - x[3])).sin_cos();
        let printed_m = |a: f64| {
            [
                [m, 0.0, -a * sin, a * sin],
                [0.0, m, a * cos, -a * cos],
                [
                    -a * sin,
                    a * cos,
                    inertia * c * c + params.i_w,
                    -inertia * c * c,
                ],
                [
                    a * sin,
                    -a * cos,
                    -inertia * c * c,
                    inertia * c * c + params.i_w,
                ],
            ]
        };
        let (as_printed, with_c) = (
            printed_m(params.m_c * params.d),
            printed_m(params.m_c * params.d * c),
        );
        for i in 0..4 {
            for j in 0..4 {
                printed.push((mass[(i, j)], as_printed[i][j]));
                corrected.push((mass[(i, j)], with_c[i][j]));
            }
        }
        let (mut f1, mut f2) = ([0.0; 6], [0.0; 6]);
        derived.drift(x, &mut f1);
        hand.drift(x, &mut f2);
        let (mut g1, mut g2) = ([0.0; 12], [0.0; 12]);
        derived.input_fields(x, &mut g1);
        hand.input_fields(x, &mut g2);
        fg.extend(f1.into_iter().zip(f2).chain(g1.into_iter().zip(g2)));
    }
    let printed_gap = relative_deviation(printed);
    let corrected_gap = relative_deviation(corrected);
    let fg_gap = relative_deviation(fg);
    let reproduced = classification.holonomic == 1
        && classification.nonholonomic == 2
        && corrected_gap < AGREES
        && fg_gap < AGREES;
    Ok(Claim {
        id: "dynamics",
        section: "2.2–2.3",
        equations: "(15)–(29)",
        paper: "the Lagrange equations with multipliers (15)–(21) and, eliminating them with \
                S(q), the state-space form (28); the computed torque (29) gives (30)",
        finding: format!(
            "the Lagrangian pipeline, from the kinetic energy of the body and the wheels, finds \
             {} holonomic and {} nonholonomic constraints, eliminates φ itself, and derives M \
             and V: M is the printed (21) only with the factor c in its coupling entries \
             (relative deviation {printed_gap:.2e} as printed, {corrected_gap:.1e} corrected); f \
             and g of (28) equal the hand-written model",
            classification.holonomic, classification.nonholonomic
        ),
        computed: vec![
            Figure::new("samples", points.len()),
            Figure::new("pipeline: holonomic", classification.holonomic),
            Figure::new("pipeline: nonholonomic", classification.nonholonomic),
            Figure::new("M vs printed (21): relative deviation", printed_gap),
            Figure::new(
                "M vs (21) with the factor c: relative deviation",
                corrected_gap,
            ),
            Figure::new(
                "f, g of (28), pipeline vs hand-written: relative deviation",
                fg_gap,
            ),
        ],
        verdict: if reproduced {
            Verdict::ReproducedWithErrata
        } else {
            Verdict::NotReproduced
        },
        errata: vec![1, 2, 3, 8],
    })
}
