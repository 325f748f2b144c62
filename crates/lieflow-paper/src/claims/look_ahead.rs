//! Section 4.3: the look-ahead point P_r as output, static decoupling (46)–(49).

use lieflow_analysis::{AnalysisConfig, StaticDecoupling, StructuralReport, decoupling_matrix};
use lieflow_core::ControlAffine;
use lieflow_models::{ReducedRobot, RobotParams};

use crate::closed_loop::check_closed_loop;
use crate::deviation::{AGREES, relative_deviation};
use crate::{Claim, Figure, Result, Verdict};

/// y = (x₁ + L cos φ, x₂ + L sin φ) (46): ẏ = Φ(x) η with the printed
/// Φ = [[cb cos φ − cL sin φ, cb cos φ + cL sin φ], [cb sin φ + cL cos φ, cb sin φ − cL cos φ]],
/// det Φ = −2c²bL; under μ = Φ⁻¹(u − Φ̇η) (47), ÿ = u (48)–(49). Compares A(x) with Φ(x) and
/// det A(x) with −2c²bL, and checks the closed loop's decoupling matrix is I with b = 0 — the
/// determinant and the closed loop to the engine's precision times the condition number of
/// A(x). A rank decided with a margin below [`DECISIVE_MARGIN`] (L → 0) is
/// [`Verdict::Undecided`]. The relative degrees and the generic rank are those of the
/// look-ahead point's structural report.
pub(crate) fn look_ahead(
    params: &RobotParams,
    config: &AnalysisConfig,
    robot: &ReducedRobot,
    structure: &StructuralReport,
) -> Result<Claim> {
    let degrees = structure.relative_degree.result()?;
    let report = structure.decoupling.result()?;
    let (c, cb, l) = (params.c(), params.cb(), params.look_ahead);
    let printed_det = -2.0 * c * c * params.b * l;
    let points = config.sampling().points(robot.signature().domain())?;
    let (mut a_pairs, mut det_pairs) = (Vec::new(), Vec::new());
    let mut condition = 1.0f64;
    for x in &points {
        let at = decoupling_matrix(robot, &report.relative_degree, x)?;
        let sigma = at.a.singular_values();
        condition = condition.max(sigma.max() / sigma.min());
        let (sin, cos) = (c * (x[2] - x[3])).sin_cos();
        let phi = [
            [cb * cos - c * l * sin, cb * cos + c * l * sin],
            [cb * sin + c * l * cos, cb * sin - c * l * cos],
        ];
        for (i, row) in phi.iter().enumerate() {
            for (j, &printed) in row.iter().enumerate() {
                a_pairs.push((at.a[(i, j)], printed));
            }
        }
        det_pairs.push((at.a.determinant(), printed_det));
    }
    let a_gap = relative_deviation(a_pairs);
    let det_gap = relative_deviation(det_pairs.iter().copied());
    let first_det = det_pairs.first().map_or(f64::NAN, |p| p.0);
    let mut computed = vec![
        Figure::new("samples", report.samples),
        Figure::new("relative degrees", report.relative_degree.clone()),
        Figure::new("generic rank of A(x)", report.generic_rank),
        Figure::new("smallest rank margin", report.min_margin),
        Figure::new("largest condition number of A(x)", condition),
        Figure::new("printed det Φ = −2c²bL", printed_det),
        Figure::new("det A(x) at the first sample", first_det),
        Figure::new("A(x) vs printed Φ: relative deviation", a_gap),
        Figure::new("det A(x) vs −2c²bL: relative deviation", det_gap),
    ];
    let degrees_ok = degrees.vector.as_deref() == Some(&[2, 2][..]);
    if !report.static_decouplable {
        let degenerate = l == 0.0 && report.generic_rank == 1;
        return Ok(Claim {
            id: "look-ahead",
            section: "4.3",
            equations: "(46)–(49)",
            paper: PAPER,
            finding: format!(
                "L = {l}: the decoupling matrix has generic rank {} — {}",
                report.generic_rank,
                if degenerate {
                    "the reference point is the centre point, the control degenerates to \
                     section 4.1 (no static decoupling), as the paper notes"
                } else {
                    "no static decoupling"
                }
            ),
            computed,
            verdict: if degenerate {
                Verdict::Degenerate
            } else {
                Verdict::NotReproduced
            },
            errata: vec![],
        });
    }
    if report.min_margin < DECISIVE_MARGIN {
        return Ok(Claim {
            id: "look-ahead",
            section: "4.3",
            equations: "(46)–(49)",
            paper: PAPER,
            finding: format!(
                "L = {l:e}: rank 2 is decided with a margin of only {:.2} (< {DECISIVE_MARGIN}): \
                 Φ is within a factor {:.2} of the rank threshold (condition number {:.1e}), too \
                 close to call static decoupling",
                report.min_margin, report.min_margin, condition
            ),
            computed,
            verdict: Verdict::Undecided,
            errata: vec![],
        });
    }
    // The closed loop (47): its own decoupling matrix is I and its drift terms vanish.
    let closed = StaticDecoupling::new(robot, &report.relative_degree)?;
    let check = check_closed_loop(&closed, &report.relative_degree, &points);
    let (i_gap, b_gap) = (check.identity_gap, check.drift_gap);
    computed.extend([
        Figure::new("closed loop (47): max |A(x) − I|", i_gap),
        Figure::new("closed loop (47): max |b(x)|", b_gap),
    ]);
    // A determinant and an inverse lose accuracy in proportion to the condition number.
    let tolerance = AGREES * condition;
    // The look-ahead feedback is regular everywhere: the closed loop must exist at every sample.
    let reproduced = degrees_ok
        && check.checked == points.len()
        && a_gap < AGREES
        && det_gap < tolerance
        && i_gap < tolerance
        && b_gap < tolerance;
    Ok(Claim {
        id: "look-ahead",
        section: "4.3",
        equations: "(46)–(49)",
        paper: PAPER,
        finding: if reproduced {
            format!(
                "relative degrees {:?}, decoupling matrix of generic rank 2 equal to the printed \
                 Φ, det A(x) = {first_det:.6e} = −2c²bL at every sample; under (47) ÿ = u",
                report.relative_degree
            )
        } else {
            format!(
                "relative degrees {:?}, generic rank 2, but the printed Φ, det Φ = −2c²bL or \
                 ÿ = u under (47) disagree with the computation beyond its precision",
                report.relative_degree
            )
        },
        computed,
        verdict: if reproduced {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        errata: vec![],
    })
}

/// Below this rank-decision margin the rank of Φ is too close to the threshold to call (see
/// [`lieflow_core::RankReport::margin`]).
pub(crate) const DECISIVE_MARGIN: f64 = 10.0;

/// The paper's statement.
const PAPER: &str = "with the look-ahead point as output the decoupling matrix is Φ(x), \
                     det Φ = −2c²bL ≠ 0 for L ≠ 0: the static feedback (47) gives ÿ₁ = u₁, \
                     ÿ₂ = u₂; for L = 0 the control degenerates to the centre point";
