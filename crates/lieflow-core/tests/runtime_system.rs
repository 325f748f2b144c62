//! The runtime form of a system: recording, guards and recording again, compositions, input
//! checks, orders beyond any compile-time cap, and sharing between threads. Values are checked
//! against closed forms.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly on a broken fixture"
)]

use std::sync::Arc;

use lieflow_core::graph::{Builder, Fun, Id};
use lieflow_core::{
    CompiledWords, ControlAffine, Domain, LieError, LieWord, RecordedFamily, Result, Scalar,
    Signature, System, SystemFields,
};

fn signature(
    name: &str,
    states: &[&str],
    inputs: &[&str],
    outputs: &[&str],
    lo: f64,
    hi: f64,
) -> Signature {
    let n = states.len();
    Signature::new(
        name,
        states,
        inputs,
        outputs,
        Domain::new(vec![lo; n], vec![hi; n]).expect("a valid box"),
    )
    .expect("distinct names")
}

/// ẋ = x² where x > 0, ẋ = −x elsewhere (a branch on the value), g = 1, y = x.
struct Branching(Signature);

impl ControlAffine for Branching {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = if x[0] > S::zero() { x[0] * x[0] } else { -x[0] };
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g[0] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
    }
}

/// The factorial k!.
fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

#[test]
fn a_branching_model_is_recorded_again_on_the_other_side_of_its_guard() -> Result<()> {
    // Recorded at the centre of [−1, 2], 0.5: the branch x².
    let system = System::record(Branching(signature(
        "branch",
        &["x"],
        &["u"],
        &["y"],
        -1.0,
        2.0,
    )))?;
    assert_eq!(system.graph().guards().len(), 1);
    // ẋ = x²: x(t) = x₀/(1 − x₀t), L_f^k x = k!·x₀^(k+1).
    let lie = system.lie_derivatives(&[0.3], 6)?;
    for k in 0..=6 {
        let want = factorial(k) * 0.3f64.powi(k as i32 + 1);
        assert!((lie[(k, 0)] - want).abs() <= 1e-14 * want.abs(), "k = {k}");
    }
    // ẋ = −x on the other side: L_f^k x = (−1)^k x₀.
    let lie = system.lie_derivatives(&[-0.4], 6)?;
    for k in 0..=6 {
        let want = (-1.0f64).powi(k as i32) * -0.4;
        assert!((lie[(k, 0)] - want).abs() <= 1e-15, "k = {k}");
    }
    Ok(())
}

#[test]
fn a_snapshot_holds_only_on_its_recorded_side() -> Result<()> {
    let model = Branching(signature("branch", &["x"], &["u"], &["y"], -1.0, 2.0));
    let snapshot = System::snapshot(&model)?;
    assert!(snapshot.lie_derivatives(&[0.3], 2).is_ok());
    assert!(matches!(
        snapshot.lie_derivatives(&[-0.4], 2),
        Err(LieError::OutsideRecording { .. })
    ));
    Ok(())
}

/// ẋ = −x, y = (ln x, x²): along the flow x(t) = x₀e^(−t), y = (ln x₀ − t, x₀²e^(−2t)).
struct Decay(Signature);

impl ControlAffine for Decay {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = -x[0];
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g[0] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0].ln();
        y[1] = x[0] * x[0];
    }
}

fn decay() -> Signature {
    signature("decay", &["x"], &["u"], &["ln x", "x^2"], 0.5, 2.0)
}

#[test]
fn orders_are_not_capped() -> Result<()> {
    // Through 60 orders (the old Taylor path stopped at 31): L_f y₁ = −1, L_f^k y₁ = 0 for
    // k ≥ 2 (the series of ln), and L_f^k y₂ = (−2)^k x₀².
    let system = System::record(Decay(decay()))?;
    let x0 = 1.3f64;
    let lie = system.lie_derivatives(&[x0], 60)?;
    assert!((lie[(0, 0)] - x0.ln()).abs() < 1e-15);
    assert!((lie[(1, 0)] + 1.0).abs() < 1e-14);
    for k in 2..=60 {
        assert!(lie[(k, 0)].abs() <= 1e-12, "k = {k}: {}", lie[(k, 0)]);
        let want = (-2.0f64).powi(k as i32) * x0 * x0;
        assert!((lie[(k, 1)] - want).abs() <= 1e-13 * want.abs(), "k = {k}");
    }
    // L_g L_f^k y₁ = d/dx (L_f^k y₁) = 1/x at k = 0 and 0 after, and
    // L_g L_f^k y₂ = (−2)^k·2x₀.
    let mixed = system.mixed_lie_derivatives(&[x0], 40)?;
    assert!((mixed[0][(0, 0)] - 1.0 / x0).abs() < 1e-15);
    assert!(mixed[1][(0, 0)].abs() < 1e-14);
    for (k, table) in mixed.iter().enumerate() {
        let want = (-2.0f64).powi(k as i32) * 2.0 * x0;
        assert!(
            (table[(1, 0)] - want).abs() <= 1e-13 * want.abs(),
            "k = {k}"
        );
    }
    Ok(())
}

