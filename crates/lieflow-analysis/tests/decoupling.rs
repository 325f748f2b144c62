//! Relative degrees and decoupling matrices of systems with known answers.

use lieflow_analysis::{AnalysisConfig, Result, decoupling, decoupling_matrix, relative_degree};
use lieflow_models::{BallBeam, FlexibleJoint, ReducedRobot, RobotOutput, RobotParams};

#[test]
fn robot_center_point_has_singular_decoupling() -> Result<()> {
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    let (degrees, report) = decoupling(&robot, &AnalysisConfig::default())?;
    assert_eq!(degrees.vector, Some(vec![2, 2]));
    assert_eq!(report.generic_rank, 1);
    assert!(!report.static_decouplable);
    println!("{degrees}{report}");
    Ok(())
}

#[test]
fn robot_look_ahead_point_decouples_with_det_minus_2c2bl() -> Result<()> {
    let params = RobotParams::default();
    let robot = ReducedRobot::new(params, RobotOutput::LookAhead)?;
    let (degrees, report) = decoupling(&robot, &AnalysisConfig::default())?;
    assert_eq!(degrees.vector, Some(vec![2, 2]));
    assert_eq!(report.generic_rank, 2);
    assert!(report.static_decouplable);
    assert!(report.singular_samples.is_empty());
    let c = params.c();
    let expected = -2.0 * c * c * params.b * params.look_ahead;
    for x in lieflow_core::Sampling::default()
        .points(lieflow_core::ControlAffine::signature(&robot).domain())?
    {
        let at = decoupling_matrix(&robot, &[2, 2], &x)?;
        assert!((at.a.determinant() - expected).abs() < 1e-15);
    }
    Ok(())
}

#[test]
fn flexible_joint_has_relative_degree_four() -> Result<()> {
    let joint = FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?;
    let report = relative_degree(&joint, &AnalysisConfig::default())?;
    assert_eq!(report.vector, Some(vec![4]));
    assert!(report.outputs[0].not_well_defined.is_empty());
    Ok(())
}

#[test]
fn ball_and_beam_relative_degree_is_not_defined_where_x1_x4_vanishes() -> Result<()> {
    // L_g L_f² h = 2 B x1 x4 (tests/reference/core.json, mixed[k = 2]).
    let ball = BallBeam::new(0.7143, 9.81)?;
    let report = relative_degree(&ball, &AnalysisConfig::default())?;
    assert_eq!(report.vector, Some(vec![3]));
    let singular = &report.outputs[0].not_well_defined;
    assert!(
        !singular.is_empty(),
        "the probes include points with x1 = 0 or x4 = 0"
    );
    for s in singular {
        assert!(
            s.point[0] * s.point[3] == 0.0,
            "not defined at {:?}",
            s.point
        );
    }
    assert!(report.outputs[0].margin > 1e-6);
    Ok(())
}

#[test]
fn static_decoupling_gives_y_r_equals_v() -> Result<()> {
    // For the closed loop, L_f̃^r h = 0 and [L_g̃ L_f̃^(r−1) h] = I at every sample: y⁽ʳ⁾ = v.
    use lieflow_analysis::StaticDecoupling;
    use lieflow_core::{ControlAffine, lie_derivatives, mixed_lie_derivatives};
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let closed = StaticDecoupling::new(&robot, &[2, 2])?;
    let (degrees, report) = decoupling(&closed, &AnalysisConfig::default())?;
    assert_eq!(degrees.vector, Some(vec![2, 2]));
    assert!(report.static_decouplable);
    for x in lieflow_core::Sampling::default().points(closed.signature().domain())? {
        let lie = lie_derivatives(&closed, &x, 2)?;
        let mixed = mixed_lie_derivatives(&closed, &x, 1)?;
        let scale = lie_derivatives(&robot, &x, 2)?.row(2).amax().max(1e-3);
        for i in 0..2 {
            assert!(
                lie[(2, i)].abs() < 1e-12 * scale,
                "L_f^2 h_{i} = {}",
                lie[(2, i)]
            );
            for j in 0..2 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((mixed[1][(i, j)] - want).abs() < 1e-12, "A = {}", mixed[1]);
            }
        }
    }
    Ok(())
}
