//! The integrators against closed-form solutions: the harmonic oscillator q = cos ωt and a
//! linear system x(t) = V e^{Λt} V⁻¹ x₀ built from chosen eigenvectors and eigenvalues, with
//! the observed order of convergence; events and early stops.

#![expect(clippy::expect_used, reason = "a test fails loudly on a broken setup")]

use lieflow_core::Scalar;
use lieflow_sim::{
    Dynamics, Guard, LinearOde, Method, Settings, SimError, Singularity, Termination, simulate,
};
use nalgebra::{DMatrix, DVector};

const OMEGA: f64 = 2.0;

/// The error at t = 2 of the oscillator q̈ = −ω² q, q(0) = 1, q̇(0) = 0 after `steps` equal
/// steps: |x(2) − (cos 2ω, −ω sin 2ω)|∞.
fn oscillator_error(method: Method, steps: usize) -> f64 {
    let ode = LinearOde::harmonic_oscillator(OMEGA).expect("ode");
    let settings = Settings::fixed(method, 2.0 / steps as f64).expect("settings");
    let sim = simulate(&ode, &[1.0, 0.0], 0.0, 2.0, &settings, &[]).expect("run");
    assert!(sim.report.completed(), "{}", sim.report);
    let (t, x) = sim.trajectory.last().expect("a point");
    assert_eq!(t, 2.0);
    let exact = [(OMEGA * 2.0).cos(), -OMEGA * (OMEGA * 2.0).sin()];
    (x[0] - exact[0]).abs().max((x[1] - exact[1]).abs())
}

/// The observed orders log₂(e(h)/e(h/2)) for h = 2/20, 2/40, 2/80, 2/160.
fn observed_orders(method: Method) -> Vec<f64> {
    let errors: Vec<f64> = [20, 40, 80, 160]
        .iter()
        .map(|&n| oscillator_error(method, n))
        .collect();
    println!("{}: errors {errors:?}", method.name());
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn observed_orders_of_convergence_are_the_methods_orders() {
    for method in [Method::Rk4, Method::Dopri5, Method::Rosenbrock23] {
        let orders = observed_orders(method);
        println!("{}: observed orders {orders:.3?}", method.name());
        let p = f64::from(method.order());
        let finest = orders[orders.len() - 1];
        assert!(
            (finest - p).abs() < 0.15,
            "{}: observed order {finest:.3} vs {p}",
            method.name()
        );
    }
}

#[test]
fn adaptive_dopri5_meets_its_tolerance_on_the_oscillator_with_dense_output() {
    let ode = LinearOde::harmonic_oscillator(OMEGA).expect("ode");
    let settings = Settings::dopri5(1e-10, 1e-12)
        .and_then(|s| s.with_output_every(0.05))
        .expect("settings");
    let sim = simulate(&ode, &[1.0, 0.0], 0.0, 10.0, &settings, &[]).expect("run");
    assert!(sim.report.completed());
    // 201 grid points, all but the step ends from the order-4 interpolant.
    assert_eq!(sim.trajectory.len(), 201);
    let mut worst = 0.0f64;
    for (t, row) in sim.trajectory.times.iter().zip(&sim.trajectory.rows) {
        worst = worst.max((row[0] - (OMEGA * t).cos()).abs());
        worst = worst.max((row[1] + OMEGA * (OMEGA * t).sin()).abs());
    }
    println!("{}\nmax dense-output error {worst:.3e}", sim.report);
    assert!(worst < 1e-8, "max error {worst:.3e}");
    assert!(sim.report.accepted_steps < 1000);
}

/// A = V Λ V⁻¹ with V = [[1, 1, 0], [0, 1, 1], [1, 0, 1]] and Λ = diag(λ): the exact
/// solution is x(t) = V e^{Λt} V⁻¹ x₀.
fn eigen_system(lambda: [f64; 3]) -> (LinearOde, impl Fn(f64, &[f64]) -> Vec<f64>) {
    let v = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0]);
    let v_inv = v.clone().try_inverse().expect("V is invertible (det 2)");
    let a = &v * DMatrix::from_diagonal(&DVector::from_row_slice(&lambda)) * &v_inv;
    let rows: Vec<f64> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| a[(i, j)])
        .collect();
    let exact = move |t: f64, x0: &[f64]| {
        let e = DMatrix::from_diagonal(&DVector::from_iterator(
            3,
            lambda.iter().map(|l| (l * t).exp()),
        ));
        (&v * e * &v_inv * DVector::from_row_slice(x0))
            .as_slice()
            .to_vec()
    };
    (LinearOde::new(3, rows).expect("ode"), exact)
}

