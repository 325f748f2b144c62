//! `lieflow eval`: the values of a model at one point — f, g, h, L_f^k h, L_g L_f^k h,
//! ad_f^k g and the decoupling matrix.

use clap::Args as ClapArgs;
use lieflow_analysis::{AnalysisConfig, decoupling_matrix, relative_degree};
use lieflow_core::{
    Drift, InputField, Output, Sampling, ad_sequence, eval_at, lie_derivatives,
    mixed_lie_derivatives,
};
use serde::Serialize;

use crate::exit::CliError;
use crate::model::{LoadedModel, parse_param};

/// Arguments of `lieflow eval`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A model file or the name of a built-in model.
    model: String,
    /// The point: `x=0.1,y=2,theta=0.5` (every state named) or `0.1,2,0.5` (in order).
    #[arg(
        long,
        value_name = "POINT",
        conflicts_with = "at_index",
        required_unless_present = "at_index",
        allow_hyphen_values = true
    )]
    at: Option<String>,
    /// The point: sample N of the model's domain (random points first, then the probes).
    #[arg(long, value_name = "N")]
    at_index: Option<usize>,
    /// The highest order K of L_f^k h and ad_f^k g (L_g L_f^k h up to K − 1).
    #[arg(long, default_value_t = 2, value_name = "K")]
    order: usize,
    /// Seed of the samples (`--at-index`, and the relative degrees).
    #[arg(long, default_value_t = Sampling::DEFAULT_SEED)]
    seed: u64,
    /// Number of random samples (`--at-index`, and the relative degrees).
    #[arg(long, default_value_t = Sampling::DEFAULT_COUNT)]
    samples: usize,
    /// Override a parameter (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
    params: Vec<(String, f64)>,
    /// Print JSON (the schema is in docs/cli.md).
    #[arg(long)]
    json: bool,
}

/// The output of `lieflow eval --json`.
#[derive(Debug, Serialize)]
pub struct EvalReport {
    /// The model's name.
    pub model: String,
    /// State names.
    pub states: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// The point x.
    pub point: Vec<f64>,
    /// K.
    pub order: usize,
    /// f(x).
    pub f: Vec<f64>,
    /// g(x), one array per input (column).
    pub g: Vec<Vec<f64>>,
    /// h(x).
    pub h: Vec<f64>,
    /// Per output i: L_f^0 hᵢ(x) … L_f^K hᵢ(x).
    pub lie: Vec<Vec<f64>>,
    /// Per output i, per input j: L_gⱼ L_f^0 hᵢ(x) … L_gⱼ L_f^(K−1) hᵢ(x).
    pub mixed: Vec<Vec<Vec<f64>>>,
    /// Per input j: ad_f^0 gⱼ(x) … ad_f^K gⱼ(x), each a vector of n.
    pub ad: Vec<Vec<Vec<f64>>>,
    /// The generic relative degree of each output over the samples (null: no input reaches it).
    pub relative_degree: Vec<Option<usize>>,
    /// A(x) = [L_gⱼ L_f^(rᵢ−1) hᵢ(x)] by rows, when every relative degree exists.
    pub decoupling_matrix: Option<Vec<Vec<f64>>>,
}

/// The point of `--at` (or `flag`): named (`x=1,y=2`) or positional (`1,2`).
pub fn parse_point(flag: &str, text: &str, states: &[String]) -> Result<Vec<f64>, CliError> {
    let usage = |m: String| CliError::Usage(format!("{flag} {text:?}: {m}"));
    let parts: Vec<&str> = text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let number = |s: &str| -> Result<f64, CliError> {
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(usage(format!("{s:?} is not a finite number"))),
        }
    };
    if parts.iter().all(|p| !p.contains('=')) {
        if parts.len() != states.len() {
            return Err(usage(format!(
                "expected {} values (the states {}), found {}",
                states.len(),
                states.join(", "),
                parts.len()
            )));
        }
        return parts.iter().map(|p| number(p)).collect();
    }
    let mut point: Vec<Option<f64>> = vec![None; states.len()];
    for part in parts {
        let (name, value) = part
            .split_once('=')
            .ok_or_else(|| usage(format!("expected NAME=VALUE, found {part:?}")))?;
        let name = name.trim();
        let i = states
            .iter()
            .position(|s| s == name)
            .ok_or_else(|| usage(format!("`{name}` is not a state ({})", states.join(", "))))?;
        if point[i].is_some() {
            return Err(usage(format!("`{name}` is given twice")));
        }
        point[i] = Some(number(value.trim())?);
    }
    let missing: Vec<&str> = states
        .iter()
        .zip(&point)
        .filter(|(_, v)| v.is_none())
        .map(|(s, _)| s.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(usage(format!("missing states {}", missing.join(", "))));
    }
    Ok(point.into_iter().flatten().collect())
}

