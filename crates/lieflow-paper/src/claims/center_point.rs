//! Section 4.1: the centre point P₀ as output, its singular decoupling matrix (32).

use lieflow_analysis::{AnalysisConfig, StructuralReport, decoupling_matrix};
use lieflow_core::ControlAffine;
use lieflow_models::{ReducedRobot, RobotParams};

use crate::deviation::{AGREES, relative_deviation};
use crate::{Claim, Figure, Result, Verdict};

/// y = (x₁, x₂) (31): ÿ = S₁(x) μ + Ṡ₁(x) η (32) with the printed
/// S₁ = cb [[cos φ, cos φ], [sin φ, sin φ]] and Ṡ₁η = c²b (η₁² − η₂²) (−sin φ, cos φ):
/// compares A(x) = [L_gⱼ L_f hᵢ] and b(x) = [L_f² hᵢ] with them and reports the generic rank.
/// The relative degrees and the generic rank are those of the centre point's structural
/// report.
pub(crate) fn center_point(
    params: &RobotParams,
    config: &AnalysisConfig,
    robot: &ReducedRobot,
    structure: &StructuralReport,
) -> Result<Claim> {
    let degrees = structure.relative_degree.result()?;
    let report = structure.decoupling.result()?;
    let (c, cb) = (params.c(), params.cb());
    let (mut a_pairs, mut b_pairs) = (Vec::new(), Vec::new());
    let points = config.sampling().points(robot.signature().domain())?;
    for x in &points {
        let at = decoupling_matrix(robot, &report.relative_degree, x)?;
        let (sin, cos) = (c * (x[2] - x[3])).sin_cos();
        let s1 = [[cb * cos, cb * cos], [cb * sin, cb * sin]];
        let drift = c * c * params.b * (x[4] * x[4] - x[5] * x[5]);
        for (i, row) in s1.iter().enumerate() {
            for (j, &printed) in row.iter().enumerate() {
                a_pairs.push((at.a[(i, j)], printed));
            }
        }
        b_pairs.push((at.b[0], -drift * sin));
        b_pairs.push((at.b[1], drift * cos));
    }
    let a_gap = relative_deviation(a_pairs);
    let b_gap = relative_deviation(b_pairs);
    let reproduced = degrees.vector.as_deref() == Some(&[2, 2][..])
        && report.generic_rank == 1
        && !report.static_decouplable
        && a_gap < AGREES
        && b_gap < AGREES;
    Ok(Claim {
        id: "centre-point",
        section: "4.1",
        equations: "(31)–(32)",
        paper: "with y = (x₁, x₂), ÿ = S₁(x) μ + Ṡ₁(x) η: the decoupling matrix S₁ is \
                singular, no static feedback linearizes and decouples the outputs",
        finding: format!(
            "relative degrees {:?}, decoupling matrix of generic rank {} of 2: no static \
             decoupling; A(x) and b(x) equal the printed S₁ and Ṡ₁η",
            report.relative_degree, report.generic_rank
        ),
        computed: vec![
            Figure::new("samples", report.samples),
            Figure::new("relative degrees", report.relative_degree.clone()),
            Figure::new("generic rank of A(x)", report.generic_rank),
            Figure::new("A(x) vs printed S₁: relative deviation", a_gap),
            Figure::new("b(x) vs printed Ṡ₁η: relative deviation", b_gap),
            Figure::new("smallest rank margin", report.min_margin),
        ],
        verdict: if reproduced {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        errata: vec![],
    })
}
