//! Closed-loop simulation for lieflow.

mod dense;
mod dopri5;
mod dynamics;
mod error;
mod guard;
mod report;
mod rk4;
mod rosenbrock;
mod settings;
mod simulate;
mod stepper;
mod trajectory;

pub use dynamics::{Dynamics, LinearOde, Singularity};
pub use error::{Result, SimError};
pub use guard::Guard;
pub use report::{SimReport, Termination};
pub use settings::{Method, OutputGrid, Settings, Stepping};
pub use simulate::{Simulation, simulate};
pub use trajectory::Trajectory;
