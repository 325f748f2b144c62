//! The knife edge on an inclined plane, through the lieflow-mech pipeline.

use lieflow_core::{Domain, Scalar};
use lieflow_mech::{MechSignature, MechanicalSystem, NullSpaceBasis};

/// A knife edge (a skate) sliding on a plane inclined at angle α (Bloch, *Nonholonomic
/// Mechanics and Control*, §1.6), q = (x, y, φ) with x pointing down the slope:
///
/// ```text
/// K = ½ m (ẋ² + ẏ²) + ½ J φ̇²,   P = −m g x sin α,
/// ẋ sin φ − ẏ cos φ = 0          (no motion across the blade),
/// E = [[cos φ, 0], [sin φ, 0], [0, 1]]   (a push along the blade u₁, a steering torque u₂).
/// ```
///
/// Known answers (textbook), with the speeds η = (v, ω) of [`KnifeEdgeBasis`]
/// (ẋ = v cos φ, ẏ = v sin φ, φ̇ = ω):
///
/// ```text
/// m v̇ = m g sin α cos φ + u₁,   J ω̇ = u₂,   λ = m v ω + m g sin α sin φ,
/// ```
///
/// (λ the force across the blade); the constraint is nonholonomic (Δ* = ℝ³).
#[derive(Debug, Clone, PartialEq)]
pub struct KnifeEdge {
    /// Mass m.
    pub mass: f64,
    /// Inertia J about the vertical.
    pub inertia: f64,
    /// Gravity g.
    pub gravity: f64,
    /// Inclination α of the plane.
    pub incline: f64,
    signature: MechSignature,
}

impl KnifeEdge {
    /// The knife edge with mass m, inertia J, gravity g and inclination α; configurations
    /// sampled in x, y ∈ [−2, 2], φ ∈ [−3, 3].
    pub fn new(mass: f64, inertia: f64, gravity: f64, incline: f64) -> lieflow_mech::Result<Self> {
        let box_ = Domain::new(vec![-2.0, -2.0, -3.0], vec![2.0, 2.0, 3.0])?;
        let signature = MechSignature::new(
            "knife_edge",
            &["x", "y", "phi"],
            &["u_push", "u_steer"],
            1,
            box_,
        )?;
        Ok(Self {
            mass,
            inertia,
            gravity,
            incline,
            signature,
        })
    }
}

impl MechanicalSystem for KnifeEdge {
    fn signature(&self) -> &MechSignature {
        &self.signature
    }

    fn kinetic_energy<S: Scalar>(&self, _q: &[S], v: &[S]) -> S {
        (v[0] * v[0] + v[1] * v[1]) * (0.5 * self.mass) + v[2] * v[2] * (0.5 * self.inertia)
    }

    fn potential_energy<S: Scalar>(&self, q: &[S]) -> S {
        q[0] * (-self.mass * self.gravity * self.incline.sin())
    }

    fn input_matrix<S: Scalar>(&self, q: &[S], e: &mut [S]) {
        let (s, c) = q[2].sin_cos();
        e.fill(S::zero());
        e[0] = c;
        e[1] = s;
        e[3 + 2] = S::one();
    }

    fn constraint_matrix<S: Scalar>(&self, q: &[S], a: &mut [S]) {
        let (s, c) = q[2].sin_cos();
        a.copy_from_slice(&[s, -c, S::zero()]);
    }
}

/// The basis S(q) = [[cos φ, 0], [sin φ, 0], [0, 1]] of the knife edge's admissible velocities,
/// given by the user rather than computed: η = (v, ω), the speed along the blade and the turn
/// rate. Smooth everywhere, where any basis solved for ẋ or ẏ fails at sin φ = 0 or cos φ = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct KnifeEdgeBasis;

impl NullSpaceBasis<KnifeEdge> for KnifeEdgeBasis {
    fn columns(&self, _system: &KnifeEdge) -> usize {
        2
    }

    fn eval<S: Scalar>(&self, _system: &KnifeEdge, q: &[S], s: &mut [S]) {
        let (sn, cs) = q[2].sin_cos();
        s.fill(S::zero());
        s[0] = cs;
        s[1] = sn;
        s[3 + 2] = S::one();
    }
}
