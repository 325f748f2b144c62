//! A model file analysed from Rust: the look-ahead point of the unicycle, written in the TOML
//! format of `docs/model-format.md`, parsed and compiled once, then analysed like any system.
//!
//! Run with `cargo run --release --example model_file`.

use lieflow::analysis::{AnalysisConfig, decoupling, input_state_linearizability};
use lieflow::core::mixed_lie_derivatives;
use lieflow_expr::ExprModel;

const MODEL: &str = r#"
name = "unicycle_look_ahead"
states = ["x", "y", "theta"]
inputs = ["v", "omega"]
params = { L = 0.5 }
defs = { px = "x + L*cos(theta)", py = "y + L*sin(theta)" }
f = ["0", "0", "0"]
g = [["cos(theta)", "sin(theta)", "0"], ["0", "0", "1"]]
h = ["px", "py"]
domain = { x = [-2.0, 2.0], y = [-2.0, 2.0], theta = [-3.0, 3.0] }
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = ExprModel::parse(MODEL, "unicycle_look_ahead.toml")?;
    let config = AnalysisConfig::default();

    println!("== the look-ahead point of the unicycle, from a model file");
    print!("{}", input_state_linearizability(&model, &config)?);
    let (degrees, report) = decoupling(&model, &config)?;
    print!("{degrees}{report}");

    // [[cos θ, −L sin θ], [sin θ, L cos θ]]: determinant L, nonsingular for L ≠ 0.
    let x = [0.1, 0.2, 0.7];
    let a = &mixed_lie_derivatives(&model, &x, 0)?[0];
    println!(
        "  decoupling matrix at θ = 0.7: [[{:+.6}, {:+.6}], [{:+.6}, {:+.6}]], det = {:+.6}",
        a[(0, 0)],
        a[(0, 1)],
        a[(1, 0)],
        a[(1, 1)],
        a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)]
    );

    println!("\n== a mistake in the file is reported with its line and column");
    let broken = MODEL.replace("L*sin(theta)", "L*sin(theta, x)");
    match ExprModel::parse(&broken, "unicycle_look_ahead.toml") {
        Ok(_) => println!("  (parsed?)"),
        Err(error) => println!("  {error}"),
    }
    Ok(())
}
