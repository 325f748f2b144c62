//! The computed-torque feedback (29) and the closed loop (30).

use lieflow_core::{ControlAffine, Scalar, Signature};
use nalgebra::{DMatrix, DVector};
use num_dual::linalg::LU;

use crate::linalg::{check_point, conditioning};
use crate::{ConstrainedDynamics, MechError, MechanicalSystem, NullSpaceBasis, Result};

/// The computed-torque feedback of a constrained system with as many inputs as speeds,
///
/// ```text
/// τ = α(x) + β(x) μ,   α = (SᵀE)⁻¹ (SᵀMṠη + SᵀV),   β = (SᵀE)⁻¹ SᵀMS,
/// ```
///
/// (the paper's (29), where SᵀE = I), and the closed loop ẋ = f + g α + g β μ, which is
/// (30): f¹ = (S η, 0), g¹ = (0, I), η̇ = μ. The closed loop is evaluated from f, g, α and β
/// as written (not simplified), so it is (30) only as far as the pipeline is right; it is a
/// [`ControlAffine`] system with inputs `mu1`, `mu2`, … . Where SᵀE or SᵀMS is singular the
/// fields are NaN; [`ComputedTorque::torque_at`] gives the typed error.
#[derive(Debug, Clone)]
pub struct ComputedTorque<Sys, B> {
    dynamics: ConstrainedDynamics<Sys, B>,
    signature: Signature,
}

impl<Sys: MechanicalSystem, B: NullSpaceBasis<Sys>> ComputedTorque<Sys, B> {
    /// The feedback for `dynamics`; SᵀE must be square (m = n − k).
    pub fn new(dynamics: ConstrainedDynamics<Sys, B>) -> Result<Self> {
        let (r, m) = (dynamics.speeds(), dynamics.signature().m());
        if r != m {
            return Err(MechError::InputMapNotSquare {
                speeds: r,
                inputs: m,
            });
        }
        let inputs = (1..=m).map(|j| format!("mu{j}")).collect();
        let base = dynamics.signature();
        let signature = base.with_inputs(format!("{}_computed_torque", base.name()), inputs)?;
        Ok(Self {
            dynamics,
            signature,
        })
    }

    /// The open-loop dynamics (28).
    pub fn dynamics(&self) -> &ConstrainedDynamics<Sys, B> {
        &self.dynamics
    }

    /// (α(x), β(x)), or `None` where SᵀE is exactly singular.
    pub fn feedback<S: Scalar>(&self, x: &[S]) -> Option<(DVector<S>, DMatrix<S>)> {
        let t = self.dynamics.terms(x);
        let inverse = LU::new(t.reduced_inputs).ok()?.inverse();
        Some((&inverse * &t.reduced_bias, &inverse * &t.reduced_inertia))
    }

    /// τ = α(x) + β(x) μ at a plain point, checked: the dynamics' checks, then SᵀE regular.
    pub fn torque_at(&self, x: &[f64], mu: &[f64]) -> Result<DVector<f64>> {
        let t = self.dynamics.terms_at(x)?;
        check_point(mu, self.signature.m(), "new inputs μ")?;
        let tol = self.dynamics.tolerance();
        let ratio = conditioning(&t.reduced_inputs);
        if ratio < tol {
            return Err(MechError::SingularInputMap {
                ratio,
                tol,
                point: x[..self.dynamics.system().signature().n()].to_vec(),
            });
        }
        let lu = LU::new(t.reduced_inputs).map_err(|_| MechError::SingularInputMap {
            ratio: 0.0,
            tol,
            point: x.to_vec(),
        })?;
        let rhs = &t.reduced_bias + &t.reduced_inertia * DVector::from_column_slice(mu);
        Ok(lu.solve(&rhs))
    }
}

impl<Sys: MechanicalSystem, B: NullSpaceBasis<Sys>> ControlAffine for ComputedTorque<Sys, B> {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let (dim, m) = (self.signature.n(), self.signature.m());
        let Some((alpha, _)) = self.feedback(x) else {
            return out.fill(S::from(f64::NAN));
        };
        let mut g = vec![S::zero(); dim * m];
        self.dynamics.drift(x, out);
        self.dynamics.input_fields(x, &mut g);
        for (i, o) in out.iter_mut().enumerate() {
            *o += (0..m).fold(S::zero(), |acc, j| acc + g[j * dim + i] * alpha[j]);
        }
    }

    fn input_fields<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let (dim, m) = (self.signature.n(), self.signature.m());
        let Some((_, beta)) = self.feedback(x) else {
            return out.fill(S::from(f64::NAN));
        };
        let mut g = vec![S::zero(); dim * m];
        self.dynamics.input_fields(x, &mut g);
        for k in 0..m {
            for i in 0..dim {
                out[k * dim + i] =
                    (0..m).fold(S::zero(), |acc, j| acc + g[j * dim + i] * beta[(j, k)]);
            }
        }
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.dynamics.output(x, y);
    }
}
