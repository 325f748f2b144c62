//! Involutivity and the involutive closure Δ* of a distribution spanned by Lie words.

use nalgebra::DMatrix;

use crate::distribution::{RankPolicy, RankReport, numerical_rank_with_terms};
use crate::{FieldFamily, LieError, LieWord, RecordedFamily, Result};

/// The values of `words` at `x`, one column per word (n × k).
pub fn span_at<F: FieldFamily>(family: &F, words: &[LieWord], x: &[f64]) -> Result<DMatrix<f64>> {
    let family = RecordedFamily::record(family, x)?;
    let mut columns = DMatrix::zeros(family.dim(), words.len());
    for (j, w) in words.iter().enumerate() {
        columns
            .column_mut(j)
            .copy_from_slice(&w.eval_recorded(&family, x)?);
    }
    Ok(columns)
}

/// The values of `words` at `x` and the sizes of their terms (see
/// [`LieWord::eval_with_terms`], with the state scales `scales`), one column per word.
pub fn span_with_terms_at<F: FieldFamily>(
    family: &F,
    words: &[LieWord],
    x: &[f64],
    scales: &[f64],
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    span_with_terms_recorded(&RecordedFamily::record(family, x)?, words, x, scales)
}

/// [`span_with_terms_at`] on a family recorded at `x`.
fn span_with_terms_recorded(
    family: &RecordedFamily,
    words: &[LieWord],
    x: &[f64],
    scales: &[f64],
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let mut columns = DMatrix::zeros(family.dim(), words.len());
    let mut terms = DMatrix::zeros(family.dim(), words.len());
    for (j, w) in words.iter().enumerate() {
        let (v, t) = w.eval_with_terms_recorded(family, x, scales)?;
        columns.column_mut(j).copy_from_slice(&v);
        terms.column_mut(j).copy_from_slice(&t);
    }
    Ok((columns, terms))
}

/// Whether Δ = span{words} is involutive at a point, and the evidence.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct InvolutivityReport {
    /// Δ is involutive at the point: rank [Δ | all [wₐ, w_b]] = rank Δ.
    pub involutive: bool,
    /// The rank of Δ itself.
    pub span: RankReport,
    /// The rank of Δ with every pairwise bracket appended.
    pub augmented: RankReport,
    /// The pairs (a, b), a < b, whose bracket leaves Δ at this point.
    pub escaping_pairs: Vec<(usize, usize)>,
}

/// The involutivity test at `x`: Δ = span{w₀, …} is involutive iff every bracket [wₐ, w_b]
/// lies in Δ, i.e. rank [Δ | [wₐ, w_b] for all a < b] = rank Δ (Frobenius).
pub fn involutivity_at<F: FieldFamily>(
    family: &F,
    words: &[LieWord],
    x: &[f64],
    scales: &[f64],
    policy: &RankPolicy,
) -> Result<InvolutivityReport> {
    let family = &RecordedFamily::record(family, x)?;
    let base = span_with_terms_recorded(family, words, x, scales)?;
    let span = numerical_rank_with_terms(&base.0, &base.1, scales, policy)?;
    let mut all = base.clone();
    let mut escaping_pairs = Vec::new();
    for a in 0..words.len() {
        for b in a + 1..words.len() {
            let w = LieWord::bracket(words[a].clone(), words[b].clone());
            let (v, t) = w.eval_with_terms_recorded(family, x, scales)?;
            let one = (with_column(&base.0, &v), with_column(&base.1, &t));
            if numerical_rank_with_terms(&one.0, &one.1, scales, policy)?.rank > span.rank {
                escaping_pairs.push((a, b));
            }
            all = (with_column(&all.0, &v), with_column(&all.1, &t));
        }
    }
    let augmented = numerical_rank_with_terms(&all.0, &all.1, scales, policy)?;
    Ok(InvolutivityReport {
        involutive: augmented.rank == span.rank,
        span,
        augmented,
        escaping_pairs,
    })
}

