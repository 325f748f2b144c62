//! The analyses against `tests/reference/analysis.json`, derived independently by
//! `tests/reference/derive_analysis.py` (SymPy, exact rationals): decoupling matrices, the
//! robot's normal form (50) and internal dynamics (52), the full dynamics (28), the PVTOL
//! aircraft, the unicycle, the flexible joint and the ball and beam.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly on a broken fixture"
)]

use lieflow_analysis::{
    AnalysisConfig, ComputedTorque, InternalDynamics, NormalCoordinates, Result, decoupling,
    decoupling_matrix, input_reach, input_state_linearizability,
};
use lieflow_core::{ControlAffine, Drift, InputField, eval_at, jacobian};
use lieflow_models::{
    BallBeam, FlexibleJoint, Pvtol, ReducedRobot, RobotDynamics, RobotOutput, RobotParams, Unicycle,
};
use serde_json::Value;

const TOL: f64 = 1e-12;

fn reference() -> Value {
    serde_json::from_str(include_str!("../../../tests/reference/analysis.json"))
        .expect("analysis.json is valid JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .flat_map(|x| match x.as_array() {
            Some(_) => floats(x),
            None => vec![x.as_f64().expect("number")],
        })
        .collect()
}

fn assert_close(actual: &[f64], reference: &[f64], what: &str) {
    assert_eq!(actual.len(), reference.len(), "{what}: lengths");
    let scale = reference.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let diff = actual
        .iter()
        .zip(reference)
        .fold(0.0f64, |m, (a, r)| m.max((a - r).abs()));
    let err = if scale > 0.0 { diff / scale } else { diff };
    assert!(
        err <= TOL,
        "{what}: error {err:.2e}\n  actual {actual:?}\n  reference {reference:?}"
    );
}

/// Row-major A, b at each reference point against the JSON's `decoupling` entry.
fn check_decoupling<Sys: ControlAffine>(system: &Sys, entry: &Value, name: &str) -> Result<()> {
    let degrees: Vec<usize> = floats(&entry["decoupling"]["relative_degrees"])
        .iter()
        .map(|&r| r as usize)
        .collect();
    for (pi, point) in entry["points"]
        .as_array()
        .expect("points")
        .iter()
        .enumerate()
    {
        let x = floats(point);
        let at = decoupling_matrix(system, &degrees, &x)?;
        let a_rows: Vec<f64> = (0..at.a.nrows())
            .flat_map(|i| at.a.row(i).iter().copied().collect::<Vec<_>>())
            .collect();
        assert_close(
            &a_rows,
            &floats(&entry["decoupling"]["A"][pi]),
            &format!("{name} A at point {pi}"),
        );
        assert_close(
            at.b.as_slice(),
            &floats(&entry["decoupling"]["b"][pi]),
            &format!("{name} b at point {pi}"),
        );
        if at.a.is_square() {
            let det = at.a.determinant();
            let want = entry["decoupling"]["det"][pi].as_f64().expect("det");
            let scale = at.a.iter().fold(0.0f64, |m, v| m.max(v * v));
            assert!(
                (det - want).abs() <= TOL * scale.max(want.abs()),
                "{name} det {det} vs {want}"
            );
        }
    }
    Ok(())
}

#[test]
fn robot_decoupling_matrices_of_both_outputs() -> Result<()> {
    let r = reference();
    let kin = &r["robot_kin"];
    for (output, key) in [
        (RobotOutput::Center, "center"),
        (RobotOutput::LookAhead, "look"),
    ] {
        let robot = ReducedRobot::new(RobotParams::default(), output)?;
        let mut entry = kin[key].clone();
        entry["points"] = kin["points"].clone();
        check_decoupling(&robot, &entry, &format!("robot (30) {key}"))?;
    }
    for (output, key) in [
        (RobotOutput::Center, "robot_dyn_center"),
        (RobotOutput::LookAhead, "robot_dyn_look"),
    ] {
        let robot = RobotDynamics::new(RobotParams::default(), output)?;
        check_decoupling(&robot, &r["systems"][key], key)?;
    }
    Ok(())
}

