//! The robot through the lieflow-mech pipeline, against the SymPy derivation
//! (`tests/reference/derive_mech.py` → `mech.json`), the hand-written models and the paper.
//!
//! Agreement is normwise relative, 1e-12: |a − b|∞ ≤ 1e-12 · |b|∞ for each vector or matrix.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly on a broken fixture"
)]

use lieflow_core::{ControlAffine, Domain, Sampling, lie_derivatives, mixed_lie_derivatives};
use lieflow_mech::{
    ConstrainedDynamics, ConstraintNullSpace, MechanicalSystem, Result, basis_matrix, bias_forces,
    constraint_forces, mass_matrix,
};
use lieflow_models::{
    ReducedRobot, RobotDynamics, RobotLagrangian, RobotOutput, RobotParams, RobotPipeline,
};
use serde_json::Value;

const TOL: f64 = 1e-12;

fn reference() -> Value {
    let text = include_str!("../../../tests/reference/mech.json");
    serde_json::from_str(text).expect("tests/reference/mech.json is valid JSON")
}

fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(flat).collect(),
        other => vec![other.as_f64().expect("a number")],
    }
}

fn rows(v: &Value) -> Vec<Value> {
    v.as_array().expect("an array").clone()
}

/// |a − b|∞ ≤ tol · max(|b|∞, floor).
fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        err <= tol * scale,
        "{what}: error {err:e} > {tol:e} · {scale:e}\n got {a:?}\nwant {b:?}"
    );
}

/// Row-major entries of a matrix.
fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

fn fields(system: &impl ControlAffine, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let s = system.signature();
    let mut f = vec![0.0; s.n()];
    let mut g = vec![0.0; s.n() * s.m()];
    system.drift(x, &mut f);
    system.input_fields(x, &mut g);
    (f, g)
}

fn robot_points(count: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
    let domain = Domain::new(
        vec![-1.0, -1.0, -10.0, -10.0, -2.0, -2.0],
        vec![1.0, 1.0, 10.0, 10.0, 2.0, 2.0],
    )?;
    Ok(Sampling::new(count, seed)?.points(&domain)?)
}

// ----------------------------------------------------------------------------------------------
// Section 2.1: the classification, from the pipeline
// ----------------------------------------------------------------------------------------------

#[test]
fn section_2_1_one_holonomic_two_nonholonomic() -> Result<()> {
    let params = RobotParams::default();
    let pipeline = RobotPipeline::new(params)?;
    let class = pipeline.classification();
    assert_eq!(class.coordinates, 5);
    assert_eq!(class.constraints, 3);
    assert_eq!(class.closure.dim, 4);
    assert!(class.closure.complete);
    assert!(class.closure.singular_samples.is_empty());
    assert_eq!(class.closure_words, ["s1", "s2", "[s1,s2]", "[s1,[s1,s2]]"]);
    assert_eq!((class.holonomic, class.nonholonomic), (1, 2));
    // The holonomic constraint: dφ − c dθ₁ + c dθ₂ (the paper's (8)–(9)), constant in q.
    let c = params.c();
    assert_close(
        "annihilator",
        &class.annihilator[0],
        &[0.0, 0.0, 1.0, -c, c],
        1e-14,
    );
    assert!(
        class.holonomic_are_linear(1e-12),
        "{}",
        class.annihilator_variation
    );
    // It is (A₃ − A₂) / 2b: equation (3) minus equation (2).
    let k = 1.0 / (2.0 * params.b);
    assert_close(
        "row combination",
        &class.row_combinations[0],
        &[0.0, -k, k],
        1e-14,
    );
    Ok(())
}

