//! # lieflow-paper: Yun & Yamamoto (1992), reproduced from first principles
//!
//! [`reproduce`] recomputes every result of *On Feedback Linearization of Mobile Robots* with
//! lieflow's engine and analyses, on any robot parameters, and returns a [`Paper`]: for each
//! claim what the paper states, the figures lieflow computed (ranks, dimensions, and the
//! relative deviation of every printed formula from the computed value) and a [`Verdict`];
//! the five results of the abstract judged from them; and the [`Erratum`]s with their
//! evidence. `lieflow paper` prints it and writes it as `paper.json`.
//!
//! ```
//! use lieflow_analysis::AnalysisConfig;
//! use lieflow_models::RobotParams;
//! use lieflow_paper::{Verdict, reproduce_claims};
//!
//! # fn main() -> lieflow_paper::Result<()> {
//! let paper = reproduce_claims(&RobotParams::default(), &AnalysisConfig::default().with_samples(8)?)?;
//! let theorem_1 = paper.claim("theorem-1").map(|c| c.verdict);
//! assert_eq!(theorem_1, Some(Verdict::Reproduced));
//! # Ok(())
//! # }
//! ```
//!
//! The claims, in the order of the paper:
//!
//! | id | section | what is computed |
//! |---|---|---|
//! | `constraints` | 2.1 | $\operatorname{rank} A(q)$, $\dim \Delta^\ast$, the brackets $s_3$, $s_4$, the holonomic constraint (9) |
//! | `dynamics` | 2.2–2.3 | $M$, $V$, $f$, $g$ by the Lagrangian pipeline against the printed (21) and the hand-written (28) |
//! | `theorem-1`, `corollary-1` | 3 | $\dim D_j$ and their involutivity for (30) and (28) |
//! | `centre-point` | 4.1 | the decoupling matrix against the printed $S_1$ and $\dot S_1 \eta$ of (32) |
//! | `dynamic-feedback` | 4.2 | the dynamic extension, $y^{(3)} = v$, the compensator's singular set |
//! | `look-ahead` | 4.3 | $A(x)$ against $\Phi(x)$, $\det \Phi = -2c^2 bL$, $\ddot y = u$ under (47) |
//! | `normal-form` | 4.4 | rank and determinant of $\partial T / \partial x$, $w(z)$ of (52), the zero dynamics (54) |
//! | `internal-motion` | 4.4 | $\dot\phi = \mp (\varepsilon / L) \sin\phi$ forward and backward, $\dot V$, (55)–(56) |

mod claim;
mod claims;
mod closed_loop;
mod deviation;
mod errata;
mod erratum;
mod error;
mod parameters;
mod report;
mod simulations;

pub use claim::{Claim, Figure, Verdict};
pub use claims::REFERENCE_SPEED;
pub use erratum::Erratum;
pub use error::{PaperError, Result};
pub use parameters::{PARAMETER_NAMES, ParameterRecord, set_parameter};
pub use report::{AbstractResult, Paper, TITLE};
pub use simulations::SimulationRecord;

use lieflow_analysis::{AnalysisConfig, structural_report, structural_report_for_output};
use lieflow_models::{ReducedRobot, RobotOutput, RobotParams};

/// Every claim of the paper recomputed for the robot `params`, each sampled analysis drawing
/// the samples of `config`, and the closed-loop simulations that show them in time: what
/// `lieflow paper` prints.
pub fn reproduce(params: &RobotParams, config: &AnalysisConfig) -> Result<Paper> {
    reproduce_with(params, config, true)
}

/// [`reproduce`] without the simulations (a fraction of the time): the claims, the errata
/// and the abstract's verdicts judged from the claims alone.
pub fn reproduce_claims(params: &RobotParams, config: &AnalysisConfig) -> Result<Paper> {
    reproduce_with(params, config, false)
}

