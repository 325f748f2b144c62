//! The structural analysis of the Yun–Yamamoto robot, section 3 and 4 of the paper.
//!
//! Run with `cargo run --release --example robot_analysis`. Prints the reports behind
//! Theorem 1 (not input-state linearizable), the centre point's singular decoupling matrix
//! and its dynamic extension (one integrator, y''' = v),
//! the look-ahead point's static decoupling (det Φ = −2c²bL), the normal form (50) and the
//! zero dynamics (54).

use lieflow::analysis::{
    AnalysisConfig, InternalDynamics, NormalCoordinates, decoupling, dynamic_extension,
    input_state_linearizability, normal_form_report,
};
use lieflow::core::{Algebra, accessibility};
use lieflow::models::{ReducedRobot, RobotOutput, RobotParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = RobotParams::default();
    let config = AnalysisConfig::default();
    let center = ReducedRobot::new(params, RobotOutput::Center)?;
    let look = ReducedRobot::new(params, RobotOutput::LookAhead)?;

    println!("== Theorem 1: system (30) is not input-state linearizable");
    print!("{}", input_state_linearizability(&center, &config)?);
    let strong = accessibility(
        &center,
        Algebra::Strong,
        config.sampling(),
        config.rank_policy(),
    )?;
    println!(
        "  strong accessibility: rank {} of {}",
        strong.rank, strong.n
    );

    println!("\n== Section 4.1: the centre point P0 as output (31)");
    let (degrees, report) = decoupling(&center, &config)?;
    print!("{degrees}{report}");

    println!("\n== Section 4.2: dynamic feedback for the centre point");
    let extension = dynamic_extension(&center, &config)?;
    print!("{}", extension.report);
    println!(
        "  singular set of the compensator: rank drops at {} samples (η1 + η2 = 0 there)",
        extension.report.final_decoupling.singular_samples.len()
    );

    println!("\n== Section 4.3: the look-ahead point Pr as output (46)");
    let (degrees, report) = decoupling(&look, &config)?;
    print!("{degrees}{report}");
    let c = params.c();
    println!(
        "  det Φ = -2 c² b L = {:+.6e} at every sample",
        -2.0 * c * c * params.b * params.look_ahead
    );

    println!("\n== Section 4.4: normal form (50) with z5 = θ1, z6 = θ2, zero dynamics (54)");
    let coordinates = NormalCoordinates::new(&look, &[2, 2], &[2, 3])?;
    print!("{}", normal_form_report(&coordinates, &config)?);
    let internal = InternalDynamics::new(coordinates)?;
    for theta in [[0.0, 0.0], [2.0, -1.0]] {
        let guess = [0.0, 0.0, theta[0], theta[1], 0.0, 0.0];
        let rate = internal.zero_dynamics(&theta, &guess)?;
        println!(
            "  zero dynamics at (θ1, θ2) = {theta:?}: ż² = ({:+.3e}, {:+.3e})",
            rate[0], rate[1]
        );
    }
    println!(
        "  (the wheels stand still when the reference point does: stable, not asymptotically)"
    );
    Ok(())
}
