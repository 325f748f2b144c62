//! # lieflow-analysis: how can this system be feedback linearized?
//!
//! The analyses of geometric nonlinear control, generic for any
//! [`ControlAffine`](lieflow_core::ControlAffine) system, each returning a report with the
//! verdict and the evidence — ranks, margins, and the samples where a property fails (the
//! singular set) — decided over seeded samples of the system's domain with the policy of
//! [`AnalysisConfig`].
//!
//! ```
//! use lieflow_analysis::{AnalysisConfig, decoupling, input_state_linearizability};
//! use lieflow_models::{ReducedRobot, RobotOutput, RobotParams};
//!
//! # fn main() -> lieflow_analysis::Result<()> {
//! let config = AnalysisConfig::default(); // 64 seeded samples and the probes
//! let center = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
//!
//! // Theorem 1 of Yun & Yamamoto: D₂ = span{g, ad_f g} is not involutive.
//! let theorem_1 = input_state_linearizability(&center, &config)?;
//! assert!(!theorem_1.linearizable);
//! assert_eq!(theorem_1.first_non_involutive, Some(2));
//!
//! // The centre point: relative degrees (2, 2), a decoupling matrix of rank 1.
//! let (degrees, report) = decoupling(&center, &config)?;
//! assert_eq!(degrees.vector, Some(vec![2, 2]));
//! assert_eq!(report.generic_rank, 1);
//! # Ok(())
//! # }
//! ```
//!
//! - [`relative_degree`]: $r_i$ is the first $k$ with $L_g L_f^{k-1} h_i \not\equiv 0$, and the
//!   samples where it is not defined.
//! - [`decoupling`]: the decoupling matrix $A(x)$ with entries $A_{ij} = L_{g_j} L_f^{r_i-1} h_i$, its
//!   generic rank and singular set.
//! - [`input_state_linearizability`]: $D_j = \operatorname{span}\lbrace \operatorname{ad}_f^k g :
//!   0 \le k \lt j \rbrace$, their involutivity, the verdict and the controllability indices.
//! - [`NormalCoordinates`], [`normal_form_report`], [`automatic_normal_coordinates`] and
//!   [`InternalDynamics`]: the normal form, its internal and zero dynamics.
//! - [`ComputedTorque`]: the preliminary feedback that makes chosen states integrators, as
//!   (29) turns the robot's dynamics (28) into (30).
//! - [`dynamic_extension`]: integrators and static feedback until the decoupling matrix is
//!   nonsingular, generically (the paper's section 4.2).
//! - [`structural_report`]: all of the above decided once, each result passed on to the
//!   analyses built on it (the relative degrees to the decoupling matrix, the decoupling
//!   matrix to the dynamic extension and the normal form), every [`Part`] decided or failed
//!   on its own.
//! - [`StaticDecoupling`]: the closed loop under $u = A(x)^{-1} \big(v - b(x)\big)$ with
//!   $b_i = L_f^{r_i} h_i$, a system again.
//!
//! The closed loop of [`StaticDecoupling`] is, output by output,
//!
//! ```math
//! y_i^{(r_i)} = L_f^{r_i} h_i(x) + \sum_{j=1}^{m} L_{g_j} L_f^{r_i-1} h_i(x)\, u_j = v_i,
//! \qquad i = 1, \dots, m .
//! ```

mod ad_fields;
mod computed_torque;
mod config;
mod decoupling;
mod dynamic_extension;
mod error;
mod extension_step;
mod feedback;
mod input_state;
mod normal_form;
mod part;
mod relative_degree;
mod samples;
mod static_feedback;
mod structure;

pub use computed_torque::ComputedTorque;
pub use config::AnalysisConfig;
pub use decoupling::{
    DecouplingAt, DecouplingReport, decoupling, decoupling_from, decoupling_matrix,
};
pub use dynamic_extension::{
    DynamicExtension, DynamicExtensionReport, ExtensionOutcome, StepReport, dynamic_extension,
    dynamic_extension_from, dynamic_extension_with_steps,
};
pub use error::{AnalysisError, Result};
pub use input_state::{DistributionStep, InputStateReport, input_state_linearizability};
pub use normal_form::{
    InternalDynamics, NormalCoordinates, NormalFormReport, automatic_normal_coordinates,
    normal_form_report,
};
pub use part::Part;
pub use relative_degree::{
    InputReach, OutputDegree, RelativeDegreeReport, input_reach, relative_degree,
};
pub use samples::{SAMPLE_MEMORY_BUDGET, SingularSample, sample_bytes};
pub use static_feedback::StaticDecoupling;
pub use structure::{
    Decoupler, StructuralReport, ZeroDynamics, structural_report, structural_report_for_output,
};
