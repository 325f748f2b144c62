//! The Lie algebra rank condition: accessibility of control systems with and without drift.

use crate::closure::{ClosureReport, involutive_closure};
use crate::distribution::RankPolicy;
use crate::{ControlAffine, FieldFamily, InputFields, LieWord, MAX_BRACKET_DEPTH, Result};
use crate::{Sampling, SystemFields};

/// Which Lie algebra is tested.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algebra {
    /// The accessibility algebra 𝒞 = Lie{f, g₁, …, g_m} (systems with drift; Sussmann &
    /// Jurdjevic 1972, Nijmeijer & van der Schaft Thm. 3.9).
    WithDrift,
    /// Lie{g₁, …, g_m} alone (drift-free systems; Chow–Rashevskii).
    InputsOnly,
}

/// The rank of a system's accessibility algebra at generic points.
#[derive(Debug, Clone, PartialEq)]
pub struct AccessibilityReport {
    /// The algebra tested.
    pub algebra: Algebra,
    /// n.
    pub n: usize,
    /// The generic rank of the algebra (dim of the distribution it spans).
    pub rank: usize,
    /// rank = n: the system is (locally) accessible at generic points — for a drift-free
    /// system with `InputsOnly`, controllable (Chow).
    pub accessible: bool,
    /// The brackets spanning the algebra, with the family's names (e.g. `[f,g_u]`).
    pub basis: Vec<String>,
    /// The closure computation behind the verdict (ranks per sample, singular samples).
    pub closure: ClosureReport,
}

/// The Lie algebra rank condition for `system` over `sampling` points of its domain.
pub fn accessibility<Sys: ControlAffine>(
    system: &Sys,
    algebra: Algebra,
    sampling: &Sampling,
    policy: &RankPolicy,
) -> Result<AccessibilityReport> {
    let signature = system.signature();
    let points = sampling.points(signature.domain())?;
    let scales = signature.domain().scales();
    let n = signature.n();
    let (closure, basis) = match algebra {
        Algebra::WithDrift => {
            let family = SystemFields(system);
            closed(&family, &points, &scales, policy)?
        }
        Algebra::InputsOnly => {
            let family = InputFields(system);
            closed(&family, &points, &scales, policy)?
        }
    };
    Ok(AccessibilityReport {
        algebra,
        n,
        rank: closure.dim,
        accessible: closure.dim == n,
        basis,
        closure,
    })
}

fn closed<F: FieldFamily>(
    family: &F,
    points: &[Vec<f64>],
    scales: &[f64],
    policy: &RankPolicy,
) -> Result<(ClosureReport, Vec<String>)> {
    let generators: Vec<LieWord> = (0..family.len()).map(LieWord::Generator).collect();
    let closure = involutive_closure(
        family,
        &generators,
        points,
        scales,
        policy,
        MAX_BRACKET_DEPTH,
    )?;
    let names = closure
        .basis
        .iter()
        .map(|w| w.display(family).to_string())
        .collect();
    Ok((closure, names))
}
