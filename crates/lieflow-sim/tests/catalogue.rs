//! Feedback linearization of catalogue systems verified in simulation: under the static
//! feedback u = A⁻¹(v − b) (flexible joint, r = 4; linear chain, r = (2, 1)) and under the
//! dynamic compensator of the unicycle (one integrator, r = (2, 2)), with the outer loop's
//! gains set to zero, v = y_d^(r), so that yᵢ^(rᵢ) = vᵢ makes y(t) the rᵢ-fold integral of
//! y_d^(rᵢ): a closed form in t, compared along the whole trajectory.

#![expect(clippy::expect_used, reason = "a test fails loudly on a broken setup")]

use lieflow_analysis::{AnalysisConfig, dynamic_extension};
use lieflow_models::{FlexibleJoint, LinearSystem, Unicycle};
use lieflow_sim::{Cosines, Settings, Simulation, Tracking, simulate};

fn settings() -> Settings {
    Settings::dopri5(1e-10, 1e-12)
        .and_then(|s| s.with_output_every(0.1))
        .expect("settings")
}

/// The largest |y(t) − y*(t)| over the trajectory, for the outputs named `outputs`.
fn worst(sim: &Simulation, outputs: &[&str], exact: impl Fn(usize, f64) -> f64) -> f64 {
    let mut worst = 0.0f64;
    for (i, name) in outputs.iter().enumerate() {
        let y = sim.trajectory.column(&format!("y:{name}")).expect("output");
        for (k, &t) in sim.trajectory.times.iter().enumerate() {
            worst = worst.max((y[k] - exact(i, t)).abs());
        }
    }
    worst
}

#[test]
fn flexible_joint_static_feedback_gives_y4_equal_v() {
    // x(0) = 0, so y, ẏ, ÿ, y⃛ start at 0; v = y_d⁽⁴⁾ = a ω⁴ cos ωt, hence
    // y(t) = a (cos ωt − 1 + ω² t² / 2).
    let joint = FlexibleJoint::new(2.0, 1.0, 0.5, 10.0).expect("model");
    let (a, w) = (0.3, 1.5);
    let reference = Cosines::new(vec![a], vec![w]).expect("reference");
    let tracking = Tracking::new(&joint, &[4], reference, &[vec![0.0; 4]]).expect("loop");
    let sim = simulate(&tracking, &[0.0; 4], 0.0, 3.0, &settings(), &[]).expect("run");
    println!("{}", sim.report);
    assert!(sim.report.completed());
    let err = worst(&sim, &["q1"], |_, t| {
        a * ((w * t).cos() - 1.0 + w * w * t * t / 2.0)
    });
    println!("flexible joint: |y − y*| ≤ {err:.2e}");
    assert!(err < 1e-8, "{err:.2e}");
}

#[test]
fn linear_chain_static_feedback_gives_y_r_equal_v() {
    // y₁ = x₁ (r = 2), y₂ = x₃ (r = 1); v = (y_d,1″, y_d,2′):
    // y₁ = x₁(0) + x₂(0) t + a₁ (cos ω₁t − 1),  y₂ = x₃(0) + a₂ (cos ω₂t − 1).
    let chain = LinearSystem::controllable_chain().expect("model");
    let (a, w) = ([1.0, 0.5], [2.0, 3.0]);
    let reference = Cosines::new(a.to_vec(), w.to_vec()).expect("reference");
    let poles = [vec![0.0, 0.0], vec![0.0]];
    let tracking = Tracking::new(&chain, &[2, 1], reference, &poles).expect("loop");
    let x0 = [0.3, -0.2, 0.1];
    let sim = simulate(&tracking, &x0, 0.0, 4.0, &settings(), &[]).expect("run");
    assert!(sim.report.completed());
    let err = worst(&sim, &["y1", "y2"], |i, t| match i {
        0 => x0[0] + x0[1] * t + a[0] * ((w[0] * t).cos() - 1.0),
        _ => x0[2] + a[1] * ((w[1] * t).cos() - 1.0),
    });
    println!("linear chain: |y − y*| ≤ {err:.2e}");
    assert!(err < 1e-9, "{err:.2e}");
}

