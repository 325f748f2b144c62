//! The unicycle's dynamic extension: no static feedback decouples its position (the
//! decoupling matrix [[cos θ, 0], [sin θ, 0]] has rank 1). The algorithm decouples x with v
//! (v = w / cos θ) and puts one integrator on w, so the extended state is (x, y, θ, ξ) with
//! ξ = ẋ; its decoupling matrix has determinant ξ / cos² θ, singular where the unicycle
//! stands still.
//!
//! Run with `cargo run --release --example unicycle_extension`.

use lieflow::analysis::{AnalysisConfig, decoupling, dynamic_extension};
use lieflow::models::Unicycle;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let unicycle = Unicycle::new()?;
    let config = AnalysisConfig::default();

    println!("== the position (x, y) as output");
    let (degrees, report) = decoupling(&unicycle, &config)?;
    print!("{degrees}{report}");

    println!("\n== the dynamic-extension algorithm");
    let extension = dynamic_extension(&unicycle, &config)?;
    print!("{}", extension.report);

    println!("\n== the compensator (ξ̇, (v, ω)) for the new inputs (ÿ₁, ÿ₂) = (0.5, 0.2), ξ = ẋ");
    for (what, z) in [
        ("heading 0, ẋ = 1 (speed 1)", [0.0, 0.0, 0.0, 1.0]),
        (
            "heading π/4, ẋ = 2 (speed 2√2)",
            [1.0, -1.0, std::f64::consts::FRAC_PI_4, 2.0],
        ),
        ("heading 0.3, ẋ = 0 (standing still)", [0.0, 0.0, 0.3, 0.0]),
    ] {
        match extension.compensator(&z, &[0.5, 0.2])? {
            Some((xi_rate, u)) => println!(
                "  {what}: ξ̇ = {:+.6}, v = {:+.6}, ω = {:+.6}",
                xi_rate[0], u[0], u[1]
            ),
            None => println!("  {what}: singular (det = ξ / cos² θ = 0)"),
        }
    }
    Ok(())
}
