//! The preliminary feedback that makes m chosen states pure integrators of new inputs, as the
//! computed-torque feedback (29) of Yun & Yamamoto turns the dynamics (28) into (30).

use lieflow_core::{ControlAffine, LieError, Scalar, Signature};
use nalgebra::{DMatrix, DVector};
use num_dual::linalg::LU;

use crate::Result;

/// The system under u = β(x) μ + α(x) with
///
/// ```text
/// β(x) = G_S(x)⁻¹,   α(x) = −G_S(x)⁻¹ f_S(x),
/// ```
///
/// where f_S and G_S are the rows of f and g of the m chosen states S. Then ẋ_S = μ: for a
/// mechanical system ẋ = (S(q)η, −(SᵀMS)⁻¹(SᵀMṠη + SᵀV)) + (0, (SᵀMS)⁻¹) τ with S = η this
/// is the computed-torque feedback τ = SᵀMṠη + SᵀV + SᵀMS μ of the paper's (29), and the
/// result is its (30). Input-state linearizability, relative degrees and decoupling are
/// invariant under such a regular feedback; it only simplifies the fields. Where G_S(x) is
/// singular the fields evaluate to NaN (reported by the engine as non-finite).
#[derive(Debug, Clone)]
pub struct ComputedTorque<'a, Sys> {
    system: &'a Sys,
    states: Vec<usize>,
    signature: Signature,
}

impl<'a, Sys: ControlAffine> ComputedTorque<'a, Sys> {
    /// The feedback that makes the states `states` (m distinct indices) integrators of μ.
    pub fn new(system: &'a Sys, states: &[usize]) -> Result<Self> {
        let s = system.signature();
        if states.len() != s.m() {
            return Err(LieError::DimensionMismatch {
                what: "integrator states (one per input)",
                expected: s.m(),
                found: states.len(),
            }
            .into());
        }
        for (k, &i) in states.iter().enumerate() {
            if i >= s.n() || states[..k].contains(&i) {
                return Err(LieError::IndexOutOfRange {
                    what: "integrator state (distinct, below n)",
                    index: i,
                    count: s.n(),
                }
                .into());
            }
        }
        let inputs: Vec<String> = (1..=s.m()).map(|j| format!("mu{j}")).collect();
        let signature = s.with_inputs(format!("{}_computed_torque", s.name()), inputs)?;
        Ok(Self {
            system,
            states: states.to_vec(),
            signature,
        })
    }

    /// (f, g, G_S⁻¹) at x, or `None` where G_S is singular.
    fn parts<S: Scalar>(&self, x: &[S]) -> Option<(Vec<S>, Vec<S>, DMatrix<S>)> {
        let (n, m) = (self.signature.n(), self.signature.m());
        let mut f = vec![S::zero(); n];
        let mut g = vec![S::zero(); n * m];
        self.system.drift(x, &mut f);
        self.system.input_fields(x, &mut g);
        let gs = DMatrix::from_fn(m, m, |r, j| g[j * n + self.states[r]]);
        let inverse = LU::new(gs).ok()?.inverse();
        Some((f, g, inverse))
    }
}

impl<Sys: ControlAffine> ControlAffine for ComputedTorque<'_, Sys> {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let (n, m) = (self.signature.n(), self.signature.m());
        let Some((f, g, inverse)) = self.parts(x) else {
            return out.fill(S::from(f64::NAN));
        };
        let fs = DVector::from_fn(m, |r, _| f[self.states[r]]);
        let alpha = -(inverse * fs);
        for i in 0..n {
            out[i] = f[i] + (0..m).fold(S::zero(), |acc, j| acc + g[j * n + i] * alpha[j]);
        }
    }

    fn input_fields<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let (n, m) = (self.signature.n(), self.signature.m());
        let Some((_, g, inverse)) = self.parts(x) else {
            return out.fill(S::from(f64::NAN));
        };
        for k in 0..m {
            for i in 0..n {
                out[k * n + i] =
                    (0..m).fold(S::zero(), |acc, j| acc + g[j * n + i] * inverse[(j, k)]);
            }
        }
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.system.output(x, y);
    }
}
