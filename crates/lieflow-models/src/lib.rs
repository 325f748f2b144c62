//! # lieflow-models: the mobile robot and a catalogue of textbook systems
//!
//! The flagship is the wheeled mobile robot of X. Yun and Y. Yamamoto, *On Feedback
//! Linearization of Mobile Robots* (GRASP Lab, MS-CIS-92-45, 1992): its parameters
//! ([`RobotParams`]), the constraint fields of section 2.1 ([`ConstraintFields`],
//! [`constraint_matrix`]) and the reduced system (30) ([`ReducedRobot`]) with either output
//! of section 4 ([`RobotOutput`]).
//!
//! The catalogue holds systems with answers known from their sources, shared by tests,
//! examples and benchmarks: [`FlexibleJoint`] and [`BallBeam`].
//!
//! ```
//! use lieflow_models::{ReducedRobot, RobotOutput, RobotParams};
//! use lieflow_core::{Path, lie_derivatives};
//!
//! # fn main() -> lieflow_core::Result<()> {
//! let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
//! let x = [0.0, 0.0, 0.0, 0.0, 1.0, 1.0]; // heading east, both wheels at 1 rad/s
//! let table = lie_derivatives(&robot, &x, 2, Path::Taylor)?;
//! // ẏ₁ = L_f h₁ = cb (η₁ + η₂) cos φ − c L (η₁ − η₂) sin φ = 0.075 · 2 = 0.15 m/s.
//! assert!((table[(1, 0)] - 0.15).abs() < 1e-15);
//! # Ok(())
//! # }
//! ```

mod ball_beam;
mod constraints;
mod flexible_joint;
mod robot;

pub use ball_beam::BallBeam;
pub use constraints::{ConstraintFields, constraint_matrix};
pub use flexible_joint::FlexibleJoint;
pub use robot::{ReducedRobot, RobotOutput, RobotParams};
