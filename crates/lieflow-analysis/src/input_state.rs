//! Input-state (full-state) linearizability: the distributions Dⱼ = span{ad_f^k g_l : k < j}
//! and the conditions of Jakubczyk–Respondek and Hunt–Su–Meyer.

use std::borrow::Cow;
use std::fmt;

use lieflow_core::{ControlAffine, LieError, System, majority, numerical_rank_with_terms};
use serde::Serialize;

use crate::ad_fields::AdFields;
use crate::samples::{SingularSample, over_samples};
use crate::{AnalysisConfig, Result};

/// One distribution Dⱼ of the sequence, decided over samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DistributionStep {
    /// j: Dⱼ = span{ad_f^k g_l : 0 ≤ k < j, 1 ≤ l ≤ m}.
    pub order: usize,
    /// The generic dimension of Dⱼ.
    pub dim: usize,
    /// Dⱼ is involutive at most samples.
    pub involutive: bool,
    /// Samples where dim Dⱼ is below its generic value (value: the rank there): where the
    /// constant-rank condition fails.
    pub rank_drops: Vec<SingularSample>,
    /// How many samples found Dⱼ not involutive.
    pub non_involutive_samples: usize,
    /// The smallest rank-decision margin at the generic samples.
    pub min_margin: f64,
}

/// The input-state linearizability test and its evidence.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputStateReport {
    /// The system's name.
    pub system: String,
    /// n.
    pub n: usize,
    /// m.
    pub m: usize,
    /// D₁, …, Dₙ.
    pub distributions: Vec<DistributionStep>,
    /// The controllability (Brunovsky) indices κ₁ ≥ … ≥ κ_m from the generic dimensions:
    /// #{i : κᵢ ≥ k} = dim D_k − dim D_(k−1). They sum to n when dim Dₙ = n.
    pub controllability_indices: Vec<usize>,
    /// dim Dₙ = n (the linearization is controllable at generic points).
    pub controllable: bool,
    /// The verdict: dim Dₙ = n and D₁, …, D_(n−1) involutive (and of constant rank near the
    /// generic points) — Jakubczyk & Respondek (1980), Hunt, Su & Meyer (1983); Isidori
    /// (1995) Thm. 5.2.3; Nijmeijer & van der Schaft (1990) Thm. 6.12.
    pub linearizable: bool,
    /// The first j whose Dⱼ is not involutive, if any.
    pub first_non_involutive: Option<usize>,
    /// Samples drawn.
    pub samples: usize,
    /// Samples skipped (model not finite).
    pub skipped: usize,
    /// The settings the verdict was decided with (samples, seed, tolerances).
    pub config: AnalysisConfig,
}

/// Ranks and involutivity of D₁..Dₙ at one point.
struct StepsAt {
    ranks: Vec<usize>,
    margins: Vec<f64>,
    involutive: Vec<bool>,
}

fn steps_at(
    system: &System,
    ad: &AdFields,
    x: &[f64],
    config: &AnalysisConfig,
) -> std::result::Result<StepsAt, LieError> {
    let s = system.signature();
    let (n, m) = (s.n(), s.m());
    let scales = s.domain().scales();
    let policy = config.rank_policy();
    // Where the system's graph does not hold, the model recorded again at x has its own.
    let here = system.at(x)?;
    let rebuilt;
    let ad = match &here {
        Cow::Borrowed(_) => ad,
        Cow::Owned(other) => {
            rebuilt = AdFields::new(other)?;
            &rebuilt
        }
    };
    let params = here.params();
    // The fields ad_f^k g_l for k < n, with the sizes of their terms.
    let (columns, terms) = ad.columns_at(x, params, &scales)?;
    let mut ranks = Vec::with_capacity(n);
    let mut margins = Vec::with_capacity(n);
    let mut involutive = Vec::with_capacity(n);
    // Brackets of pairs of fields, computed once for the largest Dⱼ that needs them.
    let mut pair_values: Vec<(usize, usize, Vec<f64>, Vec<f64>)> = Vec::new();
    for j in 1..=n {
        let width = j * m;
        let span = numerical_rank_with_terms(
            &columns.columns(0, width).into_owned(),
            &terms.columns(0, width).into_owned(),
            &scales,
            policy,
        )?;
        ranks.push(span.rank);
        margins.push(span.margin);
        // A distribution of full rank is involutive; Dₙ is tested like the others (it does
        // not enter the verdict, but the report must not call it involutive when it is not).
        if span.rank == n {
            involutive.push(true);
            continue;
        }
        let pairs: Vec<(usize, usize)> = ((j - 1) * m..width)
            .flat_map(|b| (0..b).map(move |a| (a, b)))
            .collect();
        for (&(a, b), (v, t)) in pairs.iter().zip(ad.pairs_at(&pairs, x, params, &scales)?) {
            pair_values.push((a, b, v, t));
        }
        let extra = pair_values.len();
        let mut all = columns
            .columns(0, width)
            .into_owned()
            .insert_columns(width, extra, 0.0);
        let mut all_terms = terms
            .columns(0, width)
            .into_owned()
            .insert_columns(width, extra, 0.0);
        for (c, (_, _, v, t)) in pair_values.iter().enumerate() {
            all.column_mut(width + c).copy_from_slice(v);
            all_terms.column_mut(width + c).copy_from_slice(t);
        }
        let augmented = numerical_rank_with_terms(&all, &all_terms, &scales, policy)?;
        involutive.push(augmented.rank == span.rank);
    }
    Ok(StepsAt {
        ranks,
        margins,
        involutive,
    })
}

