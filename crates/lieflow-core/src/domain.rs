//! Sampling boxes and the seeded generator behind every generic check.

use crate::{LieError, Result};

/// A box ∏ [loᵢ, hiᵢ] in state space from which generic checks draw their sample points.
///
/// A structural property ("L_g L_f h vanishes identically", "D₂ has rank 4") is decided at many
/// points of this box, so the box should cover the region the user cares about, away from
/// nothing in particular: the analyses report the samples where a property fails as the
/// singular set.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Domain {
    /// The box with the given corners; every bound finite and `lo[i] <= hi[i]`.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Result<Self> {
        if lo.len() != hi.len() {
            return Err(LieError::DimensionMismatch {
                what: "domain upper corner",
                expected: lo.len(),
                found: hi.len(),
            });
        }
        for (state, (&l, &h)) in lo.iter().zip(&hi).enumerate() {
            if !(l.is_finite() && h.is_finite() && l <= h) {
                return Err(LieError::InvalidDomain {
                    state,
                    lo: l,
                    hi: h,
                });
            }
        }
        Ok(Self { lo, hi })
    }

    /// The cube [-half_width, half_width]ⁿ.
    pub fn cube(n: usize, half_width: f64) -> Result<Self> {
        Self::new(vec![-half_width; n], vec![half_width; n])
    }

    /// Number of states.
    pub fn dim(&self) -> usize {
        self.lo.len()
    }

    /// Lower corner.
    pub fn lo(&self) -> &[f64] {
        &self.lo
    }

    /// Upper corner.
    pub fn hi(&self) -> &[f64] {
        &self.hi
    }

    /// The width hiᵢ − loᵢ of each side, or 1 where the side is degenerate: the natural unit
    /// of each state, used to scale rank decisions so they do not depend on the units chosen.
    pub fn scales(&self) -> Vec<f64> {
        self.lo
            .iter()
            .zip(&self.hi)
            .map(|(l, h)| if h > l { h - l } else { 1.0 })
            .collect()
    }

    /// `count` points drawn uniformly from the box with [`SplitMix64`] seeded by `seed`,
    /// component by component in row-major order: xᵢ = loᵢ + (hiᵢ − loᵢ)·u with u ∈ [0, 1).
    pub fn sample(&self, count: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
        if count == 0 {
            return Err(LieError::EmptyCount {
                what: "sample count",
            });
        }
        let mut rng = SplitMix64::new(seed);
        Ok((0..count)
            .map(|_| {
                self.lo
                    .iter()
                    .zip(&self.hi)
                    .map(|(&l, &h)| l + (h - l) * rng.next_unit())
                    .collect()
            })
            .collect())
    }
}

/// The sample points of a generic check: `count` points drawn from the box with a seed, then
/// (unless turned off) the *probes* — the centre of the box, and the first
/// [`Sampling::PROBED_SAMPLES`] random points with one coordinate at a time moved to the
/// centre of its side.
///
/// Random points almost never hit a singular set, but singular sets very often lie on such
/// hyperplanes (a velocity or a position equal to zero: x₁ x₄ = 0 for the ball and beam, zero
/// wheel speed for the robot), so the probes let the reports show them. The generic answer is
/// still decided by consensus, which the random points dominate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Sampling {
    count: usize,
    seed: u64,
    probes: bool,
}

impl Sampling {
    /// The default number of samples of a generic check.
    pub const DEFAULT_COUNT: usize = 64;
    /// The default seed.
    pub const DEFAULT_SEED: u64 = 20_240_601;
    /// How many random points are probed coordinate by coordinate.
    pub const PROBED_SAMPLES: usize = 4;

    /// `count >= 1` random points from `seed`, followed by the probes.
    pub fn new(count: usize, seed: u64) -> Result<Self> {
        if count == 0 {
            Err(LieError::EmptyCount {
                what: "sample count",
            })
        } else {
            Ok(Self {
                count,
                seed,
                probes: true,
            })
        }
    }

    /// The same sampling without the probes: random points only.
    pub fn without_probes(self) -> Self {
        Self {
            probes: false,
            ..self
        }
    }

    /// Number of random points.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Whether the probes are added.
    pub fn probes(&self) -> bool {
        self.probes
    }

    /// The points drawn from `domain`: the random ones, then the probes.
    pub fn points(&self, domain: &Domain) -> Result<Vec<Vec<f64>>> {
        let mut points = domain.sample(self.count, self.seed)?;
        if self.probes {
            let centre: Vec<f64> = domain
                .lo()
                .iter()
                .zip(domain.hi())
                .map(|(l, h)| 0.5 * (l + h))
                .collect();
            let mut probes = vec![centre.clone()];
            for x in points.iter().take(Self::PROBED_SAMPLES) {
                for (i, &c) in centre.iter().enumerate() {
                    let mut p = x.clone();
                    p[i] = c;
                    probes.push(p);
                }
            }
            points.extend(probes);
        }
        Ok(points)
    }
}

impl Default for Sampling {
    fn default() -> Self {
        Self {
            count: Self::DEFAULT_COUNT,
            seed: Self::DEFAULT_SEED,
            probes: true,
        }
    }
}

/// The SplitMix64 generator (Steele, Lea & Flood 2014): tiny, seedable, and identical on every
/// platform, so sample points — and the verdicts drawn from them — are reproducible.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1) with 53 random bits: `(next_u64() >> 11) · 2⁻⁵³`.
    pub fn next_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * f64::powi(2.0, -53)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_published_stream() {
        // First outputs for seed 20240601, as listed in shared/bench/WORKLOADS.md §7.
        let mut rng = SplitMix64::new(20_240_601);
        assert_eq!(rng.next_u64(), 0x0687_6576_7c3c_f2f8);
        assert_eq!(rng.next_u64(), 0xa253_9ed8_ea3f_7e6b);
        assert_eq!(rng.next_u64(), 0x0220_7029_b717_51b7);
    }

    #[test]
    fn robot_point_zero_is_reproduced_bit_for_bit() -> Result<()> {
        let domain = Domain::new(
            vec![-1.0, -1.0, -10.0, -10.0, -2.0, -2.0],
            vec![1.0, 1.0, 10.0, 10.0, 2.0, 2.0],
        )?;
        let points = domain.sample(1, 20_240_601)?;
        let expected = [
            -0.9489930316408608,
            0.2681768950610566,
            -9.83385066634417,
            6.582307756035224,
            -1.9077558038401854,
            -1.5215352032961231,
        ];
        assert_eq!(points[0], expected);
        Ok(())
    }

    #[test]
    fn bad_boxes_are_rejected() {
        assert!(matches!(
            Domain::new(vec![1.0], vec![0.0]),
            Err(LieError::InvalidDomain { state: 0, .. })
        ));
        assert!(matches!(
            Domain::new(vec![f64::NAN], vec![0.0]),
            Err(LieError::InvalidDomain { .. })
        ));
        assert!(matches!(
            Domain::new(vec![0.0, 0.0], vec![1.0]),
            Err(LieError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            Domain::cube(2, 1.0).and_then(|d| d.sample(0, 1)),
            Err(LieError::EmptyCount { .. })
        ));
    }
}
