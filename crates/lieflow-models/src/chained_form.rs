//! The chained form of Murray & Sastry (*Nonholonomic motion planning: steering using
//! sinusoids*, IEEE TAC 38(5), 1993): the kinematic car with n − 4 trailers in chained
//! coordinates.

use lieflow_core::{ControlAffine, Domain, LieError, Result, Scalar, Signature};

/// The two-input chained form with n ≥ 3 states:
///
/// ```text
/// ẋ₁ = u₁,   ẋ₂ = u₂,   ẋᵢ = xᵢ₋₁ u₁  (i = 3, …, n),
/// f(x) = 0,   g₁ = (1, 0, x₂, x₃, …, xₙ₋₁),   g₂ = e₂,   y = (x₁, xₙ).
/// ```
///
/// Known answers (Murray & Sastry 1993; the flat outputs of Fliess, Lévine, Martin & Rouchon
/// 1995): drift-free and accessible (ad_{g₁}^k g₂ reach every direction), the decoupling
/// matrix [[1, 0], [xₙ₋₁, 0]] has rank 1, and the dynamic extension needs n − 2 steps of one
/// integrator on u₁ each; the extended system of 2n − 2 states has relative degrees
/// (n − 1, n − 1), is fully linearized, and is singular only where u₁ = ξ₁ = 0 (det = ξ₁^(n−2)).
/// n = 3 is the unicycle in chained coordinates, n = 4 the kinematic car, n = 5 the car with
/// one trailer.
///
/// Sampling box: the cube [−1, 1]ⁿ.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainedForm {
    signature: Signature,
}

impl ChainedForm {
    /// The chained form with `n ≥ 3` states.
    pub fn new(n: usize) -> Result<Self> {
        if n < 3 {
            return Err(LieError::DimensionMismatch {
                what: "chained form states (at least 3)",
                expected: 3,
                found: n,
            });
        }
        let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        let signature = Signature::from_names(
            format!("chained_form_{n}"),
            states.clone(),
            vec!["u1".to_string(), "u2".to_string()],
            vec![states[0].clone(), states[n - 1].clone()],
            Domain::cube(n, 1.0)?,
        )?;
        Ok(Self { signature })
    }
}

impl ControlAffine for ChainedForm {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, _x: &[S], f: &mut [S]) {
        f.fill(S::zero());
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let n = x.len();
        g.fill(S::zero());
        g[0] = S::one();
        g[2..n].copy_from_slice(&x[1..n - 1]);
        g[n + 1] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
        y[1] = x[x.len() - 1];
    }
}
