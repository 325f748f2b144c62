//! The vertical rolling disk, through the lieflow-mech pipeline.

use lieflow_core::{Domain, Scalar};
use lieflow_mech::{MechSignature, MechanicalSystem};

/// A vertical disk rolling without slipping on the plane (Bloch, *Nonholonomic Mechanics and
/// Control*, §1.4), q = (x, y, θ, φ): contact point (x, y), rolling angle θ, heading φ,
///
/// ```text
/// K = ½ m (ẋ² + ẏ²) + ½ I θ̇² + ½ J φ̇²,
/// ẋ = R cos φ θ̇,  ẏ = R sin φ θ̇      (A = [[1, 0, −R cos φ, 0], [0, 1, −R sin φ, 0]]),
/// E = (e₃, e₄)                          (a rolling torque τ₁ and a steering torque τ₂).
/// ```
///
/// Known answers (textbook): with η = (θ̇, φ̇), (I + m R²) θ̈ = τ₁ and J φ̈ = τ₂; the
/// multipliers are the contact forces λ = −m (ẍ, ÿ); both constraints are nonholonomic
/// (Δ* is all of ℝ⁴).
#[derive(Debug, Clone, PartialEq)]
pub struct RollingDisk {
    /// Mass m.
    pub mass: f64,
    /// Radius R.
    pub radius: f64,
    /// Inertia I about the axle.
    pub axle_inertia: f64,
    /// Inertia J about the vertical.
    pub steer_inertia: f64,
    signature: MechSignature,
}

impl RollingDisk {
    /// The disk with mass m, radius R and inertias I (axle) and J (vertical); configurations
    /// sampled in x, y ∈ [−2, 2], θ ∈ [−6, 6], φ ∈ [−3, 3].
    pub fn new(
        mass: f64,
        radius: f64,
        axle_inertia: f64,
        steer_inertia: f64,
    ) -> lieflow_mech::Result<Self> {
        let box_ = Domain::new(vec![-2.0, -2.0, -6.0, -3.0], vec![2.0, 2.0, 6.0, 3.0])?;
        let signature = MechSignature::new(
            "rolling_disk",
            &["x", "y", "theta", "phi"],
            &["tau_roll", "tau_steer"],
            2,
            box_,
        )?;
        Ok(Self {
            mass,
            radius,
            axle_inertia,
            steer_inertia,
            signature,
        })
    }
}

impl MechanicalSystem for RollingDisk {
    fn signature(&self) -> &MechSignature {
        &self.signature
    }

    fn kinetic_energy<S: Scalar>(&self, _q: &[S], v: &[S]) -> S {
        (v[0] * v[0] + v[1] * v[1]) * (0.5 * self.mass)
            + v[2] * v[2] * (0.5 * self.axle_inertia)
            + v[3] * v[3] * (0.5 * self.steer_inertia)
    }

    fn input_matrix<S: Scalar>(&self, _q: &[S], e: &mut [S]) {
        e.fill(S::zero());
        e[2] = S::one();
        e[4 + 3] = S::one();
    }

    fn constraint_matrix<S: Scalar>(&self, q: &[S], a: &mut [S]) {
        let (s, c) = q[3].sin_cos();
        let (o, z) = (S::one(), S::zero());
        let rr = self.radius;
        a.copy_from_slice(&[o, z, -c * rr, z, z, o, -s * rr, z]);
    }
}