#[test]
fn adaptive_methods_match_the_matrix_exponential() {
    let (ode, exact) = eigen_system([-1.0, -0.3, -2.5]);
    let x0 = [1.0, -2.0, 0.5];
    for (settings, bound) in [
        (Settings::dopri5(1e-10, 1e-12), 1e-8),
        (Settings::adaptive(Method::Rosenbrock23, 1e-7, 1e-9), 1e-5),
    ] {
        let settings = settings.expect("settings");
        let sim = simulate(&ode, &x0, 0.0, 5.0, &settings, &[]).expect("run");
        assert!(sim.report.completed());
        let mut worst = 0.0f64;
        for (t, row) in sim.trajectory.times.iter().zip(&sim.trajectory.rows) {
            let want = exact(*t, &x0);
            for i in 0..3 {
                worst = worst.max((row[i] - want[i]).abs());
            }
        }
        println!("{}\n  max error {worst:.3e}", sim.report);
        assert!(worst < bound, "{}: {worst:.3e}", sim.report.method);
    }
}

#[test]
fn rosenbrock_handles_a_stiff_system_that_limits_dopri5_by_stability() {
    // Eigenvalues −1, −10, −10⁴: the explicit method's step is bounded by |hλ| ≲ 3.3.
    let (ode, exact) = eigen_system([-1.0, -10.0, -1.0e4]);
    let x0 = [1.0, 1.0, 1.0];
    let run = |settings: Settings| simulate(&ode, &x0, 0.0, 10.0, &settings, &[]).expect("run");
    let stiff = run(Settings::adaptive(Method::Rosenbrock23, 1e-6, 1e-9).expect("settings"));
    let explicit = run(Settings::dopri5(1e-6, 1e-9).expect("settings"));
    println!("{}\n{}", stiff.report, explicit.report);
    assert!(stiff.report.completed() && explicit.report.completed());
    for sim in [&stiff, &explicit] {
        let (t, x) = sim.trajectory.last().expect("end");
        let want = exact(t, &x0);
        for i in 0..3 {
            assert!(
                (x[i] - want[i]).abs() < 1e-5,
                "{}: {x:?} vs {want:?}",
                sim.report.method
            );
        }
    }
    assert!(
        stiff.report.accepted_steps * 20 < explicit.report.accepted_steps,
        "{} vs {} steps",
        stiff.report.accepted_steps,
        explicit.report.accepted_steps
    );
}

#[test]
fn a_guard_is_located_on_the_dense_output() {
    // q = cos 2t first reaches 0 at t = π/4.
    let ode = LinearOde::harmonic_oscillator(OMEGA).expect("ode");
    let guard = Guard::new("q", 0.0, |_, x| x[0]).expect("guard");
    let settings = Settings::dopri5(1e-10, 1e-12).expect("settings");
    let sim = simulate(&ode, &[1.0, 0.0], 0.0, 5.0, &settings, &[guard]).expect("run");
    let Termination::Guard { t, name, .. } = &sim.report.termination else {
        panic!("{}", sim.report);
    };
    assert_eq!(name, "q");
    assert!((t - std::f64::consts::FRAC_PI_4).abs() < 1e-9, "t = {t}");
    assert_eq!(sim.trajectory.last().map(|(t, _)| t), Some(*t));
}