#[test]
fn robot_normal_form_50_and_internal_dynamics_52() -> Result<()> {
    let r = reference();
    let nf = &r["robot_kin"]["normal_form"];
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let coordinates = NormalCoordinates::new(&robot, &[2, 2], &[2, 3])?;
    for (pi, point) in r["robot_kin"]["points"]
        .as_array()
        .expect("points")
        .iter()
        .enumerate()
    {
        let x = floats(point);
        assert_close(&eval_at(&coordinates, &x)?, &floats(&nf["T"][pi]), "T(x)");
        let jac = jacobian(&coordinates, &x)?;
        let rows: Vec<f64> = (0..6)
            .flat_map(|i| jac.row(i).iter().copied().collect::<Vec<_>>())
            .collect();
        assert_close(&rows, &floats(&nf["dT"][pi]), "∂T/∂x");
        let det_want = nf["det_dT"][pi].as_f64().expect("det");
        assert!((jac.determinant() - det_want).abs() < 1e-14, "det ∂T/∂x");
        let internal = InternalDynamics::new(coordinates.clone())?;
        assert_close(
            &internal.at_state(&x, &[0.0, 0.0])?,
            &floats(&nf["w"][pi]),
            "w(z) of (52)",
        );
    }
    Ok(())
}

#[test]
fn computed_torque_feedback_29_turns_28_into_30() -> Result<()> {
    // (29) as the generic feedback making η integrators; its fields equal those of (30).
    let params = RobotParams::default();
    let dynamics = RobotDynamics::new(params, RobotOutput::LookAhead)?;
    let reduced = ReducedRobot::new(params, RobotOutput::LookAhead)?;
    let feedback = ComputedTorque::new(&dynamics, &[4, 5])?;
    let config = AnalysisConfig::default();
    for x in config.sampling().points(reduced.signature().domain())? {
        let (a, b) = (
            eval_at(&Drift(&feedback), &x)?,
            eval_at(&Drift(&reduced), &x)?,
        );
        assert_close(&a, &b, "f¹");
        for j in 0..2 {
            let (a, b) = (
                eval_at(&InputField::new(&feedback, j)?, &x)?,
                eval_at(&InputField::new(&reduced, j)?, &x)?,
            );
            assert_close(&a, &b, "g¹");
        }
    }
    // Corollary 1: (28) is not input-state linearizable either — D2 fails as for (30).
    let report = input_state_linearizability(&dynamics, &config)?;
    assert!(!report.linearizable);
    assert_eq!(report.first_non_involutive, Some(2));
    // Its look-ahead decoupling matrix is nonsingular: det = −0.0075 / det(SᵀMS).
    let (_, d) = decoupling(&dynamics, &config)?;
    assert!(d.static_decouplable);
    Ok(())
}

#[test]
fn pvtol_and_unicycle_decoupling() -> Result<()> {
    let r = reference();
    check_decoupling(
        &Pvtol::new(0.0)?,
        &r["systems"]["pvtol_eps_0"],
        "pvtol ε = 0",
    )?;
    check_decoupling(
        &Pvtol::new(0.1)?,
        &r["systems"]["pvtol_eps_0.1"],
        "pvtol ε = 0.1",
    )?;
    check_decoupling(&Unicycle::new()?, &r["systems"]["unicycle"], "unicycle")?;
    let config = AnalysisConfig::default();
    assert_eq!(decoupling(&Pvtol::new(0.0)?, &config)?.1.generic_rank, 1);
    assert_eq!(decoupling(&Pvtol::new(0.1)?, &config)?.1.generic_rank, 2);
    assert_eq!(decoupling(&Unicycle::new()?, &config)?.1.generic_rank, 1);
    Ok(())
}

#[test]
fn flexible_joint_distributions_and_ball_beam_reach() -> Result<()> {
    let r = reference();
    let fj = &r["flexible_joint"];
    let get = |k: &str| fj["params"][k].as_f64().expect("param");
    let joint = FlexibleJoint::new(get("mgl"), get("I"), get("J"), get("k"))?;
    let report = input_state_linearizability(&joint, &AnalysisConfig::default())?;
    let dims: Vec<f64> = report.distributions.iter().map(|d| d.dim as f64).collect();
    assert_eq!(dims, floats(&fj["dims_D"][0]));
    for (pi, point) in fj["points"].as_array().expect("points").iter().enumerate() {
        let reach = input_reach(&joint, &floats(point), 4)?;
        assert_close(
            &[reach.values[3][(0, 0)]],
            &[fj["LgLf3h"][pi].as_f64().expect("v")],
            "L_g L_f³ h",
        );
    }
    let bb = &r["ball_beam"];
    let ball = BallBeam::new(
        bb["params"]["B"].as_f64().expect("B"),
        bb["params"]["G"].as_f64().expect("G"),
    )?;
    for (pi, point) in bb["points"].as_array().expect("points").iter().enumerate() {
        let reach = input_reach(&ball, &floats(point), 4)?;
        assert_close(
            &[reach.values[2][(0, 0)]],
            &[bb["LgLf2h"][pi].as_f64().expect("v")],
            "L_g L_f² h",
        );
        assert_close(
            &[reach.values[3][(0, 0)]],
            &[bb["LgLf3h"][pi].as_f64().expect("v")],
            "L_g L_f³ h",
        );
    }
    Ok(())
}
