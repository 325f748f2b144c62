//! The engine against independent reference values: `tests/reference/derive_core.py` derives
//! them with SymPy (exact rationals, 40-digit evaluation) into `tests/reference/core.json`.
//! Every quantity must agree to 1e-12 normwise relative error, on the runtime form recorded
//! once (`System::snapshot`) and through the free functions (the model recorded at the point).

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly on a broken fixture"
)]

mod common;

use common::{Stress, assert_close, core_reference, floats};
use lieflow::core::{
    ControlAffine, Drift, FieldFamily, InputField, LieWord, Output, Result, System, ad_sequence,
    eval_at, lie_derivatives, mixed_lie_derivatives,
};
use lieflow::models::{
    BallBeam, ConstraintFields, FlexibleJoint, ReducedRobot, RobotOutput, RobotParams,
};
use nalgebra::DMatrix;
use serde_json::Value;

const TOL: f64 = 1e-12;

fn robot(output: RobotOutput) -> ReducedRobot {
    ReducedRobot::new(RobotParams::default(), output).expect("valid robot")
}

/// Checks one system against its reference entry, on both routes.
fn check_system<Sys: ControlAffine>(system: &Sys, reference: &Value) -> Result<()> {
    let name = system.signature().name().to_string();
    let (n, m) = (system.signature().n(), system.signature().m());
    let lie_order = reference["max_lie_order"].as_u64().expect("order") as usize;
    let mixed_order = reference["max_mixed_order"].as_u64().expect("order") as usize;
    let ad_order = reference["max_ad_order"].as_u64().expect("order") as usize;
    for (pi, point) in reference["points"]
        .as_array()
        .expect("points")
        .iter()
        .enumerate()
    {
        let x = floats(point);
        let at = |q: &str| format!("{name} point {pi}: {q}");
        assert_close(
            &eval_at(&Drift(system), &x)?,
            &floats(&reference["f"][pi]),
            TOL,
            &at("f"),
        );
        assert_close(
            &eval_at(&Output(system), &x)?,
            &floats(&reference["h"][pi]),
            TOL,
            &at("h"),
        );
        for j in 0..m {
            let gj = eval_at(&InputField::new(system, j)?, &x)?;
            assert_close(
                &gj,
                &floats(&reference["g"][pi][j]),
                TOL,
                &at(&format!("g{j}")),
            );
        }
        // The runtime form recorded once (`System::snapshot`), and the free functions, which
        // record the model at the point.
        let runtime = System::snapshot(system)?;
        let routes = [
            (
                "graph",
                runtime.lie_derivatives(&x, lie_order)?,
                runtime.mixed_lie_derivatives(&x, mixed_order)?,
                runtime.ad(&x, ad_order)?,
            ),
            (
                "free functions",
                lie_derivatives(system, &x, lie_order)?,
                mixed_lie_derivatives(system, &x, mixed_order)?,
                ad_sequence(system, &x, ad_order)?,
            ),
        ];
        for (route, lie, mixed, ad) in &routes {
            for k in 0..=lie_order {
                let row: Vec<f64> = lie.row(k).iter().copied().collect();
                let want = floats(&reference["lie"][pi][k]);
                assert_close(&row, &want, TOL, &at(&format!("L_f^{k} h ({route})")));
            }
            for (k, table) in mixed.iter().enumerate() {
                for i in 0..system.signature().p() {
                    let row: Vec<f64> = table.row(i).iter().copied().collect();
                    let want = floats(&reference["mixed"][pi][k][i]);
                    assert_close(
                        &row,
                        &want,
                        TOL,
                        &at(&format!("L_g L_f^{k} h{i} ({route})")),
                    );
                }
            }
            check_ad(ad, &reference["ad"][pi], n, m, &at(route));
        }
    }
    Ok(())
}

/// ad_f^k gⱼ against the reference `ad[pt]`.
fn check_ad(ad: &[DMatrix<f64>], reference: &Value, n: usize, m: usize, what: &str) {
    for (k, table) in ad.iter().enumerate() {
        for j in 0..m {
            let col: Vec<f64> = table.column(j).iter().copied().collect();
            let want = floats(&reference[k][j]);
            assert_eq!(want.len(), n);
            assert_close(&col, &want, TOL, &format!("{what}: ad_f^{k} g{j}"));
        }
    }
}

#[test]
fn robot_look_ahead_output_matches_sympy() -> Result<()> {
    check_system(
        &robot(RobotOutput::LookAhead),
        &core_reference()["systems"]["robot_kin_look"],
    )
}

#[test]
fn robot_center_output_matches_sympy() -> Result<()> {
    check_system(
        &robot(RobotOutput::Center),
        &core_reference()["systems"]["robot_kin_center"],
    )
}

#[test]
fn flexible_joint_matches_sympy() -> Result<()> {
    let reference = core_reference();
    let p = &reference["systems"]["flexible_joint"]["params"];
    let get = |k: &str| p[k].as_f64().expect("param");
    let system = FlexibleJoint::new(get("mgl"), get("I"), get("J"), get("k"))?;
    check_system(&system, &reference["systems"]["flexible_joint"])
}

#[test]
fn ball_and_beam_matches_sympy() -> Result<()> {
    let reference = core_reference();
    let p = &reference["systems"]["ball_beam"]["params"];
    let system = BallBeam::new(p["B"].as_f64().expect("B"), p["G"].as_f64().expect("G"))?;
    check_system(&system, &reference["systems"]["ball_beam"])
}

#[test]
fn every_elementary_function_matches_sympy() -> Result<()> {
    check_system(&Stress::new()?, &core_reference()["systems"]["stress"])
}

#[test]
fn constraint_field_brackets_match_sympy() -> Result<()> {
    let reference = core_reference();
    let cf = &reference["constraint_fields"];
    let family = ConstraintFields::new(RobotParams::default());
    assert_eq!(family.dim(), 5);
    let s1 = LieWord::Generator(0);
    let s2 = LieWord::Generator(1);
    let s3 = LieWord::bracket(s1.clone(), s2.clone());
    let s4 = LieWord::bracket(s1.clone(), s3.clone());
    let s5 = LieWord::bracket(s2.clone(), s3.clone());
    for (pi, point) in cf["points"].as_array().expect("points").iter().enumerate() {
        let q = floats(point);
        for (name, word) in [
            ("s1", &s1),
            ("s2", &s2),
            ("s3", &s3),
            ("s4", &s4),
            ("s5", &s5),
        ] {
            let v = word.eval_at(&family, &q)?;
            assert_close(
                &v,
                &floats(&cf[name][pi]),
                TOL,
                &format!("{name} at point {pi}"),
            );
        }
    }
    Ok(())
}
