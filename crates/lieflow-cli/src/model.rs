//! The MODEL argument: a model file or a built-in, loaded with its parameters into the
//! engine's runtime form.

use std::path::Path;

use lieflow_core::{LieError, System};
use lieflow_expr::ExprModel;
use lieflow_models::{CatalogueError, catalogue};

use crate::exit::CliError;

/// A loaded model: its runtime [`System`] (a built-in from the catalogue, a file compiled
/// into its graph), and for a model file the file itself, which names the expression behind
/// a non-finite value.
#[derive(Debug, Clone)]
pub struct LoadedModel {
    /// The system every command works on.
    pub system: System,
    /// The model file it was compiled from, if any.
    file: Option<ExprModel>,
}

/// Parses one `--param k=v`.
pub fn parse_param(text: &str) -> Result<(String, f64), String> {
    let (k, v) = text
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, found {text:?}"))?;
    let value: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("the value of `{}` is not a number: {v:?}", k.trim()))?;
    if !value.is_finite() {
        return Err(format!("the value of `{}` is not finite: {v:?}", k.trim()));
    }
    Ok((k.trim().to_string(), value))
}

impl LoadedModel {
    /// Loads MODEL: an existing file is read as a model file, otherwise the name must be a
    /// built-in (`lieflow models` lists them).
    pub fn load(model: &str, params: &[(String, f64)]) -> Result<Self, CliError> {
        let path = Path::new(model);
        if path.is_file() {
            let file = ExprModel::load(path, params)?;
            let system = file.system().clone();
            return Ok(Self {
                system,
                file: Some(file),
            });
        }
        match catalogue::builtin(model, params) {
            Ok(system) => Ok(Self { system, file: None }),
            Err(CatalogueError::UnknownModel { .. }) => Err(CliError::Model(format!(
                "{model}: no such file, and no built-in model of that name (`lieflow models` lists them)"
            ))),
            Err(e) => Err(CliError::from(e)),
        }
    }

    /// The error of a failed computation, naming the expression at fault when the model is a
    /// file and the failure is a non-finite value.
    pub fn explain(&self, error: LieError) -> CliError {
        if let (Some(file), LieError::NonFinite { point, .. }) = (&self.file, &error)
            && let Some(culprit) = file.diagnose(point)
        {
            return CliError::Numerical(format!("{error}: {culprit}"));
        }
        CliError::from(error)
    }
}
