//! One result of the paper: what it states, what lieflow computed, and the verdict.

use std::fmt;

use serde::Serialize;

/// How a claim of the paper fared when recomputed from first principles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The computation agrees with the paper's statement and its printed formulas.
    Reproduced,
    /// The statement holds, but a printed formula behind it is wrong (see the errata named).
    ReproducedWithErrata,
    /// The computation contradicts the statement.
    NotReproduced,
    /// The statement does not apply to these parameters (e.g. L = 0 for the look-ahead
    /// point): the computation says why.
    Degenerate,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Verdict::Reproduced => "REPRODUCED",
            Verdict::ReproducedWithErrata => "REPRODUCED (with errata)",
            Verdict::NotReproduced => "NOT REPRODUCED",
            Verdict::Degenerate => "DEGENERATE",
        })
    }
}

/// A computed figure behind a verdict: a name and a JSON value (number, count, flag, list).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    /// What was computed, e.g. `"dim Δ*"` or `"max |det A(x) + 2c²bL| / 2c²bL"`.
    pub name: String,
    /// Its value.
    pub value: serde_json::Value,
}

impl Figure {
    /// A figure from any serializable value (numbers, integers, booleans, lists, strings).
    pub fn new(name: impl Into<String>, value: impl Into<serde_json::Value>) -> Self {
        Self {
            name: name.into(),
            value: value.into(),
        }
    }
}

impl fmt::Display for Figure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.value {
            serde_json::Value::Number(n) if n.is_f64() => {
                let x = n.as_f64().unwrap_or(f64::NAN);
                write!(f, "{} = {}", self.name, number(x))
            }
            serde_json::Value::String(s) => write!(f, "{} = {s}", self.name),
            serde_json::Value::Array(items) => {
                let parts: Vec<String> = items
                    .iter()
                    .map(|v| match v.as_f64() {
                        Some(x) if !v.is_i64() && !v.is_u64() => number(x),
                        _ => v.to_string(),
                    })
                    .collect();
                write!(f, "{} = [{}]", self.name, parts.join(", "))
            }
            other => write!(f, "{} = {other}", self.name),
        }
    }
}

/// A float for the text report: exact-looking values plainly, the rest with 4 significant
/// digits in scientific notation.
fn number(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e4 && (x * 1e6).fract() == 0.0) {
        format!("{x}")
    } else {
        format!("{x:.3e}")
    }
}

/// A claim of the paper and its reproduction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    /// A stable identifier, e.g. `"theorem-1"`.
    pub id: &'static str,
    /// The paper's section.
    pub section: &'static str,
    /// The equations involved, e.g. `"(46)–(49)"`.
    pub equations: &'static str,
    /// What the paper states.
    pub paper: &'static str,
    /// What lieflow found, in one sentence.
    pub finding: String,
    /// The figures behind the finding.
    pub computed: Vec<Figure>,
    /// The verdict.
    pub verdict: Verdict,
    /// The numbers of the errata (see [`crate::Erratum`]) that touch this claim.
    pub errata: Vec<usize>,
}

impl fmt::Display for Claim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "── {} — section {}, {}: {}",
            self.id, self.section, self.equations, self.verdict
        )?;
        writeln!(f, "   paper:    {}", self.paper)?;
        writeln!(f, "   lieflow:  {}", self.finding)?;
        for figure in &self.computed {
            writeln!(f, "             · {figure}")?;
        }
        if !self.errata.is_empty() {
            let list: Vec<String> = self.errata.iter().map(|e| format!("#{e}")).collect();
            writeln!(f, "   errata:   {}", list.join(", "))?;
        }
        Ok(())
    }
}
