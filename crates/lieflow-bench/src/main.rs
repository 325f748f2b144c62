//! The lieflow benchmark: workloads W1–W5 of `shared/bench/WORKLOADS.md` computed with
//! lieflow's public API, checked against `expected_values.json`, timed as §10 says, and
//! written as §11 says.
//!
//! ```text
//! cargo run --release -p lieflow-bench -- --out DIR [--workloads W1,W3] [--threads N]
//!                                          [--paths graph,generated]
//!                                          [--models kin,dyn] [--expected FILE]
//! ```
//!
//! Every workload runs on the runtime form of its model (path `graph`): the model recorded
//! once into a `System`, its tables compiled from the graph (`GraphBatch`), W4's columns one
//! `CompiledWords`; on one thread, and W1 and W5 also on `N` threads (default 2). With
//! `generated`, the tables of
//! [`GeneratedTable::all`](generated_tables::GeneratedTable::all) also run on the generated
//! path: the same programs written out as Rust by `GraphBatch::rust_source` when the bench is
//! built, and compiled into it ([`generated`]). Any result that differs from the reference
//! values beyond 1e-9 (normwise relative, §9) or from the single-point functions of the
//! recorded system, or a generated result that differs from the graph path's in a bit, stops
//! the program with a nonzero exit status before anything is written.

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
    let mut generated = false;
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
                let chosen: Vec<bool> = value("--paths")?
                    .split(',')
                    .filter(|s| !s.is_empty())
                    .map(runner::parse_path)
                    .collect::<Result<_>>()?;
                generated = chosen.contains(&true);
            }
            _ => return Err(BenchError::UnknownArgument { arg }),
        }
    }
    Ok(Options {
        out: out.ok_or(BenchError::MissingOut)?,
        workloads,
        threads,
        expected,
        generated,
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
