//! The pipeline on small systems with textbook answers, and its typed errors.

use lieflow_core::{
    ControlAffine, Domain, Drift, LieDerivative, Sampling, Scalar, SmoothMap, eval_at,
};
use lieflow_mech::{
    ComputedTorque, ConstrainedDynamics, ConstraintNullSpace, HolonomicLeaf, MechError,
    MechSignature, MechanicalSystem, NullSpaceBasis, Result, bias_forces, classify_constraints,
    mass_matrix,
};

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

// ---------------------------------------------------------------------------------------------
// The double pendulum (point masses, angles from the downward vertical), unconstrained
// ---------------------------------------------------------------------------------------------

struct DoublePendulum {
    signature: MechSignature,
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    g: f64,
    damping: f64,
}

impl DoublePendulum {
    fn new(inputs: &[&str]) -> Result<Self> {
        Ok(Self {
            signature: MechSignature::new(
                "double_pendulum",
                &["th1", "th2"],
                inputs,
                0,
                Domain::cube(2, 3.0)?,
            )?,
            m1: 1.3,
            m2: 0.7,
            l1: 0.9,
            l2: 0.6,
            g: 9.81,
            damping: 0.0,
        })
    }
}

impl MechanicalSystem for DoublePendulum {
    fn signature(&self) -> &MechSignature {
        &self.signature
    }
    // K = ½(m₁+m₂)l₁²θ̇₁² + ½m₂l₂²θ̇₂² + m₂l₁l₂ cos(θ₁−θ₂) θ̇₁θ̇₂ (textbook form, not positions).
    fn kinetic_energy<S: Scalar>(&self, q: &[S], v: &[S]) -> S {
        let (m1, m2, l1, l2) = (self.m1, self.m2, self.l1, self.l2);
        v[0] * v[0] * (0.5 * (m1 + m2) * l1 * l1)
            + v[1] * v[1] * (0.5 * m2 * l2 * l2)
            + (q[0] - q[1]).cos() * v[0] * v[1] * (m2 * l1 * l2)
    }
    fn potential_energy<S: Scalar>(&self, q: &[S]) -> S {
        -(q[0].cos() * ((self.m1 + self.m2) * self.g * self.l1)
            + q[1].cos() * (self.m2 * self.g * self.l2))
    }
    // Viscous joint friction Q = −c q̇.
    fn generalized_forces<S: Scalar>(&self, _q: &[S], v: &[S], forces: &mut [S]) {
        for (f, &vi) in forces.iter_mut().zip(v) {
            *f = vi * (-self.damping);
        }
    }
    fn input_matrix<S: Scalar>(&self, _q: &[S], e: &mut [S]) {
        e.fill(S::zero());
        if self.signature.m() == 2 {
            e[0] = S::one();
            e[3] = S::one();
        } else {
            e[1] = S::one(); // the acrobot: torque at the elbow only
        }
    }
}

#[test]
fn double_pendulum_m_and_v_are_the_textbook_ones() -> Result<()> {
    let p = DoublePendulum::new(&["u1", "u2"])?;
    let (m1, m2, l1, l2, g) = (p.m1, p.m2, p.l1, p.l2, p.g);
    let cases: [([f64; 2], [f64; 2]); 2] = [([0.3, -1.1], [0.7, 1.9]), ([2.5, 0.4], [-1.2, 0.3])];
    for (q, v) in cases {
        let m = mass_matrix(&p, &q);
        let c = (q[0] - q[1]).cos();
        let s = (q[0] - q[1]).sin();
        let want = [
            (m1 + m2) * l1 * l1,
            m2 * l1 * l2 * c,
            m2 * l1 * l2 * c,
            m2 * l2 * l2,
        ];
        close("M", m.as_slice(), &want, 1e-15);
        let bias = bias_forces(&p, &q, &v);
        let want = [
            m2 * l1 * l2 * s * v[1] * v[1] + (m1 + m2) * g * l1 * q[0].sin(),
            -m2 * l1 * l2 * s * v[0] * v[0] + m2 * g * l2 * q[1].sin(),
        ];
        close("V", bias.as_slice(), &want, 1e-14);
        // With friction Q = −c q̇, V gains + c q̇.
        let damped = DoublePendulum {
            damping: 0.25,
            ..DoublePendulum::new(&["u1", "u2"])?
        };
        let with_friction = bias_forces(&damped, &q, &v);
        let want_damped = [want[0] + 0.25 * v[0], want[1] + 0.25 * v[1]];
        close(
            "V with friction",
            with_friction.as_slice(),
            &want_damped,
            1e-14,
        );
    }
    Ok(())
}

