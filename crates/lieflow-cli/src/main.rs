//! The lieflow command line.
//!
//! ```text
//! lieflow models [--export NAME [--param k=v]…] [--json]
//! lieflow analyze MODEL [--samples N] [--seed S] [--param k=v]… [--json]
//! lieflow eval MODEL --at x=..,y=..|--at-index N [--order K] [--param k=v]… [--json]
//! lieflow simulate MODEL --x0 POINT [--t-end T] [--reference REF] [--pole P] [--csv FILE] [--svg DIR] [--json]
//! lieflow paper [--out DIR] [--param name=value]… [--samples N] [--seed S] [--json]
//! ```
//!
//! MODEL is a model file (docs/model-format.md) or a built-in model's name. Exit codes: 0
//! success, 2 usage error, 3 model error, 4 numerical failure (docs/cli.md).
//!
//! Each subcommand is one module with an `Args` (clap) and a `run`; adding one is a variant
//! of [`Command`] and one arm of the `match` in `main`.

mod analyze;
mod eval;
mod exit;
mod json;
mod model;
mod models;
mod paper;
mod simulate;

use std::io::Write as _;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exact Lie derivatives and feedback-linearization analyses of control-affine systems.
#[derive(Debug, Parser)]
#[command(name = "lieflow", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
enum Command {
    /// List the built-in models, or print one as a model file.
    Models(models::Args),
    /// The structural report: accessibility, input-state test, relative degrees,
    /// decoupling, dynamic extension, zero dynamics.
    Analyze(analyze::Args),
    /// Values at a point: f, g, h, L_f^k h, L_g L_f^k h, ad_f^k g, decoupling matrix.
    Eval(eval::Args),
    /// A closed loop tracking a reference, written as CSV and SVG.
    Simulate(simulate::Args),
    /// Yun & Yamamoto (1992) reproduced: every claim, the figures, the verdicts, the errata.
    Paper(paper::Args),
}

fn main() -> ExitCode {
    // clap prints usage errors and exits with code 2 itself (and 0 for --help).
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Models(args) => models::run(args),
        Command::Analyze(args) => analyze::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Paper(args) => paper::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // Nothing is left to do if standard error is closed too.
            let _ = writeln!(std::io::stderr(), "lieflow: {error}");
            error.code()
        }
    }
}
