//! The lieflow benchmark: workloads W1–W5 of `shared/bench/WORKLOADS.md` computed with
//! lieflow's public API, checked against `expected_values.json`, timed as §10 says, and
//! written as §11 says.
//!
//! ```text
//! cargo run --release -p lieflow-bench -- --out DIR [--workloads W1,W3] [--threads N]
//!                                          [--paths taylor,nested,generated,graph]
//!                                          [--models kin,dyn] [--expected FILE]
//! ```
//!
//! Every workload runs on both engine paths (`taylor`, `nested`) where both apply, on one
//! thread, and W1 and W5 also on `N` threads (default 2). The tables of
//! [`GeneratedTable::all`](generated_tables::GeneratedTable::all) also run on the generated
//! path: written out as Rust by `CompiledBatch::rust_source` when the bench is built, and
//! compiled into it ([`generated`]). The graph path (`graph`) runs W1, W1_k, W2, W3 and W5
//! on the tables of the runtime `System` compiled from its graph (`GraphBatch`), each timed
//! interleaved, repeat by repeat, with the engine paths' tables of the same workload. Any result that differs from the reference values beyond
//! 1e-9 (normwise relative, §9), or from the other engine path, or a generated result that
//! differs from the nested path's in a bit, stops the program with a nonzero exit status
//! before anything is written.

mod calibration;
mod error;
mod generated;
mod generated_tables;
mod models;
mod points;
mod reference;
mod report;
mod runner;
mod timing;
mod workloads;

use std::path::PathBuf;
use std::process::ExitCode;

use lieflow_core::Path;

use crate::error::{BenchError, Result};
use crate::models::RobotModel;
use crate::runner::{Options, Workload};

/// The reference values beside the workload definitions (`../shared/bench/` of the repository).
const DEFAULT_EXPECTED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/bench/expected_values.json"
);

fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Options> {
    let mut out = None;
    let mut workloads = Workload::ALL.to_vec();
    let mut threads = 2;
    let mut expected = PathBuf::from(DEFAULT_EXPECTED);
    let mut paths = vec![Path::Taylor, Path::Nested];
    let mut generated = true;
    let mut graph = true;
    let mut models = RobotModel::ALL.to_vec();
    while let Some(arg) = args.next() {
        let mut value = |flag: &'static str| args.next().ok_or(BenchError::MissingValue { flag });
        match arg.as_str() {
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--workloads" => {
                workloads = value("--workloads")?
                    .split(',')
                    .filter(|s| !s.is_empty())
                    .map(Workload::parse)
                    .collect::<Result<_>>()?;
            }
            "--threads" => {
                let v = value("--threads")?;
                threads = match v.parse::<usize>() {
                    Ok(t) if t > 0 => t,
                    _ => return Err(BenchError::BadThreads { value: v }),
                };
            }
            "--expected" => expected = PathBuf::from(value("--expected")?),
            "--models" => {
                models = value("--models")?
                    .split(',')
                    .filter(|s| !s.is_empty())
                    .map(runner::parse_model)
                    .collect::<Result<_>>()?;
            }
            "--paths" => {
                let names = value("--paths")?;
                let names: Vec<&str> = names.split(',').filter(|s| !s.is_empty()).collect();
                graph = names.iter().any(|s| s.trim().eq_ignore_ascii_case("graph"));
                let chosen: Vec<Option<Path>> = names
                    .into_iter()
                    .filter(|s| !s.trim().eq_ignore_ascii_case("graph"))
                    .map(runner::parse_path)
                    .collect::<Result<_>>()?;
                generated = chosen.contains(&None);
                paths = chosen.into_iter().flatten().collect();
            }
            _ => return Err(BenchError::UnknownArgument { arg }),
        }
    }
    Ok(Options {
        out: out.ok_or(BenchError::MissingOut)?,
        workloads,
        threads,
        expected,
        paths,
        generated,
        graph,
        models,
    })
}

fn main() -> ExitCode {
    match parse_args(std::env::args().skip(1)).and_then(runner::run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lieflow-bench: error: {e}");
            ExitCode::FAILURE
        }
    }
}
