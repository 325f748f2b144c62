//! Branch conditions: where a recording read a value (a comparison, a sign), the graph holds
//! only on the same side, and a point on the other side is recorded again there.

use crate::op::Id;

/// The sign of a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// v < 0.
    Negative,
    /// v = 0.
    Zero,
    /// v > 0.
    Positive,
}

impl Side {
    /// The side of v (`None` for NaN).
    pub fn of(v: f64) -> Option<Self> {
        if v < 0.0 {
            Some(Side::Negative)
        } else if v > 0.0 {
            Some(Side::Positive)
        } else if v == 0.0 {
            Some(Side::Zero)
        } else {
            None
        }
    }
}

/// The condition sign(v_node) = `side` that a recording's branch took: the graph computes the
/// model exactly at the points where every guard holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Guard {
    /// The node whose sign was read (for a comparison a ≶ b, the node a − b).
    pub node: Id,
    /// The side it was on.
    pub side: Side,
}

impl Guard {
    /// Whether the value `v` of the guard's node is on the recorded side.
    pub fn holds(&self, v: f64) -> bool {
        Side::of(v) == Some(self.side)
    }
}
