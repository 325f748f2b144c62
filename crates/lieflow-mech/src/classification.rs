//! Holonomic or nonholonomic: the involutive closure Δ* of the admissible velocities.

use lieflow_core::{ClosureReport, LieWord, RankPolicy, Sampling, involutive_closure, span_at};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::basis::BasisFields;
use crate::linalg::{check_finite, constraint_matrix};
use crate::{MechError, MechanicalSystem, NullSpaceBasis, Result};

/// How many of the constraints A(q) q̇ = 0 are holonomic, and which.
///
/// With Δ = span{s₁, …, s_{n−k}} (the columns of S) and Δ* its involutive closure, Frobenius
/// says: k_h = n − dim Δ* independent combinations of the constraints are integrable
/// (holonomic) — their differentials span the annihilator (Δ*)^⊥ — and the other
/// k − k_h are nonholonomic.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConstraintClassification {
    /// n, the number of coordinates.
    pub coordinates: usize,
    /// k = n − dim Δ, the number of independent constraints.
    pub constraints: usize,
    /// The closure Δ*, as decided by the engine (basis words, ranks, singular samples).
    pub closure: ClosureReport,
    /// The basis words of Δ*, printed (`s1`, `[s1,s2]`, …).
    pub closure_words: Vec<String>,
    /// k_h = n − dim Δ*.
    pub holonomic: usize,
    /// k − k_h.
    pub nonholonomic: usize,
    /// The sample q₀ at which the annihilator below is given (the first generic sample).
    pub reference: Vec<f64>,
    /// An orthonormal basis ω₁, …, ω_{k_h} of the annihilator of Δ* at q₀: the differentials
    /// of the holonomic constraints, ωᵢ · q̇ = 0. With one holonomic constraint, ω is scaled
    /// to have its largest component equal to +1.
    pub annihilator: Vec<Vec<f64>>,
    /// For each ωᵢ, the coefficients c with ωᵢ = Σ_r c_r A_r(q₀): which combination of the
    /// constraint rows is holonomic (empty when the system gives no A).
    pub row_combinations: Vec<Vec<f64>>,
    /// max over the generic samples of ‖P(q) − P(q₀)‖ (Frobenius), P the orthogonal projector
    /// onto the annihilator: 0 for linear holonomic constraints ω · q = const.
    pub annihilator_variation: f64,
}

impl ConstraintClassification {
    /// Whether the holonomic constraints are linear, ωᵢ · q = const (their annihilator is
    /// the same at every generic sample, to `tol`).
    pub fn holonomic_are_linear(&self, tol: f64) -> bool {
        self.annihilator_variation <= tol
    }
}

/// Classifies the constraints of `system` with the closure of span S over `sampling` points
/// of its configuration box, with the engine's rank `policy` and brackets up to `max_depth`.
pub fn classify_constraints<Sys, B>(
    system: &Sys,
    basis: &B,
    sampling: &Sampling,
    policy: &RankPolicy,
    max_depth: usize,
) -> Result<ConstraintClassification>
where
    Sys: MechanicalSystem + ?Sized,
    B: NullSpaceBasis<Sys>,
{
    let sig = system.signature();
    let n = sig.n();
    let domain = sig.configurations();
    let points = sampling.points(domain)?;
    let scales = domain.scales();
    let family = BasisFields::new(system, basis);
    let generators: Vec<LieWord> = (0..basis.columns(system)).map(LieWord::Generator).collect();
    let closure = involutive_closure(&family, &generators, &points, &scales, policy, max_depth)?;
    let closure_words = closure
        .basis
        .iter()
        .map(|w| w.display(&family).to_string())
        .collect();
    let holonomic = n - closure.dim;
    let constraints = n - basis.columns(system);
    let generic: Vec<usize> = (0..points.len())
        .filter(|i| closure.ranks[*i] == Some(closure.dim))
        .collect();
    let Some(&first) = generic.first() else {
        return Err(MechError::Lie(lieflow_core::LieError::EmptyCount {
            what: "generic samples of the closure",
        }));
    };
    let reference = points[first].clone();
    let annihilator_at = |q: &[f64]| -> Result<DMatrix<f64>> {
        let mut span = span_at(&family, &closure.basis, q)?;
        check_finite(span.as_slice(), "closure basis", q)?;
        for mut c in span.column_iter_mut() {
            let norm = c.norm();
            if norm > 0.0 {
                c /= norm;
            }
        }
        let gram = &span * span.transpose();
        let eig = SymmetricEigen::new(gram);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        Ok(DMatrix::from_fn(n, holonomic, |i, j| {
            eig.eigenvectors[(i, order[j])]
        }))
    };
    let w0 = annihilator_at(&reference)?;
    let p0 = &w0 * w0.transpose();
    let mut annihilator_variation: f64 = 0.0;
    for &i in &generic {
        let w = annihilator_at(&points[i])?;
        annihilator_variation = annihilator_variation.max((&w * w.transpose() - &p0).norm());
    }
    let mut annihilator: Vec<Vec<f64>> = w0
        .column_iter()
        .map(|c| c.iter().copied().collect())
        .collect();
    if let [omega] = annihilator.as_mut_slice() {
        let lead = omega
            .iter()
            .copied()
            .fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
        if lead != 0.0 {
            omega.iter_mut().for_each(|v| *v /= lead);
        }
    }
    let row_combinations = if sig.k() == 0 || !system.states_constraints() {
        Vec::new()
    } else {
        let a = constraint_matrix(system, &reference);
        let at = a.transpose();
        let svd = at.svd(true, true);
        annihilator
            .iter()
            .map(|omega| {
                let rhs = DVector::from_column_slice(omega);
                svd.solve(&rhs, 1e-12)
                    .map(|c| c.iter().copied().collect())
                    .unwrap_or_default()
            })
            .collect()
    };
    Ok(ConstraintClassification {
        coordinates: n,
        constraints,
        closure,
        closure_words,
        holonomic,
        nonholonomic: constraints.saturating_sub(holonomic),
        reference,
        annihilator,
        row_combinations,
        annihilator_variation,
    })
}

/// One paragraph: dim Δ*, the counts, and each holonomic differential with its combination of
/// the constraint rows, e.g. `ω1 = (0, 0, 1, -0.1, 0.1) = -0.6667·A2 + 0.6667·A3`.
impl std::fmt::Display for ConstraintClassification {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "dim Δ* = {} of n = {} ({}): {} holonomic, {} nonholonomic of {} constraints",
            self.closure.dim,
            self.coordinates,
            self.closure_words.join(", "),
            self.holonomic,
            self.nonholonomic,
            self.constraints
        )?;
        let show = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
        for (i, omega) in self.annihilator.iter().enumerate() {
            let entries: Vec<String> = omega.iter().map(|v| format!("{:.4}", show(*v))).collect();
            write!(f, "ω{} = ({})", i + 1, entries.join(", "))?;
            if let Some(c) = self.row_combinations.get(i) {
                let terms: Vec<String> = c
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| v.abs() > 1e-12)
                    .map(|(r, v)| format!("{v:+.4}·A{}", r + 1))
                    .collect();
                write!(f, " = {}", terms.join(" "))?;
            }
            writeln!(f)?;
        }
        write!(
            f,
            "annihilator variation over the samples: {:.1e}",
            self.annihilator_variation
        )
    }
}
