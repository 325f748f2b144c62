//! Evaluating a quantity over the seeded samples of a system's domain, skipping the samples
//! where the model is not finite.

use lieflow_core::{LieError, System, enough_samples};
use serde::Serialize;

use crate::{AnalysisConfig, Result};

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
/// [`LieError::TooFewSamples`]).
pub(crate) fn over_samples<T>(
    system: &System,
    config: &AnalysisConfig,
    mut quantity: impl FnMut(&[f64]) -> std::result::Result<T, LieError>,
) -> Result<Evaluated<T>> {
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
