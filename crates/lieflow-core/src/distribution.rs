//! Numerical rank of a span of vectors, the decision behind every distribution test.

use faer::Mat;
use nalgebra::DMatrix;

use crate::{LieError, Result};

/// How a numerical rank is decided.
///
/// The columns are first made unit-free: row i is divided by the natural scale of state i (the
/// width of the system's sampling box, so a change of units of a state changes nothing), and
/// each non-zero column is normalised to unit length (so a change of the time unit, which
/// scales ad_f^k g by Tᵏ, changes nothing). Then, with σ₁ ≥ σ₂ ≥ … the singular values of the
/// scaled matrix (faer's SVD),
///
/// ```text
/// rank = #{ i : σᵢ > rtol · σ₁ }.
/// ```
///
/// The default `rtol = 1e-9` leaves seven orders of magnitude between the round-off of exact
/// AD values (~1e-16) and the smallest singular value accepted as non-zero. Normalising a
/// column of pure round-off would make it count; vectors that are sums of cancelling terms
/// (brackets) therefore go through [`numerical_rank_with_terms`], which zeroes such entries
/// first. The report gives the margin of every decision (how far the singular values are from the
/// threshold on either side).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RankPolicy {
    rtol: f64,
    zero_rtol: f64,
}

impl RankPolicy {
    /// The default relative threshold of singular values.
    pub const DEFAULT_RTOL: f64 = 1e-9;
    /// The default threshold of the zero test of entries (see [`numerical_rank_with_terms`]).
    pub const DEFAULT_ZERO_RTOL: f64 = 1e-10;

    /// A policy with relative threshold `rtol`, finite and in (0, 1), and the default zero
    /// test.
    pub fn new(rtol: f64) -> Result<Self> {
        Ok(Self {
            rtol: check_tolerance("rank tolerance", rtol)?,
            zero_rtol: Self::DEFAULT_ZERO_RTOL,
        })
    }

    /// The same policy with the zero-test threshold `zero_rtol`, finite and in (0, 1).
    pub fn with_zero_rtol(self, zero_rtol: f64) -> Result<Self> {
        Ok(Self {
            zero_rtol: check_tolerance("zero-test tolerance", zero_rtol)?,
            ..self
        })
    }

    /// The relative threshold of singular values.
    pub fn rtol(&self) -> f64 {
        self.rtol
    }

    /// The threshold of the zero test: an entry v computed as a sum of terms of total size t
    /// is taken as zero when |v| ≤ zero_rtol · t.
    pub fn zero_rtol(&self) -> f64 {
        self.zero_rtol
    }

    /// Whether a value whose terms have total size `terms` vanishes.
    pub fn vanishes(&self, value: f64, terms: f64) -> bool {
        value.abs() <= self.zero_rtol * terms
    }
}

fn check_tolerance(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 && value < 1.0 {
        Ok(value)
    } else {
        Err(LieError::InvalidTolerance { what, value })
    }
}

impl Default for RankPolicy {
    fn default() -> Self {
        Self {
            rtol: Self::DEFAULT_RTOL,
            zero_rtol: Self::DEFAULT_ZERO_RTOL,
        }
    }
}

/// The numerical rank of a set of vectors and the evidence behind it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RankReport {
    /// The numerical rank.
    pub rank: usize,
    /// Singular values of the scaled matrix, in non-increasing order.
    pub singular_values: Vec<f64>,
    /// The absolute threshold rtol · σ₁ the singular values were compared with.
    pub threshold: f64,
    /// How clearly the decision clears the threshold t on its closer side:
    /// min(σ_r / t, t / σ_{r+1}) (a missing side counts as ∞). A margin of 10⁶ means a
    /// singular value would have to move by six orders of magnitude to change the rank.
    pub margin: f64,
}

/// The numerical rank of vectors computed as sums of terms (Lie brackets, for which
/// [`crate::LieWord::eval_with_terms`] gives the sizes): entry (i, j) is first set to zero
/// when |vᵢⱼ| ≤ zero_rtol · termsᵢⱼ — a bracket that vanishes identically comes out of
/// floating point as round-off of the size of its cancelling terms, and must not count as a
/// direction after the columns are normalised. Then as [`numerical_rank`].
pub fn numerical_rank_with_terms(
    vectors: &DMatrix<f64>,
    terms: &DMatrix<f64>,
    scales: &[f64],
    policy: &RankPolicy,
) -> Result<RankReport> {
    if terms.shape() != vectors.shape() {
        return Err(LieError::DimensionMismatch {
            what: "term sizes of a span",
            expected: vectors.len(),
            found: terms.len(),
        });
    }
    let cleaned = vectors.zip_map(terms, |v, t| if policy.vanishes(v, t) { 0.0 } else { v });
    numerical_rank(&cleaned, scales, policy)
}

