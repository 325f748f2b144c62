//! Normal forms, internal dynamics and zero dynamics: the robot's (50)–(54), a
//! non-minimum-phase system and the PVTOL aircraft.

use lieflow_analysis::{
    AnalysisConfig, InternalDynamics, NormalCoordinates, Result, automatic_normal_coordinates,
    decoupling_matrix, normal_form_report,
};
use lieflow_core::{ControlAffine, lie_derivatives};
use lieflow_models::{NonMinimumPhase, Pvtol, ReducedRobot, RobotOutput, RobotParams};

#[test]
fn robot_normal_form_50_is_a_diffeomorphism_and_its_zero_dynamics_54_vanish() -> Result<()> {
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let config = AnalysisConfig::default();
    // The paper's choice (50): z5 = θ1, z6 = θ2.
    let coordinates = NormalCoordinates::new(&robot, &[2, 2], &[2, 3])?;
    let report = normal_form_report(&coordinates, &config)?;
    assert!(report.local_diffeomorphism, "{report}");
    assert!(report.singular_samples.is_empty());
    assert_eq!(report.complement, ["theta1", "theta2"]);
    assert_eq!(report.zero_dynamics_dim, 2);
    let internal = InternalDynamics::new(coordinates)?;
    for x in config.sampling().points(robot.signature().domain())? {
        // (52): ż² = (θ̇1, θ̇2) = η, and Φ(x) η = (z2, z4) = (L_f h1, L_f h2).
        let eta_dot = internal.at_state(&x, &[0.3, -0.7])?;
        assert!((eta_dot[0] - x[4]).abs() < 1e-15 && (eta_dot[1] - x[5]).abs() < 1e-15);
        let phi = decoupling_matrix(&robot, &[2, 2], &x)?.a;
        let lie = lie_derivatives(&robot, &x, 1)?;
        let image = &phi * nalgebra::DVector::from_column_slice(&eta_dot);
        for i in 0..2 {
            assert!((image[i] - lie[(1, i)]).abs() < 1e-14);
        }
    }
    // (54): on y ≡ 0 the wheels stand still, whatever θ.
    for theta in [[0.0, 0.0], [1.5, -2.5], [7.0, 3.0]] {
        let guess = [0.1, 0.1, theta[0], theta[1], 0.1, 0.1];
        let zero = internal.zero_dynamics(&theta, &guess)?;
        assert!(zero.iter().all(|v| v.abs() < 1e-12), "{zero:?}");
        // And the state found lies on y = 0, ẏ = 0: P_r at the origin, η = 0.
        let mut z = vec![0.0; 4];
        z.extend_from_slice(&theta);
        let x = internal.state_of(&z, &guess)?;
        assert!(x[4].abs() < 1e-12 && x[5].abs() < 1e-12);
    }
    Ok(())
}

#[test]
fn automatic_complement_is_a_valid_choice() -> Result<()> {
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let (coordinates, report) =
        automatic_normal_coordinates(&robot, &[2, 2], &AnalysisConfig::default())?;
    assert!(report.local_diffeomorphism, "{report}");
    assert_eq!(coordinates.complement().len(), 2);
    Ok(())
}

#[test]
fn non_minimum_phase_zero_dynamics_are_unstable() -> Result<()> {
    // G(s) = (s − 1)/(s² + s + 1): on y = x2 − x1 = 0 the zero dynamics are ẋ1 = x1.
    let system = NonMinimumPhase::new()?;
    let coordinates = NormalCoordinates::new(&system, &[1], &[0])?;
    let internal = InternalDynamics::new(coordinates)?;
    for a in [-0.8, 0.25, 0.6] {
        let rate = internal.zero_dynamics(&[a], &[0.0, 0.0])?;
        assert!((rate[0] - a).abs() < 1e-13, "ẋ1 = {} at x1 = {a}", rate[0]);
    }
    Ok(())
}

#[test]
fn pvtol_with_coupling_has_zero_dynamics_epsilon_theta_ddot_equals_sin_theta() -> Result<()> {
    // Hauser, Sastry & Meyer (1992): y = (x, y) has relative degrees (2, 2) when ε ≠ 0 and
    // the zero dynamics ε θ̈ = sin θ (unstable at θ = 0).
    let epsilon = 0.1;
    let pvtol = Pvtol::new(epsilon)?;
    let theta_index = pvtol
        .signature()
        .states()
        .iter()
        .position(|s| s == "theta")
        .expect("θ");
    let omega_index = pvtol
        .signature()
        .states()
        .iter()
        .position(|s| s == "thetadot")
        .expect("θ̇");
    let coordinates = NormalCoordinates::new(&pvtol, &[2, 2], &[theta_index, omega_index])?;
    assert!(normal_form_report(&coordinates, &AnalysisConfig::default())?.local_diffeomorphism);
    let internal = InternalDynamics::new(coordinates)?;
    for (theta, omega) in [(0.3, -0.2), (-0.7, 0.5), (1.0, 0.0)] {
        let guess = [0.0, 0.0, 0.0, 0.0, theta, omega];
        let rate = internal.zero_dynamics(&[theta, omega], &guess)?;
        assert!((rate[0] - omega).abs() < 1e-12);
        assert!(
            (rate[1] - theta.sin() / epsilon).abs() < 1e-10,
            "θ̈ = {}",
            rate[1]
        );
    }
    Ok(())
}
