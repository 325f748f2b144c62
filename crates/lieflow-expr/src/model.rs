//! A model file compiled: a [`ControlAffine`] system whose runtime form is one graph.

use std::path::Path;
use std::sync::Arc;

use lieflow_core::graph::Builder;
use lieflow_core::{ControlAffine, Domain, Scalar, Signature, System};

use crate::compile::{Resolved, output_names};
use crate::diagnose::{Diagnostics, NonFiniteExpression};
use crate::document::Document;
use crate::error::{ErrorKind, ModelError, Result};
use crate::source::Source;

/// The default sampling interval of a state the file's `domain` does not mention.
pub const DEFAULT_INTERVAL: [f64; 2] = [-1.0, 1.0];

/// A model file compiled: a control-affine system
///
/// ```text
/// ẋ = f(x) + Σⱼ gⱼ(x) uⱼ,   y = h(x)
/// ```
///
/// with f, g and h given as expressions of the states and parameters, compiled straight into
/// one runtime graph ([`ExprModel::system`]; the translation is in [`crate::emit`]): the
/// states are its inputs, the parameters its parameters (but those that fix an exponent), and
/// the defs nodes computed once. Every analysis of the model runs on that graph, so its Lie
/// derivatives are exact.
#[derive(Debug, Clone)]
pub struct ExprModel {
    system: System,
    params: Vec<(String, f64)>,
    graph_params: Vec<String>,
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
        let graph_params: Vec<f64> = resolved.graph_params().iter().map(|(_, v)| *v).collect();
        let mut builder = Builder::new(doc.states.len(), graph_params.len());
        let emitted = resolved.emit(&source, &mut builder);
        let graph = Arc::new(builder.finish());
        emitted.denominators.check(&source, &graph, &graph_params)?;
        let [f, g, h] = emitted.fields;
        let system =
            System::from_graph(signature, Arc::clone(&graph), f, g, h, graph_params.clone())
                .map_err(|e| {
                    // The counts were checked and the parameters are finite; keep the engine's
                    // message if it still objects.
                    source.error(ErrorKind::Toml {
                        message: e.to_string(),
                    })
                })?;
        let diagnostics = Diagnostics::new(&source, graph, graph_params, &emitted.labelled);
        Ok(Self {
            system,
            graph_params: resolved
                .graph_params()
                .iter()
                .map(|(name, _)| name.clone())
                .collect(),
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

    /// The names of the graph's parameters, in the order of [`System::params`]: every
    /// parameter of the file but the shape parameters, which fix an exponent and are compiled
    /// as their values (see [`crate::emit`]).
    pub fn graph_params(&self) -> &[String] {
        &self.graph_params
    }

    /// The model's runtime form: one graph of f, g (column-major) and h, with the model's
    /// [`Signature`] (names and domain) and its graph parameters.
    ///
    /// ```
    /// use lieflow_expr::ExprModel;
    ///
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// let model = ExprModel::parse(
    ///     r#"
    ///     name = "pendulum"
    ///     states = ["theta", "omega"]
    ///     inputs = ["tau"]
    ///     params = { k = 2.0 }
    ///     f = ["omega", "-k*sin(theta)"]
    ///     g = [["0", "1"]]
    ///     h = ["theta"]
    ///     "#,
    ///     "pendulum.toml",
    /// )?;
    /// let system = model.system();
    /// // L_f² h = −k sin θ, and k is a parameter of the graph.
    /// let l = system.lie_derivatives(&[0.3, 0.1], 2)?;
    /// assert!((l[(2, 0)] + 2.0 * 0.3f64.sin()).abs() < 1e-15);
    /// let stiffer = system.with_params(vec![5.0])?;
    /// let l = stiffer.lie_derivatives(&[0.3, 0.1], 2)?;
    /// assert!((l[(2, 0)] + 5.0 * 0.3f64.sin()).abs() < 1e-15);
    /// # Ok(())
    /// # }
    /// ```
    pub fn system(&self) -> &System {
        &self.system
    }

    /// The first expression (defs first, in dependency order, then f, g, h) whose value or
    /// first derivative is not finite at `x`, if any: the explanation of a non-finite
    /// evaluation. `None` also when `x` has the wrong length.
    pub fn diagnose(&self, x: &[f64]) -> Option<NonFiniteExpression> {
        let states = self.system.signature().states();
        if x.len() != states.len() {
            return None;
        }
        self.diagnostics.diagnose(x, states)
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

/// The model is its graph: every generic entry point of the engine and the analyses takes
/// [`ExprModel::system`] as it is.
impl ControlAffine for ExprModel {
    fn signature(&self) -> &Signature {
        self.system.signature()
    }
    fn as_system(&self) -> Option<&System> {
        Some(&self.system)
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.system.drift(x, f);
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.system.input_fields(x, g);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.system.output(x, y);
    }
}

/// [`ExprModel::system`], cloned (the graph is shared).
impl From<&ExprModel> for System {
    fn from(model: &ExprModel) -> Self {
        model.system.clone()
    }
}
