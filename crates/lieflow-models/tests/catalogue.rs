//! The catalogue systems against independent reference values and against the known answers
//! their documentation states.
//!
//! `tests/reference/derive_analysis.py` derives the reference values with SymPy (exact rationals,
//! 60/100-digit evaluation) into `tests/reference/analysis.json`. Every tabulated quantity must
//! agree to 1e-12 normwise relative error. The closed forms (the robot's
//! constant SᵀMS, the η̇ polynomials, det A = −ε, the dynamic extensions) are checked at seeded
//! points of each system's sampling box.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly on a broken fixture"
)]

use lieflow_core::{
    Algebra, ControlAffine, Domain, Drift, InputField, InputFields, LieDerivative, LieError,
    LieWord, Output, RankPolicy, Result, Sampling, Scalar, Signature, SmoothMap, SystemFields,
    accessibility, ad_sequence, eval_at, involutivity_at, jacobian, lie_derivatives,
    mixed_lie_derivatives, numerical_rank, span_at,
};
use lieflow_models::{
    BallBeam, BrockettIntegrator, FlexibleJoint, LinearSystem, NonMinimumPhase, Pvtol,
    ReducedRobot, RobotDynamics, RobotOutput, RobotParams, Unicycle,
};
use serde_json::Value;

const TOL: f64 = 1e-12;

// ----------------------------------------------------------------------------------------------
// Fixture helpers
// ----------------------------------------------------------------------------------------------

/// `tests/reference/analysis.json`.
fn reference() -> Value {
    let text = include_str!("../../../tests/reference/analysis.json");
    serde_json::from_str(text).expect("tests/reference/analysis.json is valid JSON")
}

/// One entry of `systems`.
fn system_entry(name: &str) -> Value {
    let entry = reference()["systems"][name].clone();
    assert!(entry.is_object(), "analysis.json has no system {name}");
    entry
}

/// A JSON array of numbers as a vector.
fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// A nested JSON array of numbers, flattened in row-major order.
fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(flat).collect(),
        other => vec![other.as_f64().expect("a number")],
    }
}

fn order(entry: &Value, key: &str) -> usize {
    usize::try_from(entry[key].as_u64().expect("an order")).expect("a small order")
}

/// Normwise relative error max|a − r| / max|r|; for an all-zero reference, max|a| itself.
fn normwise_error(actual: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(actual.len(), reference.len(), "lengths differ");
    let diff = actual
        .iter()
        .zip(reference)
        .map(|(a, r)| (a - r).abs())
        .fold(0.0, f64::max);
    let scale = reference.iter().map(|r| r.abs()).fold(0.0, f64::max);
    if scale > 0.0 { diff / scale } else { diff }
}

fn assert_close(actual: &[f64], reference: &[f64], tol: f64, what: &str) {
    let err = normwise_error(actual, reference);
    assert!(
        err <= tol,
        "{what}: error {err:.3e} > {tol:.0e}\n  actual    {actual:?}\n  reference {reference:?}"
    );
}

/// f, g, h, L_f^k h, L_g L_f^k h and ad_f^k g at the reference points.
fn check_tables<Sys: ControlAffine>(system: &Sys, entry: &Value) -> Result<()> {
    let name = system.signature().name().to_string();
    let (n, m, p) = (
        system.signature().n(),
        system.signature().m(),
        system.signature().p(),
    );
    assert_eq!(entry["n"].as_u64(), Some(n as u64), "{name}: n");
    assert_eq!(entry["m"].as_u64(), Some(m as u64), "{name}: m");
    assert_eq!(entry["p"].as_u64(), Some(p as u64), "{name}: p");
    let states: Vec<&str> = entry["states"]
        .as_array()
        .expect("states")
        .iter()
        .map(|s| s.as_str().expect("a name"))
        .collect();
    assert_eq!(system.signature().states(), states.as_slice(), "{name}");
    let (lie_order, mixed_order, ad_order) = (
        order(entry, "max_lie_order"),
        order(entry, "max_mixed_order"),
        order(entry, "max_ad_order"),
    );
    let points = entry["points"].as_array().expect("points");
    assert_eq!(points.len(), 3);
    for (pi, point) in points.iter().enumerate() {
        let x = floats(point);
        let at = |q: &str| format!("{name} point {pi}: {q}");
        assert_close(
            &eval_at(&Drift(system), &x)?,
            &floats(&entry["f"][pi]),
            TOL,
            &at("f"),
        );
        assert_close(
            &eval_at(&Output(system), &x)?,
            &floats(&entry["h"][pi]),
            TOL,
            &at("h"),
        );
        for j in 0..m {
            let gj = eval_at(&InputField::new(system, j)?, &x)?;
            assert_close(&gj, &floats(&entry["g"][pi][j]), TOL, &at(&format!("g{j}")));
        }
        let lie = lie_derivatives(system, &x, lie_order)?;
        for k in 0..=lie_order {
            let row: Vec<f64> = lie.row(k).iter().copied().collect();
            let want = floats(&entry["lie"][pi][k]);
            assert_close(&row, &want, TOL, &at(&format!("L_f^{k} h")));
        }
        let mixed = mixed_lie_derivatives(system, &x, mixed_order)?;
        for (k, table) in mixed.iter().enumerate() {
            for i in 0..p {
                let row: Vec<f64> = table.row(i).iter().copied().collect();
                let want = floats(&entry["mixed"][pi][k][i]);
                let what = at(&format!("L_g L_f^{k} h{i}"));
                assert_close(&row, &want, TOL, &what);
            }
        }
        let ad = ad_sequence(system, &x, ad_order)?;
        for (k, table) in ad.iter().enumerate() {
            for j in 0..m {
                let col: Vec<f64> = table.column(j).iter().copied().collect();
                let want = floats(&entry["ad"][pi][k][j]);
                assert_eq!(want.len(), n);
                assert_close(&col, &want, TOL, &at(&format!("ad_f^{k} g{j}")));
            }
        }
    }
    Ok(())
}

