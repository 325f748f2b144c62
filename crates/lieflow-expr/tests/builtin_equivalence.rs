//! The catalogue's model files (`models/*.toml`) describe the same systems as the Rust
//! models of lieflow-models: f, g, h and the Lie derivatives L_f^k h (k ≤ 5),
//! L_g L_f^k h (k ≤ 4) and ad_f^k g (k ≤ 4) agree to 1e-12 (relative to the size of the
//! entries) at sample points of the domain. The Rust models are the independent reference:
//! they are hand-written code, the files are parsed expressions.

use std::path::PathBuf;

use lieflow_core::{ControlAffine, Sampling, ad_sequence, lie_derivatives, mixed_lie_derivatives};
use lieflow_expr::ExprModel;
use lieflow_models::{
    BallBeam, BrockettIntegrator, FlexibleJoint, KinematicCar, LinearSystem, NonMinimumPhase,
    Pvtol, ReducedRobot, RobotDynamics, RobotOutput, RobotParams, Unicycle,
};

type TestResult = Result<(), Box<dyn std::error::Error>>;

fn model_file(name: &str) -> Result<ExprModel, Box<dyn std::error::Error>> {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "..", "..", "models", name]
        .iter()
        .collect();
    Ok(ExprModel::load(&path, &[])?)
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * scale.max(1.0)
}

/// Compares every table at 8 random points and the probes of the domain.
fn same_system(file: &ExprModel, rust: &impl ControlAffine) -> TestResult {
    let (s, r) = (file.signature(), rust.signature());
    assert_eq!(s.states(), r.states());
    assert_eq!(s.inputs(), r.inputs());
    assert_eq!(s.outputs(), r.outputs());
    assert_eq!(s.domain(), r.domain());
    let (n, m, p) = (s.n(), s.m(), s.p());
    let points = Sampling::new(8, 7)?.points(s.domain())?;
    for x in &points {
        let (mut fa, mut fb) = (vec![0.0; n], vec![0.0; n]);
        file.drift(x, &mut fa);
        rust.drift(x, &mut fb);
        let (mut ga, mut gb) = (vec![0.0; n * m], vec![0.0; n * m]);
        file.input_fields(x, &mut ga);
        rust.input_fields(x, &mut gb);
        let (mut ha, mut hb) = (vec![0.0; p], vec![0.0; p]);
        file.output(x, &mut ha);
        rust.output(x, &mut hb);
        for (what, a, b) in [("f", &fa, &fb), ("g", &ga, &gb), ("h", &ha, &hb)] {
            let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for (k, (u, v)) in a.iter().zip(b.iter()).enumerate() {
                assert!(
                    close(*u, *v, scale),
                    "{} {what}[{k}] at {x:?}: {u} vs {v}",
                    s.name()
                );
            }
        }
        let la = lie_derivatives(file, x, 5)?;
        let lb = lie_derivatives(rust, x, 5)?;
        let scale = lb.amax();
        for (u, v) in la.iter().zip(lb.iter()) {
            assert!(
                close(*u, *v, scale),
                "{} L_f^k h at {x:?}: {u} vs {v}",
                s.name()
            );
        }
        let ma = mixed_lie_derivatives(file, x, 4)?;
        let mb = mixed_lie_derivatives(rust, x, 4)?;
        for (k, (a, b)) in ma.iter().zip(&mb).enumerate() {
            let scale = b.amax();
            for (u, v) in a.iter().zip(b.iter()) {
                assert!(
                    close(*u, *v, scale),
                    "{} L_g L_f^{k} h at {x:?}: {u} vs {v}",
                    s.name()
                );
            }
        }
        let aa = ad_sequence(file, x, 4)?;
        let ab = ad_sequence(rust, x, 4)?;
        for (k, (a, b)) in aa.iter().zip(&ab).enumerate() {
            let scale = b.amax();
            for (u, v) in a.iter().zip(b.iter()) {
                assert!(
                    close(*u, *v, scale),
                    "{} ad_f^{k} g at {x:?}: {u} vs {v}",
                    s.name()
                );
            }
        }
    }
    Ok(())
}

#[test]
fn robot_reduced_system_both_outputs() -> TestResult {
    let params = RobotParams::default();
    same_system(
        &model_file("robot_reduced_center.toml")?,
        &ReducedRobot::new(params, RobotOutput::Center)?,
    )?;
    same_system(
        &model_file("robot_reduced_look_ahead.toml")?,
        &ReducedRobot::new(params, RobotOutput::LookAhead)?,
    )
}

#[test]
fn robot_full_dynamics_both_outputs() -> TestResult {
    let params = RobotParams::default();
    same_system(
        &model_file("robot_dynamics_center.toml")?,
        &RobotDynamics::new(params, RobotOutput::Center)?,
    )?;
    same_system(
        &model_file("robot_dynamics_look_ahead.toml")?,
        &RobotDynamics::new(params, RobotOutput::LookAhead)?,
    )
}

#[test]
fn kinematic_catalogue() -> TestResult {
    same_system(&model_file("unicycle.toml")?, &Unicycle::new()?)?;
    same_system(&model_file("kinematic_car.toml")?, &KinematicCar::new(0.5)?)?;
    same_system(&model_file("brockett.toml")?, &BrockettIntegrator::new()?)
}

#[test]
fn mechanical_and_linear_catalogue() -> TestResult {
    same_system(&model_file("pvtol.toml")?, &Pvtol::new(0.0)?)?;
    same_system(
        &model_file("flexible_joint.toml")?,
        &FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?,
    )?;
    same_system(
        &model_file("ball_beam.toml")?,
        &BallBeam::new(0.7143, 9.81)?,
    )?;
    same_system(
        &model_file("non_minimum_phase.toml")?,
        &NonMinimumPhase::new()?,
    )?;
    same_system(
        &model_file("linear_controllable_chain.toml")?,
        &LinearSystem::controllable_chain()?,
    )?;
    same_system(
        &model_file("linear_uncontrollable.toml")?,
        &LinearSystem::uncontrollable()?,
    )
}

#[test]
fn overridden_parameters_match_the_rust_model() -> TestResult {
    let path: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "..",
        "..",
        "models",
        "pvtol.toml",
    ]
    .iter()
    .collect();
    let file = ExprModel::load(&path, &[("epsilon".to_string(), 0.25)])?;
    same_system(&file, &Pvtol::new(0.25)?)?;
    let path: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "..",
        "..",
        "models",
        "robot_reduced_look_ahead.toml",
    ]
    .iter()
    .collect();
    let file = ExprModel::load(&path, &[("L".to_string(), 0.8), ("b".to_string(), 0.6)])?;
    let params = RobotParams {
        look_ahead: 0.8,
        b: 0.6,
        ..RobotParams::default()
    };
    same_system(&file, &ReducedRobot::new(params, RobotOutput::LookAhead)?)
}
