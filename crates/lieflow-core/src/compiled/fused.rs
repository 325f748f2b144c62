//! Sums fused with the products and sums that only they read: a·b + c, a·b + c·e and
//! t₀ + t₁ + t₂ as one instruction each.
//!
//! A derivative program is full of sums of products — a dual number's product
//! (a + a′ε)(b + b′ε) has the part a·b′ + a′·b, the Taylor sweep's convolutions Σ aⱼ bₖ₋ⱼ —
//! and a value read only by the sum after it needs neither a slot nor a dispatch of its own.
//! A fused instruction rounds each product and then each sum from the left, as the
//! instructions it replaces did (`x * y + z` in Rust, never contracted to a fused
//! multiply-add), so its value equals (`==`) theirs. A value fused is read by no one else: it
//! is not a result, it has no check, and the sum is its only use. Since a + b and b + a are
//! exactly equal in IEEE arithmetic, the fused operand may be either side of the sum.

use super::{Def, Val};
use crate::f64_fn::Arith;

/// A term of a [`Shape::Three`].
#[derive(Debug, Clone, Copy)]
pub(super) enum Term {
    /// A value.
    Value(Val),
    /// The product of two values.
    Product(Val, Val),
}

/// How a value of the program is computed when it is emitted.
#[derive(Debug, Clone, Copy)]
pub(super) enum Shape {
    /// By its definition.
    Def(Def),
    /// a·b + c: a sum with a product fused into it (b may be a constant, a and c are not).
    MulAdd(Val, Val, Val),
    /// a·b + c·e: a sum of two products, both fused into it (four values).
    Dot(Val, Val, Val, Val),
    /// t₀ + t₁ + t₂, summed from the left: a sum with a fused sum of two terms (or a sum of
    /// two values) that only it reads, and its other operand, a value or a product of values.
    Three([Term; 3]),
    /// Not emitted: a product or a sum fused into the one sum that reads it.
    Fused,
}

impl Shape {
    /// The values the emitted instruction reads.
    pub(super) fn operands(&self) -> [Option<u32>; 6] {
        let read: [Option<Val>; 6] = match *self {
            Shape::Def(def) => {
                let [a, b] = def.operands();
                return [a, b, None, None, None, None];
            }
            Shape::MulAdd(a, b, c) => [Some(a), Some(b), Some(c), None, None, None],
            Shape::Dot(a, b, c, e) => [Some(a), Some(b), Some(c), Some(e), None, None],
            Shape::Three(terms) => {
                let [t0, t1, t2] = terms.map(|t| match t {
                    Term::Value(v) => [Some(v), None],
                    Term::Product(a, b) => [Some(a), Some(b)],
                });
                [t0[0], t0[1], t1[0], t1[1], t2[0], t2[1]]
            }
            Shape::Fused => [None; 6],
        };
        read.map(|v| v.and_then(Val::node))
    }
}

/// The shape of every value of `defs`. A live sum x + y is fused with the operands that
/// `uses` says only it reads:
/// - with two products of values, into a [`Shape::Dot`];
/// - with a sum of two terms fused already (or a sum of two values) on one side, into a
///   [`Shape::Three`], whose last term is the other side, a value or a product of values;
/// - with one product (of two values, or of a value and a constant), into a
///   [`Shape::MulAdd`].
///
/// The values fused become [`Shape::Fused`]; every other value keeps its definition.
/// `uses[i]` counts the reads of value `i` by live values, its checks and the results.
pub(super) fn shapes(defs: &[Def], live: &[bool], uses: &[u32]) -> Vec<Shape> {
    let mut shapes: Vec<Shape> = defs.iter().map(|&def| Shape::Def(def)).collect();
    for i in (0..defs.len()).filter(|&i| live[i]) {
        let Def::Arith(Arith::Add, x, y) = defs[i] else {
            continue;
        };
        let (Val::Node(xi), Val::Node(yi)) = (x, y) else {
            continue;
        };
        let (px, py) = (product(x, &shapes, uses), product(y, &shapes, uses));
        let (sx, sy) = (pair(x, &shapes, uses), pair(y, &shapes, uses));
        // A product's term, if both factors are values.
        let term = |p: Option<(Val, Val)>| match p {
            Some((a, b @ Val::Node(_))) => Some(Term::Product(a, b)),
            _ => None,
        };
        let (shape, fused): (Shape, &[u32]) = match (px, py) {
            (Some((a, b @ Val::Node(_))), Some((c, e @ Val::Node(_)))) => {
                (Shape::Dot(a, b, c, e), &[xi, yi])
            }
            _ => match (sx, sy) {
                (Some([t0, t1]), _) => match term(py) {
                    Some(t2) => (Shape::Three([t0, t1, t2]), &[xi, yi]),
                    None => (Shape::Three([t0, t1, Term::Value(y)]), &[xi]),
                },
                (None, Some([t0, t1])) => match term(px) {
                    Some(t2) => (Shape::Three([t0, t1, t2]), &[xi, yi]),
                    None => (Shape::Three([t0, t1, Term::Value(x)]), &[yi]),
                },
                (None, None) => match (px, py) {
                    (Some((a, b)), _) => (Shape::MulAdd(a, b, y), &[xi]),
                    (None, Some((a, b))) => (Shape::MulAdd(a, b, x), &[yi]),
                    (None, None) => continue,
                },
            },
        };
        for &p in fused {
            shapes[p as usize] = Shape::Fused;
        }
        shapes[i] = shape;
    }
    shapes
}

/// The factors of `v`, the value first, if it is a product that one value alone reads.
fn product(v: Val, shapes: &[Shape], uses: &[u32]) -> Option<(Val, Val)> {
    let i = v.node()? as usize;
    match shapes[i] {
        Shape::Def(Def::Arith(Arith::Mul, a, b)) if uses[i] == 1 => match (a, b) {
            (Val::Node(_), _) => Some((a, b)),
            (Val::Const(_), Val::Node(_)) => Some((b, a)),
            (Val::Const(_), Val::Const(_)) => None,
        },
        _ => None,
    }
}

/// The two terms of `v`, in the order they are summed, if it is a sum of two values or a sum
/// fused with products of values that one value alone reads.
fn pair(v: Val, shapes: &[Shape], uses: &[u32]) -> Option<[Term; 2]> {
    let i = v.node()? as usize;
    if uses[i] != 1 {
        return None;
    }
    match shapes[i] {
        Shape::Def(Def::Arith(Arith::Add, a @ Val::Node(_), b @ Val::Node(_))) => {
            Some([Term::Value(a), Term::Value(b)])
        }
        Shape::MulAdd(a, b @ Val::Node(_), c) => Some([Term::Product(a, b), Term::Value(c)]),
        Shape::Dot(a, b, c, e) => Some([Term::Product(a, b), Term::Product(c, e)]),
        _ => None,
    }
}
