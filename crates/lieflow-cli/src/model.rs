//! The MODEL argument: a model file or a built-in, loaded with its parameters.

use std::path::Path;

use lieflow_core::{ControlAffine, LieError, Scalar, Signature};
use lieflow_expr::ExprModel;

use crate::builtin::{self, BuiltinSystem};
use crate::exit::CliError;

/// A loaded model: from a file or built in. Both are one type, so the engine and the
/// analyses are compiled once for the command line.
#[derive(Debug, Clone)]
pub enum Model {
    /// A model file.
    File(ExprModel),
    /// A built-in model.
    Builtin(BuiltinSystem),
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

impl Model {
    /// Loads MODEL: an existing file is read as a model file, otherwise the name must be a
    /// built-in (`lieflow models` lists them).
    pub fn load(model: &str, params: &[(String, f64)]) -> Result<Self, CliError> {
        let path = Path::new(model);
        if path.is_file() {
            return Ok(Model::File(ExprModel::load(path, params)?));
        }
        match builtin::find(model) {
            Some(b) => {
                let values = builtin::values(b, params)?;
                Ok(Model::Builtin(builtin::build(b, &values)?))
            }
            None => Err(CliError::Model(format!(
                "{model}: no such file, and no built-in model of that name (`lieflow models` lists them)"
            ))),
        }
    }

    /// The error of a failed computation, naming the expression at fault when the model is a
    /// file and the failure is a non-finite value.
    pub fn explain(&self, error: LieError) -> CliError {
        if let (Model::File(file), LieError::NonFinite { point, .. }) = (self, &error)
            && let Some(culprit) = file.diagnose(point)
        {
            return CliError::Numerical(format!("{error}: {culprit}"));
        }
        CliError::from(error)
    }
}

impl ControlAffine for Model {
    fn signature(&self) -> &Signature {
        match self {
            Model::File(m) => m.signature(),
            Model::Builtin(m) => m.signature(),
        }
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        match self {
            Model::File(m) => m.drift(x, f),
            Model::Builtin(m) => m.drift(x, f),
        }
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        match self {
            Model::File(m) => m.input_fields(x, g),
            Model::Builtin(m) => m.input_fields(x, g),
        }
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        match self {
            Model::File(m) => m.output(x, y),
            Model::Builtin(m) => m.output(x, y),
        }
    }
    fn input_field<S: Scalar>(&self, j: usize, x: &[S], gj: &mut [S]) {
        match self {
            Model::File(m) => m.input_field(j, x, gj),
            Model::Builtin(m) => m.input_field(j, x, gj),
        }
    }
}