#[test]
fn a_chain_of_nine_integrators_follows_the_ninth_derivative_of_the_reference() {
    // ẋᵢ = xᵢ₊₁, ẋ₉ = u, y = x₁: r = 9, beyond the eight derivatives a reference once
    // carried. From x(0) = 0 with v = y_d⁽⁹⁾, y(t) = y_d(t) minus its Taylor polynomial of
    // degree 8 at 0: for y_d = a cos ωt, y = a (cos ωt − Σ_{k ≤ 4} (−1)ᵏ (ωt)²ᵏ/(2k)!).
    let n = 9;
    let mut a_matrix = vec![0.0; n * n];
    for i in 0..n - 1 {
        a_matrix[i * n + i + 1] = 1.0;
    }
    let mut b = vec![0.0; n];
    b[n - 1] = 1.0;
    let mut c = vec![0.0; n];
    c[0] = 1.0;
    let chain = LinearSystem::new("chain9", n, 1, 1, a_matrix, b, c, 2.0).expect("model");
    let (a, w) = (0.5, 1.2);
    let reference = Cosines::new(vec![a], vec![w]).expect("reference");
    let tracking = Tracking::new(&chain, &[n], reference, &[vec![0.0; n]]).expect("loop");
    let sim = simulate(&tracking, &[0.0; 9], 0.0, 2.0, &settings(), &[]).expect("run");
    assert!(sim.report.completed());
    let err = worst(&sim, &["y1"], |_, t| {
        let (mut taylor, mut term) = (0.0, 1.0);
        for k in 0..=4 {
            if k > 0 {
                let j = 2.0 * k as f64;
                term *= -(w * t) * (w * t) / (j * (j - 1.0));
            }
            taylor += term;
        }
        a * ((w * t).cos() - taylor)
    });
    println!("chain of nine: |y − y*| ≤ {err:.2e}");
    assert!(err < 1e-9, "{err:.2e}");
}

#[test]
fn unicycle_dynamic_compensator_gives_y2_equal_v() {
    // The extension integrates w₁ = ẋ (pivot output x, pivot input v): state (x, y, θ, ξ)
    // with ẏ = ξ (1, tan θ). From (0, 0, θ₀, ξ₀) with v = y_d″:
    // yᵢ(t) = ẏᵢ(0) t + aᵢ (cos ωᵢt − 1).
    let unicycle = Unicycle::new().expect("model");
    let config = AnalysisConfig::default().with_samples(16).expect("config");
    let extension = dynamic_extension(&unicycle, &config).expect("extension");
    assert_eq!(extension.report.relative_degree, [2, 2]);
    let (a, w) = ([0.2, 0.2], [1.0, 1.5]);
    let reference = Cosines::new(a.to_vec(), w.to_vec()).expect("reference");
    let poles = [vec![0.0, 0.0], vec![0.0, 0.0]];
    let tracking = Tracking::with_compensator(&extension, reference, &poles).expect("loop");
    let (theta0, xi0) = (0.3f64, 1.0);
    let x0 = [0.0, 0.0, theta0, xi0];
    let sim = simulate(&tracking, &x0, 0.0, 4.0, &settings(), &[]).expect("run");
    println!("{}", sim.report);
    assert!(sim.report.completed());
    let velocity = [xi0, xi0 * theta0.tan()];
    let err = worst(&sim, &["x", "y"], |i, t| {
        velocity[i] * t + a[i] * ((w[i] * t).cos() - 1.0)
    });
    println!("unicycle: |y − y*| ≤ {err:.2e}");
    assert!(err < 1e-8, "{err:.2e}");
}

#[test]
fn the_implicit_method_differentiates_through_the_feedback() {
    // The Rosenbrock pair takes ∂F/∂(x, t) of the whole closed loop — decoupling feedback,
    // Taylor-path Lie derivatives, the reference's jets — by dual numbers; the same closed
    // form as above must come out, to the method's accuracy.
    use lieflow_sim::Method;
    let chain = LinearSystem::controllable_chain().expect("model");
    let (a, w) = ([1.0, 0.5], [2.0, 3.0]);
    let reference = Cosines::new(a.to_vec(), w.to_vec()).expect("reference");
    let poles = [vec![-1.0, -2.0], vec![-3.0]];
    let tracking = Tracking::new(&chain, &[2, 1], reference, &poles).expect("loop");
    // Start on the reference: y₁ = a₁, ẏ₁ = 0, y₂ = a₂ — then y ≡ y_d.
    let x0 = [a[0], 0.0, a[1]];
    let settings = Settings::adaptive(Method::Rosenbrock23, 1e-7, 1e-9)
        .and_then(|s| s.with_output_every(0.1))
        .expect("settings");
    let sim = simulate(&tracking, &x0, 0.0, 2.0, &settings, &[]).expect("run");
    println!("{}", sim.report);
    assert!(sim.report.completed());
    assert!(sim.report.jacobian_evaluations > 0);
    let err = worst(&sim, &["y1", "y2"], |i, t| a[i] * (w[i] * t).cos());
    println!("rosenbrock on the closed loop: |y − y_d| ≤ {err:.2e}");
    assert!(err < 1e-5, "{err:.2e}");
}