/// E(x) = K(q, η) + P(q) for the unconstrained pendulum (S = I, η = q̇).
struct Energy<'a>(&'a DoublePendulum);

impl SmoothMap for Energy<'_> {
    fn dim_in(&self) -> usize {
        4
    }
    fn dim_out(&self) -> usize {
        1
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = self.0.kinetic_energy(&x[..2], &x[2..]) + self.0.potential_energy(&x[..2]);
    }
}

#[test]
fn the_free_motion_conserves_energy_and_the_loop_is_30() -> Result<()> {
    let p = DoublePendulum::new(&["u1", "u2"])?;
    let energy_map = DoublePendulum::new(&["u1", "u2"])?;
    let basis = ConstraintNullSpace::automatic(&p)?;
    assert_eq!(basis.independent(), &[0, 1]);
    let dynamics = ConstrainedDynamics::new(p, basis, &Domain::cube(2, 2.0)?)?;
    // L_f (K + P) = 0: the engine differentiates through M, V and the solve.
    let rate = LieDerivative::new(Drift(&dynamics), Energy(&energy_map))?;
    for x in Sampling::new(8, 3)?.points(dynamics.signature().domain())? {
        let de = eval_at(&rate, &x)?;
        let e = eval_at(&Energy(&energy_map), &x)?;
        assert!(de[0].abs() < 1e-12 * (1.0 + e[0].abs()), "dE/dt = {de:?}");
    }
    // The computed torque makes η̇ = μ.
    let loop_ = ComputedTorque::new(dynamics)?;
    let x = [0.4, -0.2, 1.1, 0.5];
    let mut f = [0.0; 4];
    let mut g = [0.0; 8];
    loop_.drift(&x, &mut f);
    loop_.input_fields(&x, &mut g);
    close("f¹", &f, &[1.1, 0.5, 0.0, 0.0], 1e-13);
    close("g¹", &g, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], 1e-13);
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Typed errors
// ---------------------------------------------------------------------------------------------

#[test]
fn an_underactuated_system_has_no_computed_torque() -> Result<()> {
    let acrobot = DoublePendulum::new(&["u_elbow"])?;
    let basis = ConstraintNullSpace::automatic(&acrobot)?;
    let dynamics = ConstrainedDynamics::new(acrobot, basis, &Domain::cube(2, 2.0)?)?;
    // (28) exists: g = (0, M⁻¹ E).
    let g = eval_at(
        &lieflow_core::InputField::new(&dynamics, 0)?,
        &[0.1, 0.2, 0.0, 0.0],
    )?;
    assert!(g[..2].iter().all(|v| *v == 0.0) && g[3] != 0.0);
    assert!(matches!(
        ComputedTorque::new(dynamics),
        Err(MechError::InputMapNotSquare {
            speeds: 2,
            inputs: 1
        })
    ));
    Ok(())
}

/// A particle in the plane, q = (x, y), with a configurable K, E, constraint and basis.
struct Particle {
    signature: MechSignature,
    degenerate: bool,
    circle: bool,
}

impl Particle {
    fn new(constraints: usize, degenerate: bool, circle: bool) -> Result<Self> {
        Ok(Self {
            signature: MechSignature::new(
                "particle",
                &["x", "y"],
                &["ux", "uy"],
                constraints,
                Domain::new(vec![0.5, 0.5], vec![1.5, 1.5])?,
            )?,
            degenerate,
            circle,
        })
    }
}

