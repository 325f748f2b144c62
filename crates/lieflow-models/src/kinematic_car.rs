//! The kinematic car (rear-wheel drive, front-wheel steering): De Luca, Oriolo & Samson,
//! "Feedback control of a nonholonomic car-like robot", in *Robot Motion Planning and
//! Control* (Laumond, ed.), LNCIS 229, 1998, §3.

use lieflow_core::{ControlAffine, Domain, Result, Scalar, Signature};

/// A car with wheelbase ℓ, rear-axle midpoint (x, y), heading θ and steering angle φ, driven
/// by its forward speed v and its steering rate ω, with the rear-axle midpoint as output:
///
/// ```text
/// x = (x, y, θ, φ),   u = (v, ω),
/// f = 0,   g_v = (cos θ, sin θ, tan φ / ℓ, 0),   g_ω = (0, 0, 0, 1),   y = (x, y).
/// ```
///
/// Known answers: relative degrees (1, 1) with the decoupling matrix [[cos θ, 0], [sin θ, 0]]
/// of rank 1 (no static decoupling); the dynamic extension needs two integrators on the
/// forward speed, after which the relative degrees are (3, 3) and 3 + 3 = 4 + 2: full
/// linearization, singular where v = 0 (De Luca et al., §3.3).
///
/// Sampling box: x, y ∈ [−2, 2], θ ∈ [−3, 3], φ ∈ [−1, 1] (|φ| < π/2).
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicCar {
    /// The wheelbase ℓ (m).
    pub wheelbase: f64,
    signature: Signature,
}

impl KinematicCar {
    /// The car with wheelbase ℓ.
    pub fn new(wheelbase: f64) -> Result<Self> {
        let signature = Signature::new(
            "kinematic_car",
            &["x", "y", "theta", "phi"],
            &["v", "omega"],
            &["x", "y"],
            Domain::new(vec![-2.0, -2.0, -3.0, -1.0], vec![2.0, 2.0, 3.0, 1.0])?,
        )?;
        Ok(Self {
            wheelbase,
            signature,
        })
    }
}

impl ControlAffine for KinematicCar {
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
        g[2] = x[3].tan() / self.wheelbase;
        g[4 + 3] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y.copy_from_slice(&x[..2]);
    }
}
