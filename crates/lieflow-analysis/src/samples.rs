//! Evaluating a quantity over the seeded samples of a system's domain, skipping the samples
//! where the model is not finite.

use lieflow_core::{LieError, Signature, System, enough_samples};
use serde::Serialize;

use crate::{AnalysisConfig, AnalysisError, Result};

/// The memory the analyses may keep for their samples: 8 GiB. A sample count whose
/// [`sample_bytes`] would exceed it is refused ([`AnalysisError::TooManySamples`]) before a
/// point is drawn.
pub const SAMPLE_MEMORY_BUDGET: usize = 8 << 30;

/// An upper estimate of the bytes an analysis keeps per sample of a system with n states,
/// m inputs and p outputs,
///
/// ```text
/// 2048 + n·(1024 + 32·p·m),
/// ```
///
/// for the point, the tables L_gⱼ L_f^k hᵢ (k < n) with their term sizes, and the rank
/// reports. (Measured as the growth of peak memory between two sample counts of
/// `lieflow analyze`: 2.0 kB for the unicycle, 3.4 kB for PVTOL, 6.1 kB for the chained form
/// with 12 states, where this gives 5.5, 8.9 and 15.9 kB.)
pub fn sample_bytes(n: usize, m: usize, p: usize) -> usize {
    let per_state = p.saturating_mul(m).saturating_mul(32).saturating_add(1024);
    n.saturating_mul(per_state).saturating_add(2048)
}

/// Refuses a sample count whose memory ([`sample_bytes`] each) would exceed
/// [`SAMPLE_MEMORY_BUDGET`].
pub(crate) fn check_sample_budget(signature: &Signature, config: &AnalysisConfig) -> Result<()> {
    let per_sample = sample_bytes(signature.n(), signature.m(), signature.p());
    let max = SAMPLE_MEMORY_BUDGET / per_sample;
    let samples = config.sampling().count();
    if samples > max {
        return Err(AnalysisError::TooManySamples {
            samples,
            max,
            per_sample,
            budget: SAMPLE_MEMORY_BUDGET,
        });
    }
    Ok(())
}

/// One sample point where a generic property fails, with the figure that shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SingularSample {
    /// Index of the sample among those drawn.
    pub index: usize,
    /// The point.
    pub point: Vec<f64>,
    /// The figure behind the decision (a zero-test ratio, or a rank).
    pub value: f64,
}

/// The usable samples of a system with the value of a quantity at each.
pub(crate) struct Evaluated<T> {
    /// (sample index, point, value) for every usable sample.
    pub values: Vec<(usize, Vec<f64>, T)>,
    /// Samples drawn.
    pub total: usize,
    /// Samples skipped because the model was not finite there.
    pub skipped: usize,
}

/// Evaluates `quantity` at every sample of the system's domain. Samples where the model gives
/// a non-finite value, or where no SVD converges, are skipped and counted; other errors are
/// returned; too many skips are an error ([`lieflow_core::enough_samples`]:
/// [`LieError::TooFewSamples`]), and so is a count beyond the memory budget
/// ([`AnalysisError::TooManySamples`]).
pub(crate) fn over_samples<T>(
    system: &System,
    config: &AnalysisConfig,
    mut quantity: impl FnMut(&[f64]) -> std::result::Result<T, LieError>,
) -> Result<Evaluated<T>> {
    check_sample_budget(system.signature(), config)?;
    let points = config.sampling().points(system.signature().domain())?;
    let total = points.len();
    let mut values = Vec::with_capacity(total);
    for (index, x) in points.into_iter().enumerate() {
        match quantity(&x) {
            Ok(v) => values.push((index, x, v)),
            // Not finite there, or a rank decision no SVD could take: not used.
            Err(LieError::NonFinite { .. } | LieError::SvdNoConvergence { .. }) => {}
            Err(e) => return Err(e.into()),
        }
    }
    let skipped = total - values.len();
    enough_samples(values.len(), total)?;
    Ok(Evaluated {
        values,
        total,
        skipped,
    })
}