/// The involutive closure Δ* of a distribution, decided over sample points.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClosureReport {
    /// dim Δ* at generic points (the rank reached at most usable samples).
    pub dim: usize,
    /// A basis of Δ* made of Lie words: the generators that are independent, then the brackets
    /// that raised the rank, in the order they were found.
    pub basis: Vec<LieWord>,
    /// The rank of the basis at each sample point; `None` where the point was skipped.
    pub ranks: Vec<Option<usize>>,
    /// The usable samples where the rank is below `dim` (the singular set found).
    pub singular_samples: Vec<usize>,
    /// The samples skipped because a field or a bracket was not finite there (NaN or ±∞); they
    /// take no part in any vote.
    pub skipped: Vec<usize>,
    /// The smallest rank-decision margin ([`RankReport::margin`]) over the generic samples.
    pub min_margin: f64,
    /// False if the search stopped at the depth limit with brackets still unexamined.
    pub complete: bool,
}

/// The smallest involutive distribution Δ* containing span{generators}, decided at `points`.
///
/// Brackets of pairs of basis words are examined shallowest first; a bracket joins the basis
/// when it raises the rank at a strict majority of the points (ranks decided with
/// [`numerical_rank_with_terms`], so brackets that vanish identically do not count). The
/// search ends when every bracket of basis words lies in the span (Δ* found: the span is
/// involutive), when the rank is n at enough points that no word can raise it further, or
/// when words would exceed `max_depth` (`complete = false`). For a regular distribution
/// span{all iterated brackets} is Δ*, and brackets of the basis words suffice by bilinearity and
/// the Jacobi identity.
///
/// A point where a word is not finite ([`LieError::NonFinite`]) is skipped from then on and
/// listed in [`ClosureReport::skipped`]; the votes are taken over the usable points, and fewer
/// than [`MIN_GOOD_FRACTION`] of them usable is [`LieError::TooFewSamples`].
pub fn involutive_closure<F: FieldFamily>(
    family: &F,
    generators: &[LieWord],
    points: &[Vec<f64>],
    scales: &[f64],
    policy: &RankPolicy,
    max_depth: usize,
) -> Result<ClosureReport> {
    ideal_closure(family, generators, &[], points, scales, policy, max_depth)
}

