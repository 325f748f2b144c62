//! The ball and beam (Hauser, Sastry & Kokotović, IEEE TAC 37(3), 1992).

use lieflow_core::{ControlAffine, Domain, Result, Scalar, Signature};

/// A ball rolling on a beam whose angular acceleration is the input:
///
/// ```text
/// x = (r, ṙ, θ, θ̇),   f(x) = (x₂, B (x₁ x₄² − G sin x₃), x₄, 0),   g = (0, 0, 0, 1),   y = r,
/// ```
///
/// B = m / (J_b/R² + m). Known answers: not input-state linearizable (D₃ is not involutive);
/// L_g h = L_g L_f h = 0 and L_g L_f² h = 2 B x₁ x₄, which vanishes on the set x₁ x₄ = 0
/// (containing the origin) without vanishing identically: the relative degree is 3 at
/// generic points and not defined on that set. (Hauser, Sastry & Kokotović drop this term to
/// get an approximate model of relative degree 4.)
#[derive(Debug, Clone, PartialEq)]
pub struct BallBeam {
    /// B = m / (J_b/R² + m).
    pub b: f64,
    /// Gravity G [m/s²].
    pub gravity: f64,
    signature: Signature,
}

impl BallBeam {
    /// The ball and beam with the given constants.
    pub fn new(b: f64, gravity: f64) -> Result<Self> {
        let signature = Signature::new(
            "ball_beam",
            &["r", "rdot", "theta", "thetadot"],
            &["u"],
            &["r"],
            Domain::new(vec![-1.0, -1.0, -0.7, -1.0], vec![1.0, 1.0, 0.7, 1.0])?,
        )?;
        Ok(Self {
            b,
            gravity,
            signature,
        })
    }
}

impl ControlAffine for BallBeam {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = x[1];
        f[1] = (x[0] * x[3] * x[3] - x[2].sin() * self.gravity) * self.b;
        f[2] = x[3];
        f[3] = S::zero();
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.fill(S::zero());
        g[3] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
    }
}