impl MechanicalSystem for Particle {
    fn signature(&self) -> &MechSignature {
        &self.signature
    }
    fn kinetic_energy<S: Scalar>(&self, _q: &[S], v: &[S]) -> S {
        if self.degenerate {
            (v[0] + v[1]) * (v[0] + v[1]) * 0.5
        } else {
            (v[0] * v[0] + v[1] * v[1]) * 0.5
        }
    }
    fn input_matrix<S: Scalar>(&self, q: &[S], e: &mut [S]) {
        // E = [[cos x, 0], [0, 1]]: singular where x = π/2.
        e.copy_from_slice(&[q[0].cos(), S::zero(), S::zero(), S::one()]);
    }
    fn constraint_matrix<S: Scalar>(&self, q: &[S], a: &mut [S]) {
        if self.circle {
            // x ẋ + y ẏ = 0: motion on a circle, holonomic but not linear.
            a.copy_from_slice(&[q[0], q[1]]);
        }
    }
}

#[test]
fn bad_points_and_singular_matrices_give_typed_errors() -> Result<()> {
    let free = Particle::new(0, false, false)?;
    let basis = ConstraintNullSpace::automatic(&free)?;
    let dynamics = ConstrainedDynamics::new(free, basis, &Domain::cube(2, 1.0)?)?;
    assert!(matches!(
        dynamics.terms_at(&[1.0, 1.0, 0.0]),
        Err(MechError::DimensionMismatch {
            expected: 4,
            found: 3,
            ..
        })
    ));
    assert!(matches!(
        dynamics.terms_at(&[1.0, f64::NAN, 0.0, 0.0]),
        Err(MechError::NonFinite { .. })
    ));
    let loop_ = ComputedTorque::new(dynamics)?;
    assert!(loop_.torque_at(&[0.3, 1.0, 0.0, 0.0], &[1.0, 1.0]).is_ok());
    assert!(matches!(
        loop_.torque_at(&[std::f64::consts::FRAC_PI_2, 1.0, 0.0, 0.0], &[1.0, 1.0]),
        Err(MechError::SingularInputMap { .. })
    ));

    let degenerate = Particle::new(0, true, false)?;
    let basis = ConstraintNullSpace::automatic(&degenerate)?;
    let dynamics = ConstrainedDynamics::new(degenerate, basis, &Domain::cube(2, 1.0)?)?;
    assert!(matches!(
        dynamics.terms_at(&[1.0, 1.0, 0.0, 0.0]),
        Err(MechError::SingularReducedInertia { .. })
    ));
    assert!(matches!(
        dynamics.speed_rates_at(&[1.0, 1.0, 0.0, 0.0], &[1.0, 0.0]),
        Err(MechError::SingularReducedInertia { .. })
    ));
    // Where SᵀMS is exactly singular the fields are NaN, which the engine reports.
    assert!(matches!(
        eval_at(&Drift(&dynamics), &[1.0, 1.0, 0.0, 0.0]),
        Err(lieflow_core::LieError::NonFinite { .. })
    ));
    Ok(())
}

