//! How a run ended and what it cost: the typed, serializable report of every simulation.

use std::fmt;

use serde::Serialize;

/// Why a run ended. Every early stop carries the time and state where it happened; a run
/// never ends with a NaN state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Termination {
    /// The end of the time span was reached.
    Completed,
    /// A guard's margin reached its threshold (located by bisection on the dense output).
    Guard {
        /// The guard's name.
        name: String,
        /// The time of the crossing.
        t: f64,
        /// The margin there.
        margin: f64,
        /// The threshold.
        threshold: f64,
        /// The state there.
        state: Vec<f64>,
    },
    /// The controller is singular at the current point (or arbitrarily close to it: every
    /// step, down to the step-size floor, met a singular stage point).
    SingularController {
        /// What is singular.
        what: String,
        /// The last time reached.
        t: f64,
        /// The last state reached.
        state: Vec<f64>,
    },
    /// The state or F(t, x) became NaN or infinite (at every step size down to the floor).
    NonFinite {
        /// The last time with a finite state.
        t: f64,
        /// That state.
        state: Vec<f64>,
    },
    /// The error control asked for a step below the floor.
    StepSizeFloor {
        /// The time reached.
        t: f64,
        /// The step asked for.
        step: f64,
        /// The floor.
        min_step: f64,
        /// The state reached.
        state: Vec<f64>,
    },
    /// The maximum number of steps was taken.
    StepLimit {
        /// The steps taken.
        steps: usize,
        /// The time reached.
        t: f64,
    },
}

/// The report of one run: how it ended, how far it got and the work it took.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimReport {
    /// The integration method.
    pub method: String,
    /// The start of the time span.
    pub t_start: f64,
    /// The requested end.
    pub t_end: f64,
    /// The time reached.
    pub t_reached: f64,
    /// How it ended.
    pub termination: Termination,
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected steps (error too large, or a stage met a singular or non-finite point).
    pub rejected_steps: usize,
    /// Evaluations of F on f64.
    pub rate_evaluations: usize,
    /// Jacobians ∂F/∂(x, t) (implicit method only).
    pub jacobian_evaluations: usize,
}

impl SimReport {
    /// Whether the run reached the end of its span.
    pub fn completed(&self) -> bool {
        self.termination == Termination::Completed
    }
}

impl fmt::Display for Termination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Termination::Completed => write!(f, "completed"),
            Termination::Guard {
                name,
                t,
                margin,
                threshold,
                ..
            } => write!(
                f,
                "stopped by guard {name:?} at t = {t:.6}: margin {margin:.3e} <= {threshold:.3e}"
            ),
            Termination::SingularController { what, t, .. } => {
                write!(f, "stopped at t = {t:.6}: singular controller ({what})")
            }
            Termination::NonFinite { t, .. } => {
                write!(f, "stopped at t = {t:.6}: the state became non-finite")
            }
            Termination::StepSizeFloor {
                t, step, min_step, ..
            } => write!(
                f,
                "stopped at t = {t:.6}: step {step:.3e} below the floor {min_step:.3e}"
            ),
            Termination::StepLimit { steps, t } => {
                write!(f, "stopped at t = {t:.6} after the step limit of {steps}")
            }
        }
    }
}

impl fmt::Display for SimReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} on [{}, {}]: {}; reached t = {:.6}",
            self.method, self.t_start, self.t_end, self.termination, self.t_reached
        )?;
        write!(
            f,
            "  {} accepted, {} rejected steps; {} evaluations of F, {} Jacobians",
            self.accepted_steps,
            self.rejected_steps,
            self.rate_evaluations,
            self.jacobian_evaluations
        )
    }
}
