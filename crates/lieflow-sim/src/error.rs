//! The simulator's error type: invalid settings and inputs, never a stop of a run (a run that
//! stops early is a [`Termination`](crate::Termination) of a successful simulation).

use lieflow_analysis::AnalysisError;
use lieflow_core::LieError;

/// What can go wrong before or around a simulation, with the numbers that explain it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// An error of an analysis (building a feedback, a dynamic extension).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// An error of the engine (dimensions, non-finite model values).
    #[error(transparent)]
    Engine(#[from] LieError),
    /// A setting outside its range (a tolerance, a step size, a time span, a speed).
    #[error("invalid {what} {value}: {rule}")]
    InvalidSetting {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// Error control asked of a method without an error estimate.
    #[error("{method} has no error estimate: use it with fixed steps")]
    NotAdaptive {
        /// The method's name.
        method: &'static str,
    },
    /// A vector or list with the wrong length.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was checked.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// The initial state has NaN or an infinity.
    #[error("the initial state has a non-finite component {index}: {value}")]
    NonFiniteInitialState {
        /// The component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A plant or reference whose recording holds only where its guards do (or only at the
    /// recording point).
    #[error(
        "{system} branches (its recorded graph holds only near where it was recorded): the \
         tracking loop is compiled once and needs a model and a reference that hold everywhere"
    )]
    Branching {
        /// The plant's name.
        system: String,
    },

    /// Writing a file failed.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// Drawing a plot failed.
    #[error("cannot plot {path}: {message}")]
    Plot {
        /// The file.
        path: String,
        /// The drawing back end's message.
        message: String,
    },
    /// A column asked for by name is not in the trajectory.
    #[error("the trajectory has no column {name:?}")]
    NoSuchColumn {
        /// The name asked for.
        name: String,
    },
}

/// Shorthand for results of the simulator.
pub type Result<T> = std::result::Result<T, SimError>;

/// Checks that `value` is finite and positive.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::InvalidSetting {
            what,
            value,
            rule: "must be finite and positive",
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::InvalidSetting {
            what,
            value,
            rule: "must be finite",
        })
    }
}