#[test]
fn bad_points_are_errors() -> Result<()> {
    let system = System::record(Decay(decay()))?;
    assert!(matches!(
        system.lie_derivatives(&[1.0, 2.0], 2),
        Err(LieError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        system.lie_derivatives(&[f64::NAN], 2),
        Err(LieError::NonFinitePoint { .. })
    ));
    // ln of a negative number: the output is not finite there.
    assert!(matches!(
        system.mixed_lie_derivatives(&[-1.0], 2),
        Err(LieError::NonFinite { .. })
    ));
    Ok(())
}

#[test]
fn a_graph_with_bad_nodes_is_refused() {
    let mut b = Builder::new(1, 0);
    let x = b.input(0);
    let graph = Arc::new(b.finish());
    let sig = signature("one", &["x"], &["u"], &["y"], -1.0, 1.0);
    let built = System::from_graph(
        sig.clone(),
        Arc::clone(&graph),
        vec![x],
        vec![x],
        vec![Id(7)],
        vec![],
    );
    assert!(matches!(built, Err(LieError::IndexOutOfRange { .. })));
    let built = System::from_graph(sig, graph, vec![x], vec![], vec![x], vec![]);
    assert!(matches!(built, Err(LieError::DimensionMismatch { .. })));
}

#[test]
fn a_feedback_through_a_solve_node_composes_into_a_system() -> Result<()> {
    // ẋ₁ = x₂, ẋ₂ = (1 + x₁²) u, y = x₁; the feedback u = v/(1 + x₁²) as a solve node gives
    // the double integrator: f̃ = (x₂, 0), g̃ = (0, 1).
    let mut b = Builder::new(2, 0);
    let (x1, x2) = (b.input(0), b.input(1));
    let (zero, one) = (b.constant(0.0), b.constant(1.0));
    let square = b.mul(x1, x1);
    let a = b.add(one, square);
    let graph = Arc::new(b.finish());
    let sig = signature("plant", &["x1", "x2"], &["u"], &["y"], -1.0, 1.0);
    let plant = System::from_graph(
        sig.clone(),
        graph,
        vec![x2, zero],
        vec![zero, a],
        vec![x1],
        vec![],
    )?;
    let (closed, beta) = plant.compose(sig, 2, |b, sys| {
        let g = sys.input_nodes().to_vec();
        let one = b.constant(1.0);
        let beta = b.solve(1, &[g[1]], &[one]).expect("sizes")[0];
        let g_new = vec![b.mul(g[0], beta), b.mul(g[1], beta)];
        Ok((
            sys.drift_nodes().to_vec(),
            g_new,
            sys.output_nodes().to_vec(),
            beta,
        ))
    })?;
    for x in [[0.3, -0.2], [-0.9, 0.5]] {
        let (_, g, _) = closed.fields_at(&x)?;
        assert!((g[(1, 0)] - 1.0).abs() < 1e-15 && g[(0, 0)] == 0.0);
        let b = closed.eval_nodes(&x, &[beta])?;
        assert!((b[0] - 1.0 / (1.0 + x[0] * x[0])).abs() < 1e-15);
        // y'' = v: L_g L_f y = 1, and the graph's derivative goes through the solve.
        let mixed = closed.mixed_lie_derivatives(&x, 1)?;
        assert!((mixed[1][(0, 0)] - 1.0).abs() < 1e-15);
    }
    Ok(())
}

/// A system that holds everywhere is evaluated without reading its point, so its fields
/// record as a family without a value read: Lie words of them compile into one program.
#[test]
fn the_fields_of_a_system_record_as_a_family_that_compiles() -> Result<()> {
    let system = System::record(Decay(decay()))?;
    assert!(system.holds_everywhere());
    let family = RecordedFamily::record(&SystemFields(&system), &[1.3])?;
    assert!(family.holds_everywhere());
    let word = LieWord::bracket(LieWord::Generator(0), LieWord::Generator(1));
    let columns = CompiledWords::new(SystemFields(&system), &[word], &[1.3])?;
    assert!(columns.is_compiled());
    // f = −x, g = 1: [f, g] = Dg·f − Df·g = 0 − (−1)·1 = 1.
    assert_eq!(columns.eval(&[0.7, 1.9])?, [1.0, 1.0]);
    Ok(())
}

#[test]
fn parameters_change_without_recording_again() -> Result<()> {
    // ẋ = −p x, y = sin x: L_f y = −p x cos x.
    let mut b = Builder::new(1, 1);
    let (x, p) = (b.input(0), b.param(0));
    let px = b.mul(p, x);
    let f = b.neg(px);
    let one = b.constant(1.0);
    let y = b.unary(Fun::Sin, x);
    let sig = signature("decay", &["x"], &["u"], &["y"], -1.0, 1.0);
    let system = System::from_graph(
        sig,
        Arc::new(b.finish()),
        vec![f],
        vec![one],
        vec![y],
        vec![2.0],
    )?;
    let other = system.with_params(vec![3.0])?;
    for (s, p) in [(&system, 2.0), (&other, 3.0)] {
        let lie = s.lie_derivatives(&[0.4], 1)?;
        assert!((lie[(1, 0)] + p * 0.4 * 0.4f64.cos()).abs() < 1e-15);
    }
    assert!(matches!(
        system.with_params(vec![f64::INFINITY]),
        Err(LieError::NonFiniteEntry { .. })
    ));
    Ok(())
}

#[test]
fn a_system_is_shared_between_threads() -> Result<()> {
    fn shareable<T: Send + Sync + 'static>(_: &T) {}
    let system = Arc::new(System::record(Decay(decay()))?);
    shareable(&*system);
    let here = system.lie_derivatives(&[1.1], 8)?;
    let there = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2)
            .map(|_| {
                let system = Arc::clone(&system);
                s.spawn(move || system.lie_derivatives(&[1.1], 8))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("the thread finishes"))
            .collect::<Vec<_>>()
    });
    for t in there {
        assert_eq!(t?, here);
    }
    Ok(())
}
