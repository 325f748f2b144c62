//! The size of the terms behind a value, as a graph → graph transform.
//!
//! A quantity that vanishes identically — L_g L_f h of a model whose terms p·q·x₁x₂x₃ cancel,
//! a bracket of commuting fields — comes out of floating point as round-off, not as 0, and
//! round-off is small only against the terms that produced it. [`magnitudes`] appends to a
//! builder, for each node v the outputs depend on, a node m(v) ≥ |v|: the size of those
//! terms, carried through every operation (and so through derivatives, which are graphs of
//! the same operations) as the rounding errors are, to first order — the computed v is
//! within a modest multiple of ε·m(v) of the exact one, so |v| ≲ ε·m(v) is what round-off of
//! an exact zero looks like. The rules, with v the node's value:
//!
//! | node | m(v) |
//! |---|---|
//! | input, parameter, constant | \|v\| |
//! | −a, \|a\| | m(a) |
//! | a ± b | m(a) + m(b) |
//! | a·b | m(a)·\|b\| + \|a\|·m(b) |
//! | a/b | (m(a) + \|v\|·m(b))/\|b\| |
//! | φ(u) (a function, uᵉ) | \|v\| + \|φ′(u)\|·m(u) |
//! | atan2(y, x) | \|v\| + (\|x\|·m(y) + \|y\|·m(x))/(x² + y²) |
//! | X = A⁻¹B | \|X\| + \|A⁻¹\|·(m(B) + m(A)·\|X\|) (entrywise absolute values) |
//!
//! A sum's size is the sum of its terms' sizes. Every other node propagates its operands'
//! sizes as their rounding errors propagate, to first order (an error of ε·m(u) in u moves
//! φ(u) by |φ′(u)|·ε·m(u), a·b by |b|·ε·m(a) + |a|·ε·m(b)), plus its own value: a function of
//! a cancelled argument (sin of round-off) keeps the argument's scale, and nested products do
//! not multiply their operands' sizes (m(a)·m(b) would, and a decoupled closed loop
//! A·A⁻¹ = I would then carry terms of 10²⁰). m is invariant under a change of units in the
//! sense that matters: scaling an input by c scales every term, and so v and m(v), by the
//! same factor.

use std::collections::HashMap;

use crate::error::{GraphError, Result};
use crate::graph::Builder;
use crate::jvp::fun_tangent;
use crate::op::{Fun, Id, Op};

