//! The robot's centre point under the dynamic compensator of section 4.2 (lieflow's dynamic
//! extension of (30): one integrator, y⁽³⁾ = v) on a circle and a figure eight: the tracking
//! error follows the closed form of e⁽³⁾ + 9 ë + 26 ė + 24 e = 0 (poles −2, −3, −4); runs stop
//! cleanly, with a report, at the compensator's singular set.

#![expect(clippy::expect_used, reason = "a test fails loudly on a broken setup")]

use lieflow_sim::{
    CenterPath, CenterScenario, CenterStart, Simulation, Termination, center_point_run,
};

/// e(t) = −δ Σⱼ cⱼ e^{pⱼt} with e(0) = −δ, ė(0) = ë(0) = 0, poles (−2, −3, −4): the
/// Vandermonde system gives (c₁, c₂, c₃) = (6, −8, 3).
fn error_closed_form(delta: f64, t: f64) -> f64 {
    -delta * (6.0 * (-2.0 * t).exp() - 8.0 * (-3.0 * t).exp() + 3.0 * (-4.0 * t).exp())
}

fn check_tracking(scenario: &CenterScenario, sim: &Simulation) -> f64 {
    let tr = &sim.trajectory;
    let e = [
        tr.column("e:x1").expect("e1"),
        tr.column("e:x2").expect("e2"),
    ];
    let mut worst = 0.0f64;
    for (k, &t) in tr.times.iter().enumerate() {
        for (ei, &delta) in e.iter().zip(&scenario.initial_offset) {
            worst = worst.max((ei[k] - error_closed_form(delta, t)).abs());
        }
    }
    worst
}

#[test]
fn circle_tracking_error_decays_at_the_poles_rate_until_the_singular_set() {
    // Counter-clockwise from the angle −π + 0.4 (heading −π/2 + 0.4): the heading turns at
    // ω = 0.3 rad/s towards π/2, where the pivot cb cos φ of (36) vanishes.
    let path = CenterPath::Circle {
        radius: 1.0,
        angular_speed: 0.3,
        phase: -std::f64::consts::PI + 0.4,
    };
    let scenario = CenterScenario::new(path).expect("scenario");
    let sim = center_point_run(&scenario).expect("run");
    println!("{}", sim.report);
    let worst = check_tracking(&scenario, &sim);
    println!("|e − e*| ≤ {worst:.2e}");
    assert!(worst < 1e-6, "{worst:.2e}");
    // The error is below 1e-4 of its start by t = 6 s (the slowest mode e^{−2t}).
    let e1 = sim.trajectory.column("e:x1").expect("e1");
    let k6 = sim
        .trajectory
        .times
        .iter()
        .position(|&t| t >= 6.0)
        .expect("t = 6");
    assert!(e1[k6].abs() < 1e-4 * 0.1, "e1(6) = {}", e1[k6]);
    // The run ends at |cos φ| = 0.05 (φ = π/2 − 0.05, reached at t ≈ (π − 0.45)/0.3 ≈ 8.97).
    match &sim.report.termination {
        Termination::Guard {
            name, t, margin, ..
        } => {
            assert!(name.contains("cos phi"), "{name}");
            assert!((margin - 0.05).abs() < 1e-9);
            assert!(
                (t - (std::f64::consts::PI - 0.4 - 0.05f64.asin()) / 0.3).abs() < 1e-3,
                "t = {t}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn figure_eight_tracking_error_decays_at_the_poles_rate() {
    // Through the crossing of the eight, from ωt = −π/2 + 0.4 to just before ωt = π/2.
    let path = CenterPath::FigureEight {
        size: 1.0,
        angular_speed: 0.3,
        phase: -std::f64::consts::FRAC_PI_2 + 0.4,
    };
    let mut scenario = CenterScenario::new(path).expect("scenario");
    scenario.duration = 8.0;
    let sim = center_point_run(&scenario).expect("run");
    println!("{}", sim.report);
    assert!(sim.report.completed(), "{}", sim.report);
    let worst = check_tracking(&scenario, &sim);
    println!("|e − e*| ≤ {worst:.2e}");
    assert!(worst < 1e-6, "{worst:.2e}");
}

#[test]
fn a_start_at_rest_stops_at_once_with_a_report() {
    let path = CenterPath::Circle {
        radius: 1.0,
        angular_speed: 0.3,
        phase: -std::f64::consts::FRAC_PI_2,
    };
    let mut scenario = CenterScenario::new(path).expect("scenario");
    scenario.start = CenterStart::AtRest;
    let sim = center_point_run(&scenario).expect("run");
    println!("{}", sim.report);
    let json = serde_json::to_string(&sim.report).expect("serializable");
    assert!(json.contains("forward speed"), "{json}");
    match &sim.report.termination {
        Termination::Guard {
            name, t, margin, ..
        } => {
            assert!(name.contains("forward speed"));
            assert_eq!((*t, *margin), (0.0, 0.0));
        }
        other => panic!("{other:?}"),
    }
    // Without the guard, the compensator itself is singular there: det = −2c²b(η₁+η₂)/cos φ = 0.
    scenario.min_speed = -1.0;
    let sim = center_point_run(&scenario).expect("run");
    println!("{}", sim.report);
    assert!(
        matches!(
            sim.report.termination,
            Termination::SingularController { t: 0.0, .. }
        ),
        "{}",
        sim.report
    );
    assert!(sim.trajectory.rows.iter().flatten().all(|v| v.is_finite()));
}
