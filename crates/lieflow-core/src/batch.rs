//! What every batch of points shares: the tables a batch computes, the size from which a batch
//! is compiled, and the checks and the evaluation of a prepared program over the points.

use crate::compiled::{self, Program};
use crate::{LieError, Result};

/// The fewest points for which the batch functions ([`crate::lie_derivatives_batch`], …)
/// compile their table: recording and compiling cost some tens of evaluations at one point,
/// so a smaller batch goes point by point.
pub(crate) const MIN_COMPILED_POINTS: usize = 256;

/// Which table a batch computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Table {
    /// L_f^k hᵢ.
    Lie,
    /// L_gⱼ L_f^k hᵢ.
    Mixed,
    /// ad_f^k gⱼ.
    Ad,
}

impl Table {
    /// The table's name: L_f^k h, L_g L_f^k h or ad_f^k g.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Table::Lie => "L_f^k h",
            Table::Mixed => "L_g L_f^k h",
            Table::Ad => "ad_f^k g",
        }
    }
}

/// The values of a prepared computation at the `points` (states of dimension n) into `out`
/// (`width` per point): through `program` if there is one, whose failed points go to
/// `single`, otherwise point by point through `single`.
pub(crate) fn eval_prepared(
    program: Option<&Program>,
    n: usize,
    width: usize,
    points: &[f64],
    out: &mut [f64],
    mut single: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<()> {
    check_batch(points, n)?;
    match program {
        Some(program) => compiled::run_batch(program, n, points, out, single),
        None => {
            // Indices rather than chunks of `out`: a table may have no entries.
            for p in 0..points.len() / n.max(1) {
                single(
                    &points[p * n..(p + 1) * n],
                    &mut out[p * width..(p + 1) * width],
                )?;
            }
            Ok(())
        }
    }
}

/// Checks that `out` holds `width` values for each state of dimension n in `points`.
pub(crate) fn check_output(points: &[f64], n: usize, width: usize, out: &[f64]) -> Result<()> {
    let expected = points.len() / n.max(1) * width;
    if out.len() != expected {
        return Err(LieError::DimensionMismatch {
            what: "batch output",
            expected,
            found: out.len(),
        });
    }
    Ok(())
}

/// Checks that `name` is a Rust identifier: ASCII letters, digits and `_`, not starting with a
/// digit, not `_` alone, and not a keyword.
pub(crate) fn check_identifier(name: &str) -> Result<()> {
    const KEYWORDS: [&str; 52] = [
        "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum",
        "extern", "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod",
        "move", "mut", "pub", "ref", "return", "self", "Self", "static", "struct", "super",
        "trait", "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box",
        "do", "final", "macro", "override", "priv", "try", "typeof", "unsized", "virtual", "yield",
    ];
    let mut chars = name.chars();
    let starts = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    let rest = chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if starts && rest && name != "_" && !KEYWORDS.contains(&name) {
        Ok(())
    } else {
        Err(LieError::InvalidIdentifier {
            name: name.to_string(),
        })
    }
}

/// Checks that `points` is a whole number of states of dimension n.
pub(crate) fn check_batch(points: &[f64], n: usize) -> Result<()> {
    if (n == 0 && !points.is_empty()) || !points.len().is_multiple_of(n.max(1)) {
        return Err(LieError::DimensionMismatch {
            what: "batch of points",
            expected: n,
            found: points.len(),
        });
    }
    Ok(())
}