/// The numerical rank of the columns of `vectors` (n × k) under `policy`, with state scales
/// `scales` (length n; use [`crate::Domain::scales`], or ones).
pub fn numerical_rank(
    vectors: &DMatrix<f64>,
    scales: &[f64],
    policy: &RankPolicy,
) -> Result<RankReport> {
    let (n, k) = vectors.shape();
    if scales.len() != n {
        return Err(LieError::DimensionMismatch {
            what: "state scales",
            expected: n,
            found: scales.len(),
        });
    }
    if let Some(index) = scales.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(LieError::InvalidScale {
            what: "state scale",
            value: scales[index],
        });
    }
    if let Some(index) = vectors.iter().position(|v| !v.is_finite()) {
        return Err(LieError::NonFiniteEntry {
            what: "vectors of a span",
            index,
            value: vectors[index],
        });
    }
    if n == 0 || k == 0 {
        return Ok(RankReport {
            rank: 0,
            singular_values: Vec::new(),
            threshold: 0.0,
            margin: f64::INFINITY,
        });
    }
    let mut scaled = Mat::<f64>::from_fn(n, k, |i, j| vectors[(i, j)] / scales[i]);
    for j in 0..k {
        let norm = (0..n).map(|i| scaled[(i, j)].powi(2)).sum::<f64>().sqrt();
        if norm > 0.0 {
            for i in 0..n {
                scaled[(i, j)] /= norm;
            }
        }
    }
    let singular_values =
        singular_values_of(&scaled).ok_or(LieError::SvdNoConvergence { rows: n, cols: k })?;
    let sigma_max = singular_values.first().copied().unwrap_or(0.0);
    let threshold = policy.rtol * sigma_max;
    let rank = singular_values.iter().filter(|&&s| s > threshold).count();
    let above = match rank.checked_sub(1) {
        Some(last) => singular_values[last] / threshold,
        None => f64::INFINITY,
    };
    let below = match singular_values.get(rank) {
        Some(&next) if next > 0.0 => threshold / next,
        _ => f64::INFINITY,
    };
    let margin = above.min(below);
    Ok(RankReport {
        rank,
        singular_values,
        threshold,
        margin,
    })
}

/// The singular values of a matrix, largest first: faer's SVD, retried where it does not
/// converge on the transpose (the same singular values by another sequence of rotations) and
/// then by nalgebra's Golub–Kahan iteration without an iteration limit. `None` only if all
/// three fail.
fn singular_values_of(m: &Mat<f64>) -> Option<Vec<f64>> {
    if let Ok(values) = m.singular_values() {
        return Some(values);
    }
    if let Ok(values) = m.transpose().to_owned().singular_values() {
        return Some(values);
    }
    let matrix = DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)]);
    let svd = nalgebra::linalg::SVD::try_new(matrix, false, false, f64::EPSILON, 0)?;
    let mut values: Vec<f64> = svd.singular_values.iter().copied().collect();
    values.sort_by(|a, b| b.total_cmp(a));
    Some(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_of_simple_spans() -> Result<()> {
        let policy = RankPolicy::default();
        let m = DMatrix::from_column_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]);
        let r = numerical_rank(&m, &[1.0; 3], &policy)?;
        assert_eq!(r.rank, 2);
        assert!(r.margin > 1e8);
        let zero = DMatrix::zeros(3, 2);
        assert_eq!(numerical_rank(&zero, &[1.0; 3], &policy)?.rank, 0);
        Ok(())
    }

    #[test]
    fn rank_ignores_units_of_states_and_of_time() -> Result<()> {
        // Two independent columns of very different sizes (ad_f^k g after a time rescaling),
        // in a state of very different units.
        let m = DMatrix::from_column_slice(2, 2, &[1e-6, 0.0, 1e6, 1e9]);
        let r = numerical_rank(&m, &[1e-3, 1e3], &RankPolicy::default())?;
        assert_eq!(r.rank, 2);
        Ok(())
    }

    #[test]
    fn bad_policies_and_scales_are_errors() {
        assert!(RankPolicy::new(0.0).is_err());
        assert!(RankPolicy::new(-1e-9).is_err());
        assert!(RankPolicy::new(f64::NAN).is_err());
        let m = DMatrix::zeros(2, 1);
        assert!(numerical_rank(&m, &[1.0], &RankPolicy::default()).is_err());
        assert!(numerical_rank(&m, &[1.0, 0.0], &RankPolicy::default()).is_err());
    }

    /// A 6 × 10 span of the look-ahead robot's input-state test (`lieflow analyze
    /// robot_reduced_look_ahead --samples 1644`), columns normalised, on which faer's SVD does
    /// not converge: the retry ranks it. Columns e₅, e₆ and three independent ones in the
    /// first four states, the rest zero: rank 5.
    #[test]
    fn a_span_whose_svd_does_not_converge_at_first_is_still_ranked() -> Result<()> {
        let rows: [[f64; 10]; 6] = [
            [
                0.0,
                0.0,
                -0.39972465685759556,
                -0.39972465685759556,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                -0.7457661956748417,
            ],
            [
                0.0,
                0.0,
                -0.44745971740490503,
                -0.44745971740490503,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.6662077614293259,
            ],
            [0.0, 0.0, -0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, -0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ];
        let faer_alone = Mat::<f64>::from_fn(6, 10, |i, j| rows[i][j]).singular_values();
        assert!(faer_alone.is_err(), "faer converges now: {faer_alone:?}");
        let m = DMatrix::from_fn(6, 10, |i, j| rows[i][j]);
        let report = numerical_rank(&m, &[1.0; 6], &RankPolicy::default())?;
        assert_eq!(report.rank, 5);
        assert_eq!(report.singular_values.len(), 6);
        Ok(())
    }
}
