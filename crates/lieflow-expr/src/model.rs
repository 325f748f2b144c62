//! A model file compiled: a [`ControlAffine`] system whose f, g and h are tapes.

use std::path::Path;

use lieflow_core::{ControlAffine, Domain, Scalar, Signature};

use crate::compile::{Resolved, output_names};
use crate::diagnose::{Diagnostics, NonFiniteExpression};
use crate::document::Document;
use crate::error::{ErrorKind, ModelError, Result};
use crate::source::Source;
use crate::tape::Tape;

/// The default sampling interval of a state the file's `domain` does not mention.
pub const DEFAULT_INTERVAL: [f64; 2] = [-1.0, 1.0];

/// A model file compiled to tapes: a control-affine system
///
/// ```text
/// ẋ = f(x) + Σⱼ gⱼ(x) uⱼ,   y = h(x)
/// ```
///
/// with f, g and h given as expressions of the states and parameters. Each of f, g and h is
/// one [`Tape`] (the defs it needs computed once, in dependency order), evaluated generically
/// on the engine's scalars, so every Lie derivative of the model is exact.
#[derive(Debug, Clone)]
pub struct ExprModel {
    signature: Signature,
    params: Vec<(String, f64)>,
    drift: Tape,
    fields: Tape,
    output: Tape,
    diagnostics: Diagnostics,
}

impl ExprModel {
    /// Compiles the text of a model file with its parameters at the file's values; `file`
    /// names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        Self::parse_with(text, file, &[])
    }

    /// Compiles the text of a model file with some parameters overridden (`(name, value)`;
    /// every name must be a parameter of the file and every value finite).
    pub fn parse_with(text: &str, file: &str, overrides: &[(String, f64)]) -> Result<Self> {
        let source = Source { file, text };
        let doc = Document::parse(&source)?;
        let mut params: Vec<(String, f64)> = doc
            .params
            .iter()
            .map(|(p, v)| (p.name.clone(), *v))
            .collect();
        for (name, value) in overrides {
            let known = || {
                if params.is_empty() {
                    "none".to_string()
                } else {
                    params
                        .iter()
                        .map(|(p, _)| p.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            };
            let Some(slot) = params.iter().position(|(p, _)| p == name) else {
                return Err(source.error(ErrorKind::UnknownParam {
                    name: name.clone(),
                    known: known(),
                }));
            };
            if !value.is_finite() {
                return Err(source.error(ErrorKind::InvalidNumber {
                    what: format!("value of parameter `{name}`"),
                    value: *value,
                    expected: "a finite number",
                }));
            }
            params[slot].1 = *value;
        }
        let resolved = Resolved::new(&source, &doc, &params)?;
        let domain = domain(&source, &doc)?;
        let outputs = output_names(&source, &doc)?;
        let names = |v: &[crate::document::Named]| v.iter().map(|s| s.name.clone()).collect();
        let signature = Signature::from_names(
            doc.name.clone(),
            names(&doc.states),
            names(&doc.inputs),
            outputs,
            domain,
        )
        .map_err(|e| {
            // Names were checked already; keep the engine's message if it still objects.
            source.error(ErrorKind::Toml {
                message: e.to_string(),
            })
        })?;
        let (diagnostic, labels) = resolved.diagnostic_tape(&source, doc.states.len())?;
        let diagnostics = Diagnostics::new(&source, diagnostic, &labels);
        Ok(Self {
            drift: resolved.tape(&resolved.f),
            fields: resolved.tape(&resolved.g),
            output: resolved.tape(&resolved.h),
            signature,
            params,
            diagnostics,
        })
    }

    /// Reads and compiles a model file.
    pub fn load(path: &Path, overrides: &[(String, f64)]) -> Result<Self> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ModelError {
            file: file.clone(),
            location: None,
            kind: ErrorKind::Read {
                message: e.to_string(),
            },
        })?;
        Self::parse_with(&text, &file, overrides)
    }

    /// The parameters and the values used (after the overrides), in the file's order.
    pub fn params(&self) -> &[(String, f64)] {
        &self.params
    }

    /// The first expression (defs first, in dependency order, then f, g, h) whose value or
    /// first derivative is not finite at `x`, if any: the explanation of a non-finite
    /// evaluation. `None` also when `x` has the wrong length.
    pub fn diagnose(&self, x: &[f64]) -> Option<NonFiniteExpression> {
        if x.len() != self.signature.n() {
            return None;
        }
        self.diagnostics.diagnose(x, self.signature.states())
    }

    /// The tapes of f, g (column-major) and h.
    pub fn tapes(&self) -> [&Tape; 3] {
        [&self.drift, &self.fields, &self.output]
    }
}

/// The sampling box: `domain` where given, [`DEFAULT_INTERVAL`] elsewhere.
fn domain(source: &Source<'_>, doc: &Document) -> Result<Domain> {
    let n = doc.states.len();
    let mut lo = vec![DEFAULT_INTERVAL[0]; n];
    let mut hi = vec![DEFAULT_INTERVAL[1]; n];
    let mut seen = vec![None; n];
    for interval in &doc.domain {
        let Some(i) = doc
            .states
            .iter()
            .position(|s| s.name == interval.state.name)
        else {
            return Err(source.error_at(
                interval.state.span.start,
                ErrorKind::UnknownName {
                    name: interval.state.name.clone(),
                },
            ));
        };
        if let Some(first) = seen[i] {
            return Err(source.error_at(
                interval.state.span.start,
                ErrorKind::DuplicateName {
                    name: interval.state.name.clone(),
                    first,
                },
            ));
        }
        seen[i] = Some(source.location(interval.state.span.start));
        lo[i] = interval.lo;
        hi[i] = interval.hi;
    }
    Domain::new(lo, hi).map_err(|e| {
        source.error(ErrorKind::Toml {
            message: e.to_string(),
        })
    })
}

impl ControlAffine for ExprModel {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.drift.eval(x, f);
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.fields.eval(x, g);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.output.eval(x, y);
    }
}
