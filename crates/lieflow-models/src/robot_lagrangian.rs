//! The robot as a mechanical system: the kinetic energy of its body and wheels, built from the
//! geometry of Figure 1, and the three constraints (5), in the coordinates
//! q = (x₁, x₂, φ, θ₁, θ₂) of section 2.1.

use lieflow_core::{Domain, Scalar};
use lieflow_mech::{MechSignature, MechanicalSystem};
use num_dual::Dual;

use crate::RobotParams;

/// The Yun–Yamamoto robot as a [`MechanicalSystem`] on q = (x₁, x₂, φ, θ₁, θ₂), with φ an
/// independent coordinate (nothing eliminated).
///
/// The kinetic energy is assembled from the positions of the parts (Figure 1), P₀ = (x₁, x₂)
/// the wheel-axis centre, u = (cos φ, sin φ) the heading and w = (sin φ, −cos φ) pointing to
/// the right wheel (θ₁, the wheel at +b of (2)):
///
/// ```text
/// mass centre  G  = P₀ + d u,        wheels  W₁ = P₀ + b w,   W₂ = P₀ − b w,
/// K = ½ m_c |Ġ|² + ½ (I_c − m_c d²) φ̇²                 (I_c is about P₀: parallel axes)
///   + Σᵢ [ ½ m_w |Ẇᵢ|² + ½ I_w θ̇ᵢ² + ½ I_m φ̇² ],
/// ```
///
/// with the velocities Ġ, Ẇᵢ = ∂p/∂q q̇ taken by one dual number from the positions. Expanded,
/// K = ½ m (ẋ₁² + ẋ₂²) + m_c d φ̇ (ẋ₂ cos φ − ẋ₁ sin φ) + ½ I φ̇² + ½ I_w (θ̇₁² + θ̇₂²),
/// m = m_c + 2m_w, I = I_c + 2m_w b² + 2I_m: the paper's (15) once φ̇ = c (θ̇₁ − θ̇₂), with
/// the factor c its cross term omits.
///
/// Constraints (5): no lateral slip, A₁ = (−sin φ, cos φ, 0, 0, 0); wheels rolling,
/// A₂ = (−cos φ, −sin φ, −b, r, 0), A₃ = (−cos φ, −sin φ, b, 0, r). Inputs: the wheel
/// torques, E = (e₄, e₅).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotLagrangian {
    params: RobotParams,
    signature: MechSignature,
}

impl RobotLagrangian {
    /// The robot with the given parameters; configurations sampled in x₁, x₂ ∈ [−1, 1] m,
    /// φ ∈ [−3.2, 3.2] rad, θ₁, θ₂ ∈ [−10, 10] rad.
    pub fn new(params: RobotParams) -> lieflow_mech::Result<Self> {
        let box_ = Domain::new(
            vec![-1.0, -1.0, -3.2, -10.0, -10.0],
            vec![1.0, 1.0, 3.2, 10.0, 10.0],
        )?;
        let signature = MechSignature::new(
            "robot_lagrangian",
            &["x1", "x2", "phi", "theta1", "theta2"],
            &["tau1", "tau2"],
            3,
            box_,
        )?;
        Ok(Self { params, signature })
    }

    /// The parameters.
    pub fn params(&self) -> &RobotParams {
        &self.params
    }

    /// The positions (G, W₁, W₂) of the mass centre and the wheel centres at q.
    pub fn positions<S: Scalar>(&self, q: &[S]) -> [[S; 2]; 3] {
        let p = &self.params;
        let (s, c) = q[2].sin_cos();
        let (x1, x2) = (q[0], q[1]);
        [
            [x1 + c * p.d, x2 + s * p.d],
            [x1 + s * p.b, x2 - c * p.b],
            [x1 - s * p.b, x2 + c * p.b],
        ]
    }
}

impl MechanicalSystem for RobotLagrangian {
    fn signature(&self) -> &MechSignature {
        &self.signature
    }

    fn kinetic_energy<S: Scalar>(&self, q: &[S], q_dot: &[S]) -> S {
        let p = &self.params;
        let moving: Vec<Dual<S>> = q
            .iter()
            .zip(q_dot)
            .map(|(&x, &v)| Dual::new(x, v))
            .collect();
        let [g, w1, w2] = self.positions(&moving);
        let speed2 = |pt: [Dual<S>; 2]| pt[0].eps * pt[0].eps + pt[1].eps * pt[1].eps;
        let phi_dot = q_dot[2];
        let half = 0.5;
        let body =
            speed2(g) * (half * p.m_c) + phi_dot * phi_dot * (half * (p.i_c - p.m_c * p.d * p.d));
        let wheels = (speed2(w1) + speed2(w2)) * (half * p.m_w)
            + (q_dot[3] * q_dot[3] + q_dot[4] * q_dot[4]) * (half * p.i_w)
            + phi_dot * phi_dot * p.i_m;
        body + wheels
    }

    fn input_matrix<S: Scalar>(&self, _q: &[S], e: &mut [S]) {
        e.fill(S::zero());
        e[3] = S::one();
        e[5 + 4] = S::one();
    }

    fn constraint_matrix<S: Scalar>(&self, q: &[S], a: &mut [S]) {
        let (s, c) = q[2].sin_cos();
        let (b, r) = (S::from(self.params.b), S::from(self.params.r));
        let z = S::zero();
        a.copy_from_slice(&[-s, c, z, z, z, -c, -s, -b, r, z, -c, -s, b, z, r]);
    }
}
