//! Products fused into the sums that read them: a·b + c as one instruction instead of two.
//!
//! A derivative program is full of sums of products — a dual number's product
//! (a + a′ε)(b + b′ε) has the part a·b′ + a′·b, the Taylor sweep's convolutions Σ aⱼ bₖ₋ⱼ —
//! and a product read only by one sum needs neither a slot nor a dispatch of its own. The
//! fused instruction computes the same two roundings, the product's and then the sum's
//! (`x * y + z` in Rust, never contracted to a fused multiply-add), so its value equals
//! (`==`) that of the two instructions. A product fused is read by no one else: it is not a
//! result, it has no check, and the sum is its only use. Since a + b and b + a are exactly
//! equal in IEEE arithmetic, the product may be either term of the sum.

use super::{Def, Val};
use crate::trace::Arith;

/// How a value of the program is computed when it is emitted.
#[derive(Debug, Clone, Copy)]
pub(super) enum Shape {
    /// By its definition.
    Def(Def),
    /// a·b + c: a sum with a product fused into it (b may be a constant, a and c are not).
    MulAdd(Val, Val, Val),
    /// a·b + c·e: a sum of two products, both fused into it (four values).
    Dot(Val, Val, Val, Val),
    /// Not emitted: a product fused into the one sum that reads it.
    Fused,
}

impl Shape {
    /// The values the emitted instruction reads.
    pub(super) fn operands(&self) -> [Option<u32>; 4] {
        match self {
            Shape::Def(def) => {
                let [a, b] = def.operands();
                [a, b, None, None]
            }
            Shape::MulAdd(a, b, c) => [a.node(), b.node(), c.node(), None],
            Shape::Dot(a, b, c, e) => [a.node(), b.node(), c.node(), e.node()],
            Shape::Fused => [None; 4],
        }
    }
}

/// The shape of every value of `defs`: a live sum of two values whose terms are products of
/// two values (or of a value and a constant) that `uses` says are read by this sum alone is
/// fused with them — both into a [`Shape::Dot`] where both are products of values, one into
/// a [`Shape::MulAdd`] otherwise — and the products fused become [`Shape::Fused`]; every
/// other value keeps its definition. `uses[i]` counts the reads of value `i` by live values, its
/// checks and the results.
pub(super) fn shapes(defs: &[Def], live: &[bool], uses: &[u32]) -> Vec<Shape> {
    let mut shapes: Vec<Shape> = defs.iter().map(|&def| Shape::Def(def)).collect();
    // The factors of `v`, the value first, if it is a product that one value alone reads.
    let product = |v: Val, shapes: &[Shape]| -> Option<(Val, Val)> {
        let i = v.node()? as usize;
        match shapes[i] {
            Shape::Def(Def::Arith(Arith::Mul, a, b)) if uses[i] == 1 => match (a, b) {
                (Val::Node(_), _) => Some((a, b)),
                (Val::Const(_), Val::Node(_)) => Some((b, a)),
                (Val::Const(_), Val::Const(_)) => None,
            },
            _ => None,
        }
    };
    for i in (0..defs.len()).filter(|&i| live[i]) {
        let Def::Arith(Arith::Add, x, y) = defs[i] else {
            continue;
        };
        let (Val::Node(xi), Val::Node(yi)) = (x, y) else {
            continue;
        };
        let (px, py) = (product(x, &shapes), product(y, &shapes));
        let (shape, fused): (Shape, &[u32]) = match (px, py) {
            (Some((a, b @ Val::Node(_))), Some((c, e @ Val::Node(_)))) => {
                (Shape::Dot(a, b, c, e), &[xi, yi])
            }
            (Some((a, b)), _) => (Shape::MulAdd(a, b, y), &[xi]),
            (None, Some((a, b))) => (Shape::MulAdd(a, b, x), &[yi]),
            (None, None) => continue,
        };
        for &p in fused {
            shapes[p as usize] = Shape::Fused;
        }
        shapes[i] = shape;
    }
    shapes
}
