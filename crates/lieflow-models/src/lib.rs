//! # lieflow-models: the mobile robot and a catalogue of textbook systems
//!
//! The flagship is the wheeled mobile robot of X. Yun and Y. Yamamoto, *On Feedback
//! Linearization of Mobile Robots* (GRASP Lab, MS-CIS-92-45, 1992): its parameters
//! ([`RobotParams`]), the constraint fields of section 2.1 ([`ConstraintFields`],
//! [`constraint_matrix`]) and the reduced system (30) ([`ReducedRobot`]) with either output
//! of section 4 ([`RobotOutput`]).
//!
//! The full dynamics (28) of the same robot, driven by its wheel torques, is
//! [`RobotDynamics`] (with the paper's erratum in M corrected).
//!
//! The catalogue holds systems with answers known from their sources, shared by tests,
//! examples and benchmarks; each type's documentation states its equations, its source and
//! its known answers:
//!
//! | system | n, m, p | what it exhibits |
//! |---|---|---|
//! | [`FlexibleJoint`] | 4, 1, 1 | input-state linearizable, relative degree 4 = n |
//! | [`BallBeam`] | 4, 1, 1 | not input-state linearizable; ill-defined relative degree |
//! | [`Unicycle`] | 3, 2, 2 | drift-free, accessible, singular decoupling; one integrator fixes it |
//! | [`KinematicCar`] | 4, 2, 2 | drift-free, singular decoupling; two integrators on v fix it |
//! | [`BrockettIntegrator`] | 3, 2, 2 | drift-free, accessible, not involutive |
//! | [`ChainedForm`] | n, 2, 2 | drift-free, singular decoupling; n − 2 steps of one integrator on u₁ |
//! | [`Pvtol`] | 6, 2, 2 | $\varepsilon = 0$: needs two integrators; $\varepsilon \ne 0$: non-minimum phase |
//! | [`NonMinimumPhase`] | 2, 1, 1 | relative degree 1, unstable zero dynamics $\dot x_1 = x_1$ |
//! | [`LinearSystem`] | n, m, p | $\dot x = Ax + Bu$, $y = Cx$; [`LinearSystem::controllable_chain`], [`LinearSystem::uncontrollable`] |
//!
//! Every built-in model is also in the [`catalogue`], by name with its parameters, as a
//! runtime [`System`](lieflow_core::System): [`catalogue::builtin`]`("pvtol", …)`.
//!
//! ```
//! use lieflow_models::{ReducedRobot, RobotOutput, RobotParams};
//! use lieflow_core::lie_derivatives;
//!
//! # fn main() -> lieflow_core::Result<()> {
//! let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
//! let x = [0.0, 0.0, 0.0, 0.0, 1.0, 1.0]; // heading east, both wheels at 1 rad/s
//! let table = lie_derivatives(&robot, &x, 2)?;
//! // ẏ₁ = L_f h₁ = cb (η₁ + η₂) cos φ − c L (η₁ − η₂) sin φ = 0.075 · 2 = 0.15 m/s.
//! assert!((table[(1, 0)] - 0.15).abs() < 1e-15);
//! # Ok(())
//! # }
//! ```

mod ball_beam;
mod brockett;
pub mod catalogue;
mod chained_form;
mod constraints;
mod flexible_joint;
mod kinematic_car;
mod knife_edge;
mod linear;
mod non_minimum_phase;
mod pvtol;
mod robot;
mod robot_dynamics;
mod robot_lagrangian;
mod robot_pipeline;
mod rolling_disk;
mod unicycle;

pub use ball_beam::BallBeam;
pub use brockett::BrockettIntegrator;
pub use catalogue::{Builtin, CatalogueError};
pub use chained_form::ChainedForm;
pub use constraints::{ConstraintFields, constraint_matrix};
pub use flexible_joint::FlexibleJoint;
pub use kinematic_car::KinematicCar;
pub use knife_edge::{KnifeEdge, KnifeEdgeBasis};
pub use linear::LinearSystem;
pub use non_minimum_phase::NonMinimumPhase;
pub use pvtol::Pvtol;
pub use robot::{ReducedRobot, RobotOutput, RobotParams};
pub use robot_dynamics::RobotDynamics;
pub use robot_lagrangian::RobotLagrangian;
pub use robot_pipeline::{
    PipelineReducedRobot, PipelineRobotDynamics, RobotLeaf, RobotLeafDynamics, RobotPipeline,
};
pub use rolling_disk::RollingDisk;
pub use unicycle::Unicycle;