/// The decoupling matrix A[i][j] = L_gⱼ L_f^{rᵢ−1} hᵢ(x) and b[i] = L_f^{rᵢ} hᵢ(x).
fn decoupling<Sys: ControlAffine>(
    system: &Sys,
    x: &[f64],
    degrees: &[usize],
) -> Result<(Vec<Vec<f64>>, Vec<f64>)> {
    let top = degrees.iter().copied().max().unwrap_or(1);
    let mixed = mixed_lie_derivatives(system, x, top - 1)?;
    let lie = lie_derivatives(system, x, top)?;
    let m = system.signature().m();
    let a = degrees
        .iter()
        .enumerate()
        .map(|(i, &r)| (0..m).map(|j| mixed[r - 1][(i, j)]).collect())
        .collect();
    let b = degrees
        .iter()
        .enumerate()
        .map(|(i, &r)| lie[(r, i)])
        .collect();
    Ok((a, b))
}

/// det of a 2 × 2 matrix and the size of the products that cancel in it.
fn det2(a: &[Vec<f64>]) -> (f64, f64) {
    let (p, q) = (a[0][0] * a[1][1], a[0][1] * a[1][0]);
    (p - q, p.abs() + q.abs())
}

/// A and det against a `decoupling` block of analysis.json (det judged against its terms).
fn check_decoupling<Sys: ControlAffine>(system: &Sys, points: &Value, block: &Value) -> Result<()> {
    let name = system.signature().name().to_string();
    let degrees: Vec<usize> = floats(&block["relative_degrees"])
        .iter()
        .map(|&r| r as usize)
        .collect();
    for (pi, point) in points.as_array().expect("points").iter().enumerate() {
        let (a, b) = decoupling(system, &floats(point), &degrees)?;
        let a_flat: Vec<f64> = a.iter().flatten().copied().collect();
        assert_close(
            &a_flat,
            &flat(&block["A"][pi]),
            TOL,
            &format!("{name} {pi}: A"),
        );
        assert_close(
            &b,
            &floats(&block["b"][pi]),
            TOL,
            &format!("{name} {pi}: b"),
        );
        if let Some(det_ref) = block["det"][pi].as_f64() {
            let (det, scale) = det2(&a);
            assert!(
                (det - det_ref).abs() <= TOL * scale,
                "{name} {pi}: det {det} vs {det_ref} (scale {scale})"
            );
        }
    }
    Ok(())
}

fn samples(domain: &Domain, count: usize) -> Result<Vec<Vec<f64>>> {
    domain.sample(count, Sampling::DEFAULT_SEED)
}

/// The rank of span{ad_f^k gⱼ : k < depth, all j} at x (the distribution D_depth).
fn rank_of_d<Sys: ControlAffine>(system: &Sys, x: &[f64], depth: usize) -> Result<usize> {
    let m = system.signature().m();
    let words: Vec<LieWord> = (0..depth)
        .flat_map(|k| (1..=m).map(move |j| LieWord::ad(0, k, j)))
        .collect();
    let span = span_at(&SystemFields(system), &words, x)?;
    let scales = system.signature().domain().scales();
    Ok(numerical_rank(&span, &scales, &RankPolicy::default())?.rank)
}

// ----------------------------------------------------------------------------------------------
// A dynamic extension: q integrators on the first input (test-local, generic over the model)
// ----------------------------------------------------------------------------------------------

/// `base` with q integrators in front of its first input: states x ⊕ (u₁, u̇₁, …, u₁^(q−1)),
/// inputs (u₁^(q), u₂, …), same outputs.
struct Integrators<Sys> {
    base: Sys,
    q: usize,
    signature: Signature,
}

