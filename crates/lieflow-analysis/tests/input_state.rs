//! Input-state linearizability of systems with known answers.

use lieflow_analysis::{AnalysisConfig, Result, input_state_linearizability};
use lieflow_models::{BallBeam, FlexibleJoint, ReducedRobot, RobotOutput, RobotParams};

#[test]
fn flexible_joint_is_input_state_linearizable() -> Result<()> {
    let joint = FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?;
    let report = input_state_linearizability(&joint, &AnalysisConfig::default())?;
    let dims: Vec<usize> = report.distributions.iter().map(|d| d.dim).collect();
    assert_eq!(dims, [1, 2, 3, 4]);
    assert!(report.linearizable, "{report}");
    assert_eq!(report.controllability_indices, [4]);
    Ok(())
}

#[test]
fn theorem_1_the_robot_is_not_input_state_linearizable() -> Result<()> {
    // Yun & Yamamoto, Theorem 1: D2 = span{g, ad_f g} of system (30) is not involutive.
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    let report = input_state_linearizability(&robot, &AnalysisConfig::default())?;
    println!("{report}");
    assert!(!report.linearizable);
    assert_eq!(report.first_non_involutive, Some(2));
    assert!(report.distributions[0].involutive);
    assert_eq!(report.distributions[0].dim, 2);
    assert_eq!(report.distributions[1].dim, 4);
    assert!(report.controllable);
    Ok(())
}

#[test]
fn ball_and_beam_is_not_input_state_linearizable() -> Result<()> {
    let ball = BallBeam::new(0.7143, 9.81)?;
    let report = input_state_linearizability(&ball, &AnalysisConfig::default())?;
    println!("{report}");
    assert!(!report.linearizable);
    assert!(report.controllable);
    // g = e4, ad_f g = −(0, 2B x1 x4, 1, 0): [g, ad_f g] = −(0, 2B x1, 0, 0) leaves D2.
    assert_eq!(report.first_non_involutive, Some(2));
    Ok(())
}
