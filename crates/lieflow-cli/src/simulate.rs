//! `lieflow simulate`: the closed loop that tracks a reference — static decoupling when the
//! decoupling matrix is regular, the dynamic compensator otherwise — integrated with
//! lieflow-sim, written as CSV and SVG.

use clap::Args as ClapArgs;
use lieflow_analysis::{AnalysisConfig, ExtensionOutcome, decoupling, dynamic_extension};
use lieflow_core::{Output, Scalar, System, eval_at};
use lieflow_sim::{
    Circle, Constant, Reference, Settings, SimError, Simulation, StraightLine, Tracking,
    plot_tracking, simulate, write_csv,
};
use serde::Serialize;

use crate::eval::parse_point;
use crate::exit::CliError;
use crate::model::{LoadedModel, parse_param};

/// Arguments of `lieflow simulate`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A model file or the name of a built-in model.
    model: String,
    /// The initial state, as for `eval --at` (after a dynamic extension: the extended state,
    /// whose names the error message lists).
    #[arg(long, value_name = "POINT", allow_hyphen_values = true)]
    x0: String,
    /// The end time.
    #[arg(long, default_value_t = 10.0, value_name = "T")]
    t_end: f64,
    /// The output interval of the trajectory.
    #[arg(long, default_value_t = 0.05, value_name = "DT")]
    dt: f64,
    /// The reference: `constant` (y_d = h(x0)), `constant:Y1,Y2,…`, `line:VX,VY` (from
    /// h(x0)) or `circle:R,OMEGA` (centred at the origin); the last two need two outputs.
    #[arg(long, default_value = "constant", value_name = "REF")]
    reference: String,
    /// The pole of every tracking-error mode (negative).
    #[arg(long, default_value_t = -2.0, value_name = "P", allow_hyphen_values = true)]
    pole: f64,
    /// Write the trajectory as CSV to FILE.
    #[arg(long, value_name = "FILE")]
    csv: Option<String>,
    /// Write SVG plots (paths, tracking errors) into DIR.
    #[arg(long, value_name = "DIR")]
    svg: Option<String>,
    /// Override a parameter (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
    params: Vec<(String, f64)>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// The references of the command line, one type for the closed loop.
#[derive(Debug, Clone)]
enum CliReference {
    Constant(Constant),
    Line(StraightLine),
    Circle(Circle),
}

impl Reference for CliReference {
    fn dim(&self) -> usize {
        match self {
            CliReference::Constant(r) => r.dim(),
            CliReference::Line(r) => r.dim(),
            CliReference::Circle(r) => r.dim(),
        }
    }
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]) {
        match self {
            CliReference::Constant(r) => r.eval(t, y),
            CliReference::Line(r) => r.eval(t, y),
            CliReference::Circle(r) => r.eval(t, y),
        }
    }
}

/// The output of `lieflow simulate --json`.
#[derive(Debug, Serialize)]
pub struct SimulateReport {
    /// The model's name.
    pub model: String,
    /// `static` (u = A⁻¹(v − b)) or `dynamic` (the compensator of the dynamic extension).
    pub closed_loop: &'static str,
    /// The relative degrees of the loop (of the extended system after an extension).
    pub relative_degree: Vec<usize>,
    /// The integrators of the compensator (0 for static feedback).
    pub integrators: usize,
    /// How the run ended (lieflow-sim's report).
    pub report: lieflow_sim::SimReport,
    /// The number of output samples.
    pub samples: usize,
    /// The largest |y_d − y| over the run, per output.
    pub max_tracking_error: Vec<f64>,
    /// The last state.
    pub final_state: Vec<f64>,
    /// The files written.
    pub files: Vec<String>,
}

fn sim_error(e: SimError) -> CliError {
    match e {
        SimError::DimensionMismatch { .. } | SimError::InvalidSetting { .. } => {
            CliError::Usage(e.to_string())
        }
        e => CliError::Numerical(e.to_string()),
    }
}

fn numbers(text: &str, what: &str) -> Result<Vec<f64>, CliError> {
    text.split(',')
        .map(|s| match s.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(CliError::Usage(format!(
                "--reference {what}: {s:?} is not a finite number"
            ))),
        })
        .collect()
}

/// The reference asked for, given y(x0).
fn reference(text: &str, y0: &[f64]) -> Result<CliReference, CliError> {
    let (kind, values) = text.split_once(':').unwrap_or((text, ""));
    let two = |v: &[f64]| -> Result<[f64; 2], CliError> {
        match (v, y0.len()) {
            ([a, b], 2) => Ok([*a, *b]),
            _ => Err(CliError::Usage(format!(
                "--reference {text}: needs two values and a model with two outputs"
            ))),
        }
    };
    match kind {
        "constant" if values.is_empty() => Ok(CliReference::Constant(Constant(y0.to_vec()))),
        "constant" => Ok(CliReference::Constant(Constant(numbers(values, text)?))),
        "line" => {
            let velocity = two(&numbers(values, text)?)?;
            Ok(CliReference::Line(StraightLine {
                start: two(y0)?,
                velocity,
            }))
        }
        "circle" => {
            let [radius, angular_speed] = two(&numbers(values, text)?)?;
            Ok(CliReference::Circle(Circle {
                center: [0.0, 0.0],
                radius,
                angular_speed,
                phase: 0.0,
            }))
        }
        _ => Err(CliError::Usage(format!(
            "--reference {text}: expected constant, constant:Y1,…, line:VX,VY or circle:R,OMEGA"
        ))),
    }
}

