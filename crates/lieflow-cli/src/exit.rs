//! Exit codes and the error of a command: 0 success, 2 usage, 3 model, 4 numerical failure.

use std::fmt;
use std::process::ExitCode;

use lieflow_analysis::AnalysisError;
use lieflow_core::LieError;
use lieflow_expr::{ErrorKind, ModelError};
use lieflow_models::CatalogueError;

/// The exit code of a usage error (as clap's own).
pub const USAGE: u8 = 2;
/// The exit code of a model error: the file cannot be read, parsed or compiled.
pub const MODEL: u8 = 3;
/// The exit code of a numerical failure: a non-finite value, too few usable samples, no
/// convergence.
pub const NUMERICAL: u8 = 4;

/// Why a command failed; each variant has its exit code.
#[derive(Debug, Clone, PartialEq)]
pub enum CliError {
    /// Bad arguments (a parameter the model does not have, a malformed point).
    Usage(String),
    /// A model that cannot be loaded.
    Model(String),
    /// A numerical failure.
    Numerical(String),
}

impl CliError {
    /// The process exit code.
    pub fn code(&self) -> ExitCode {
        ExitCode::from(match self {
            CliError::Usage(_) => USAGE,
            CliError::Model(_) => MODEL,
            CliError::Numerical(_) => NUMERICAL,
        })
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Usage(m) => write!(f, "usage error: {m}"),
            CliError::Model(m) => write!(f, "model error: {m}"),
            CliError::Numerical(m) => write!(f, "numerical failure: {m}"),
        }
    }
}

impl From<ModelError> for CliError {
    fn from(e: ModelError) -> Self {
        match e.kind {
            // The parameter came from the command line.
            ErrorKind::UnknownParam { .. } => CliError::Usage(e.to_string()),
            _ => CliError::Model(e.to_string()),
        }
    }
}

impl From<LieError> for CliError {
    fn from(e: LieError) -> Self {
        match e {
            // The order came from the command line.
            LieError::OrderTooHigh { .. } => CliError::Usage(e.to_string()),
            _ => CliError::Numerical(e.to_string()),
        }
    }
}

impl From<AnalysisError> for CliError {
    fn from(e: AnalysisError) -> Self {
        match e {
            // The sample count came from the command line.
            AnalysisError::TooManySamples { .. } => CliError::Usage(e.to_string()),
            _ => CliError::Numerical(e.to_string()),
        }
    }
}

impl From<CatalogueError> for CliError {
    fn from(e: CatalogueError) -> Self {
        match e {
            // The name or the parameter came from the command line.
            CatalogueError::UnknownModel { .. }
            | CatalogueError::UnknownParameter { .. }
            | CatalogueError::InvalidParameter { .. } => CliError::Usage(e.to_string()),
            _ => CliError::Model(e.to_string()),
        }
    }
}
