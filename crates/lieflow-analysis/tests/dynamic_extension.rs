//! The dynamic-extension algorithm on the robot and on catalogue systems that need it.

use lieflow_analysis::{
    AnalysisConfig, ExtensionOutcome, Result, StaticDecoupling, decoupling, dynamic_extension,
};
use lieflow_core::{ControlAffine, lie_derivatives, mixed_lie_derivatives};
use lieflow_models::{Pvtol, ReducedRobot, RobotOutput, RobotParams, Unicycle};

/// For the decoupled closed loop of `open`: L^r h = 0 and [L_g L^(r−1) h] = I at the samples,
/// i.e. yᵢ^(rᵢ) = vᵢ. Each is judged against the size of the terms an r-th derivative along the
/// closed loop is made of, (1 + |f̃| + |g̃|)^r, which grows near the singular set of the
/// compensator (e.g. 1/cos θ for the car near θ = π/2).
fn check_y_r_equals_v<Sys: ControlAffine>(open: &Sys, degrees: &[usize]) -> Result<()> {
    use lieflow_core::{Drift, eval_at};
    let closed = StaticDecoupling::new(open, degrees)?;
    let r = degrees[0];
    assert!(
        degrees.iter().all(|&d| d == r),
        "equal degrees in these tests"
    );
    let (n, m) = (closed.signature().n(), degrees.len());
    let config = AnalysisConfig::default().with_samples(16)?;
    for x in config.sampling().points(closed.signature().domain())? {
        let Ok(f) = eval_at(&Drift(&closed), &x) else {
            continue; // a sample on the singular set
        };
        let mut g = vec![0.0; n * m];
        closed.input_fields(&x, &mut g);
        let size = f.iter().chain(&g).fold(0.0f64, |s, v| s.max(v.abs()));
        let tol = 1e-12 * (1.0 + size).powi(r as i32);
        let lie = lie_derivatives(&closed, &x, r)?;
        let mixed = mixed_lie_derivatives(&closed, &x, r - 1)?;
        for i in 0..m {
            assert!(
                lie[(r, i)].abs() <= tol,
                "L^{r} h{i} = {} at {x:?}",
                lie[(r, i)]
            );
            for j in 0..m {
                let want = if i == j { 1.0 } else { 0.0 };
                let err = (mixed[r - 1][(i, j)] - want).abs();
                assert!(err <= tol, "A = {} at {x:?}", mixed[r - 1]);
            }
        }
    }
    Ok(())
}

#[test]
fn robot_centre_point_needs_one_integrator_and_gets_y_triple_dot_equals_v() -> Result<()> {
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    let result = dynamic_extension(&robot, &AnalysisConfig::default())?;
    let report = &result.report;
    println!("{report}");
    assert_eq!(report.outcome, ExtensionOutcome::Decoupled);
    assert_eq!(report.steps.len(), 1);
    assert_eq!(report.integrators, 1);
    assert_eq!(report.relative_degree, [3, 3]);
    assert_eq!(report.differential_output_rank, 2);
    assert!(
        !report.fully_linearizable,
        "3 + 3 = 6 < 6 + 1: one-dimensional zero dynamics"
    );
    assert_eq!(report.steps[0].pivot_outputs, ["x1"]);
    assert_eq!(report.steps[0].pivot_inputs, ["mu1"]);
    check_y_r_equals_v(&result.extended, &report.relative_degree)
}

#[test]
fn unicycle_needs_one_integrator_and_is_fully_linearized() -> Result<()> {
    let unicycle = Unicycle::new()?;
    let result = dynamic_extension(&unicycle, &AnalysisConfig::default())?;
    println!("{}", result.report);
    assert_eq!(result.report.outcome, ExtensionOutcome::Decoupled);
    assert_eq!(result.report.integrators, 1);
    assert_eq!(result.report.relative_degree, [2, 2]);
    assert!(result.report.fully_linearizable, "2 + 2 = 3 + 1");
    check_y_r_equals_v(&result.extended, &result.report.relative_degree)
}

