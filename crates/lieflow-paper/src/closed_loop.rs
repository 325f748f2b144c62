//! The check that a decoupled closed loop is a chain of integrators.

use lieflow_analysis::decoupling_matrix;
use lieflow_core::ControlAffine;

use crate::deviation::relative_deviation;

/// How far a closed loop is from yᵢ^(rᵢ) = vᵢ over the points where it is defined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ClosedLoopCheck {
    /// max |A(x) − I|, relative to 1.
    pub identity_gap: f64,
    /// max |b(x)|.
    pub drift_gap: f64,
    /// The largest term behind an entry of A(x): the scale of its round-off.
    pub largest_term: f64,
    /// The points used (points on the singular set have no closed loop and are left out).
    pub checked: usize,
}

/// Checks that the decoupling matrix of `closed` for `degrees` is I and its drift terms
/// b = (L_f^rᵢ hᵢ) vanish at `points`.
pub(crate) fn check_closed_loop(
    closed: &impl ControlAffine,
    degrees: &[usize],
    points: &[Vec<f64>],
) -> ClosedLoopCheck {
    let (mut identity, mut drift, mut largest_term, mut checked) =
        (Vec::new(), Vec::new(), 0.0f64, 0usize);
    for x in points {
        let Ok(at) = decoupling_matrix(closed, degrees, x) else {
            continue;
        };
        checked += 1;
        largest_term = largest_term.max(at.terms.amax());
        let (p, m) = at.a.shape();
        for i in 0..p {
            for j in 0..m {
                identity.push((at.a[(i, j)], if i == j { 1.0 } else { 0.0 }));
            }
            drift.push((at.b[i], 0.0));
        }
    }
    ClosedLoopCheck {
        identity_gap: relative_deviation(identity),
        drift_gap: relative_deviation(drift),
        largest_term,
        checked,
    }
}