impl<Sys: ControlAffine> Integrators<Sys> {
    fn new(base: Sys, q: usize) -> Result<Self> {
        let sig = base.signature();
        let mut states: Vec<String> = sig.states().to_vec();
        states.extend((0..q).map(|i| format!("u1_d{i}")));
        let mut inputs = vec![format!("u1_d{q}")];
        inputs.extend(sig.inputs()[1..].iter().cloned());
        let (mut lo, mut hi) = (sig.domain().lo().to_vec(), sig.domain().hi().to_vec());
        lo.extend(std::iter::repeat_n(0.5, q));
        hi.extend(std::iter::repeat_n(1.5, q));
        fn names(v: &[String]) -> Vec<&str> {
            v.iter().map(String::as_str).collect()
        }
        let outputs: Vec<String> = sig.outputs().to_vec();
        let signature = Signature::new(
            format!("{}_extended", sig.name()),
            &names(&states),
            &names(&inputs),
            &names(&outputs),
            Domain::new(lo, hi)?,
        )?;
        Ok(Self { base, q, signature })
    }
}

impl<Sys: ControlAffine> ControlAffine for Integrators<Sys> {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let n = self.base.signature().n();
        let mut g1 = vec![S::zero(); n];
        self.base.drift(&x[..n], &mut f[..n]);
        self.base.input_field(0, &x[..n], &mut g1);
        for (fi, gi) in f[..n].iter_mut().zip(&g1) {
            *fi += *gi * x[n];
        }
        for i in 0..self.q {
            f[n + i] = if i + 1 < self.q {
                x[n + i + 1]
            } else {
                S::zero()
            };
        }
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let (n, m) = (self.base.signature().n(), self.base.signature().m());
        let total = n + self.q;
        g.fill(S::zero());
        g[total - 1] = S::one();
        for j in 1..m {
            self.base
                .input_field(j, &x[..n], &mut g[j * total..j * total + n]);
        }
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.base.output(&x[..self.base.signature().n()], y);
    }
}

// ----------------------------------------------------------------------------------------------
// The robot: full dynamics (28)
// ----------------------------------------------------------------------------------------------

/// (SᵀMS)⁻¹ = [[705100, −24900], [−24900, 705100]] / 248273 (WORKLOADS.md §4).
const MINV: [[f64; 2]; 2] = [
    [705_100.0 / 248_273.0, -24_900.0 / 248_273.0],
    [-24_900.0 / 248_273.0, 705_100.0 / 248_273.0],
];

fn robot_dynamics(output: RobotOutput) -> RobotDynamics {
    RobotDynamics::new(RobotParams::default(), output).expect("valid robot")
}

#[test]
fn robot_dynamics_matches_sympy_on_both_paths() -> Result<()> {
    for (output, name) in [
        (RobotOutput::LookAhead, "robot_dyn_look"),
        (RobotOutput::Center, "robot_dyn_center"),
    ] {
        let robot = robot_dynamics(output);
        let entry = system_entry(name);
        check_tables(&robot, &entry)?;
        check_decoupling(&robot, &entry["points"], &entry["decoupling"])?;
    }
    Ok(())
}

#[test]
fn robot_dynamics_has_the_closed_form_of_the_workloads() -> Result<()> {
    let robot = robot_dynamics(RobotOutput::LookAhead);
    let cb = robot.params().cb();
    let sms = [[0.35255, 0.01245], [0.01245, 0.35255]];
    for x in samples(robot.signature().domain(), 64)? {
        let (e1, e2) = (x[4], x[5]);
        // g is constant: (0, 0, 0, 0, Minv[.][j]).
        let g: Vec<Vec<f64>> = (0..2)
            .map(|j| eval_at(&InputField::new(&robot, j)?, &x))
            .collect::<Result<_>>()?;
        for j in 0..2 {
            let want = [0.0, 0.0, 0.0, 0.0, MINV[0][j], MINV[1][j]];
            assert_close(&g[j], &want, 1e-14, &format!("g{j} at {x:?}"));
        }
        // Its inverse is the constant SᵀMS.
        let (a, b, c, d) = (g[0][4], g[1][4], g[0][5], g[1][5]);
        let det = a * d - b * c;
        let inverse = [d / det, -b / det, -c / det, a / det];
        assert_close(&inverse, &sms.concat(), 1e-14, "SᵀMS");
        // f = (S η, η̇) with the closed-form η̇.
        let f = eval_at(&Drift(&robot), &x)?;
        let phi = robot.params().c() * (x[2] - x[3]);
        let (s, co) = phi.sin_cos();
        let eta1_dot = -6723.0 / 4_965_460.0 * e1 * e1 - 27.0 / 730.0 * e1 * e2
            + 190_377.0 / 4_965_460.0 * e2 * e2;
        let eta2_dot = 190_377.0 / 4_965_460.0 * e1 * e1
            - 27.0 / 730.0 * e1 * e2
            - 6723.0 / 4_965_460.0 * e2 * e2;
        let want = [
            cb * co * (e1 + e2),
            cb * s * (e1 + e2),
            e1,
            e2,
            eta1_dot,
            eta2_dot,
        ];
        assert_close(&f[..4], &want[..4], 1e-15, &format!("S η at {x:?}"));
        // η̇ is a quadratic form: judge it against the size of its terms.
        let scale = 0.04 * (e1 * e1 + e2 * e2);
        for i in 4..6 {
            assert!(
                (f[i] - want[i]).abs() <= 1e-14 * scale,
                "η̇{} at {x:?}: {} vs {}",
                i - 3,
                f[i],
                want[i]
            );
        }
    }
    Ok(())
}

