//! A non-minimum-phase linear system: the controllable realization of
//! G(s) = (s − 1)/(s² + s + 1) (Isidori, *Nonlinear Control Systems*, §4.3; Khalil,
//! *Nonlinear Systems*, 3rd ed., §13.2).

use lieflow_core::{ControlAffine, Domain, Result, Scalar, Signature};

/// The companion-form realization of G(s) = (s − 1)/(s² + s + 1):
///
/// ```text
/// x = (x₁, x₂),   ẋ₁ = x₂,   ẋ₂ = −x₁ − x₂ + u,   y = x₂ − x₁,
/// f(x) = (x₂, −x₁ − x₂),   g = (0, 1),   h(x) = x₂ − x₁.
/// ```
///
/// Known answers: relative degree 1 (L_g h = 1 everywhere); the zero dynamics live on y = 0,
/// i.e. x₂ = x₁, where ẋ₁ = x₁: unstable, the transmission zero at s = +1 (non-minimum
/// phase). The system is controllable (hence input-state linearizable: it is linear).
///
/// Sampling box: the square [−1, 1]².
#[derive(Debug, Clone, PartialEq)]
pub struct NonMinimumPhase {
    signature: Signature,
}

impl NonMinimumPhase {
    /// The system (it has no parameters).
    pub fn new() -> Result<Self> {
        let signature = Signature::new(
            "non_minimum_phase",
            &["x1", "x2"],
            &["u"],
            &["y"],
            Domain::cube(2, 1.0)?,
        )?;
        Ok(Self { signature })
    }
}

impl ControlAffine for NonMinimumPhase {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = x[1];
        f[1] = -x[0] - x[1];
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g[0] = S::zero();
        g[1] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[1] - x[0];
    }
}
