//! Writing model files: a system's parts as expression strings, printed as TOML.

use std::fmt::Write as _;

/// The parts of a model file, as text: what [`ModelFile::to_toml`] prints and
/// [`ExprModel::parse`](crate::ExprModel::parse) reads back.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModelFile {
    /// `name`.
    pub name: String,
    /// `description`.
    pub description: String,
    /// `states`.
    pub states: Vec<String>,
    /// `inputs`.
    pub inputs: Vec<String>,
    /// `outputs`.
    pub outputs: Vec<String>,
    /// `params`, in order.
    pub params: Vec<(String, f64)>,
    /// `defs`, in order.
    pub defs: Vec<(String, String)>,
    /// `f`, one per state.
    pub f: Vec<String>,
    /// `g`, one column per input.
    pub g: Vec<Vec<String>>,
    /// `h`.
    pub h: Vec<String>,
    /// `domain`: `[lo, hi]` per state, in the order of `states`.
    pub domain: Vec<(f64, f64)>,
}

/// A TOML basic string.
fn quoted(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A TOML key: bare when it is an identifier.
fn key(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        s.to_string()
    } else {
        quoted(s)
    }
}

/// A finite number as TOML reads it back exactly (`{:?}` is the shortest round trip).
fn number(x: f64) -> String {
    format!("{x:?}")
}

fn list(items: &[String]) -> String {
    let items: Vec<String> = items.iter().map(|s| quoted(s)).collect();
    format!("[{}]", items.join(", "))
}

impl ModelFile {
    /// The model as the text of a model file.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "name = {}", quoted(&self.name));
        if !self.description.is_empty() {
            let _ = writeln!(out, "description = {}", quoted(&self.description));
        }
        let _ = writeln!(out, "states = {}", list(&self.states));
        let _ = writeln!(out, "inputs = {}", list(&self.inputs));
        if !self.outputs.is_empty() {
            let _ = writeln!(out, "outputs = {}", list(&self.outputs));
        }
        let _ = writeln!(out, "f = {}", list(&self.f));
        let columns: Vec<String> = self.g.iter().map(|c| list(c)).collect();
        if columns.is_empty() {
            let _ = writeln!(out, "g = []");
        } else {
            let _ = writeln!(out, "g = [\n    {},\n]", columns.join(",\n    "));
        }
        if !self.h.is_empty() {
            let _ = writeln!(out, "h = {}", list(&self.h));
        }
        if !self.params.is_empty() {
            let _ = writeln!(out, "\n[params]");
            for (name, value) in &self.params {
                let _ = writeln!(out, "{} = {}", key(name), number(*value));
            }
        }
        if !self.defs.is_empty() {
            let _ = writeln!(out, "\n[defs]");
            for (name, text) in &self.defs {
                let _ = writeln!(out, "{} = {}", key(name), quoted(text));
            }
        }
        if !self.domain.is_empty() {
            let _ = writeln!(out, "\n[domain]");
            for (state, (lo, hi)) in self.states.iter().zip(&self.domain) {
                let _ = writeln!(out, "{} = [{}, {}]", key(state), number(*lo), number(*hi));
            }
        }
        out
    }
}