#[test]
fn robot_dynamics_decoupling_is_the_reduced_one_times_the_inverse_inertia() -> Result<()> {
    let params = RobotParams::default();
    let det_sms = 0.35255 * 0.35255 - 0.01245 * 0.01245;
    for output in [RobotOutput::LookAhead, RobotOutput::Center] {
        let dynamics = robot_dynamics(output);
        let reduced = ReducedRobot::new(params, output)?;
        for x in samples(dynamics.signature().domain(), 32)? {
            let (a_dyn, _) = decoupling(&dynamics, &x, &[2, 2])?;
            let (a_kin, _) = decoupling(&reduced, &x, &[2, 2])?;
            let product: Vec<f64> = (0..2)
                .flat_map(|i| {
                    let row = &a_kin[i];
                    (0..2).map(move |j| row[0] * MINV[0][j] + row[1] * MINV[1][j])
                })
                .collect();
            let a_flat: Vec<f64> = a_dyn.iter().flatten().copied().collect();
            assert_close(&a_flat, &product, 1e-13, &format!("{output:?} A at {x:?}"));
            let (det, scale) = det2(&a_dyn);
            match output {
                RobotOutput::LookAhead => {
                    let c = params.c();
                    let want = -2.0 * c * c * params.b * params.look_ahead / det_sms;
                    assert!((want + 0.060_417_363_144_602_9).abs() < 1e-15);
                    assert!((det - want).abs() < 1e-14, "det {det} vs {want}");
                }
                // Singular: the two columns of A are proportional (S₁ has equal columns).
                RobotOutput::Center => assert!(det.abs() <= 1e-15 * scale, "det {det}"),
            }
        }
    }
    Ok(())
}

#[test]
fn robot_dynamics_signature() -> Result<()> {
    let robot = robot_dynamics(RobotOutput::Center);
    let sig = robot.signature();
    assert_eq!((sig.n(), sig.m(), sig.p()), (6, 2, 2));
    assert_eq!(sig.inputs(), ["tau1", "tau2"]);
    assert_eq!(sig.outputs(), ["x1", "x2"]);
    assert_eq!(robot.output_point(), RobotOutput::Center);
    let look = robot_dynamics(RobotOutput::LookAhead);
    assert_eq!(look.signature().outputs(), ["xr1", "xr2"]);
    // The same sampling box as the reduced robot.
    let reduced = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    assert_eq!(sig.domain(), reduced.signature().domain());
    assert_eq!(sig.states(), reduced.signature().states());
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// The robot: reduced system (30), decoupling and normal form (50)
// ----------------------------------------------------------------------------------------------

/// T(x) = (h₁, L_f h₁, h₂, L_f h₂, θ₁, θ₂), paper (50), from the engine's L_f h.
struct NormalForm<'a> {
    output: Output<'a, ReducedRobot>,
    lie: LieDerivative<Drift<'a, ReducedRobot>, Output<'a, ReducedRobot>>,
}

impl SmoothMap for NormalForm<'_> {
    fn dim_in(&self) -> usize {
        6
    }
    fn dim_out(&self) -> usize {
        6
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let (mut h, mut lf) = ([S::zero(); 2], [S::zero(); 2]);
        self.output.eval(x, &mut h);
        self.lie.eval(x, &mut lf);
        out.copy_from_slice(&[h[0], lf[0], h[1], lf[1], x[2], x[3]]);
    }
}

#[test]
fn robot_kin_decoupling_matches_sympy_and_the_paper() -> Result<()> {
    let kin = reference()["robot_kin"].clone();
    for (output, key) in [
        (RobotOutput::Center, "center"),
        (RobotOutput::LookAhead, "look"),
    ] {
        assert_eq!(kin[key]["paper_agrees"].as_bool(), Some(true), "{key}");
        let robot = ReducedRobot::new(RobotParams::default(), output)?;
        check_decoupling(&robot, &kin["points"], &kin[key]["decoupling"])?;
    }
    assert_eq!(kin["look"]["decoupling"]["det_symbolic"], "-3/400");
    assert_eq!(kin["center"]["decoupling"]["det_symbolic"], "0");
    Ok(())
}