#[test]
fn pvtol_without_coupling_needs_two_integrators() -> Result<()> {
    let pvtol = Pvtol::new(0.0)?;
    let result = dynamic_extension(&pvtol, &AnalysisConfig::default())?;
    println!("{}", result.report);
    assert_eq!(result.report.outcome, ExtensionOutcome::Decoupled);
    assert_eq!(result.report.integrators, 2);
    assert_eq!(result.report.relative_degree, [4, 4]);
    assert!(result.report.fully_linearizable, "4 + 4 = 6 + 2");
    check_y_r_equals_v(&result.extended, &result.report.relative_degree)
}

#[test]
fn statically_decouplable_systems_need_no_step() -> Result<()> {
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let result = dynamic_extension(&robot, &AnalysisConfig::default())?;
    assert!(result.report.steps.is_empty());
    assert_eq!(result.report.integrators, 0);
    assert!(
        decoupling(&robot, &AnalysisConfig::default())?
            .1
            .static_decouplable
    );
    Ok(())
}

/// A JSON array of numbers (nested arrays flattened row-major).
fn floats(v: &serde_json::Value) -> Vec<f64> {
    match v.as_array() {
        Some(items) => items.iter().flat_map(floats).collect(),
        None => v.as_f64().into_iter().collect(),
    }
}

#[test]
fn robot_compensator_matches_the_sympy_derivation_of_36_to_43() -> Result<()> {
    // tests/reference/extension.json: the extended system (x, ξ) of the generic step, its
    // decoupling matrix [[1, 0], [tan φ, −2c²b(η1+η2)/cos φ]] (= [[1, 0], [Q3, −Q4]] of (40))
    // and b_ext = (0, Q1 + Q2 ξ).
    use lieflow_analysis::decoupling_matrix;
    use lieflow_core::{Drift, InputField, eval_at};
    let reference: serde_json::Value = serde_json::from_str(include_str!(
        "../../../tests/reference/extension.json"
    ))
    .map_err(|_| lieflow_core::LieError::EmptyCount {
        what: "extension.json",
    })?;
    let generic = &reference["generic"];
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    let result = dynamic_extension(&robot, &AnalysisConfig::default().with_samples(16)?)?;
    let extended = &result.extended;
    let close = |a: &[f64], b: &[f64], what: &str| {
        let scale = b.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
        let err = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / scale;
        assert!(err < 1e-12, "{what}: {a:?} vs {b:?} ({err:.2e})");
    };
    for (pi, point) in generic["points"]
        .as_array()
        .into_iter()
        .flatten()
        .enumerate()
    {
        let z = floats(point);
        close(
            &eval_at(&Drift(extended), &z)?,
            &floats(&generic["F"][pi]),
            "F",
        );
        close(
            &eval_at(&InputField::new(extended, 0)?, &z)?,
            &floats(&generic["G1"][pi]),
            "G1",
        );
        close(
            &eval_at(&InputField::new(extended, 1)?, &z)?,
            &floats(&generic["G2"][pi]),
            "G2",
        );
        let at = decoupling_matrix(extended, &[3, 3], &z)?;
        let rows: Vec<f64> = (0..2).flat_map(|i| [at.a[(i, 0)], at.a[(i, 1)]]).collect();
        close(&rows, &floats(&generic["A_ext"][pi]), "A_ext");
        close(at.b.as_slice(), &floats(&generic["b_ext"][pi]), "b_ext");
        close(
            &[at.a.determinant()],
            &floats(&generic["det_A_ext"][pi]),
            "det A_ext",
        );
    }
    Ok(())
}

#[test]
fn robot_compensator_singular_set_is_reported() -> Result<()> {
    // det A_ext = −2c²b(η1 + η2)/cos φ: the final decoupling matrix drops rank where the
    // forward wheel speed vanishes (the probes put η1 = η2 = 0), and the step's own feedback
    // is weakest near cos φ = 0.
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    let result = dynamic_extension(&robot, &AnalysisConfig::default().with_samples(16)?)?;
    let singular = &result.report.final_decoupling.singular_samples;
    assert!(!singular.is_empty());
    for s in singular {
        assert!(
            (s.point[4] + s.point[5]).abs() < 1e-12,
            "η1 + η2 ≠ 0 at {:?}",
            s.point
        );
    }
    let weakest = result.report.steps[0]
        .weakest_sample
        .as_ref()
        .expect("a weakest sample");
    let phi = RobotParams::default().c() * (weakest.point[2] - weakest.point[3]);
    let others: Vec<f64> = AnalysisConfig::default()
        .with_samples(16)?
        .sampling()
        .points(robot.signature().domain())?
        .iter()
        .map(|x| (RobotParams::default().c() * (x[2] - x[3])).cos().abs())
        .collect();
    let smallest = others.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        (phi.cos().abs() - smallest).abs() < 1e-12,
        "the weakest sample has the smallest |cos φ|"
    );
    Ok(())
}

