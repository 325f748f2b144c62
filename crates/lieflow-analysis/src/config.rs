//! The settings every sampling-based analysis shares.

use lieflow_core::{RankPolicy, Sampling};
use serde::Serialize;

use crate::Result;

/// How generic answers are decided: the samples, the rank policy, the zero test.
///
/// **The zero test.** A quantity such as L_gⱼ L_f^k hᵢ(x) = Σₗ ∂ₗφ(x) gⱼₗ(x) (φ = L_f^k hᵢ) is
/// taken to vanish at x when
///
/// ```text
/// |Σₗ ∂ₗφ gⱼₗ|  ≤  zero_rtol · Σₗ |∂ₗφ| |gⱼₗ|,
/// ```
///
/// i.e. relative to the size of the terms that cancel — which is invariant under changes of
/// the units of states and of time. An exact zero (all terms zero) always vanishes. It is
/// *identically* zero when it vanishes at every usable sample, and the samples where a
/// generically non-zero quantity vanishes form the reported singular set.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct AnalysisConfig {
    sampling: Sampling,
    rank: RankPolicy,
}

impl AnalysisConfig {
    /// A validated configuration: `samples >= 1`, tolerances finite and in (0, 1).
    pub fn new(samples: usize, seed: u64, rank_rtol: f64, zero_rtol: f64) -> Result<Self> {
        Ok(Self {
            sampling: Sampling::new(samples, seed)?,
            rank: RankPolicy::new(rank_rtol)?.with_zero_rtol(zero_rtol)?,
        })
    }

    /// The same configuration with another number of samples.
    pub fn with_samples(self, samples: usize) -> Result<Self> {
        Ok(Self {
            sampling: Sampling::new(samples, self.sampling.seed())?,
            ..self
        })
    }

    /// The same configuration with another seed.
    pub fn with_seed(self, seed: u64) -> Result<Self> {
        Ok(Self {
            sampling: Sampling::new(self.sampling.count(), seed)?,
            ..self
        })
    }

    /// The sample points (count, seed).
    pub fn sampling(&self) -> &Sampling {
        &self.sampling
    }

    /// The rank policy.
    pub fn rank_policy(&self) -> &RankPolicy {
        &self.rank
    }

    /// The relative threshold of the zero test (default
    /// [`RankPolicy::DEFAULT_ZERO_RTOL`]: far above AD round-off, far below genuine values).
    pub fn zero_rtol(&self) -> f64 {
        self.rank.zero_rtol()
    }

    /// Whether Σₗ aₗ bₗ = `value` vanishes relative to the terms Σₗ |aₗ| |bₗ| = `terms`.
    pub fn vanishes(&self, value: f64, terms: f64) -> bool {
        self.rank.vanishes(value, terms)
    }
}