/// The smallest distribution containing span{generators} that is closed under brackets of its
/// own elements *and* under brackets with the fields `ambient` (which need not belong to it):
/// with generators g₁…g_m and ambient {f} this is the strong accessibility distribution 𝒞₀,
/// the ideal generated by the gⱼ in Lie{f, g}. Decided like [`involutive_closure`].
pub fn ideal_closure<F: FieldFamily>(
    family: &F,
    generators: &[LieWord],
    ambient: &[LieWord],
    points: &[Vec<f64>],
    scales: &[f64],
    policy: &RankPolicy,
    max_depth: usize,
) -> Result<ClosureReport> {
    if points.is_empty() {
        return Err(LieError::EmptyCount {
            what: "sample points",
        });
    }
    let n = family.dim();
    // The family recorded at each point, once.
    let families = points
        .iter()
        .map(|x| RecordedFamily::record(family, x))
        .collect::<Result<Vec<_>>>()?;
    let mut basis: Vec<LieWord> = Vec::new();
    let empty = (DMatrix::zeros(n, 0), DMatrix::zeros(n, 0));
    let mut spans: Vec<(DMatrix<f64>, DMatrix<f64>)> = vec![empty; points.len()];
    let mut ranks: Vec<Option<usize>> = vec![Some(0); points.len()];
    let mut queue: Vec<LieWord> = generators.to_vec();
    let mut complete = true;
    // Examine the shallowest waiting word first (ties in the order found).
    while let Some(next) = (0..queue.len()).min_by_key(|&i| queue[i].depth()) {
        enough_usable(&ranks)?;
        // A word can only raise the rank where it is below n: once those points are no
        // majority of the usable ones, no word can win the vote.
        let usable = ranks.iter().flatten().count();
        if 2 * ranks.iter().flatten().filter(|&&r| r < n).count() <= usable {
            break;
        }
        let candidate = queue.remove(next);
        if candidate.depth() > max_depth {
            complete = false;
            continue;
        }
        let mut raised = ranks.clone();
        let mut grown = Vec::with_capacity(points.len());
        for (i, x) in points.iter().enumerate() {
            if ranks[i].is_none() {
                continue;
            }
            candidate.check(family)?;
            let (v, t) = match candidate.eval_with_terms_recorded(&families[i], x, scales) {
                Ok(value) => value,
                Err(LieError::NonFinite { .. }) => {
                    raised[i] = None;
                    continue;
                }
                Err(e) => return Err(e),
            };
            let s = (with_column(&spans[i].0, &v), with_column(&spans[i].1, &t));
            raised[i] = Some(numerical_rank_with_terms(&s.0, &s.1, scales, policy)?.rank);
            grown.push((i, s));
        }
        let usable = raised.iter().flatten().count();
        let votes = raised
            .iter()
            .zip(&ranks)
            .filter(|(r, old)| matches!((r, old), (Some(r), Some(old)) if r > old))
            .count();
        if 2 * votes > usable {
            for w in basis.iter().chain(ambient) {
                queue.push(LieWord::bracket(w.clone(), candidate.clone()));
            }
            basis.push(candidate);
            for (i, s) in grown {
                spans[i] = s;
            }
            ranks = raised;
        } else {
            // The word is not kept, but a point where it is not finite is skipped all the same:
            // the closure's verdict must not rest on points where part of the algebra is undefined.
            for (rank, new) in ranks.iter_mut().zip(&raised) {
                if new.is_none() {
                    *rank = None;
                }
            }
        }
    }
    enough_usable(&ranks)?;
    let usable: Vec<usize> = ranks.iter().flatten().copied().collect();
    let dim = majority(&usable);
    let singular_samples = ranks
        .iter()
        .enumerate()
        .filter(|(_, r)| matches!(r, Some(r) if *r < dim))
        .map(|(i, _)| i)
        .collect();
    let skipped = ranks
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_none())
        .map(|(i, _)| i)
        .collect();
    let mut min_margin = f64::INFINITY;
    for (span, r) in spans.iter().zip(&ranks) {
        if *r == Some(dim) {
            min_margin =
                min_margin.min(numerical_rank_with_terms(&span.0, &span.1, scales, policy)?.margin);
        }
    }
    Ok(ClosureReport {
        dim,
        basis,
        ranks,
        singular_samples,
        skipped,
        min_margin,
        complete,
    })
}

/// At least this fraction of the sample points must be usable (finite) for a sampled verdict.
pub const MIN_GOOD_FRACTION: f64 = 0.5;

/// Whether enough of the points (`None`: skipped) remain for a verdict: at least
/// ⌈[`MIN_GOOD_FRACTION`] · total⌉, and at least one.
pub fn enough_samples(good: usize, total: usize) -> Result<()> {
    let needed = ((total as f64 * MIN_GOOD_FRACTION).ceil() as usize).max(1);
    if good >= needed {
        Ok(())
    } else {
        Err(LieError::TooFewSamples {
            good,
            total,
            needed,
        })
    }
}

fn enough_usable(ranks: &[Option<usize>]) -> Result<()> {
    enough_samples(ranks.iter().flatten().count(), ranks.len())
}

/// `m` with `v` appended as its last column.
fn with_column(m: &DMatrix<f64>, v: &[f64]) -> DMatrix<f64> {
    let c = m.ncols();
    let mut out = m.clone().insert_column(c, 0.0);
    out.column_mut(c).copy_from_slice(v);
    out
}

/// The generic value of a per-sample figure: the one taken at most samples (ties go to the
/// larger value). This is the consensus rule of every generic decision.
pub fn majority(values: &[usize]) -> usize {
    let max = values.iter().copied().max().unwrap_or(0);
    (0..=max)
        .rev()
        .max_by_key(|v| values.iter().filter(|x| *x == v).count())
        .unwrap_or(0)
}
