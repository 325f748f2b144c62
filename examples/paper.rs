//! Yun & Yamamoto (1992) reproduced: every claim, the computed figures, the verdicts and the
//! errata, on the default robot parameters.
//!
//! Run with `cargo run --release --example paper`; `lieflow paper` prints the same report and
//! writes it as `paper.json`.

use lieflow::analysis::AnalysisConfig;
use lieflow::models::RobotParams;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let paper = lieflow_paper::reproduce(&RobotParams::default(), &AnalysisConfig::default())?;
    print!("{paper}");
    Ok(())
}
