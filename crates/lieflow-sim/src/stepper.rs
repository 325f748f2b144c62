//! What one step of any method returns, and the checked evaluation of F.

use crate::dense::Dense;
use crate::{Dynamics, Singularity};

/// The work counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Counters {
    /// Evaluations of F on f64.
    pub rates: usize,
    /// Jacobians ∂F/∂(x, t) by dual numbers.
    pub jacobians: usize,
}

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum StepFailure {
    /// F is singular at a stage point.
    Singular(Singularity),
    /// F or the new state is not finite.
    NonFinite,
    /// The implicit method's matrix I − γhJ has no inverse.
    SingularIteration,
}

/// One attempted step from (t, x) to t + h.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Step {
    /// The new state x₁.
    pub x: Vec<f64>,
    /// F(t + h, x₁).
    pub f: Vec<f64>,
    /// The scaled norm of the local error estimate (≤ 1: accept), `None` for RK4.
    pub error: Option<f64>,
    /// The continuous extension over the step.
    pub dense: Dense,
}

/// The weights of the error norm: ‖e‖ = √(mean (eᵢ / (atol + rtol max(|x₀ᵢ|, |x₁ᵢ|)))²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
}

impl Tolerances {
    /// The scaled RMS norm of the error estimate `e` of the step from x₀ to x₁.
    pub(crate) fn norm(&self, e: &[f64], x0: &[f64], x1: &[f64]) -> f64 {
        let n = e.len().max(1) as f64;
        let sum: f64 = e
            .iter()
            .zip(x0.iter().zip(x1))
            .map(|(ei, (a, b))| {
                let sc = self.atol + self.rtol * a.abs().max(b.abs());
                (ei / sc) * (ei / sc)
            })
            .sum();
        (sum / n).sqrt()
    }
}

/// F(t, x) on f64, with finiteness checked.
pub(crate) fn rate<D: Dynamics>(
    d: &D,
    t: f64,
    x: &[f64],
    counters: &mut Counters,
) -> Result<Vec<f64>, StepFailure> {
    if x.iter().any(|v| !v.is_finite()) {
        return Err(StepFailure::NonFinite);
    }
    let mut dx = vec![0.0; x.len()];
    counters.rates += 1;
    d.rate(t, x, &mut dx).map_err(StepFailure::Singular)?;
    if dx.iter().all(|v| v.is_finite()) {
        Ok(dx)
    } else {
        Err(StepFailure::NonFinite)
    }
}

/// x + h Σ aⱼ kⱼ.
pub(crate) fn combine(x: &[f64], h: f64, terms: &[(f64, &[f64])]) -> Vec<f64> {
    (0..x.len())
        .map(|i| x[i] + h * terms.iter().fold(0.0, |acc, (a, k)| acc + a * k[i]))
        .collect()
}
