//! # lieflow-sim: closed loops in time
//!
//! Integrators for $\dot x = F(t, x)$, the closed loops of lieflow's feedback laws, reference
//! trajectories with exact derivatives, clean stops with typed reports, CSV and SVG output
//! and parallel sweeps. The paper's simulations (Yun & Yamamoto 1992, section 4.4 and the
//! compensator of section 4.2) are one call each.
//!
//! ```
//! use lieflow_sim::{LinearOde, Settings, simulate};
//!
//! # fn main() -> lieflow_sim::Result<()> {
//! // q̈ = −4 q, q(0) = 1: q = cos 2t.
//! let ode = LinearOde::harmonic_oscillator(2.0)?;
//! let settings = Settings::dopri5(1e-10, 1e-12)?.with_output_every(0.5)?;
//! let sim = simulate(&ode, &[1.0, 0.0], 0.0, 5.0, &settings, &[])?;
//! assert!(sim.report.completed());
//! let (t, x) = sim.trajectory.last().expect("the end point");
//! assert_eq!(t, 5.0);
//! assert!((x[0] - 10.0f64.cos()).abs() < 1e-8);
//! # Ok(())
//! # }
//! ```
//!
//! ## The concepts, in the order you meet them
//!
//! - [`Dynamics`]: $\dot x = F(t, x)$, generic over the [`Scalar`](lieflow_core::Scalar) type so
//!   that the implicit method takes $\partial F / \partial (x, t)$ exactly by dual numbers; F may report a
//!   [`Singularity`] of the controller instead of a value.
//! - [`Settings`] and [`Method`]: Dormand–Prince 5(4) with error control and dense output
//!   of order 4, the classical RK4 with fixed steps, and the Rosenbrock pair 2(3) of
//!   Shampine & Reichelt for stiff systems (L-stable, exact Jacobian). Every method also runs
//!   with fixed steps, for convergence studies.
//! - [`simulate`]: the driver. A run ends with a [`SimReport`] whose [`Termination`] says
//!   why — completed, a [`Guard`] tripped (located by bisection on the dense output), the
//!   controller is singular, the state became non-finite, the step-size floor or the step
//!   limit — with the time and the state. A trajectory never holds a NaN.
//! - [`Reference`]: $y_d(t)$ written generically; [`RecordedReference`] records it into a graph
//!   of t once and gives $y_d^{(k)}$ of any order exactly by Taylor propagation. [`StraightLine`], [`Circle`],
//!   [`FigureEight`], [`Cosines`], [`Constant`].
//! - [`Tracking`]: a plant under lieflow-analysis's
//!   [`StaticDecoupling`](lieflow_analysis::StaticDecoupling) $u = A^{-1}(v - b)$, or the
//!   dynamic compensator of a [`DynamicExtension`](lieflow_analysis::DynamicExtension)
//!   ([`Tracking::with_compensator`]), with the outer loop
//!   $v_i = y_{d,i}^{(r_i)} + \sum_{k \lt r_i} k_{i,k} \big(y_{d,i}^{(k)} - y_i^{(k)}\big)$ whose gains are
//!   the coefficients of $\prod_j (s - p_j)$ ([`gains_from_poles`]).
//! - The paper: [`look_ahead_run`] ((28) + (29) + (47), the reference point moving
//!   [`Direction::Forward`] or [`Direction::Backward`]) with the closed-form internal motion
//!   [`look_ahead_internal_motion`]; [`center_point_run`] (the compensator (36)–(43) on a
//!   [`CenterPath::Circle`] or [`CenterPath::FigureEight`], guarded at its singular set).
//! - Output: [`write_csv`] / [`to_csv`] (header `t,<names>`, round-trip numbers),
//!   [`plot_svg`], [`plot_columns`] and [`plot_tracking`] (paths, tracking errors, internal
//!   states; SVG text needs no fonts), and [`sweep`] (rayon, with an indicatif bar on a
//!   terminal; parallel results are bit-identical to serial ones).
//!
//! ## Entry points for front ends
//!
//! ```no_run
//! use lieflow_sim::*;
//!
//! # fn main() -> lieflow_sim::Result<()> {
//! let backward = look_ahead_run(&LookAheadScenario::new(Direction::Backward)?)?;
//! println!("{}", backward.report);
//! write_csv("look_ahead_backward.csv", &backward.trajectory)?;
//! plot_tracking(".", "look_ahead_backward", &backward.trajectory, &["phi"])?;
//!
//! let circle = CenterPath::Circle { radius: 1.0, angular_speed: 0.3, phase: -2.74 };
//! let centre = center_point_run(&CenterScenario::new(circle)?)?;
//! println!("{}", serde_json_free_report(&centre.report));
//! # Ok(())
//! # }
//! # fn serde_json_free_report(r: &SimReport) -> String { r.to_string() }
//! ```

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
pub use guard::{Guard, decoupling_guard};
pub use plot::{Series, plot_columns, plot_svg, plot_tracking};
pub use poles::gains_from_poles;
pub use reference::{
    Circle, Constant, Cosines, FigureEight, RecordedReference, Reference, StraightLine,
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
