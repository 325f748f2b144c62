//! Which expression made an evaluation non-finite.

use std::fmt;
use std::sync::Arc;

use lieflow_core::graph::{Graph, Id, eval};
use num_dual::Dual64;

use crate::compile::Parsed;
use crate::error::Location;
use crate::source::Source;

/// An expression of a model file whose value, or first derivative along a state, is not
/// finite at a point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NonFiniteExpression {
    /// `defs.NAME`, `f.STATE`, `g.INPUT.STATE` or `h.OUTPUT`.
    pub label: String,
    /// The expression's text.
    pub text: String,
    /// The file.
    pub file: String,
    /// Where the expression is.
    pub location: Location,
    /// The point.
    pub point: Vec<f64>,
    /// `None` if the value itself is not finite, or the state along which the first
    /// derivative is not (e.g. `sqrt(x)` at x = 0).
    pub derivative_along: Option<String>,
}

impl fmt::Display for NonFiniteExpression {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: {} = {:?} ",
            self.file, self.location, self.label, self.text
        )?;
        match &self.derivative_along {
            None => write!(f, "is not finite at x = {:?}", self.point),
            Some(state) => write!(
                f,
                "has a non-finite derivative along `{state}` at x = {:?}",
                self.point
            ),
        }
    }
}

/// The node of every expression of a model (defs in dependency order, then f, g, h) in the
/// model's graph, with their labels.
#[derive(Debug, Clone)]
pub struct Diagnostics {
    graph: Arc<Graph>,
    params: Vec<f64>,
    nodes: Vec<Id>,
    labels: Vec<(String, String, Location)>,
    file: String,
}

impl Diagnostics {
    /// From the model's graph, its parameter values and its labelled expressions.
    pub fn new(
        source: &Source<'_>,
        graph: Arc<Graph>,
        params: Vec<f64>,
        labelled: &[(&Parsed, Id)],
    ) -> Self {
        Self {
            graph,
            params,
            nodes: labelled.iter().map(|(_, id)| *id).collect(),
            labels: labelled
                .iter()
                .map(|(p, _)| {
                    (
                        p.label.clone(),
                        p.text.clone(),
                        source.location(p.span.start),
                    )
                })
                .collect(),
            file: source.file.to_string(),
        }
    }

    /// The first expression not finite at `x` (value first, then each first derivative).
    pub fn diagnose(&self, x: &[f64], states: &[String]) -> Option<NonFiniteExpression> {
        let report = |k: usize, derivative_along: Option<String>| {
            self.labels
                .get(k)
                .map(|(label, text, location)| NonFiniteExpression {
                    label: label.clone(),
                    text: text.clone(),
                    file: self.file.clone(),
                    location: *location,
                    point: x.to_vec(),
                    derivative_along,
                })
        };
        let values = eval(&self.graph, x, &self.params).ok()?;
        if let Some(k) = self
            .nodes
            .iter()
            .position(|id| !values[id.index()].is_finite())
        {
            return report(k, None);
        }
        // The first expression whose derivative along some state is not finite.
        let mut first: Option<(usize, usize)> = None;
        for i in 0..states.len() {
            let seeded: Vec<Dual64> = x
                .iter()
                .enumerate()
                .map(|(l, &v)| Dual64::new(v, if l == i { 1.0 } else { 0.0 }))
                .collect();
            let values = eval(&self.graph, &seeded, &self.params).ok()?;
            if let Some(k) = self
                .nodes
                .iter()
                .position(|id| !values[id.index()].eps.is_finite())
                && first.is_none_or(|(k0, _)| k < k0)
            {
                first = Some((k, i));
            }
        }
        first.and_then(|(k, i)| report(k, states.get(i).cloned()))
    }
}