#[test]
fn bad_bases_give_typed_errors() -> Result<()> {
    let circle = Particle::new(1, false, true)?;
    assert!(matches!(
        ConstraintNullSpace::with_independent(&circle, &[0, 1]),
        Err(MechError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        ConstraintNullSpace::with_independent(&circle, &[2]),
        Err(MechError::InvalidIndex { index: 2, .. })
    ));
    // A basis that is not in the null space of A.
    struct Wrong;
    impl NullSpaceBasis<Particle> for Wrong {
        fn columns(&self, _: &Particle) -> usize {
            1
        }
        fn eval<S: Scalar>(&self, _: &Particle, q: &[S], s: &mut [S]) {
            s.copy_from_slice(&[q[0], q[1]]);
        }
    }
    let dynamics = ConstrainedDynamics::new(circle, Wrong, &Domain::cube(1, 1.0)?)?;
    assert!(matches!(
        dynamics.terms_at(&[1.0, 1.0, 0.5]),
        Err(MechError::NotANullSpaceBasis { .. })
    ));
    // Solving x ẋ + y ẏ = 0 for ẋ fails on x = 0.
    let circle = Particle::new(1, false, true)?;
    let basis = ConstraintNullSpace::with_independent(&circle, &[1])?;
    let dynamics = ConstrainedDynamics::new(circle, basis, &Domain::cube(1, 1.0)?)?;
    assert!(dynamics.terms_at(&[1.0, 0.5, 0.5]).is_ok());
    assert!(matches!(
        dynamics.terms_at(&[0.0, 0.5, 0.5]),
        Err(MechError::SingularEliminationBlock { .. })
    ));
    Ok(())
}

#[test]
fn the_circle_is_holonomic_but_not_linear() -> Result<()> {
    let circle = Particle::new(1, false, true)?;
    let basis = ConstraintNullSpace::automatic(&circle)?;
    let class = classify_constraints(
        &circle,
        &basis,
        &Sampling::new(32, 1)?,
        &lieflow_core::RankPolicy::default(),
        4,
    )?;
    assert_eq!((class.holonomic, class.nonholonomic), (1, 0));
    // The annihilator (x, y)/|q| turns with q: the leaf cannot be solved for linearly.
    assert!(class.annihilator_variation > 1e-3);
    assert!(matches!(
        HolonomicLeaf::new(circle, &class, &[0.0], 1e-9),
        Err(MechError::NonlinearHolonomic { .. })
    ));
    let free = Particle::new(0, false, false)?;
    let basis = ConstraintNullSpace::automatic(&free)?;
    let class = classify_constraints(
        &free,
        &basis,
        &Sampling::new(8, 1)?,
        &lieflow_core::RankPolicy::default(),
        4,
    )?;
    assert_eq!(class.holonomic, 0);
    assert!(matches!(
        HolonomicLeaf::new(free, &class, &[], 1e-9),
        Err(MechError::NoHolonomicConstraint)
    ));
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// A system stated by its basis S(q) alone
// ---------------------------------------------------------------------------------------------

/// A planar body that moves only along its heading, stated by S(q) = [(cos θ, sin θ, 0),
/// (0, 0, 1)] without a constraint matrix: K = ½ m (ẋ² + ẏ²) + ½ J θ̇², a force F along the
/// heading and a torque T. Textbook: m v̇ = F, J ω̇ = T with η = (v, ω).
struct Skate(MechSignature);

impl MechanicalSystem for Skate {
    fn signature(&self) -> &MechSignature {
        &self.0
    }
    fn kinetic_energy<S: Scalar>(&self, _q: &[S], v: &[S]) -> S {
        (v[0] * v[0] + v[1] * v[1]) * 1.5 + v[2] * v[2] * 0.1
    }
    fn input_matrix<S: Scalar>(&self, q: &[S], e: &mut [S]) {
        let (s, c) = q[2].sin_cos();
        e.copy_from_slice(&[c, s, S::zero(), S::zero(), S::zero(), S::one()]);
    }
    fn states_constraints(&self) -> bool {
        false
    }
}

struct SkateBasis;

impl NullSpaceBasis<Skate> for SkateBasis {
    fn columns(&self, _: &Skate) -> usize {
        2
    }
    fn eval<S: Scalar>(&self, _: &Skate, q: &[S], s: &mut [S]) {
        let (sn, cs) = q[2].sin_cos();
        s.copy_from_slice(&[cs, sn, S::zero(), S::zero(), S::zero(), S::one()]);
    }
}

#[test]
fn a_system_given_by_its_basis_alone() -> Result<()> {
    let skate = Skate(MechSignature::new(
        "skate",
        &["x", "y", "theta"],
        &["force", "torque"],
        1,
        Domain::cube(3, 2.0)?,
    )?);
    assert!(matches!(
        ConstraintNullSpace::automatic(&skate),
        Err(MechError::NoConstraints)
    ));
    let class = classify_constraints(
        &skate,
        &SkateBasis,
        &Sampling::new(16, 2)?,
        &lieflow_core::RankPolicy::default(),
        4,
    )?;
    assert_eq!((class.holonomic, class.nonholonomic), (0, 1));
    assert!(class.row_combinations.is_empty());
    let dynamics = ConstrainedDynamics::new(skate, SkateBasis, &Domain::cube(2, 2.0)?)?;
    // m = 3, J = 0.2: v̇ = F / 3, ω̇ = T / 0.2.
    let rates = dynamics.speed_rates_at(&[0.1, 0.2, 0.7, 1.1, -0.4], &[0.6, 0.05])?;
    close("η̇", rates.as_slice(), &[0.2, 0.25], 1e-14);
    assert!(matches!(
        lieflow_mech::constraint_forces(&dynamics, &[0.1, 0.2, 0.7, 1.1, -0.4], &[0.6, 0.05]),
        Err(MechError::NoConstraints)
    ));
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// A linear holonomic constraint with gravity, eliminated
// ---------------------------------------------------------------------------------------------

/// Two vertical particles tied by a rigid rod, q = (z₁, z₂), ż₁ − ż₂ = 0, P = g (m₁z₁ + m₂z₂),
/// a force on particle 1. Textbook on the leaf z₁ = z₂ + ℓ: (m₁ + m₂) z̈₂ = u − (m₁ + m₂) g.
struct Rod(MechSignature);

impl MechanicalSystem for Rod {
    fn signature(&self) -> &MechSignature {
        &self.0
    }
    fn kinetic_energy<S: Scalar>(&self, _q: &[S], v: &[S]) -> S {
        v[0] * v[0] * 1.0 + v[1] * v[1] * 1.5
    }
    fn potential_energy<S: Scalar>(&self, q: &[S]) -> S {
        (q[0] * 2.0 + q[1] * 3.0) * 9.81
    }
    fn input_matrix<S: Scalar>(&self, _q: &[S], e: &mut [S]) {
        e.copy_from_slice(&[S::one(), S::zero()]);
    }
    fn constraint_matrix<S: Scalar>(&self, _q: &[S], a: &mut [S]) {
        a.copy_from_slice(&[S::one(), -S::one()]);
    }
}

#[test]
fn a_rod_is_eliminated_with_its_weight() -> Result<()> {
    let rod = Rod(MechSignature::new(
        "rod",
        &["z1", "z2"],
        &["u"],
        1,
        Domain::cube(2, 1.0)?,
    )?);
    let basis = ConstraintNullSpace::automatic(&rod)?;
    let class = classify_constraints(
        &rod,
        &basis,
        &Sampling::new(8, 4)?,
        &lieflow_core::RankPolicy::default(),
        4,
    )?;
    assert_eq!((class.holonomic, class.nonholonomic), (1, 0));
    close("ω", &class.annihilator[0], &[1.0, -1.0], 1e-15);
    let leaf = HolonomicLeaf::new(rod, &class, &[0.4], 1e-9)?;
    assert_eq!((leaf.pivots(), leaf.free()), (&[0][..], &[1][..]));
    close("ι", &leaf.embed(&[0.25]), &[0.65, 0.25], 1e-15);
    assert_eq!(leaf.signature().k(), 0);
    close("M", mass_matrix(&leaf, &[0.25]).as_slice(), &[5.0], 1e-15);
    close(
        "V",
        bias_forces(&leaf, &[0.25], &[0.3]).as_slice(),
        &[5.0 * 9.81],
        1e-15,
    );
    let basis = ConstraintNullSpace::automatic(&leaf)?;
    let dynamics = ConstrainedDynamics::new(leaf, basis, &Domain::cube(1, 1.0)?)?;
    let rates = dynamics.speed_rates_at(&[0.25, 0.3], &[60.0])?;
    close("z̈", rates.as_slice(), &[(60.0 - 5.0 * 9.81) / 5.0], 1e-14);
    Ok(())
}
