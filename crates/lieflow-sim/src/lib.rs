//! Closed-loop simulation for lieflow.

mod csv;
mod dense;
mod dopri5;
mod dynamics;
mod error;
mod guard;
mod plot;
mod poles;
mod reference;
mod report;
mod rk4;
mod robot;
mod rosenbrock;
mod settings;
mod simulate;
mod stepper;
mod sweep;
mod tracking;
mod trajectory;

pub use csv::{to_csv, write_csv};
pub use dynamics::{Dynamics, LinearOde, Singularity};
pub use error::{Result, SimError};
pub use guard::Guard;
pub use plot::{Series, plot_columns, plot_svg, plot_tracking};
pub use poles::gains_from_poles;
pub use reference::{
    Circle, Constant, Cosines, FigureEight, MAX_REFERENCE_ORDER, Reference, StraightLine,
    reference_derivatives,
};
pub use report::{SimReport, Termination};
pub use robot::{
    CenterPath, CenterScenario, CenterStart, Direction, LookAheadScenario, center_point_run,
    look_ahead_internal_motion, look_ahead_run,
};
pub use settings::{Method, OutputGrid, Settings, Stepping};
pub use simulate::{Simulation, simulate};
pub use sweep::{SweepOptions, sweep};
pub use tracking::Tracking;
pub use trajectory::Trajectory;