/// Runs the loop `tracking` from `x0`, writes the files and builds the report.
fn run_loop(
    args: &Args,
    model: &System,
    tracking: &Tracking<CliReference>,
    x0: &[f64],
    closed_loop: &'static str,
    integrators: usize,
) -> Result<SimulateReport, CliError> {
    let settings = Settings::dopri5(1e-9, 1e-11)
        .and_then(|s| s.with_output_every(args.dt))
        .map_err(sim_error)?;
    let Simulation { trajectory, report } =
        simulate(tracking, x0, 0.0, args.t_end, &settings, &[]).map_err(sim_error)?;
    let mut files = Vec::new();
    if let Some(path) = &args.csv {
        write_csv(path, &trajectory).map_err(sim_error)?;
        files.push(path.clone());
    }
    if let Some(dir) = &args.svg {
        let stem = model.signature().name().to_string();
        for p in plot_tracking(dir, &stem, &trajectory, &[]).map_err(sim_error)? {
            files.push(p.display().to_string());
        }
    }
    let max_tracking_error = model
        .signature()
        .outputs()
        .iter()
        .map(|y| {
            trajectory
                .column(&format!("e:{y}"))
                .map(|e| e.iter().fold(0.0f64, |m, v| m.max(v.abs())))
                .unwrap_or(f64::NAN)
        })
        .collect();
    Ok(SimulateReport {
        model: model.signature().name().to_string(),
        closed_loop,
        relative_degree: tracking.relative_degree().to_vec(),
        integrators,
        samples: trajectory.len(),
        max_tracking_error,
        final_state: trajectory
            .last()
            .map(|(_, x)| x.to_vec())
            .unwrap_or_default(),
        report,
        files,
    })
}

/// Runs `lieflow simulate`.
pub fn run(args: &Args) -> Result<(), CliError> {
    if !(args.pole < 0.0 && args.pole.is_finite()) {
        return Err(CliError::Usage(format!(
            "--pole {} must be negative",
            args.pole
        )));
    }
    let loaded = LoadedModel::load(&args.model, &args.params)?;
    let model = &loaded.system;
    let config = AnalysisConfig::default();
    let (degrees, report) = decoupling(model, &config).map_err(CliError::from)?;
    let poles = |r: &[usize]| -> Vec<Vec<f64>> { r.iter().map(|&k| vec![args.pole; k]).collect() };
    let result = if report.static_decouplable {
        let x0 = parse_point("--x0", &args.x0, model.signature().states())?;
        let y0 = eval_at(&Output(model), &x0).map_err(|e| loaded.explain(e))?;
        let r = degrees.vector.clone().unwrap_or_default();
        let tracking = Tracking::new(model, &r, reference(&args.reference, &y0)?, &poles(&r))
            .map_err(sim_error)?;
        run_loop(args, model, &tracking, &x0, "static", 0)?
    } else {
        let extension = dynamic_extension(model, &config).map_err(CliError::from)?;
        if extension.report.outcome != ExtensionOutcome::Decoupled {
            return Err(CliError::Numerical(format!(
                "no feedback decouples {}: the dynamic extension ended with {:?}",
                model.signature().name(),
                extension.report.outcome
            )));
        }
        let x0 = parse_point("--x0", &args.x0, extension.extended.signature().states())?;
        let n = model.signature().n();
        let y0 = eval_at(&Output(model), &x0[..n]).map_err(|e| loaded.explain(e))?;
        let r = extension.report.relative_degree.clone();
        let tracking =
            Tracking::with_compensator(&extension, reference(&args.reference, &y0)?, &poles(&r))
                .map_err(sim_error)?;
        run_loop(
            args,
            model,
            &tracking,
            &x0,
            "dynamic",
            extension.report.integrators,
        )?
    };
    let completed = result.report.completed();
    if args.json {
        crate::json::print(&result)?;
    } else {
        let errors: Vec<String> = result
            .max_tracking_error
            .iter()
            .map(|e| format!("{e:.3e}"))
            .collect();
        let mut text = format!(
            "{}: {} closed loop, relative degrees {:?}, {} integrator(s)\n{}\n",
            result.model,
            result.closed_loop,
            result.relative_degree,
            result.integrators,
            result.report
        );
        text += &format!("max |y_d - y| per output: {}\n", errors.join(", "));
        for f in &result.files {
            text += &format!("wrote {f}\n");
        }
        crate::json::print_text(&text)?;
    }
    if completed {
        Ok(())
    } else {
        Err(CliError::Numerical(format!(
            "the simulation stopped early: {:?}",
            result.report.termination
        )))
    }
}