#[test]
fn compensator_drives_the_original_system_like_the_closed_loop() -> Result<()> {
    // (ξ̇, u) from the compensator: (f(x) + g(x) u, ξ̇) must be the closed loop's velocity.
    use lieflow_core::{Drift, eval_at};
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    let result = dynamic_extension(&robot, &AnalysisConfig::default().with_samples(16)?)?;
    let closed = result.closed_loop()?;
    let v = [0.4, -0.9];
    for z in AnalysisConfig::default()
        .with_samples(16)?
        .sampling()
        .points(closed.signature().domain())?
    {
        let Some((xi_rate, u)) = result.compensator(&z, &v)? else {
            continue;
        };
        let mut velocity = eval_at(&Drift(&closed), &z)?;
        let mut g = vec![0.0; 7 * 2];
        closed.input_fields(&z, &mut g);
        for (i, vel) in velocity.iter_mut().enumerate() {
            *vel += g[i] * v[0] + g[7 + i] * v[1];
        }
        let mut original = eval_at(&Drift(&robot), &z[..6])?;
        let mut g0 = vec![0.0; 6 * 2];
        robot.input_fields(&z[..6], &mut g0);
        for (i, o) in original.iter_mut().enumerate() {
            *o += g0[i] * u[0] + g0[6 + i] * u[1];
        }
        original.extend(xi_rate);
        let scale = velocity.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for (a, b) in velocity.iter().zip(&original) {
            assert!(
                (a - b).abs() < 1e-12 * scale,
                "{velocity:?} vs {original:?}"
            );
        }
    }
    Ok(())
}

/// ẋ₁ = u₁, ẋ₂ = u₂ with the output y = (x₁, x₁): not right-invertible (ρ* = 1).
struct Duplicated(lieflow_core::Signature);

impl ControlAffine for Duplicated {
    fn signature(&self) -> &lieflow_core::Signature {
        &self.0
    }
    fn drift<S: lieflow_core::Scalar>(&self, _x: &[S], f: &mut [S]) {
        f.fill(S::zero());
    }
    fn input_fields<S: lieflow_core::Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.copy_from_slice(&[S::one(), S::zero(), S::zero(), S::one()]);
    }
    fn output<S: lieflow_core::Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
        y[1] = x[0];
    }
}

#[test]
fn a_system_that_is_not_right_invertible_gets_a_report_not_a_loop() -> Result<()> {
    let system = Duplicated(lieflow_core::Signature::new(
        "duplicated",
        &["x1", "x2"],
        &["u1", "u2"],
        &["y1", "y2"],
        lieflow_core::Domain::cube(2, 1.0)?,
    )?);
    let result = dynamic_extension(&system, &AnalysisConfig::default().with_samples(8)?)?;
    println!("{}", result.report);
    assert_eq!(result.report.outcome, ExtensionOutcome::StepLimit);
    assert_eq!(result.report.differential_output_rank, 1);
    // The default bound on the steps is n, the number of states.
    assert_eq!(result.report.steps.len(), system.signature().n());
    assert!(result.closed_loop().is_err());
    Ok(())
}

#[test]
fn kinematic_car_needs_two_integrators_on_the_speed() -> Result<()> {
    let car = lieflow_models::KinematicCar::new(0.5)?;
    let result = dynamic_extension(&car, &AnalysisConfig::default().with_samples(16)?)?;
    println!("{}", result.report);
    assert_eq!(result.report.outcome, ExtensionOutcome::Decoupled);
    assert_eq!(result.report.integrators, 2);
    assert_eq!(result.report.relative_degree, [3, 3]);
    assert!(result.report.fully_linearizable, "3 + 3 = 4 + 2");
    assert!(result.closed_loop().is_ok());
    check_y_r_equals_v(&result.extended, &result.report.relative_degree)
}
