//! Why the reproduction could not run.

use thiserror::Error;

/// An error of the reproduction: bad parameters or a failure of the engine.
#[derive(Debug, Error)]
pub enum PaperError {
    /// An unknown parameter name in `name=value`.
    #[error("unknown robot parameter `{name}` (known: {known})")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The known names.
        known: String,
    },
    /// A parameter value that is not a finite number, or out of its physical range.
    #[error("robot parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: String,
        /// The value given.
        value: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The engine failed.
    #[error(transparent)]
    Engine(#[from] lieflow_core::LieError),
    /// An analysis failed.
    #[error(transparent)]
    Analysis(#[from] lieflow_analysis::AnalysisError),
    /// The Lagrangian pipeline failed.
    #[error(transparent)]
    Mechanics(#[from] lieflow_mech::MechError),
    /// A simulation could not be set up or its output not written.
    #[error(transparent)]
    Simulation(#[from] lieflow_sim::SimError),
    /// Writing the outputs failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// The reproduction's result type.
pub type Result<T> = std::result::Result<T, PaperError>;