/// The input-state linearizability test over the samples of `system`'s domain (Isidori 1995,
/// Thm. 5.2.3; Jakubczyk–Respondek, Hunt–Su–Meyer): with
/// $D_j = \operatorname{span}\lbrace \operatorname{ad}_f^k g_i : 0 \le k \lt j,\ 1 \le i \le m \rbrace$,
/// the system is linearizable by static state feedback and a change of coordinates near generic
/// points iff
///
/// ```math
/// \dim D_n = n \quad\text{and}\quad D_1, \dots, D_{n-1} \text{ are involutive and of constant rank.}
/// ```
pub fn input_state_linearizability(
    system: &impl ControlAffine,
    config: &AnalysisConfig,
) -> Result<InputStateReport> {
    let system = &*System::of(system)?;
    let s = system.signature();
    let (n, m) = (s.n(), s.m());
    let ad = AdFields::new(system)?;
    let evaluated = over_samples(system, config, |x| steps_at(system, &ad, x, config))?;
    let mut distributions = Vec::with_capacity(n);
    for j in 0..n {
        let ranks: Vec<usize> = evaluated
            .values
            .iter()
            .map(|(_, _, st)| st.ranks[j])
            .collect();
        let dim = majority(&ranks);
        let non_involutive_samples = evaluated
            .values
            .iter()
            .filter(|(_, _, st)| !st.involutive[j])
            .count();
        let mut rank_drops = Vec::new();
        let mut min_margin = f64::INFINITY;
        for (index, x, st) in &evaluated.values {
            if st.ranks[j] < dim {
                rank_drops.push(SingularSample {
                    index: *index,
                    point: x.clone(),
                    value: st.ranks[j] as f64,
                });
            } else {
                min_margin = min_margin.min(st.margins[j]);
            }
        }
        distributions.push(DistributionStep {
            order: j + 1,
            dim,
            involutive: 2 * non_involutive_samples < evaluated.values.len(),
            rank_drops,
            non_involutive_samples,
            min_margin,
        });
    }
    let dims: Vec<usize> = distributions.iter().map(|d| d.dim).collect();
    let controllable = dims.last().is_some_and(|&d| d == n);
    let first_non_involutive = distributions
        .iter()
        .take(n.saturating_sub(1))
        .find(|d| !d.involutive)
        .map(|d| d.order);
    Ok(InputStateReport {
        system: s.name().to_string(),
        n,
        m,
        controllability_indices: controllability_indices(&dims, m),
        controllable,
        linearizable: controllable && first_non_involutive.is_none(),
        first_non_involutive,
        distributions,
        samples: evaluated.total,
        skipped: evaluated.skipped,
        config: *config,
    })
}

/// κᵢ = #{k : dim D_k − dim D_(k−1) ≥ i}, for i = 1..m (zeros dropped).
fn controllability_indices(dims: &[usize], m: usize) -> Vec<usize> {
    let increments: Vec<usize> = dims
        .iter()
        .scan(0, |prev, &d| {
            let inc = d.saturating_sub(*prev);
            *prev = d;
            Some(inc)
        })
        .collect();
    (1..=m)
        .map(|i| increments.iter().filter(|&&r| r >= i).count())
        .filter(|&k| k > 0)
        .collect()
}

impl fmt::Display for InputStateReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "input-state linearizability of {} (n = {}, m = {}, {} samples, {} skipped):",
            self.system, self.n, self.m, self.samples, self.skipped
        )?;
        for d in &self.distributions {
            writeln!(
                f,
                "  D{}: dim {}, {}{}",
                d.order,
                d.dim,
                if d.involutive {
                    "involutive"
                } else {
                    "NOT involutive"
                },
                if d.rank_drops.is_empty() {
                    String::new()
                } else {
                    format!(", rank drops at {} samples", d.rank_drops.len())
                }
            )?;
        }
        writeln!(
            f,
            "  controllability indices {:?}; {}",
            self.controllability_indices,
            if self.linearizable {
                "input-state linearizable".to_string()
            } else if !self.controllable {
                "not input-state linearizable: dim Dn < n".to_string()
            } else {
                format!(
                    "not input-state linearizable: D{} is not involutive",
                    self.first_non_involutive.unwrap_or(0)
                )
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::controllability_indices;

    #[test]
    fn indices_from_dimensions() {
        // dims 2, 3, 3: κ = (2, 1).
        assert_eq!(controllability_indices(&[2, 3, 3], 2), vec![2, 1]);
        // Single input, dims 1..4: κ = (4).
        assert_eq!(controllability_indices(&[1, 2, 3, 4], 1), vec![4]);
        // Robot (30): dims 2, 4, 5?, … — whatever they are, they sum to the last dim.
        let k = controllability_indices(&[2, 4, 6, 6, 6, 6], 2);
        assert_eq!(k.iter().sum::<usize>(), 6);
    }
}