#[test]
fn robot_kin_normal_form_matches_sympy() -> Result<()> {
    let kin = reference()["robot_kin"].clone();
    let nf = &kin["normal_form"];
    assert_eq!(nf["eta_check"].as_bool(), Some(true));
    assert_eq!(nf["paper_w_agrees"].as_bool(), Some(true));
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let t = NormalForm {
        output: Output(&robot),
        lie: LieDerivative::new(Drift(&robot), Output(&robot))?,
    };
    for (pi, point) in kin["points"].as_array().expect("points").iter().enumerate() {
        let x = floats(point);
        let z = eval_at(&t, &x)?;
        assert_close(&z, &floats(&nf["T"][pi]), TOL, &format!("T at point {pi}"));
        let dt = jacobian(&t, &x)?;
        let dt_rows: Vec<f64> = (0..6)
            .flat_map(|i| (0..6).map(move |j| (i, j)))
            .map(|ij| dt[ij])
            .collect();
        assert_close(&dt_rows, &flat(&nf["dT"][pi]), TOL, "dT/dx");
        let det = dt.determinant();
        let want = nf["det_dT"][pi].as_f64().expect("det");
        assert!((det - want).abs() < 1e-15, "det dT/dx = {det} vs {want}");
        assert!((det - 0.0075).abs() < 1e-15);
        // Φ⁻¹ from the engine's decoupling matrix, and w(z) = Φ⁻¹ (z₂, z₄) = η.
        let (phi, _) = decoupling(&robot, &x, &[2, 2])?;
        let (d, _) = det2(&phi);
        let phi_inv = [phi[1][1] / d, -phi[0][1] / d, -phi[1][0] / d, phi[0][0] / d];
        assert_close(&phi_inv, &flat(&nf["Phi_inv"][pi]), TOL, "Φ⁻¹");
        let w = [
            phi_inv[0] * z[1] + phi_inv[1] * z[3],
            phi_inv[2] * z[1] + phi_inv[3] * z[3],
        ];
        assert_close(&w, &x[4..], 1e-13, "w(T(x)) = η");
        assert_close(&w, &floats(&nf["w"][pi]), 1e-13, "w(T(x))");
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// Unicycle and Brockett's integrator
// ----------------------------------------------------------------------------------------------

fn bracket_g1_g2<Sys: ControlAffine>(system: &Sys, x: &[f64]) -> Result<Vec<f64>> {
    LieWord::bracket(LieWord::Generator(0), LieWord::Generator(1)).eval_at(&InputFields(system), x)
}

#[test]
fn unicycle_matches_sympy() -> Result<()> {
    let unicycle = Unicycle::new()?;
    let entry = system_entry("unicycle");
    check_tables(&unicycle, &entry)?;
    check_decoupling(&unicycle, &entry["points"], &entry["decoupling"])?;
    assert_eq!(
        entry["bracket_g1_g2"]["symbolic"],
        "[sin(theta), -cos(theta), 0]"
    );
    for (pi, point) in entry["points"]
        .as_array()
        .expect("points")
        .iter()
        .enumerate()
    {
        let v = bracket_g1_g2(&unicycle, &floats(point))?;
        let want = floats(&entry["bracket_g1_g2"]["values"][pi]);
        assert_close(&v, &want, TOL, "[g1, g2]");
    }
    Ok(())
}

#[test]
fn unicycle_known_answers() -> Result<()> {
    let unicycle = Unicycle::new()?;
    let sig = unicycle.signature();
    assert_eq!((sig.n(), sig.m(), sig.p()), (3, 2, 2));
    assert_eq!(sig.domain().hi(), [2.0, 2.0, 3.0]);
    let policy = RankPolicy::default();
    let report = accessibility(
        &unicycle,
        Algebra::InputsOnly,
        &Sampling::default(),
        &policy,
    )?;
    assert_eq!(report.rank, 3);
    assert!(report.accessible);
    let scales = sig.domain().scales();
    let inputs = [LieWord::Generator(0), LieWord::Generator(1)];
    for x in samples(sig.domain(), 16)? {
        let (s, c) = x[2].sin_cos();
        let v = bracket_g1_g2(&unicycle, &x)?;
        assert_close(&v, &[s, -c, 0.0], 1e-15, "[g1, g2]");
        let inv = involutivity_at(&InputFields(&unicycle), &inputs, &x, &scales, &policy)?;
        assert!(!inv.involutive, "span{{g1, g2}} is not involutive");
        assert_eq!((inv.span.rank, inv.augmented.rank), (2, 3));
        // Relative degrees (1, 1); the decoupling matrix [[cos θ, 0], [sin θ, 0]] has rank 1.
        let (a, _) = decoupling(&unicycle, &x, &[1, 1])?;
        let a_flat: Vec<f64> = a.iter().flatten().copied().collect();
        assert_close(&a_flat, &[c, 0.0, s, 0.0], 1e-15, "unicycle A");
        assert_eq!((a[0][1], a[1][1], det2(&a).0), (0.0, 0.0, 0.0), "rank 1");
    }
    Ok(())
}

#[test]
fn unicycle_with_an_integrator_on_v_is_decouplable() -> Result<()> {
    let extended = Integrators::new(Unicycle::new()?, 1)?;
    assert_eq!(extended.signature().n(), 4);
    for x in samples(extended.signature().domain(), 16)? {
        let (s, c) = x[2].sin_cos();
        let v = x[3];
        let mixed = mixed_lie_derivatives(&extended, &x, 1)?;
        assert!(mixed[0].iter().all(|&e| e == 0.0), "L_g h = 0");
        let (a, _) = decoupling(&extended, &x, &[2, 2])?;
        let want = [c, -v * s, s, v * c];
        let a_flat: Vec<f64> = a.iter().flatten().copied().collect();
        assert_close(&a_flat, &want, 1e-15, "extended unicycle A");
        // det = v ≠ 0: relative degrees (2, 2), 2 + 2 = 3 + 1.
        assert!((det2(&a).0 - v).abs() < 1e-15);
    }
    Ok(())
}

#[test]
fn brockett_matches_sympy_and_its_known_answers() -> Result<()> {
    let brockett = BrockettIntegrator::new()?;
    let entry = system_entry("brockett");
    check_tables(&brockett, &entry)?;
    assert_eq!(entry["bracket_g1_g2"]["symbolic"], "[0, 0, 2]");
    let policy = RankPolicy::default();
    let report = accessibility(
        &brockett,
        Algebra::InputsOnly,
        &Sampling::default(),
        &policy,
    )?;
    assert_eq!(report.rank, 3);
    assert!(report.accessible);
    let sig = brockett.signature();
    let inputs = [LieWord::Generator(0), LieWord::Generator(1)];
    for x in samples(sig.domain(), 16)? {
        assert_eq!(bracket_g1_g2(&brockett, &x)?, [0.0, 0.0, 2.0]);
        let inv = involutivity_at(
            &InputFields(&brockett),
            &inputs,
            &x,
            &sig.domain().scales(),
            &policy,
        )?;
        assert!(!inv.involutive);
        // Drift-free: ad_f g = 0, so D₂ = D₁ = span{g1, g2} is not involutive either.
        assert_eq!(rank_of_d(&brockett, &x, 2)?, 2);
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// PVTOL
// ----------------------------------------------------------------------------------------------

#[test]
fn pvtol_matches_sympy() -> Result<()> {
    for (epsilon, name) in [(0.0, "pvtol_eps_0"), (0.1, "pvtol_eps_0.1")] {
        let pvtol = Pvtol::new(epsilon)?;
        let entry = system_entry(name);
        assert_eq!(entry["params"]["epsilon"].as_f64(), Some(epsilon));
        check_tables(&pvtol, &entry)?;
        check_decoupling(&pvtol, &entry["points"], &entry["decoupling"])?;
    }
    assert_eq!(
        system_entry("pvtol_eps_0.1")["zero_dynamics"]["thetaddot"],
        "10*sin(theta)"
    );
    Ok(())
}

#[test]
fn pvtol_decoupling_determinant_is_minus_epsilon() -> Result<()> {
    for epsilon in [0.0, 0.1, -0.3] {
        let pvtol = Pvtol::new(epsilon)?;
        for x in samples(pvtol.signature().domain(), 16)? {
            let mixed = mixed_lie_derivatives(&pvtol, &x, 0)?;
            assert!(mixed[0].iter().all(|&e| e == 0.0), "relative degree > 1");
            let (a, b) = decoupling(&pvtol, &x, &[2, 2])?;
            let (s, c) = x[4].sin_cos();
            let a_flat: Vec<f64> = a.iter().flatten().copied().collect();
            assert_close(&a_flat, &[-s, epsilon * c, c, epsilon * s], 1e-15, "A");
            assert_eq!(b, [0.0, -1.0], "b = L_f² h = (0, −1)");
            assert!((det2(&a).0 + epsilon).abs() < 1e-15, "det A = −ε");
            if epsilon != 0.0 {
                // y'' = 0 needs A u = −b; then θ̈ = u₂ = sin θ / ε: the zero dynamics
                // ε θ̈ = sin θ (unstable).
                let (d, _) = det2(&a);
                let u2 = (-a[1][0] * -b[0] + a[0][0] * -b[1]) / d;
                assert!((epsilon * u2 - s).abs() < 1e-15, "ε θ̈ = sin θ");
            }
        }
    }
    Ok(())
}

#[test]
fn pvtol_without_coupling_needs_two_integrators_on_the_thrust() -> Result<()> {
    let extended = Integrators::new(Pvtol::new(0.0)?, 2)?;
    assert_eq!(extended.signature().n(), 8);
    assert_eq!(extended.signature().inputs(), ["u1_d2", "u2"]);
    for x in samples(extended.signature().domain(), 16)? {
        let (s, c) = x[4].sin_cos();
        let u1 = x[6];
        let mixed = mixed_lie_derivatives(&extended, &x, 3)?;
        for (k, table) in mixed.iter().take(3).enumerate() {
            assert!(table.iter().all(|&e| e == 0.0), "L_g L_f^{k} h = 0");
        }
        // Relative degrees (4, 4): 4 + 4 = 6 + 2, det = u₁.
        let (a, _) = decoupling(&extended, &x, &[4, 4])?;
        let a_flat: Vec<f64> = a.iter().flatten().copied().collect();
        assert_close(&a_flat, &[-s, -u1 * c, c, -u1 * s], 1e-14, "A");
        assert!((det2(&a).0 - u1).abs() < 1e-14);
    }
    Ok(())
}

#[test]
fn pvtol_rejects_a_non_finite_coupling() {
    assert!(matches!(
        Pvtol::new(f64::NAN),
        Err(LieError::NonFiniteEntry { index: 0, .. })
    ));
    assert!(Pvtol::new(f64::INFINITY).is_err());
}

// ----------------------------------------------------------------------------------------------
// The non-minimum-phase system
// ----------------------------------------------------------------------------------------------

#[test]
fn non_minimum_phase_matches_sympy_and_has_unstable_zero_dynamics() -> Result<()> {
    let system = NonMinimumPhase::new()?;
    let entry = system_entry("non_minimum_phase");
    check_tables(&system, &entry)?;
    assert_eq!(entry["zero_dynamics"]["x1dot_on_y0"], "x1");
    for x in samples(system.signature().domain(), 16)? {
        let mixed = mixed_lie_derivatives(&system, &x, 0)?;
        assert_eq!(mixed[0][(0, 0)], 1.0, "L_g h = 1: relative degree 1");
    }
    // On y = 0 (x₂ = x₁) the feedback u* = −L_f h / L_g h keeps y = 0, and ẋ₁ = x₁.
    for s in [-0.9, -0.25, 0.4, 1.0] {
        let x = [s, s];
        let lie = lie_derivatives(&system, &x, 1)?;
        let lgh = mixed_lie_derivatives(&system, &x, 0)?[0][(0, 0)];
        let u = -lie[(1, 0)] / lgh;
        let f = eval_at(&Drift(&system), &x)?;
        let g = eval_at(&InputField::new(&system, 0)?, &x)?;
        let xdot = [f[0] + g[0] * u, f[1] + g[1] * u];
        assert_eq!(lie[(0, 0)], 0.0);
        assert!((xdot[1] - xdot[0]).abs() < 1e-15, "ẏ = 0");
        assert!((xdot[0] - s).abs() < 1e-15, "ẋ₁ = x₁ (zero at s = +1)");
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// Linear systems
// ----------------------------------------------------------------------------------------------

#[test]
fn linear_systems_match_sympy() -> Result<()> {
    let chain = LinearSystem::controllable_chain()?;
    let entry = system_entry("linear_controllable_chain");
    check_tables(&chain, &entry)?;
    assert_eq!(entry["controllability_rank"].as_u64(), Some(3));
    let unc = LinearSystem::uncontrollable()?;
    let entry = system_entry("linear_uncontrollable");
    check_tables(&unc, &entry)?;
    assert_eq!(entry["controllability_rank"].as_u64(), Some(1));
    Ok(())
}

#[test]
fn controllable_chain_known_answers() -> Result<()> {
    let chain = LinearSystem::controllable_chain()?;
    let sig = chain.signature();
    assert_eq!((sig.n(), sig.m(), sig.p()), (3, 2, 2));
    assert_eq!(sig.states(), ["x1", "x2", "x3"]);
    assert_eq!(sig.inputs(), ["u1", "u2"]);
    assert_eq!(chain.a().len(), 9);
    for x in samples(sig.domain(), 8)? {
        // rank D₁ = 2, rank D₂ = 3: Brunovský indices (2, 1).
        let ranks = [rank_of_d(&chain, &x, 1)?, rank_of_d(&chain, &x, 2)?];
        assert_eq!(ranks, [2, 3]);
        let increments = [ranks[0], ranks[1] - ranks[0]];
        let indices: Vec<usize> = (1..=2)
            .map(|i| increments.iter().filter(|&&r| r >= i).count())
            .collect();
        assert_eq!(indices, [2, 1]);
        // Relative degrees (2, 1) with decoupling matrix I.
        let mixed = mixed_lie_derivatives(&chain, &x, 1)?;
        assert_eq!((mixed[0][(0, 0)], mixed[0][(0, 1)]), (0.0, 0.0));
        let (a, _) = decoupling(&chain, &x, &[2, 1])?;
        assert_eq!(a, vec![vec![1.0, 0.0], vec![0.0, 1.0]]);
    }
    let report = accessibility(
        &chain,
        Algebra::Strong,
        &Sampling::default(),
        &RankPolicy::default(),
    )?;
    assert_eq!(report.rank, 3);
    Ok(())
}

#[test]
fn uncontrollable_known_answers() -> Result<()> {
    let unc = LinearSystem::uncontrollable()?;
    let sig = unc.signature();
    assert_eq!((sig.n(), sig.m(), sig.p()), (2, 1, 1));
    for x in samples(sig.domain(), 8)? {
        // ad_f g = −A b = (0, −1): D₂ = D₁ has dimension 1 < 2.
        let ad = ad_sequence(&unc, &x, 1)?;
        assert_eq!((ad[1][(0, 0)], ad[1][(1, 0)]), (0.0, -1.0));
        assert_eq!(rank_of_d(&unc, &x, 2)?, 1);
        // Relative degree 1 (CB = 1).
        assert_eq!(mixed_lie_derivatives(&unc, &x, 0)?[0][(0, 0)], 1.0);
    }
    let policy = RankPolicy::default();
    let strong = accessibility(&unc, Algebra::Strong, &Sampling::default(), &policy)?;
    assert_eq!(strong.rank, 1);
    assert!(!strong.accessible);
    // Lie{f, g} gains the drift direction A x where x₁ ≠ 0: accessible, not strongly.
    let weak = accessibility(&unc, Algebra::WithDrift, &Sampling::default(), &policy)?;
    assert_eq!(weak.rank, 2);
    Ok(())
}

#[test]
fn linear_system_validates_its_matrices() {
    let a = vec![0.0; 4];
    let b = vec![0.0, 1.0];
    let c = vec![1.0, 0.0];
    assert!(LinearSystem::new("ok", 2, 1, 1, a.clone(), b.clone(), c.clone(), 1.0).is_ok());
    assert!(matches!(
        LinearSystem::new("a", 2, 1, 1, vec![0.0; 3], b.clone(), c.clone(), 1.0),
        Err(LieError::DimensionMismatch {
            expected: 4,
            found: 3,
            ..
        })
    ));
    assert!(matches!(
        LinearSystem::new("b", 2, 2, 1, a.clone(), b.clone(), c.clone(), 1.0),
        Err(LieError::DimensionMismatch {
            expected: 4,
            found: 2,
            ..
        })
    ));
    assert!(matches!(
        LinearSystem::new("c", 2, 1, 2, a.clone(), b.clone(), c.clone(), 1.0),
        Err(LieError::DimensionMismatch {
            expected: 4,
            found: 2,
            ..
        })
    ));
    // Row-major entry (0, 1) of a 2 × 2 matrix is column-major entry 2.
    assert!(matches!(
        LinearSystem::new(
            "nan",
            2,
            1,
            1,
            vec![0.0, f64::NAN, 0.0, 0.0],
            b.clone(),
            c.clone(),
            1.0
        ),
        Err(LieError::NonFiniteEntry { index: 2, .. })
    ));
    assert!(matches!(
        LinearSystem::new("empty", 0, 1, 1, vec![], vec![], vec![], 1.0),
        Err(LieError::EmptyCount { .. })
    ));
    assert!(matches!(
        LinearSystem::new("box", 2, 1, 1, a, b, c, -1.0),
        Err(LieError::InvalidDomain { .. })
    ));
}

// ----------------------------------------------------------------------------------------------
// Ball and beam, flexible joint: the analysis values of the existing models
// ----------------------------------------------------------------------------------------------

#[test]
fn ball_beam_mixed_derivatives_match_sympy() -> Result<()> {
    let entry = reference()["ball_beam"].clone();
    let p = &entry["params"];
    let system = BallBeam::new(p["B"].as_f64().expect("B"), p["G"].as_f64().expect("G"))?;
    // SymPy: L_g L_f² h = 2 B x1 x4, L_g L_f³ h = 2 B x2 x4 − B G cos x3 (not −2 B x1 x4).
    assert_eq!(entry["claim_LgLf3h_is_minus_2Bx1x4"].as_bool(), Some(false));
    for (pi, point) in entry["points"]
        .as_array()
        .expect("points")
        .iter()
        .enumerate()
    {
        let x = floats(point);
        let mixed = mixed_lie_derivatives(&system, &x, 3)?;
        assert_eq!((mixed[0][(0, 0)], mixed[1][(0, 0)]), (0.0, 0.0));
        let want2 = entry["LgLf2h"][pi].as_f64().expect("value");
        let want3 = entry["LgLf3h"][pi].as_f64().expect("value");
        assert_close(&[mixed[2][(0, 0)]], &[want2], TOL, "L_g L_f² h");
        assert_close(&[mixed[3][(0, 0)]], &[want3], TOL, "L_g L_f³ h");
        let (b, g) = (system.b, system.gravity);
        assert_close(
            &[mixed[2][(0, 0)]],
            &[2.0 * b * x[0] * x[3]],
            1e-15,
            "2Bx1x4",
        );
        let closed = 2.0 * b * x[1] * x[3] - b * g * x[2].cos();
        assert_close(
            &[mixed[3][(0, 0)]],
            &[closed],
            1e-14,
            "L_g L_f³ h closed form",
        );
    }
    Ok(())
}

#[test]
fn flexible_joint_distributions_match_sympy() -> Result<()> {
    let entry = reference()["flexible_joint"].clone();
    let p = &entry["params"];
    let get = |k: &str| p[k].as_f64().expect("param");
    let system = FlexibleJoint::new(get("mgl"), get("I"), get("J"), get("k"))?;
    assert_eq!(entry["LgLf3h_equals_k_over_IJ"].as_bool(), Some(true));
    for (pi, point) in entry["points"]
        .as_array()
        .expect("points")
        .iter()
        .enumerate()
    {
        let x = floats(point);
        let dims: Vec<usize> = (1..=4)
            .map(|j| rank_of_d(&system, &x, j))
            .collect::<Result<_>>()?;
        let want: Vec<usize> = floats(&entry["dims_D"][pi])
            .iter()
            .map(|&d| d as usize)
            .collect();
        assert_eq!(dims, want);
        assert_eq!(dims, [1, 2, 3, 4]);
        let mixed = mixed_lie_derivatives(&system, &x, 3)?;
        let want3 = entry["LgLf3h"][pi].as_f64().expect("value");
        assert_close(&[mixed[3][(0, 0)]], &[want3], TOL, "L_g L_f³ h");
        assert_close(&[mixed[3][(0, 0)]], &[2.5 / (0.8 * 0.4)], 1e-15, "k/(I J)");
    }
    Ok(())
}
