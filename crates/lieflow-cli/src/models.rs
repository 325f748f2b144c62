//! `lieflow models`: the built-in models of the catalogue, and `--export NAME` to print one
//! as a model file (written from its recorded graph by `ModelFile::from_system`).

use clap::Args as ClapArgs;
use lieflow_expr::ModelFile;
use lieflow_models::catalogue::{self, BUILTINS, Builtin};
use serde::Serialize;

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

/// The model file of the built-in `b` with the parameters `overrides`: its recorded graph
/// written out, described by its summary and its parameter values.
fn export(b: &Builtin, overrides: &[(String, f64)]) -> Result<ModelFile, CliError> {
    let values = b.values(overrides)?;
    let system = b.system(overrides)?;
    let mut file = ModelFile::from_system(&system).map_err(|e| CliError::Model(e.to_string()))?;
    let params: Vec<String> = b
        .params
        .iter()
        .zip(&values)
        .map(|(p, v)| format!("{} = {v:?}", p.name))
        .collect();
    file.description = if params.is_empty() {
        format!("{}: {}.", b.name, b.summary)
    } else {
        format!("{}: {}; with {}.", b.name, b.summary, params.join(", "))
    };
    Ok(file)
}

/// Runs `lieflow models`.
pub fn run(args: &Args) -> Result<(), CliError> {
    if let Some(name) = &args.export {
        let b = catalogue::find(name)?;
        return crate::json::print_text(&export(b, &args.params)?.to_toml());
    }
    if !args.params.is_empty() {
        return Err(CliError::Usage("--param needs --export NAME".into()));
    }
    let mut entries = Vec::with_capacity(BUILTINS.len());
    for b in BUILTINS {
        let system = b.system(&[])?;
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
                .map(|p| Param {
                    name: p.name,
                    value: p.default,
                })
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
