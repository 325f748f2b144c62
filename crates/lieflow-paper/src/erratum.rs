//! A misprint of the paper: the printed form, the correct one, and the evidence.

use std::fmt;

use serde::Serialize;

use crate::Figure;

/// One erratum of the printed paper.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Erratum {
    /// Its number in `docs/paper-errata.md`.
    pub number: usize,
    /// The equation or passage, e.g. `"(21), M(q)"`.
    pub equation: &'static str,
    /// The printed form.
    pub printed: &'static str,
    /// The correct form.
    pub correct: &'static str,
    /// Why the correct form is right.
    pub evidence: &'static str,
    /// Figures computed here that show it (empty for notational errata).
    pub computed: Vec<Figure>,
}

impl fmt::Display for Erratum {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "#{} {}", self.number, self.equation)?;
        writeln!(f, "   printed:  {}", self.printed)?;
        writeln!(f, "   correct:  {}", self.correct)?;
        writeln!(f, "   evidence: {}", self.evidence)?;
        for figure in &self.computed {
            writeln!(f, "             · {figure}")?;
        }
        Ok(())
    }
}
