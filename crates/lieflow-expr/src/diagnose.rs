//! Which expression made an evaluation non-finite.

use std::fmt;

use num_dual::Dual64;

use crate::compile::Parsed;
use crate::error::Location;
use crate::source::Source;
use crate::tape::Tape;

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

/// The tape of every expression (defs in dependency order, then f, g, h) with their labels.
#[derive(Debug, Clone)]
pub struct Diagnostics {
    tape: Tape,
    labels: Vec<(String, String, Location)>,
    file: String,
}

impl Diagnostics {
    /// From the diagnostic tape of [`crate::compile::Resolved`] and its labels.
    pub fn new(source: &Source<'_>, tape: Tape, labels: &[&Parsed]) -> Self {
        Self {
            tape,
            labels: labels
                .iter()
                .map(|p| {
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
        let mut values = vec![0.0; self.tape.outputs()];
        self.tape.eval(x, &mut values);
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return report(k, None);
        }
        // The first output whose derivative along some state is not finite.
        let mut first: Option<(usize, usize)> = None;
        for (i, _) in states.iter().enumerate() {
            let seeded: Vec<Dual64> = x
                .iter()
                .enumerate()
                .map(|(l, &v)| Dual64::new(v, if l == i { 1.0 } else { 0.0 }))
                .collect();
            let mut out = vec![Dual64::from(0.0); self.tape.outputs()];
            self.tape.eval(&seeded, &mut out);
            if let Some(k) = out.iter().position(|v| !v.eps.is_finite())
                && first.is_none_or(|(k0, _)| k < k0)
            {
                first = Some((k, i));
            }
        }
        first.and_then(|(k, i)| report(k, states.get(i).cloned()))
    }
}
