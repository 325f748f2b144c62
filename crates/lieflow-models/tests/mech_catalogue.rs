//! The rolling disk and the knife edge through the lieflow-mech pipeline, against their
//! textbook equations (Bloch, *Nonholonomic Mechanics and Control*, §1.4 and §1.6).

use lieflow_core::{Domain, RankPolicy, Sampling};
use lieflow_mech::{
    ConstrainedDynamics, ConstraintNullSpace, MechError, MechanicalSystem, Result, basis_report,
    classify_constraints, constraint_forces,
};
use lieflow_models::{KnifeEdge, KnifeEdgeBasis, RollingDisk};

fn close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    let scale = b.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        a.len() == b.len() && err <= tol * scale,
        "{what}: {a:?} vs {b:?}"
    );
}

#[test]
fn rolling_disk_follows_the_textbook_equations() -> Result<()> {
    let (m, r, i, j) = (2.0, 0.3, 0.09, 0.045);
    let disk = RollingDisk::new(m, r, i, j)?;
    let basis = ConstraintNullSpace::automatic(&disk)?;
    // The pivoting solves for ẋ, ẏ: η = (θ̇, φ̇).
    assert_eq!(basis.independent(), &[2, 3]);
    let class = classify_constraints(
        &disk,
        &basis,
        &Sampling::default(),
        &RankPolicy::default(),
        6,
    )?;
    assert_eq!(class.closure.dim, 4);
    assert_eq!((class.holonomic, class.nonholonomic), (0, 2));
    let dynamics = ConstrainedDynamics::new(disk, basis, &Domain::cube(2, 3.0)?)?;
    let cases: [([f64; 6], [f64; 2]); 2] = [
        ([0.2, -0.4, 1.3, 0.7, 1.5, -0.8], [0.6, -0.25]),
        ([-1.1, 0.9, -4.0, -2.2, -0.3, 2.1], [-1.4, 0.5]),
    ];
    for (x, tau) in cases {
        let forces = constraint_forces(&dynamics, &x, &tau)?;
        // (I + m R²) θ̈ = τ₁, J φ̈ = τ₂.
        let rates = [tau[0] / (i + m * r * r), tau[1] / j];
        close("η̇", forces.speed_rates.as_slice(), &rates, 1e-13);
        // ẍ = R (cos φ θ̈ − sin φ θ̇ φ̇), ÿ = R (sin φ θ̈ + cos φ θ̇ φ̇), λ = −m (ẍ, ÿ).
        let (s, c) = x[3].sin_cos();
        let (w, p) = (x[4], x[5]);
        let xdd = r * (c * rates[0] - s * w * p);
        let ydd = r * (s * rates[0] + c * w * p);
        close(
            "q̈",
            forces.accelerations.as_slice(),
            &[xdd, ydd, rates[0], rates[1]],
            1e-13,
        );
        close(
            "λ",
            forces.multipliers.as_slice(),
            &[-m * xdd, -m * ydd],
            1e-13,
        );
    }
    Ok(())
}

#[test]
fn knife_edge_on_an_incline_follows_the_textbook_equations() -> Result<()> {
    let (m, j, g, alpha) = (1.5, 0.2, 9.81, 0.35);
    let knife = KnifeEdge::new(m, j, g, alpha)?;
    let class = classify_constraints(
        &knife,
        &KnifeEdgeBasis,
        &Sampling::default(),
        &RankPolicy::default(),
        6,
    )?;
    assert_eq!(class.closure.dim, 3);
    assert_eq!((class.holonomic, class.nonholonomic), (0, 1));
    let dynamics = ConstrainedDynamics::new(knife, KnifeEdgeBasis, &Domain::cube(2, 2.0)?)?;
    let cases: [([f64; 5], [f64; 2]); 2] = [
        ([0.3, -0.6, 0.9, 1.2, -0.7], [0.4, -0.1]),
        ([-1.5, 1.1, -2.4, -0.5, 1.3], [-0.8, 0.3]),
    ];
    for (x, u) in cases {
        let (s, c) = x[2].sin_cos();
        let (v, w) = (x[3], x[4]);
        let forces = constraint_forces(&dynamics, &x, &u)?;
        // m v̇ = m g sin α cos φ + u₁, J ω̇ = u₂.
        let rates = [g * alpha.sin() * c + u[0] / m, u[1] / j];
        close("η̇", forces.speed_rates.as_slice(), &rates, 1e-13);
        // λ = m v ω + m g sin α sin φ.
        let lambda = m * v * w + m * g * alpha.sin() * s;
        close("λ", forces.multipliers.as_slice(), &[lambda], 1e-13);
    }
    Ok(())
}

#[test]
fn solving_the_knife_edge_for_a_velocity_fails_where_the_textbook_says() -> Result<()> {
    let knife = KnifeEdge::new(1.0, 0.1, 9.81, 0.2)?;
    // At the centre of the box (φ = 0) the pivoting solves the constraint for ẏ:
    // ẏ = tan φ ẋ, which is not defined where cos φ = 0.
    let basis = ConstraintNullSpace::automatic(&knife)?;
    assert_eq!(basis.independent(), &[0, 2]);
    let mut points = Sampling::new(40, 9)?.points(knife.signature().configurations())?;
    points.push(vec![0.1, 0.2, std::f64::consts::FRAC_PI_2]);
    points.push(vec![0.1, 0.2, -std::f64::consts::FRAC_PI_2]);
    let report = basis_report(&knife, &basis, &points, 1e-10)?;
    let failing: Vec<usize> = report.failures.iter().map(|(i, _)| *i).collect();
    let expected: Vec<usize> = (0..points.len())
        .filter(|&i| points[i][2].cos().abs() < 1e-10)
        .collect();
    assert_eq!(failing, expected);
    assert_eq!(expected.len(), 2);
    assert!(report.failures.iter().all(|(_, e)| matches!(
        e,
        MechError::SingularEliminationBlock { dependent, .. } if dependent == &[1]
    )));
    // The given basis (v, ω) holds everywhere.
    assert!(basis_report(&knife, &KnifeEdgeBasis, &points, 1e-10)?.holds_everywhere());
    Ok(())
}