/// Computes the report.
pub fn evaluate(
    loaded: &LoadedModel,
    x: &[f64],
    order: usize,
    config: &AnalysisConfig,
) -> Result<EvalReport, CliError> {
    let model = &loaded.system;
    let s = model.signature();
    let (m, p) = (s.m(), s.p());
    let explain = |e| loaded.explain(e);
    let f = eval_at(&Drift(model), x).map_err(explain)?;
    let g = (0..m)
        .map(|j| eval_at(&InputField::new(model, j)?, x))
        .collect::<Result<Vec<_>, _>>()
        .map_err(explain)?;
    let h = eval_at(&Output(model), x).map_err(explain)?;
    let lie_table = lie_derivatives(model, x, order).map_err(explain)?;
    let lie = (0..p)
        .map(|i| (0..=order).map(|k| lie_table[(k, i)]).collect())
        .collect();
    let mixed = if order == 0 {
        vec![vec![Vec::new(); m]; p]
    } else {
        let tables = mixed_lie_derivatives(model, x, order - 1).map_err(explain)?;
        (0..p)
            .map(|i| {
                (0..m)
                    .map(|j| tables.iter().map(|t| t[(i, j)]).collect())
                    .collect()
            })
            .collect()
    };
    let ad_tables = ad_sequence(model, x, order).map_err(explain)?;
    let ad = (0..m)
        .map(|j| {
            ad_tables
                .iter()
                .map(|t| t.column(j).iter().copied().collect())
                .collect()
        })
        .collect();
    let degrees = relative_degree(model, config).map_err(|e| match e {
        lieflow_analysis::AnalysisError::Engine(e) => explain(e),
        e => CliError::from(e),
    })?;
    let relative_degree: Vec<Option<usize>> =
        degrees.outputs.iter().map(|o| o.relative_degree).collect();
    let decoupling = match &degrees.vector {
        Some(r) if p > 0 => {
            let at = decoupling_matrix(model, r, x).map_err(explain)?;
            Some(
                (0..p)
                    .map(|i| (0..m).map(|j| at.a[(i, j)]).collect())
                    .collect(),
            )
        }
        _ => None,
    };
    Ok(EvalReport {
        model: s.name().to_string(),
        states: s.states().to_vec(),
        inputs: s.inputs().to_vec(),
        outputs: s.outputs().to_vec(),
        point: x.to_vec(),
        order,
        f,
        g,
        h,
        lie,
        mixed,
        ad,
        relative_degree,
        decoupling_matrix: decoupling,
    })
}

/// Runs `lieflow eval`.
pub fn run(args: &Args) -> Result<(), CliError> {
    let config = AnalysisConfig::default()
        .with_samples(args.samples)
        .and_then(|c| c.with_seed(args.seed))
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let model = LoadedModel::load(&args.model, &args.params)?;
    let s = model.system.signature();
    let x = match (&args.at, args.at_index) {
        (Some(text), _) => parse_point("--at", text, s.states())?,
        (None, Some(index)) => {
            let points = config.sampling().points(s.domain())?;
            let count = points.len();
            points.into_iter().nth(index).ok_or_else(|| {
                CliError::Usage(format!(
                    "--at-index {index}: there are {count} sample points (0..{count})"
                ))
            })?
        }
        (None, None) => return Err(CliError::Usage("give --at or --at-index".into())),
    };
    let report = evaluate(&model, &x, args.order, &config)?;
    if args.json {
        crate::json::print(&report)
    } else {
        crate::json::print_text(&text(&report))
    }
}

fn vector(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:+.12e}")).collect();
    format!("[{}]", items.join(", "))
}

/// The report for people.
fn text(r: &EvalReport) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(out, "{} at x = {}", r.model, vector(&r.point));
    let _ = writeln!(out, "  states {}", r.states.join(", "));
    let _ = writeln!(out, "f(x) = {}", vector(&r.f));
    for (j, u) in r.inputs.iter().enumerate() {
        let _ = writeln!(out, "g_{u}(x) = {}", vector(&r.g[j]));
    }
    let _ = writeln!(out, "h(x) = {}", vector(&r.h));
    for (i, y) in r.outputs.iter().enumerate() {
        let _ = writeln!(out, "L_f^k {y}, k = 0..{}: {}", r.order, vector(&r.lie[i]));
        for (j, u) in r.inputs.iter().enumerate() {
            if r.order > 0 {
                let _ = writeln!(
                    out,
                    "  L_g_{u} L_f^k {y}, k = 0..{}: {}",
                    r.order - 1,
                    vector(&r.mixed[i][j])
                );
            }
        }
    }
    for (j, u) in r.inputs.iter().enumerate() {
        for (k, v) in r.ad[j].iter().enumerate() {
            let _ = writeln!(out, "ad_f^{k} g_{u} = {}", vector(v));
        }
    }
    let degrees: Vec<String> = r
        .relative_degree
        .iter()
        .map(|d| d.map_or("none".to_string(), |d| d.to_string()))
        .collect();
    let _ = writeln!(out, "relative degrees (generic): ({})", degrees.join(", "));
    match &r.decoupling_matrix {
        Some(rows) => {
            let _ = writeln!(out, "decoupling matrix A(x):");
            for row in rows {
                let _ = writeln!(out, "  {}", vector(row));
            }
        }
        None => {
            let _ = writeln!(
                out,
                "decoupling matrix: not defined (an output has no relative degree)"
            );
        }
    }
    out
}
