//! The robot's look-ahead control of section 4.4 — full dynamics (28), computed torque (29),
//! decoupling (47) — against the closed-form internal motion derived in docs/simulation.md:
//! with P_r moving at ẏ = (sε, 0),
//!
//! φ̇ = −(sε/L) sin φ,  so  tan(φ(t)/2) = tan(φ₀/2) e^{−sεt/L},
//! θ₁ + θ₂ = σ₀ + sεt/cb + (2L/cb) ln(cos(φ₀/2) / cos(φ(t)/2)),  θ₁ − θ₂ = φ/c.

#![expect(clippy::expect_used, reason = "a test fails loudly on a broken setup")]

use lieflow_models::RobotParams;
use lieflow_sim::{Direction, LookAheadScenario, Simulation, look_ahead_run};

/// The heading and the wheel angles of the internal motion, written out here from the
/// derivation (independently of the crate's own copy).
fn closed_form(p: &RobotParams, s_eps: f64, phi0: f64, t: f64) -> (f64, f64, f64) {
    let (l, cb, c) = (p.look_ahead, p.r / 2.0, p.r / (2.0 * p.b));
    let phi = 2.0 * ((phi0 / 2.0).tan() * (-s_eps * t / l).exp()).atan();
    let sum = s_eps * t / cb + 2.0 * l / cb * ((phi0 / 2.0).cos() / (phi / 2.0).cos()).ln();
    let diff = phi / c;
    (phi, (sum + diff) / 2.0, (sum - diff) / 2.0)
}

fn run(direction: Direction, phi0: f64) -> (LookAheadScenario, Simulation) {
    let mut scenario = LookAheadScenario::new(direction).expect("scenario");
    scenario.initial_heading = phi0;
    let sim = look_ahead_run(&scenario).expect("run");
    println!("{}", sim.report);
    assert!(sim.report.completed(), "{}", sim.report);
    (scenario, sim)
}

/// The largest deviation of (φ, θ₁, θ₂) from the closed form over the trajectory, and the
/// largest tracking error |y_d − y|.
fn deviations(scenario: &LookAheadScenario, sim: &Simulation) -> (f64, f64, f64) {
    let tr = &sim.trajectory;
    let s_eps = scenario.direction.sign() * scenario.speed;
    let phi = tr.column("phi").expect("phi");
    let (e1, e2) = (
        tr.column("e:xr1").expect("e1"),
        tr.column("e:xr2").expect("e2"),
    );
    let (mut heading, mut wheels, mut tracking) = (0.0f64, 0.0f64, 0.0f64);
    for (k, &t) in tr.times.iter().enumerate() {
        let (phi_c, th1, th2) = closed_form(&scenario.params, s_eps, scenario.initial_heading, t);
        let x = tr.state(k).expect("state");
        heading = heading.max((phi[k] - phi_c).abs());
        wheels = wheels.max((x[2] - th1).abs()).max((x[3] - th2).abs());
        tracking = tracking.max(e1[k].abs()).max(e2[k].abs());
    }
    (heading, wheels, tracking)
}

#[test]
fn forward_the_heading_error_decays_as_the_closed_form() {
    let (scenario, sim) = run(Direction::Forward, 0.5);
    let phi = sim.trajectory.column("phi").expect("phi");
    // tan(φ/2) shrinks by e^{−εT/L} = e^{−6}: φ(30) ≈ 2 atan(tan(0.25) e^{−6}) = 1.27e-3.
    assert!(phi.windows(2).all(|w| w[1] < w[0]), "monotone decay");
    let end = phi[phi.len() - 1];
    assert!((end - 1.2659e-3).abs() < 1e-6, "φ(30) = {end}");
    let (heading, wheels, tracking) = deviations(&scenario, &sim);
    println!("forward: |φ − φ*| ≤ {heading:.2e}, |θ − θ*| ≤ {wheels:.2e}, |e| ≤ {tracking:.2e}");
    assert!(heading < 1e-7 && wheels < 1e-6 && tracking < 1e-8);
}

#[test]
fn backward_the_heading_error_grows_until_the_robot_turns_around() {
    let (scenario, sim) = run(Direction::Backward, 0.1);
    let phi = sim.trajectory.column("phi").expect("phi");
    assert!(phi.windows(2).all(|w| w[1] > w[0]), "monotone growth");
    // tan(φ/2) grows by e^{6}: φ(30) = 2 atan(tan(0.05) e^{6}) = 3.04261, past π/2: turned around.
    let end = phi[phi.len() - 1];
    assert!((end - 3.04261).abs() < 1e-5, "φ(30) = {end}");
    let (heading, wheels, tracking) = deviations(&scenario, &sim);
    println!("backward: |φ − φ*| ≤ {heading:.2e}, |θ − θ*| ≤ {wheels:.2e}, |e| ≤ {tracking:.2e}");
    assert!(heading < 1e-7 && wheels < 1e-6 && tracking < 1e-8);
}

#[test]
fn an_initial_offset_decays_at_the_rate_of_the_poles() {
    // ë + 5 ė + 6 e = 0 (poles −2, −3), e(0) = −δ, ė(0) = 0: e(t) = −δ (3 e^{−2t} − 2 e^{−3t}).
    let mut scenario = LookAheadScenario::new(Direction::Forward).expect("scenario");
    scenario.initial_offset = [0.2, -0.1];
    scenario.duration = 6.0;
    let sim = look_ahead_run(&scenario).expect("run");
    assert!(sim.report.completed(), "{}", sim.report);
    let tr = &sim.trajectory;
    let e = [
        tr.column("e:xr1").expect("e1"),
        tr.column("e:xr2").expect("e2"),
    ];
    let mut worst = 0.0f64;
    for (k, &t) in tr.times.iter().enumerate() {
        for (ei, &delta) in e.iter().zip(&scenario.initial_offset) {
            let want = -delta * (3.0 * (-2.0 * t).exp() - 2.0 * (-3.0 * t).exp());
            worst = worst.max((ei[k] - want).abs());
        }
    }
    println!("{}\n|e − e*| ≤ {worst:.2e}", sim.report);
    assert!(worst < 1e-8, "{worst:.2e}");
}
