//! `lieflow models`: the built-in models, and `--export NAME` to print one as a model file.

use clap::Args as ClapArgs;
use lieflow_core::ControlAffine;
use serde::Serialize;

use crate::builtin::{self, BUILTINS};
use crate::exit::CliError;
use crate::model::parse_param;

/// Arguments of `lieflow models`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Print the built-in model NAME as a model file.
    #[arg(long, value_name = "NAME")]
    export: Option<String>,
    /// Override a parameter of the exported model (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
    params: Vec<(String, f64)>,
    /// Print the list as JSON.
    #[arg(long)]
    json: bool,
}

/// One built-in in the JSON list.
#[derive(Debug, Serialize)]
pub struct Entry {
    /// The command-line name.
    pub name: &'static str,
    /// One line about it.
    pub summary: &'static str,
    /// n.
    pub n: usize,
    /// m.
    pub m: usize,
    /// p.
    pub p: usize,
    /// State names.
    pub states: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// Parameters and defaults.
    pub params: Vec<Param>,
}

/// A parameter and its default.
#[derive(Debug, Serialize)]
pub struct Param {
    /// Its name (for `--param NAME=VALUE`).
    pub name: &'static str,
    /// Its default value.
    pub value: f64,
}

/// Runs `lieflow models`.
pub fn run(args: &Args) -> Result<(), CliError> {
    if let Some(name) = &args.export {
        let b = builtin::find(name).ok_or_else(|| {
            CliError::Usage(format!(
                "no built-in model `{name}` (`lieflow models` lists them)"
            ))
        })?;
        let values = builtin::values(b, &args.params)?;
        return crate::json::print_text(&builtin::export(b, &values)?.to_toml());
    }
    if !args.params.is_empty() {
        return Err(CliError::Usage("--param needs --export NAME".into()));
    }
    let mut entries = Vec::with_capacity(BUILTINS.len());
    for b in BUILTINS {
        let system = builtin::build(b, &builtin::values(b, &[])?)?;
        let s = system.signature();
        entries.push(Entry {
            name: b.name,
            summary: b.summary,
            n: s.n(),
            m: s.m(),
            p: s.p(),
            states: s.states().to_vec(),
            inputs: s.inputs().to_vec(),
            outputs: s.outputs().to_vec(),
            params: b
                .params
                .iter()
                .map(|&(name, value)| Param { name, value })
                .collect(),
        });
    }
    if args.json {
        return crate::json::print(&entries);
    }
    let mut text = format!("{:<28} {:>2} {:>2} {:>2}  summary\n", "name", "n", "m", "p");
    for e in &entries {
        text += &format!(
            "{:<28} {:>2} {:>2} {:>2}  {}\n",
            e.name, e.n, e.m, e.p, e.summary
        );
    }
    crate::json::print_text(&text)
}