#[test]
fn computed_basis_is_the_papers_6_and_22() -> Result<()> {
    let params = RobotParams::default();
    let pipeline = RobotPipeline::new(params)?;
    let (c, cb) = (params.c(), params.cb());
    // On q = (x₁, x₂, φ, θ₁, θ₂) the pivoting makes the wheel velocities the speeds.
    assert_eq!(pipeline.full_basis().independent(), &[3, 4]);
    let lagrangian = pipeline.lagrangian();
    for q in Sampling::new(16, 5)?.points(lagrangian.signature().configurations())? {
        let s = basis_matrix(lagrangian, pipeline.full_basis(), &q);
        let (sn, cs) = q[2].sin_cos();
        let paper = [
            cb * cs,
            cb * cs,
            cb * sn,
            cb * sn,
            c,
            -c,
            1.0,
            0.0,
            0.0,
            1.0,
        ];
        assert_close("S (6)", &row_major(&s), &paper, 1e-15);
    }
    // The leaf: φ solved for, (x₁, x₂, θ₁, θ₂) kept, φ = c (θ₁ − θ₂) (9).
    let leaf = pipeline.leaf();
    assert_eq!(leaf.pivots(), &[2]);
    assert_eq!(leaf.free(), &[0, 1, 3, 4]);
    assert_eq!(
        leaf.signature().coordinates(),
        ["x1", "x2", "theta1", "theta2"]
    );
    let q = leaf.embed(&[0.3, -0.4, 2.5, -1.5]);
    assert_close("ι(q)", &q, &[0.3, -0.4, c * 4.0, 2.5, -1.5], 1e-15);
    assert_eq!(pipeline.leaf_dynamics().basis().independent(), &[2, 3]);
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// M, V, S, f, g against SymPy
// ----------------------------------------------------------------------------------------------

#[test]
fn five_coordinate_m_and_v_match_sympy() -> Result<()> {
    let r = reference();
    let robot = RobotLagrangian::new(RobotParams::default())?;
    let entry = &r["robot5"];
    for (i, p) in rows(&entry["points"]).iter().enumerate() {
        let x = flat(p);
        let (q, v) = x.split_at(5);
        let m = mass_matrix(&robot, q);
        assert_close("M5", &row_major(&m), &flat(&entry["M"][i]), TOL);
        let bias = bias_forces(&robot, q, v);
        assert_close("V5", bias.as_slice(), &flat(&entry["V"][i]), TOL);
        let k = robot.kinetic_energy(q, v);
        assert_close("K5", &[k], &[entry["K"][i].as_f64().expect("K")], TOL);
    }
    Ok(())
}

#[test]
fn leaf_dynamics_28_match_sympy() -> Result<()> {
    let r = reference();
    let entry = &r["robot4"];
    let pipeline = RobotPipeline::new(RobotParams::default())?;
    let dynamics = pipeline.dynamics(RobotOutput::LookAhead)?;
    let inner = pipeline.leaf_dynamics();
    for (i, p) in rows(&entry["points"]).iter().enumerate() {
        let x = flat(p);
        let t = inner.terms_at(&x)?;
        assert_close("M", &row_major(&t.mass), &flat(&entry["M"][i]), TOL);
        assert_close("V", t.bias.as_slice(), &flat(&entry["V"][i]), TOL);
        assert_close("S", &row_major(&t.basis), &flat(&entry["S"][i]), TOL);
        assert_close(
            "Ṡη",
            t.basis_rate.as_slice(),
            &flat(&entry["Sdot_eta"][i]),
            TOL,
        );
        assert_close(
            "SᵀMS",
            &row_major(&t.reduced_inertia),
            &flat(&entry["STMS"][i]),
            TOL,
        );
        assert_close(
            "SᵀMṠη + SᵀV",
            t.reduced_bias.as_slice(),
            &flat(&entry["reduced_bias"][i]),
            TOL,
        );
        let (f, g) = fields(&dynamics, &x);
        assert_close("f", &f, &flat(&entry["f"][i]), TOL);
        assert_close("g", &g, &flat(&entry["g"][i]), TOL);
        let k = pipeline.leaf().kinetic_energy(&x[..4], t.q_dot.as_slice());
        assert_close("K", &[k], &[entry["K"][i].as_f64().expect("K")], TOL);
    }
    Ok(())
}

#[test]
fn computed_torque_29_matches_sympy_and_gives_30() -> Result<()> {
    let r = reference();
    let entry = &r["robot4"];
    let pipeline = RobotPipeline::new(RobotParams::default())?;
    let reduced = pipeline.reduced(RobotOutput::LookAhead)?;
    let kinematic = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    for (i, p) in rows(&entry["points"]).iter().enumerate() {
        let x = flat(p);
        // τ(μ = 0) = α and τ(eⱼ) − α = β eⱼ.
        let alpha = reduced.feedback().torque_at(&x, &[0.0, 0.0])?;
        assert_close("α", alpha.as_slice(), &flat(&entry["alpha"][i]), TOL);
        let beta = flat(&entry["beta"][i]);
        for j in 0..2 {
            let mut mu = [0.0; 2];
            mu[j] = 1.0;
            let tau = reduced.feedback().torque_at(&x, &mu)?;
            let column: Vec<f64> = (0..2).map(|row| tau[row] - alpha[row]).collect();
            assert_close("β", &column, &[beta[j], beta[2 + j]], 1e-11);
        }
        let (f1, g1) = fields(&reduced, &x);
        let (f30, g30) = fields(&kinematic, &x);
        assert_close("f¹ (30)", &f1, &f30, TOL);
        assert_close("g¹ (30)", &g1, &g30, TOL);
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// The pipeline robot against the hand-written models
// ----------------------------------------------------------------------------------------------

#[test]
fn pipeline_equals_hand_written_robot_dynamics() -> Result<()> {
    let pipeline = RobotPipeline::new(RobotParams::default())?;
    for output in [RobotOutput::Center, RobotOutput::LookAhead] {
        let ours = pipeline.dynamics(output)?;
        let theirs = RobotDynamics::new(RobotParams::default(), output)?;
        assert_eq!(ours.signature().states(), theirs.signature().states());
        assert_eq!(ours.signature().domain(), theirs.signature().domain());
        for x in robot_points(64, 11)? {
            let (f, g) = fields(&ours, &x);
            let (f_h, g_h) = fields(&theirs, &x);
            assert_close("f vs RobotDynamics", &f, &f_h, TOL);
            assert_close("g vs RobotDynamics", &g, &g_h, TOL);
        }
    }
    Ok(())
}

#[test]
fn the_engine_differentiates_the_pipeline() -> Result<()> {
    let pipeline = RobotPipeline::new(RobotParams::default())?;
    let ours = pipeline.dynamics(RobotOutput::LookAhead)?;
    let theirs = RobotDynamics::new(RobotParams::default(), RobotOutput::LookAhead)?;
    for x in robot_points(3, 17)? {
        let a = lie_derivatives(&ours, &x, 3)?;
        let b = lie_derivatives(&theirs, &x, 3)?;
        assert_close("L_f^k h", a.as_slice(), b.as_slice(), 1e-11);
        let a = mixed_lie_derivatives(&ours, &x, 1)?;
        let b = mixed_lie_derivatives(&theirs, &x, 1)?;
        for (ma, mb) in a.iter().zip(&b) {
            assert_close("L_g L_f^k h", ma.as_slice(), mb.as_slice(), 1e-11);
        }
        // The decoupling matrix: det = −2c²bL / det(SᵀMS) = −0.0075 / 0.1241365.
        let phi = &mixed_lie_derivatives(&ours, &x, 1)?[1];
        let det = phi[(0, 0)] * phi[(1, 1)] - phi[(0, 1)] * phi[(1, 0)];
        let k = 0.35255f64 * 0.35255 - 0.01245 * 0.01245;
        assert_close("det Φ", &[det], &[-0.0075 / k], 1e-12);
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// The paper's printed formulas
// ----------------------------------------------------------------------------------------------

/// K of (15) as printed and with the factor c in the cross term, on the leaf.
fn k15(params: &RobotParams, q: &[f64], v: &[f64], with_c: bool) -> f64 {
    let (c, p) = (params.c(), params);
    let m = p.m_c + 2.0 * p.m_w;
    let i = p.i_c + 2.0 * p.m_w * p.b * p.b + 2.0 * p.i_m;
    let (sn, cs) = (c * (q[2] - q[3])).sin_cos();
    let cross = p.m_c * p.d * if with_c { c } else { 1.0 };
    0.5 * m * (v[0] * v[0] + v[1] * v[1])
        + cross * (v[2] - v[3]) * (v[1] * cs - v[0] * sn)
        + 0.5 * p.i_w * (v[2] * v[2] + v[3] * v[3])
        + 0.5 * i * c * c * (v[2] - v[3]).powi(2)
}

/// M of (21) as printed (coupling m_c d), or with m_c d c.
fn m21(params: &RobotParams, q: &[f64], with_c: bool) -> Vec<f64> {
    let (c, p) = (params.c(), params);
    let m = p.m_c + 2.0 * p.m_w;
    let i = p.i_c + 2.0 * p.m_w * p.b * p.b + 2.0 * p.i_m;
    let (sn, cs) = (c * (q[2] - q[3])).sin_cos();
    let a = p.m_c * p.d * if with_c { c } else { 1.0 };
    let (d, o) = (i * c * c + p.i_w, -i * c * c);
    vec![
        m,
        0.0,
        -a * sn,
        a * sn,
        0.0,
        m,
        a * cs,
        -a * cs,
        -a * sn,
        a * cs,
        d,
        o,
        a * sn,
        -a * cs,
        o,
        d,
    ]
}

#[test]
fn paper_15_21_28_29_against_the_pipeline() -> Result<()> {
    let params = RobotParams::default();
    let pipeline = RobotPipeline::new(params)?;
    let leaf = pipeline.leaf();
    let dynamics = pipeline.leaf_dynamics();
    let c = params.c();
    let checks = &reference()["paper"]["checks"];
    let flag = |k: &str| checks[k].as_bool().expect("a boolean");
    let mut printed_k_misses = 0;
    let mut printed_m_misses = 0;
    let points = Sampling::new(32, 23)?
        .without_probes()
        .points(pipeline.dynamics(RobotOutput::Center)?.signature().domain())?;
    for x in points {
        let (q, eta) = x.split_at(4);
        let t = dynamics.terms_at(&x)?;
        // (15) is a function of every q̇, not only of the admissible ones (along q̇ = Sη its
        // cross term vanishes with the lateral velocity, printed or not): take q̇ = (η, q₃, q₄).
        let v = [eta[0], eta[1], q[2] / 10.0, q[3] / 10.0];
        let k = leaf.kinetic_energy(q, &v);
        assert_close("K (15) with c", &[k], &[k15(&params, q, &v, true)], TOL);
        if (k - k15(&params, q, &v, false)).abs() > 1e-6 * k.abs() {
            printed_k_misses += 1;
        }
        let k_admissible = leaf.kinetic_energy(q, t.q_dot.as_slice());
        let printed_admissible = k15(&params, q, t.q_dot.as_slice(), false);
        assert_close(
            "K (15) on q̇ = Sη",
            &[k_admissible],
            &[printed_admissible],
            TOL,
        );
        // (21): M with c is right, as printed it is not; V as printed is right.
        let m = row_major(&t.mass);
        assert_close("M (21) with c", &m, &m21(&params, q, true), TOL);
        let printed = m21(&params, q, false);
        if m.iter().zip(&printed).any(|(a, b)| (a - b).abs() > 1e-6) {
            printed_m_misses += 1;
        }
        let phi = c * (q[2] - q[3]);
        let phi_dot = c * (eta[0] - eta[1]);
        let w = params.m_c * params.d * phi_dot * phi_dot;
        assert_close(
            "V (21)",
            t.bias.as_slice(),
            &[-w * phi.cos(), -w * phi.sin(), 0.0, 0.0],
            TOL,
        );
        // (22) and SᵀE = I, which (25) uses.
        assert_close(
            "SᵀE",
            &row_major(&t.reduced_inputs),
            &[1.0, 0.0, 0.0, 1.0],
            1e-15,
        );
        // (29): with SᵀE = I, τ = SᵀMṠη + SᵀV + SᵀMS μ as printed.
        let mu = [0.3, -0.8];
        let tau = pipeline
            .reduced(RobotOutput::Center)?
            .feedback()
            .torque_at(&x, &mu)?;
        let printed_tau: Vec<f64> = (0..2)
            .map(|i| {
                t.reduced_bias[i]
                    + t.reduced_inertia[(i, 0)] * mu[0]
                    + t.reduced_inertia[(i, 1)] * mu[1]
            })
            .collect();
        assert_close("τ (29)", tau.as_slice(), &printed_tau, TOL);
    }
    assert_eq!(
        printed_k_misses, 32,
        "(15) as printed should differ at every sample"
    );
    assert_eq!(
        printed_m_misses, 32,
        "(21) as printed should differ at every sample"
    );
    // The SymPy script reaches the same verdicts with the parameters symbolic.
    assert!(!flag("K15_as_printed_matches_geometry"));
    assert!(flag("K15_with_c_in_cross_term_matches_geometry"));
    assert!(!flag("M21_as_printed_matches"));
    assert!(flag("M21_with_c_matches"));
    assert!(flag("V21_as_printed_matches"));
    // The missing c is invisible along q̇ = Sη and in SᵀMS, but not in SᵀMṠη + SᵀV (so f).
    assert!(flag("K15_as_printed_matches_on_admissible_velocities"));
    assert!(flag("STMS_with_printed_M_matches"));
    assert!(!flag("reduced_bias_with_printed_M_matches"));
    assert!(flag("eq17_as_printed_matches") && flag("eq18_as_printed_matches"));
    assert!(!flag("eq19_as_printed_matches") && !flag("eq20_as_printed_matches"));
    assert!(flag("eq19_with_c_matches") && flag("eq20_with_c_matches"));
    // (28) as printed, SᵀMS·Ṡη, multiplies a 2 × 2 matrix by a 4-vector.
    assert!(!flag("f28_as_printed_is_dimensionally_consistent"));
    assert_eq!(dynamics.speeds(), 2);
    assert_eq!(leaf.signature().n(), 4);
    assert!(flag("alpha29_as_printed_matches") && flag("beta29_as_printed_matches"));
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// Lagrange multipliers of the three constraints (5)
// ----------------------------------------------------------------------------------------------

#[test]
fn multipliers_of_5_match_sympy() -> Result<()> {
    let r = reference();
    let entry = &r["multipliers5"];
    let robot = RobotLagrangian::new(RobotParams::default())?;
    let basis = ConstraintNullSpace::automatic(&robot)?;
    let speeds = Domain::new(vec![-2.0, -2.0], vec![2.0, 2.0])?;
    let dynamics = ConstrainedDynamics::new(robot, basis, &speeds)?;
    for (i, p) in rows(&entry["points"]).iter().enumerate() {
        let x = flat(p);
        let tau = flat(&entry["tau"][i]);
        let forces = constraint_forces(&dynamics, &x, &tau)?;
        assert_close(
            "η̇",
            forces.speed_rates.as_slice(),
            &flat(&entry["eta_dot"][i]),
            TOL,
        );
        assert_close(
            "λ",
            forces.multipliers.as_slice(),
            &flat(&entry["lambda"][i]),
            1e-11,
        );
        assert!(forces.residual < 1e-13, "residual {}", forces.residual);
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// The paper's own model (15) + (14), through the same pipeline
// ----------------------------------------------------------------------------------------------

/// The paper's section 2.2 as stated: q = (x₁, x₂, θ₁, θ₂), K of (15) (printed, or with the
/// factor c in its cross term), constraints (14), E of (21).
struct PaperModel {
    params: RobotParams,
    with_c: bool,
    signature: lieflow_mech::MechSignature,
}

impl PaperModel {
    fn new(with_c: bool) -> Result<Self> {
        let domain = Domain::new(vec![-1.0, -1.0, -10.0, -10.0], vec![1.0, 1.0, 10.0, 10.0])?;
        Ok(Self {
            params: RobotParams::default(),
            with_c,
            signature: lieflow_mech::MechSignature::new(
                "paper_15_14",
                &["x1", "x2", "theta1", "theta2"],
                &["tau1", "tau2"],
                2,
                domain,
            )?,
        })
    }
}

impl MechanicalSystem for PaperModel {
    fn signature(&self) -> &lieflow_mech::MechSignature {
        &self.signature
    }
    fn kinetic_energy<S: lieflow_core::Scalar>(&self, q: &[S], v: &[S]) -> S {
        let (c, p) = (self.params.c(), &self.params);
        let m = p.m_c + 2.0 * p.m_w;
        let i = p.i_c + 2.0 * p.m_w * p.b * p.b + 2.0 * p.i_m;
        let (sn, cs) = ((q[2] - q[3]) * c).sin_cos();
        let cross = p.m_c * p.d * if self.with_c { c } else { 1.0 };
        (v[0] * v[0] + v[1] * v[1]) * (0.5 * m)
            + (v[2] - v[3]) * (v[1] * cs - v[0] * sn) * cross
            + (v[2] * v[2] + v[3] * v[3]) * (0.5 * p.i_w)
            + (v[2] - v[3]) * (v[2] - v[3]) * (0.5 * i * c * c)
    }
    fn input_matrix<S: lieflow_core::Scalar>(&self, _q: &[S], e: &mut [S]) {
        e.fill(S::zero());
        e[2] = S::one();
        e[4 + 3] = S::one();
    }
    fn constraint_matrix<S: lieflow_core::Scalar>(&self, q: &[S], a: &mut [S]) {
        let (sn, cs) = ((q[2] - q[3]) * self.params.c()).sin_cos();
        let (z, cb) = (S::zero(), S::from(self.params.cb()));
        a.copy_from_slice(&[-sn, cs, z, z, -cs, -sn, cb, cb]);
    }
}

#[test]
fn the_papers_15_through_the_pipeline_gives_the_wrong_f_and_with_c_the_right_one() -> Result<()> {
    let r = reference();
    let entry = &r["robot4"];
    let speeds = Domain::new(vec![-2.0, -2.0], vec![2.0, 2.0])?;
    let mut printed_misses = 0;
    for with_c in [false, true] {
        let model = PaperModel::new(with_c)?;
        let basis = ConstraintNullSpace::with_independent(&model, &[2, 3])?;
        let dynamics = ConstrainedDynamics::new(model, basis, &speeds)?;
        for (i, p) in rows(&entry["points"]).iter().enumerate() {
            let x = flat(p);
            let (f, g) = fields(&dynamics, &x);
            let want_f = flat(&entry["f"][i]);
            // g depends on SᵀMS only, which the missing c does not touch.
            assert_close("g (paper's model)", &g, &flat(&entry["g"][i]), TOL);
            if with_c {
                assert_close("f (paper's model with c)", &f, &want_f, TOL);
            } else if f.iter().zip(&want_f).any(|(a, b)| (a - b).abs() > 1e-9) {
                printed_misses += 1;
            }
        }
    }
    // Every point with η₁ ≠ η₂ (φ̇ ≠ 0) shows the printed (15)'s error; the last has η = 0.
    assert_eq!(printed_misses, rows(&entry["points"]).len() - 1);
    Ok(())
}
