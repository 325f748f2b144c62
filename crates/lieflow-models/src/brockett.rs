//! Brockett's nonholonomic integrator (R. W. Brockett, *Asymptotic stability and feedback
//! stabilization*, in Differential Geometric Control Theory, Birkhäuser, 1983).

use lieflow_core::{ControlAffine, Domain, Result, Scalar, Signature};

/// The nonholonomic (Heisenberg) integrator:
///
/// ```text
/// x = (x, y, z),   u = (u₁, u₂),
/// ẋ = u₁,   ẏ = u₂,   ż = x u₂ − y u₁,
/// f(x) = 0,   g₁ = (1, 0, −y),   g₂ = (0, 1, x),   y = (x, y).
/// ```
///
/// Known answers: drift-free; [g₁, g₂] = (0, 0, 2), so Lie{g₁, g₂} has rank 3 everywhere
/// (controllable by Chow–Rashevskii) while span{g₁, g₂} is not involutive: not input-state
/// linearizable, and — Brockett's condition — not stabilisable by continuous static feedback.
///
/// Sampling box: the cube [−1, 1]³.
#[derive(Debug, Clone, PartialEq)]
pub struct BrockettIntegrator {
    signature: Signature,
}

impl BrockettIntegrator {
    /// The integrator (it has no parameters).
    pub fn new() -> Result<Self> {
        let signature = Signature::new(
            "brockett",
            &["x", "y", "z"],
            &["u1", "u2"],
            &["x", "y"],
            Domain::cube(3, 1.0)?,
        )?;
        Ok(Self { signature })
    }
}

impl ControlAffine for BrockettIntegrator {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, _x: &[S], f: &mut [S]) {
        f.fill(S::zero());
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        g[0] = S::one();
        g[1] = S::zero();
        g[2] = -x[1];
        g[3] = S::zero();
        g[3 + 1] = S::one();
        g[3 + 2] = x[0];
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y.copy_from_slice(&x[..2]);
    }
}