/// The claims, and the simulations when `simulate` is set.
///
/// When the look-ahead point does not decouple (L = 0, where it is the centre point), the
/// claims built on its static feedback — the normal form and the internal motion — are
/// reported as [`Verdict::Degenerate`] with the reason, not as errors.
///
/// The structure of the reduced system (30) is decided once per output, by one
/// [`structural_report`] each (the look-ahead point's sharing the centre point's
/// accessibility and input-state test, which do not depend on the output): the claims take
/// their input-state test, relative degrees, decoupling matrices and dynamic extension from
/// them.
fn reproduce_with(params: &RobotParams, config: &AnalysisConfig, simulate: bool) -> Result<Paper> {
    let look_ahead_robot = ReducedRobot::new(*params, RobotOutput::LookAhead)?;
    let center_robot = ReducedRobot::new(*params, RobotOutput::Center)?;
    let center = structural_report(&center_robot, config)?;
    let look_ahead_structure = structural_report_for_output(&look_ahead_robot, config, &center)?;
    let look_ahead = claims::look_ahead(params, config, &look_ahead_robot, &look_ahead_structure)?;
    let look_ahead_verdict = look_ahead.verdict;
    let mut list = vec![
        claims::constraints(params, config.sampling())?,
        claims::dynamics(params, config)?,
        claims::theorem_1(&center_robot, &center, config)?,
        claims::corollary_1(params, config)?,
        claims::center_point(params, config, &center_robot, &center)?,
        claims::dynamic_feedback(params, config, &center)?,
        look_ahead,
    ];
    let mut internal_errata = None;
    if look_ahead_verdict == Verdict::Undecided {
        for (id, equations) in [
            ("normal-form", "(50)–(54)"),
            ("internal-motion", "(52), (55)–(56)"),
        ] {
            list.push(unsupported(
                id,
                equations,
                Verdict::Undecided,
                "undecided: builds on the look-ahead feedback (47), whose rank is too close to \
                 the threshold at these parameters"
                    .to_string(),
            ));
        }
    } else if look_ahead_verdict != Verdict::Degenerate {
        list.push(
            claims::normal_form(params, config)
                .or_else(|e| undecided("normal-form", "(50)–(54)", e))?,
        );
        match claims::internal_motion(params, config) {
            Ok((claim, figures)) => {
                list.push(claim);
                internal_errata = Some(figures);
            }
            Err(e) => list.push(undecided("internal-motion", "(52), (55)–(56)", e)?),
        }
    } else {
        list.extend([
            unsupported(
                "normal-form",
                "(50)–(54)",
                Verdict::Degenerate,
                NO_DECOUPLING.to_string(),
            ),
            unsupported(
                "internal-motion",
                "(52), (55)–(56)",
                Verdict::Degenerate,
                NO_DECOUPLING.to_string(),
            ),
        ]);
    }
    let look_ahead_decouples = matches!(
        look_ahead_verdict,
        Verdict::Reproduced | Verdict::ReproducedWithErrata
    );
    let simulations = if simulate {
        simulations::simulations(params, look_ahead_decouples)?
    } else {
        Vec::new()
    };
    Ok(Paper::new(
        ParameterRecord::from(params),
        config.sampling().count(),
        config.sampling().seed(),
        list,
        simulations,
        errata::errata(internal_errata.as_ref()),
    ))
}

/// Why the claims of section 4.4 are not defined when the look-ahead point does not decouple.
const NO_DECOUPLING: &str = "not defined: the look-ahead point does not decouple (L = 0), so \
                             there is no feedback (47) and no normal form built on it";

/// A claim of section 4.4 that could not be computed, with the verdict and the reason.
fn unsupported(
    id: &'static str,
    equations: &'static str,
    verdict: Verdict,
    finding: String,
) -> Claim {
    Claim {
        id,
        section: "4.4",
        equations,
        paper: "the normal form and the internal dynamics under the look-ahead feedback (47)",
        finding,
        computed: vec![],
        verdict,
        errata: vec![],
    }
}

/// A section 4.4 claim whose computation failed numerically (the look-ahead feedback is
/// nearly singular): [`Verdict::Undecided`] with the reason. Other errors are passed on.
fn undecided(id: &'static str, equations: &'static str, error: PaperError) -> Result<Claim> {
    match error {
        PaperError::Analysis(e) => Ok(unsupported(
            id,
            equations,
            Verdict::Undecided,
            format!("undecided: the computation is too ill-conditioned at these parameters ({e})"),
        )),
        other => Err(other),
    }
}