/// The term sizes m(v) of the nodes `outputs`, appended to `b` as new nodes (one per output,
/// in order; see the [module docs](self) for the rules).
///
/// # Errors
///
/// [`GraphError::NoSuchNode`] if an output is not a node of `b`;
/// [`GraphError::DimensionMismatch`] only for a malformed solve node.
pub fn magnitudes(b: &mut Builder, outputs: &[Id]) -> Result<Vec<Id>> {
    if let Some(id) = outputs.iter().find(|id| id.index() >= b.len()) {
        return Err(GraphError::NoSuchNode {
            index: id.index(),
            len: b.len(),
        });
    }
    let live = b.live(outputs);
    let limit = live.len();
    let zero = b.constant(0.0);
    let mut size = vec![zero; limit];
    let mut solve_sizes: HashMap<Id, Vec<Id>> = HashMap::new();
    for i in 0..limit {
        if !live[i] {
            continue;
        }
        let v = Id(i as u32);
        let op = b.op(v).clone();
        let m = |a: Id| size[a.index()];
        size[i] = match op {
            Op::Input(_) | Op::Param(_) => b.unary(Fun::Abs, v),
            Op::Const(c) => b.constant(c.abs()),
            Op::Neg(a) | Op::Unary(Fun::Abs, a) => m(a),
            Op::Add(a, c) | Op::Sub(a, c) => b.add(m(a), m(c)),
            Op::Mul(a, c) => {
                let (abs_a, abs_c) = (b.unary(Fun::Abs, a), b.unary(Fun::Abs, c));
                let p = b.mul(m(a), abs_c);
                let q = b.mul(abs_a, m(c));
                b.add(p, q)
            }
            Op::Div(a, c) => {
                let abs_v = b.unary(Fun::Abs, v);
                let moved = b.mul(abs_v, m(c));
                let numerator = b.add(m(a), moved);
                let abs_c = b.unary(Fun::Abs, c);
                b.div(numerator, abs_c)
            }
            Op::Powf(u, e) => {
                // |e·u^(e−1)|·m(u).
                let p = b.powf(u, e - 1.0);
                let ce = b.constant(e.abs());
                let abs_p = b.unary(Fun::Abs, p);
                let slope = b.mul(ce, abs_p);
                let moved = b.mul(slope, m(u));
                let abs_v = b.unary(Fun::Abs, v);
                b.add(abs_v, moved)
            }
            Op::Unary(fun, u) => {
                // φ′(u)·m(u), whose absolute value is |φ′(u)|·m(u) since m(u) ≥ 0.
                let moved = fun_tangent(b, fun, u, v, m(u));
                let abs_moved = b.unary(Fun::Abs, moved);
                let abs_v = b.unary(Fun::Abs, v);
                b.add(abs_v, abs_moved)
            }
            Op::Atan2(y, x) => {
                let (abs_x, abs_y) = (b.unary(Fun::Abs, x), b.unary(Fun::Abs, y));
                let p = b.mul(abs_x, m(y));
                let q = b.mul(abs_y, m(x));
                let numerator = b.add(p, q);
                let xx = b.mul(x, x);
                let yy = b.mul(y, y);
                let den = b.add(xx, yy);
                let moved = b.div(numerator, den);
                let abs_v = b.unary(Fun::Abs, v);
                b.add(abs_v, moved)
            }
            Op::Solve { n, r, ref args } => {
                let entries = solve_sizes_of(b, n as usize, r as usize, args, &size)?;
                let head = entries[0];
                solve_sizes.insert(v, entries);
                head
            }
            Op::SolveOut(head, k) => solve_sizes
                .get(&head)
                .and_then(|entries| entries.get(k as usize).copied())
                .unwrap_or(zero),
        };
    }
    Ok(outputs.iter().map(|id| size[id.index()]).collect())
}

/// The term sizes of the n·r entries of X = A⁻¹B (`args` = A row-major, then B row-major):
///
/// ```text
/// m(X)ᵢₖ = |Xᵢₖ| + Σⱼ |(A⁻¹)ᵢⱼ| (m(B)ⱼₖ + Σₗ m(A)ⱼₗ |Xₗₖ|),
/// ```
///
/// the first-order bound of δX = A⁻¹(δB − δA·X) for perturbations of the size of the terms.
fn solve_sizes_of(
    b: &mut Builder,
    n: usize,
    r: usize,
    args: &[Id],
    size: &[Id],
) -> Result<Vec<Id>> {
    let (a, rhs) = args.split_at(n * n);
    // X's entries: the same solve again, which value numbering resolves to the head's.
    let x = b.solve(n, a, rhs)?;
    let (zero, one) = (b.constant(0.0), b.constant(1.0));
    let identity: Vec<Id> = (0..n * n)
        .map(|k| if k / n == k % n { one } else { zero })
        .collect();
    let inverse = b.solve(n, a, &identity)?;
    let abs = |b: &mut Builder, ids: &[Id]| -> Vec<Id> {
        ids.iter().map(|&id| b.unary(Fun::Abs, id)).collect()
    };
    let abs_x = abs(b, &x);
    let abs_inverse = abs(b, &inverse);
    let mut out = Vec::with_capacity(n * r);
    for i in 0..n {
        for k in 0..r {
            let mut terms = Vec::with_capacity(n);
            for j in 0..n {
                // m(B)ⱼₖ + Σₗ m(A)ⱼₗ |Xₗₖ|.
                let row: Vec<Id> = (0..n).map(|l| size[a[j * n + l].index()]).collect();
                let column: Vec<Id> = (0..n).map(|l| abs_x[l * r + k]).collect();
                let moved = b.dot(&row, &column);
                let perturbation = b.add(size[rhs[j * r + k].index()], moved);
                terms.push(b.mul(abs_inverse[i * n + j], perturbation));
            }
            let spread = b.sum(&terms);
            out.push(b.add(abs_x[i * r + k], spread));
        }
    }
    Ok(out)
}