/// ẋ = x², x(0) = 1: x = 1/(1 − t) blows up at t = 1.
struct BlowUp;

impl Dynamics for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x".into()]
    }
    fn rate<S: Scalar>(&self, _t: S, x: &[S], dx: &mut [S]) -> Result<(), Singularity> {
        dx[0] = x[0] * x[0];
        Ok(())
    }
}

#[test]
fn a_finite_time_blow_up_stops_cleanly_without_nan() {
    // The adaptive method closes in on t = 1 until the step-size floor; the fixed-step one
    // may step across the pole, but stops where the state overflows.
    for (settings, window) in [
        (Settings::dopri5(1e-8, 1e-10).expect("settings"), 1e-6),
        (Settings::fixed(Method::Rk4, 0.01).expect("settings"), 0.1),
    ] {
        let sim = simulate(&BlowUp, &[1.0], 0.0, 2.0, &settings, &[]).expect("run");
        println!("{}", sim.report);
        assert!(!sim.report.completed());
        assert!(sim.trajectory.rows.iter().flatten().all(|v| v.is_finite()));
        assert!(
            (sim.report.t_reached - 1.0).abs() < window,
            "{}",
            sim.report
        );
    }
}

/// ẋ = 1 with a "controller" that is singular for x ≥ 1/2.
struct SingularBeyondHalf;

impl Dynamics for SingularBeyondHalf {
    fn dim(&self) -> usize {
        1
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x".into()]
    }
    fn rate<S: Scalar>(&self, _t: S, x: &[S], dx: &mut [S]) -> Result<(), Singularity> {
        if x[0].re() >= 0.5 {
            return Err(Singularity::new("x >= 1/2"));
        }
        dx[0] = S::one();
        Ok(())
    }
}

#[test]
fn a_singular_controller_ends_the_run_with_its_reason() {
    let settings = Settings::dopri5(1e-8, 1e-10)
        .and_then(|s| s.with_min_step(1e-9))
        .expect("settings");
    let sim = simulate(&SingularBeyondHalf, &[0.0], 0.0, 1.0, &settings, &[]).expect("run");
    println!("{}", sim.report);
    let Termination::SingularController { what, t, .. } = &sim.report.termination else {
        panic!("{}", sim.report);
    };
    assert_eq!(what, "x >= 1/2");
    assert!((t - 0.5).abs() < 1e-8, "t = {t}");
    // Started on the singular set: a stop at t = 0.
    let sim = simulate(&SingularBeyondHalf, &[0.7], 0.0, 1.0, &settings, &[]).expect("run");
    assert!(matches!(
        sim.report.termination,
        Termination::SingularController { t: 0.0, .. }
    ));
}

#[test]
fn invalid_input_gives_typed_errors() {
    let ode = LinearOde::harmonic_oscillator(OMEGA).expect("ode");
    let ok = Settings::dopri5(1e-6, 1e-9).expect("settings");
    assert!(matches!(
        simulate(&ode, &[1.0], 0.0, 1.0, &ok, &[]),
        Err(SimError::DimensionMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    assert!(matches!(
        simulate(&ode, &[f64::NAN, 0.0], 0.0, 1.0, &ok, &[]),
        Err(SimError::NonFiniteInitialState { index: 0, .. })
    ));
    assert!(matches!(
        simulate(&ode, &[1.0, 0.0], 1.0, 0.0, &ok, &[]),
        Err(SimError::InvalidSetting { .. })
    ));
    assert!(Settings::dopri5(0.0, 1e-9).is_err());
    assert!(Settings::dopri5(1e-6, -1.0).is_err());
    assert!(Settings::adaptive(Method::Rk4, 1e-6, 1e-9).is_err());
    assert!(Settings::fixed(Method::Rk4, f64::INFINITY).is_err());
    assert!(ok.with_output_every(0.0).is_err());
}
