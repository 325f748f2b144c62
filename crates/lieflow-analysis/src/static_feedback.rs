//! Static input-output linearization and decoupling: the closed loop under
//! u = A(x)⁻¹ (v − b(x)), which is again a control-affine system.

use lieflow_core::{ControlAffine, LieError, Scalar, Signature};
use num_dual::linalg::LU;

use crate::decoupling::decoupling_generic;
use crate::{AnalysisError, Result};

/// The system under the decoupling feedback u = α(x) + β(x) v with
///
/// ```text
/// α(x) = −A(x)⁻¹ b(x),   β(x) = A(x)⁻¹,
/// ẋ = f(x) + g(x) α(x) + g(x) β(x) v,   y = h(x),
/// ```
///
/// so that yᵢ^(rᵢ) = vᵢ (Isidori 1995, §5.3). A and b are computed inside the model's
/// generic evaluation (Taylor path, `num_dual::linalg::LU`), so the closed loop can itself be
/// differentiated, analysed and simulated. Where A(x) is singular its evaluation is NaN,
/// which every engine function reports as a non-finite value at that point.
#[derive(Debug, Clone)]
pub struct StaticDecoupling<'a, Sys> {
    system: &'a Sys,
    degrees: Vec<usize>,
    signature: Signature,
}

impl<'a, Sys: ControlAffine> StaticDecoupling<'a, Sys> {
    /// The decoupled closed loop of a square system with relative degrees `degrees`.
    pub fn new(system: &'a Sys, degrees: &[usize]) -> Result<Self> {
        let s = system.signature();
        if s.p() != s.m() {
            return Err(AnalysisError::NotSquare {
                outputs: s.p(),
                inputs: s.m(),
            });
        }
        if degrees.len() != s.p() {
            return Err(LieError::DimensionMismatch {
                what: "relative degrees",
                expected: s.p(),
                found: degrees.len(),
            }
            .into());
        }
        if let Some(i) = degrees.iter().position(|&r| r == 0 || r > s.n()) {
            return Err(AnalysisError::NoRelativeDegree {
                output: i,
                name: s.outputs()[i].clone(),
            });
        }
        let inputs: Vec<String> = (1..=s.m()).map(|j| format!("v{j}")).collect();
        let signature = s.with_inputs(format!("{}_decoupled", s.name()), inputs)?;
        Ok(Self {
            system,
            degrees: degrees.to_vec(),
            signature,
        })
    }

    /// The relative degrees the feedback was built for.
    pub fn relative_degree(&self) -> &[usize] {
        &self.degrees
    }

    /// α(x) (m) and β(x) (m × m, column-major), or `None` where A(x) is singular.
    pub fn feedback<S: Scalar>(&self, x: &[S]) -> Option<(Vec<S>, Vec<S>)> {
        let (a, b) = decoupling_generic(self.system, &self.degrees, x);
        let lu = LU::new(a).ok()?;
        let alpha = lu.solve(&-b);
        let beta = lu.inverse();
        Some((
            alpha.iter().copied().collect(),
            beta.iter().copied().collect(),
        ))
    }
}

impl<Sys: ControlAffine> ControlAffine for StaticDecoupling<'_, Sys> {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let (n, m) = (self.signature.n(), self.signature.m());
        self.system.drift(x, f);
        let Some((alpha, _)) = self.feedback(x) else {
            return f.fill(S::from(f64::NAN));
        };
        let mut g = vec![S::zero(); n * m];
        self.system.input_fields(x, &mut g);
        for (j, &aj) in alpha.iter().enumerate() {
            for (fi, &gij) in f.iter_mut().zip(&g[j * n..(j + 1) * n]) {
                *fi += gij * aj;
            }
        }
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g_out: &mut [S]) {
        let (n, m) = (self.signature.n(), self.signature.m());
        let Some((_, beta)) = self.feedback(x) else {
            return g_out.fill(S::from(f64::NAN));
        };
        let mut g = vec![S::zero(); n * m];
        self.system.input_fields(x, &mut g);
        for k in 0..m {
            for i in 0..n {
                g_out[k * n + i] =
                    (0..m).fold(S::zero(), |acc, j| acc + g[j * n + i] * beta[k * m + j]);
            }
        }
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.system.output(x, y);
    }
}
