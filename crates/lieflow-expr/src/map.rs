//! A list of expressions of named variables as a [`SmoothMap`].

use std::sync::Arc;

use lieflow_core::graph::{Builder, Graph, Id, eval};
use lieflow_core::{Scalar, SmoothMap};

use crate::compile::Resolved;
use crate::document::{Columns, Document, ExprList, ExprText, Named};
use crate::error::Result;
use crate::source::Source;

/// φ: ℝⁿ → ℝᵖ given by p expressions of n named variables (no parameters, no defs),
/// compiled into one graph (shared sub-expressions once): the smallest way to differentiate
/// a formula.
///
/// ```
/// use lieflow_core::{SmoothMap, eval_at};
/// use lieflow_expr::ExprMap;
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let phi = ExprMap::new(&["x", "y"], &["x^2 * y", "atan2(y, x)"])?;
/// let v = eval_at(&phi, &[2.0, 3.0])?;
/// assert_eq!(v[0], 12.0);
/// assert_eq!(v[1], 3f64.atan2(2.0));
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone)]
pub struct ExprMap {
    n: usize,
    graph: Arc<Graph>,
    outputs: Vec<Id>,
}

impl ExprMap {
    /// The map x ↦ (e₁(x), …, e_p(x)) of the variables `names`. Errors point into a
    /// pseudo-file `<expression k>` at the column of the expression.
    pub fn new(names: &[&str], expressions: &[&str]) -> Result<Self> {
        let named = |name: &str| Named {
            name: name.to_string(),
            span: 0..0,
        };
        let mut builder = Builder::new(names.len(), 0);
        let mut outputs = Vec::with_capacity(expressions.len());
        let mut denominators = Vec::with_capacity(expressions.len());
        // Each expression is its own source, so errors have the expression's columns.
        for (k, text) in expressions.iter().enumerate() {
            let file = format!("<expression {}>", k + 1);
            let quoted = format!("\"{text}\"");
            let source = Source {
                file: &file,
                text: &quoted,
            };
            let mut doc = Document {
                name: String::new(),
                states: names.iter().map(|s| named(s)).collect(),
                inputs: Vec::new(),
                outputs: None,
                params: Vec::new(),
                defs: Vec::new(),
                f: ExprList::default(),
                g: Columns::default(),
                h: ExprList {
                    items: vec![ExprText {
                        text: (*text).to_string(),
                        span: 0..quoted.len(),
                    }],
                    span: 0..0,
                },
                domain: Vec::new(),
            };
            // f must have one entry per state: give it zeros (constant nodes, not read).
            doc.f.items = names
                .iter()
                .map(|_| ExprText {
                    text: "0".into(),
                    span: 0..0,
                })
                .collect();
            let resolved = Resolved::new(&source, &doc, &[])?;
            let emitted = resolved.emit(&source, &mut builder);
            outputs.extend_from_slice(&emitted.fields[2]);
            denominators.push((file, quoted, emitted.denominators));
        }
        let graph = Arc::new(builder.finish());
        for (file, text, zero_checked) in &denominators {
            let source = Source { file, text };
            zero_checked.check(&source, &graph, &[])?;
        }
        Ok(Self {
            n: names.len(),
            graph,
            outputs,
        })
    }
}

impl SmoothMap for ExprMap {
    fn dim_in(&self) -> usize {
        self.n
    }
    fn dim_out(&self) -> usize {
        self.outputs.len()
    }
    /// The graph's values at x (NaN everywhere if x does not have [`SmoothMap::dim_in`]
    /// entries).
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        match eval(&self.graph, x, &[]) {
            Ok(values) => {
                for (o, id) in out.iter_mut().zip(&self.outputs) {
                    *o = values[id.index()];
                }
            }
            Err(_) => out.fill(S::from(f64::NAN)),
        }
    }
}
