//! The flexible-joint robot (Spong 1987), the textbook input-state linearizable system:
//! D₁ ⊂ D₂ ⊂ D₃ are involutive and D₄ = ℝ⁴, with the link angle as the linearizing output
//! of relative degree 4.
//!
//! Run with `cargo run --release --example flexible_joint`.

use lieflow::analysis::{AnalysisConfig, input_state_linearizability, relative_degree};
use lieflow::core::lie_derivatives;
use lieflow::models::FlexibleJoint;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // m g l, link inertia, motor inertia, joint stiffness.
    let joint = FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?;
    let config = AnalysisConfig::default();

    println!("== input-state linearizability");
    print!("{}", input_state_linearizability(&joint, &config)?);

    println!("\n== the link angle q₁ as output");
    print!("{}", relative_degree(&joint, &config)?);

    println!("\n== the linearizing coordinates z = (h, L_f h, L_f² h, L_f³ h) at a point");
    let x = [0.3, -0.2, 0.5, 0.1];
    let lie = lie_derivatives(&joint, &x, 4)?;
    for k in 0..=4 {
        println!("  L_f^{k} h = {:+.12}", lie[(k, 0)]);
    }
    Ok(())
}
