//! A compiled table written out as Rust: the decoupling matrix Φ = [L_gj L_f h_i] of the
//! Yun–Yamamoto robot's look-ahead output, as the source of a function that a controller can
//! compile in and call without lieflow's interpreter.
//!
//! Run with `cargo run --release --example generated_code`. Prints the source that
//! `GraphBatch::rust_source` writes, and the table at one state through `GraphBatch::eval`,
//! whose bits the generated function gives.

use lieflow::core::{GraphBatch, System};
use lieflow::models::{ReducedRobot, RobotOutput, RobotParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    // x = (x1, x2, θ1, θ2, η1, η2): heading φ = c(θ1 − θ2) = 0.3 rad.
    let x = [0.2, -0.1, 2.0, -1.0, 1.5, 0.5];
    let phi = GraphBatch::mixed_lie_derivatives(&System::record(robot)?, 1..=1)?;
    println!("{}", phi.rust_source("decoupling_matrix")?);
    let at_x = phi.eval(&x)?;
    println!("at x = {x:?}, through GraphBatch::eval (row-major):");
    println!("  [{:+.12e} {:+.12e}]", at_x[0], at_x[1]);
    println!("  [{:+.12e} {:+.12e}]", at_x[2], at_x[3]);
    Ok(())
}
