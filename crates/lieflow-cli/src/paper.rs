//! `lieflow paper`: Yun & Yamamoto (1992) reproduced from first principles.

use std::path::PathBuf;
use std::time::Instant;

use lieflow_analysis::AnalysisConfig;
use lieflow_core::Sampling;
use lieflow_models::RobotParams;
use lieflow_paper::{PaperError, reproduce, set_parameter};

use crate::exit::CliError;
use crate::json;

/// Arguments of `lieflow paper`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Where to write paper.json, the simulations' CSV files and the SVG plots.
    #[arg(long, value_name = "DIR", default_value = "lieflow-paper")]
    out: PathBuf,
    /// Set a robot parameter: b, d, r, m_c, m_w, I_c, I_w, I_m or L (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_setting)]
    params: Vec<(String, String)>,
    /// Samples per sampled analysis (plus the probes). At most what 8 GiB holds at
    /// (2048 + n·(1024 + 32·p·m)) bytes a sample: about 960 000 for the robot.
    #[arg(long, default_value_t = Sampling::DEFAULT_COUNT)]
    samples: usize,
    /// Seed of the samples.
    #[arg(long, default_value_t = Sampling::DEFAULT_SEED)]
    seed: u64,
    /// Print paper.json to standard output instead of the text report.
    #[arg(long)]
    json: bool,
}

/// `NAME=VALUE`, the value kept as text for the parameter's own validation.
fn parse_setting(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() => {
            Ok((name.trim().to_string(), value.trim().to_string()))
        }
        _ => Err(format!("expected NAME=VALUE, found {text:?}")),
    }
}

impl From<PaperError> for CliError {
    fn from(e: PaperError) -> Self {
        match e {
            PaperError::UnknownParameter { .. } | PaperError::InvalidParameter { .. } => {
                CliError::Usage(e.to_string())
            }
            PaperError::Analysis(e) => CliError::from(e),
            other => CliError::Numerical(other.to_string()),
        }
    }
}

/// Runs every claim on the robot, prints the report and writes the output folder.
pub fn run(args: &Args) -> Result<(), CliError> {
    let start = Instant::now();
    let mut params = RobotParams::default();
    for (name, value) in &args.params {
        set_parameter(&mut params, name, value)?;
    }
    let config = AnalysisConfig::default()
        .with_samples(args.samples)?
        .with_seed(args.seed)?;
    let paper = reproduce(&params, &config)?;
    let files = paper.write_to(&args.out)?;
    if args.json {
        json::print(&paper)?;
    } else {
        json::print_text(&format!(
            "{paper}\nwrote {} files to {} (paper.json, CSV, SVG) in {:.2} s\n",
            files.len(),
            args.out.display(),
            start.elapsed().as_secs_f64()
        ))?;
    }
    Ok(())
}
