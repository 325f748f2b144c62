//! The kinematic unicycle, the simplest nonholonomic vehicle (Murray, Li & Sastry, *A
//! Mathematical Introduction to Robotic Manipulation*, 1994, ch. 7; its dynamic extension:
//! d'Andréa-Novel, Bastin & Campion, ICRA 1992).

use lieflow_core::{ControlAffine, Domain, Result, Scalar, Signature};

/// A wheel rolling without slipping on the plane, driven by its forward speed v and its
/// turning rate ω, with the contact point as output:
///
/// ```text
/// x = (x, y, θ),   u = (v, ω),
/// f(x) = 0,   g₁ = g_v = (cos θ, sin θ, 0),   g₂ = g_ω = (0, 0, 1),   y = (x, y).
/// ```
///
/// Known answers:
/// - drift-free and accessible: [g₁, g₂] = (sin θ, −cos θ, 0), so Lie{g₁, g₂} has rank 3
///   everywhere (controllable by Chow–Rashevskii), while span{g₁, g₂} is not involutive
///   (hence not input-state linearizable by static feedback);
/// - relative degrees (1, 1) with the decoupling matrix [L_gⱼ hᵢ] = [[cos θ, 0], [sin θ, 0]]
///   of rank 1 everywhere: no static feedback decouples (x, y);
/// - one integrator on v (state (x, y, θ, v), inputs (v̇, ω)) makes the relative degrees (2, 2)
///   with decoupling matrix [[cos θ, −v sin θ], [sin θ, v cos θ]] of determinant v, so the
///   extended system is fully linearized where v ≠ 0: 2 + 2 = 3 + 1.
///
/// Sampling box: x, y ∈ [−2, 2], θ ∈ [−3, 3].
#[derive(Debug, Clone, PartialEq)]
pub struct Unicycle {
    signature: Signature,
}

impl Unicycle {
    /// The unicycle (it has no parameters).
    pub fn new() -> Result<Self> {
        let signature = Signature::new(
            "unicycle",
            &["x", "y", "theta"],
            &["v", "omega"],
            &["x", "y"],
            Domain::new(vec![-2.0, -2.0, -3.0], vec![2.0, 2.0, 3.0])?,
        )?;
        Ok(Self { signature })
    }
}

impl ControlAffine for Unicycle {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, _x: &[S], f: &mut [S]) {
        f.fill(S::zero());
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let (s, c) = x[2].sin_cos();
        g.fill(S::zero());
        g[0] = c;
        g[1] = s;
        g[3 + 2] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y.copy_from_slice(&x[..2]);
    }
}
