//! The planar vertical take-off and landing aircraft (Hauser, Sastry & Meyer, *Nonlinear
//! control design for slightly non-minimum phase systems: application to V/STOL aircraft*,
//! Automatica 28(4), 1992).

use lieflow_core::{ControlAffine, Domain, LieError, Result, Scalar, Signature};

/// The PVTOL aircraft in the plane, with gravity normalised to 1: thrust u₁ along the body
/// axis, rolling moment u₂, and a coupling ε between the rolling moment and the lateral
/// force,
///
/// ```text
/// x = (x, ẋ, y, ẏ, θ, θ̇),   u = (u₁, u₂),   output (x, y),
/// ẍ = −u₁ sin θ + ε u₂ cos θ,   ÿ = u₁ cos θ + ε u₂ sin θ − 1,   θ̈ = u₂,
/// f(x) = (ẋ, 0, ẏ, −1, θ̇, 0),
/// g₁ = (0, −sin θ, 0, cos θ, 0, 0),   g₂ = (0, ε cos θ, 0, ε sin θ, 0, 1).
/// ```
///
/// Known answers:
/// - relative degrees (2, 2) with decoupling matrix [[−sin θ, ε cos θ], [cos θ, ε sin θ]],
///   det = −ε;
/// - ε = 0: the decoupling matrix is singular everywhere; two integrators on the thrust
///   (state (x, ẋ, y, ẏ, θ, θ̇, u₁, u̇₁), inputs (ü₁, u₂)) give relative degrees (4, 4) with
///   decoupling matrix [[−sin θ, −u₁ cos θ], [cos θ, −u₁ sin θ]] of determinant u₁: full
///   linearization 4 + 4 = 6 + 2 where u₁ ≠ 0;
/// - ε ≠ 0: decouplable by static feedback, but non-minimum phase: on y ≡ 0 the zero
///   dynamics are ε θ̈ = sin θ — for the physical ε > 0 a saddle at θ = 0, unstable (for
///   ε < 0 an undamped pendulum, still not asymptotically stable).
///
/// Sampling box: x, y ∈ [−2, 2], ẋ, ẏ, θ̇ ∈ [−1, 1], θ ∈ [−1.2, 1.2].
#[derive(Debug, Clone, PartialEq)]
pub struct Pvtol {
    /// The coupling ε between rolling moment and lateral force (small; 0 for the ideal model).
    pub epsilon: f64,
    signature: Signature,
}

impl Pvtol {
    /// The aircraft with coupling `epsilon` (finite).
    pub fn new(epsilon: f64) -> Result<Self> {
        if !epsilon.is_finite() {
            return Err(LieError::NonFiniteEntry {
                what: "PVTOL coupling epsilon",
                index: 0,
                value: epsilon,
            });
        }
        let signature = Signature::new(
            "pvtol",
            &["x", "xdot", "y", "ydot", "theta", "thetadot"],
            &["u1", "u2"],
            &["x", "y"],
            Domain::new(
                vec![-2.0, -1.0, -2.0, -1.0, -1.2, -1.0],
                vec![2.0, 1.0, 2.0, 1.0, 1.2, 1.0],
            )?,
        )?;
        Ok(Self { epsilon, signature })
    }
}

impl ControlAffine for Pvtol {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = x[1];
        f[1] = S::zero();
        f[2] = x[3];
        f[3] = -S::one();
        f[4] = x[5];
        f[5] = S::zero();
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let (s, c) = x[4].sin_cos();
        g.fill(S::zero());
        g[1] = -s;
        g[3] = c;
        g[6 + 1] = c * self.epsilon;
        g[6 + 3] = s * self.epsilon;
        g[6 + 5] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
        y[1] = x[2];
    }
}
