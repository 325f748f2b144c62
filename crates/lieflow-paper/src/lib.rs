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
//! use lieflow_paper::{Verdict, reproduce};
//!
//! # fn main() -> lieflow_paper::Result<()> {
//! let paper = reproduce(&RobotParams::default(), &AnalysisConfig::default().with_samples(8)?)?;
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
//! | `constraints` | 2.1 | rank A(q), dim Δ*, the brackets s₃, s₄, the holonomic constraint (9) |
//! | `theorem-1`, `corollary-1` | 3 | dim Dⱼ and their involutivity for (30) and (28) |
//! | `centre-point` | 4.1 | the decoupling matrix against the printed S₁ and Ṡ₁η of (32) |
//! | `dynamic-feedback` | 4.2 | the dynamic extension, y⁽³⁾ = v, the compensator's singular set |
//! | `look-ahead` | 4.3 | A(x) against Φ(x), det Φ = −2c²bL, ÿ = u under (47) |
//! | `normal-form` | 4.4 | rank and determinant of ∂T/∂x, w(z) of (52), the zero dynamics (54) |
//! | `internal-motion` | 4.4 | φ̇ = ∓(ε/L) sin φ forward and backward, V̇, (55)–(56) |

mod claim;
mod claims;
mod deviation;
mod errata;
mod erratum;
mod error;
mod parameters;
mod report;

pub use claim::{Claim, Figure, Verdict};
pub use claims::REFERENCE_SPEED;
pub use erratum::Erratum;
pub use error::{PaperError, Result};
pub use parameters::{PARAMETER_NAMES, ParameterRecord, set_parameter};
pub use report::{AbstractResult, Paper, TITLE};

use lieflow_analysis::AnalysisConfig;
use lieflow_models::RobotParams;

/// Every claim of the paper recomputed for the robot `params`, each sampled analysis drawing
/// the samples of `config`.
///
/// When the look-ahead point does not decouple (L = 0, where it is the centre point), the
/// claims built on its static feedback — the normal form and the internal motion — are
/// reported as [`Verdict::Degenerate`] with the reason, not as errors.
pub fn reproduce(params: &RobotParams, config: &AnalysisConfig) -> Result<Paper> {
    let look_ahead = claims::look_ahead(params, config)?;
    let decouples = look_ahead.verdict != Verdict::Degenerate;
    let mut list = vec![
        claims::constraints(params, config.sampling())?,
        claims::theorem_1(params, config)?,
        claims::corollary_1(params, config)?,
        claims::center_point(params, config)?,
        claims::dynamic_feedback(params, config)?,
        look_ahead,
    ];
    let mut internal_errata = None;
    if decouples {
        list.push(claims::normal_form(params, config)?);
        let (claim, figures) = claims::internal_motion(params, config)?;
        list.push(claim);
        internal_errata = Some(figures);
    } else {
        list.extend([
            degenerate("normal-form", "(50)–(54)"),
            degenerate("internal-motion", "(52), (55)–(56)"),
        ]);
    }
    Ok(Paper::new(
        ParameterRecord::from(params),
        config.sampling().count(),
        config.sampling().seed(),
        list,
        errata::errata(internal_errata.as_ref()),
    ))
}

/// A claim of section 4.4 that needs the look-ahead decoupling, when there is none.
fn degenerate(id: &'static str, equations: &'static str) -> Claim {
    Claim {
        id,
        section: "4.4",
        equations,
        paper: "the normal form and the internal dynamics under the look-ahead feedback (47)",
        finding: "not defined: the look-ahead point does not decouple (L = 0), so there is no \
                  feedback (47) and no normal form built on it"
            .to_string(),
        computed: vec![],
        verdict: Verdict::Degenerate,
        errata: vec![],
    }
}
