//! Forward mode as a graph → graph transform.
//!
//! [`jvp`] takes nodes v of a [`Builder`] and a tangent direction s (one node per input) and
//! appends to the same builder the nodes of the directional derivatives
//!
//! ```text
//! dv = (∂v/∂x)·s,
//! ```
//!
//! computed by the chain rule over the nodes v depends on, in increasing id order (a
//! topological order): each node's tangent is built from its operands' tangents with the
//! builder's own operations, so that value numbering merges repeated nodes (the primal
//! subexpressions a rule needs, sin u for d(cos u), are the nodes already there) and constant
//! folding drops the zeros and ones derivatives are full of. A node whose operands all have
//! zero tangent (parameters, constants, parameter-only subgraphs) gets the constant 0 without
//! a rule being applied.
//!
//! The result is a graph again, in the same builder, so the transform applies to its own
//! output: Lie derivatives L_X h = (∂h/∂x)·X ([`lie_derivative`]), iterated L_f^k h, Lie brackets
//! [X, Y] = (∂Y/∂x)·X − (∂X/∂x)·Y ([`lie_bracket`]) and ad_f^k g are built to any depth with no
//! nested dual type. The rules, with v the node's own value:
//!
//! | node | tangent |
//! |---|---|
//! | a ± b, −a | da ± db, −da |
//! | a·b | a·db + b·da |
//! | a/b | (da − v·db)/b |
//! | uᵃ | a·u^(a−1)·du |
//! | √u, ∛u | du/(2v), du/(3v²) |
//! | eᵘ, eᵘ − 1 | v·du, (v + 1)·du |
//! | ln u, ln(1 + u) | du/u, du/(1 + u) |
//! | sin u, cos u, tan u | cos u·du, −sin u·du, (1 + v²)·du |
//! | arcsin u, arccos u, arctan u | du/√(1 − u²), −du/√(1 − u²), du/(1 + u²) |
//! | sinh u, cosh u, tanh u | cosh u·du, sinh u·du, (1 − v²)·du |
//! | arsinh u, arcosh u, artanh u | du/√(u² + 1), du/√(u² − 1), du/(1 − u²) |
//! | \|u\| | (u/\|u\|)·du (non-finite at u = 0, where \|u\| has no derivative) |
//! | atan2(y, x) | (x·dy − y·dx)/(x² + y²) |
//! | X = A⁻¹B | dX = A⁻¹(dB − dA·X) |
//!
//! The tangent of a solve is a new [`Op::Solve`] with the same A and the right-hand sides
//! dB − dA·X, so derivative graphs stay closed under the transform (and an A that does not
//! depend on x gives a solve whose A is shared node for node with the original).

use std::collections::HashMap;

use crate::error::{GraphError, Result};
use crate::graph::Builder;
use crate::op::{Fun, Id, Op};

/// The tangents dv of the nodes `outputs` when the inputs move along `seeds`: the directional
/// derivatives
///
/// ```text
/// dv = (∂v/∂x)·s = Σᵢ (∂v/∂xᵢ)·sᵢ,
/// ```
///
/// appended to `b` as new nodes (one per output, in order). `seeds[i]` is the node of dxᵢ, one
/// per input of the builder, and may be any node (a constant for a coordinate direction, a
/// vector field's component for a Lie derivative); parameters and constants have zero
/// tangent. The nodes of `outputs` are left as they are.
///
/// # Errors
///
/// [`GraphError::DimensionMismatch`] if `seeds.len()` is not the builder's number of inputs,
/// [`GraphError::NoSuchNode`] if an output or a seed is not a node of `b`.
pub fn jvp(b: &mut Builder, outputs: &[Id], seeds: &[Id]) -> Result<Vec<Id>> {
    if seeds.len() != b.n_inputs() {
        return Err(GraphError::DimensionMismatch {
            what: "jvp seeds (one per input of the builder)",
            expected: b.n_inputs(),
            found: seeds.len(),
        });
    }
    if let Some(id) = outputs.iter().chain(seeds).find(|id| id.index() >= b.len()) {
        return Err(GraphError::NoSuchNode {
            index: id.index(),
            len: b.len(),
        });
    }
    let zero = b.constant(0.0);
    let live = b.live(outputs);
    let limit = live.len();

    // tangent[i] is the node of dvᵢ for live i; the entries of each solve's tangent, by head.
    let mut tangent = vec![zero; limit];
    let mut solve_tangents: HashMap<Id, Vec<Id>> = HashMap::new();
    for i in 0..limit {
        if !live[i] {
            continue;
        }
        let id = Id(i as u32);
        let op = b.op(id).clone();
        let dv = match op {
            Op::Input(k) => seeds[k as usize],
            Op::Param(_) | Op::Const(_) => zero,
            Op::SolveOut(head, k) => solve_tangents
                .get(&head)
                .map_or(zero, |entries| entries[k as usize]),
            Op::Solve { n, r, ref args } => {
                let entries = solve_tangent(b, id, n as usize, r as usize, args, &tangent)?;
                let head = entries[0];
                solve_tangents.insert(id, entries);
                head
            }
            ref op => {
                let operands = op.operands();
                if operands
                    .as_slice()
                    .iter()
                    .all(|a| is_zero(b, tangent[a.index()]))
                {
                    zero
                } else {
                    let d = |a: Id| tangent[a.index()];
                    node_tangent(b, id, op, d)
                }
            }
        };
        tangent[i] = dv;
    }
    Ok(outputs.iter().map(|id| tangent[id.index()]).collect())
}

/// The Lie derivative of each component of h along the vector field X (one node per input):
///
/// ```text
/// L_X h = (∂h/∂x)·X = Σᵢ (∂h/∂xᵢ)·Xᵢ,
/// ```
///
/// the [`jvp`] of `h` seeded with `field`. Iterate it for L_X^k h, or alternate fields for
/// mixed derivatives L_Y L_X h.
///
/// # Errors
///
/// As [`jvp`]: `field` must have one node per input of the builder.
pub fn lie_derivative(b: &mut Builder, h: &[Id], field: &[Id]) -> Result<Vec<Id>> {
    jvp(b, h, field)
}

/// The Lie bracket of the vector fields X and Y (each one node per input):
///
/// ```text
/// [X, Y] = (∂Y/∂x)·X − (∂X/∂x)·Y,
/// ```
///
/// the convention of Isidori and of Yun & Yamamoto (ad_X Y = [X, Y]; for the unicycle's
/// g₁ = (cos θ, sin θ, 0), g₂ = (0, 0, 1), [g₁, g₂] = (sin θ, −cos θ, 0)).
///
/// # Errors
///
/// As [`jvp`]: `x` and `y` must each have one node per input of the builder.
pub fn lie_bracket(b: &mut Builder, x: &[Id], y: &[Id]) -> Result<Vec<Id>> {
    let dy_x = jvp(b, y, x)?;
    let dx_y = jvp(b, x, y)?;
    Ok(dy_x.iter().zip(&dx_y).map(|(&p, &q)| b.sub(p, q)).collect())
}

/// The Jacobian of `outputs` with respect to the inputs,
///
/// ```text
/// J_ij = ∂v_i/∂x_j,
/// ```
///
/// as nodes, row-major (`outputs.len()` × n_inputs): column j is the [`jvp`] along the
/// coordinate direction e_j.
///
/// # Errors
///
/// [`GraphError::NoSuchNode`] if an output is not a node of `b`.
pub fn jacobian(b: &mut Builder, outputs: &[Id]) -> Result<Vec<Id>> {
    let n = b.n_inputs();
    let (zero, one) = (b.constant(0.0), b.constant(1.0));
    let mut jac = vec![zero; outputs.len() * n];
    let mut seeds = vec![zero; n];
    for j in 0..n {
        seeds[j] = one;
        let column = jvp(b, outputs, &seeds)?;
        seeds[j] = zero;
        for (i, d) in column.into_iter().enumerate() {
            jac[i * n + j] = d;
        }
    }
    Ok(jac)
}

/// Whether the node is a constant zero (±0).
fn is_zero(b: &Builder, id: Id) -> bool {
    b.constant_value(id) == Some(0.0)
}

/// The tangent of the node `v` = `op` (not an input, parameter, constant or solve), given the
/// tangents `d` of its operands, at least one of which is not zero.
fn node_tangent(b: &mut Builder, v: Id, op: &Op, d: impl Fn(Id) -> Id) -> Id {
    match *op {
        // d(a ± b) = da ± db, d(−a) = −da.
        Op::Add(a, c) => b.add(d(a), d(c)),
        Op::Sub(a, c) => b.sub(d(a), d(c)),
        Op::Neg(a) => b.neg(d(a)),
        // d(a·c) = a·dc + c·da.
        Op::Mul(a, c) => {
            let p = b.mul(a, d(c));
            let q = b.mul(c, d(a));
            b.add(p, q)
        }
        // d(a/c) = (da − v·dc)/c with v = a/c.
        Op::Div(a, c) => {
            let vdc = b.mul(v, d(c));
            let num = b.sub(d(a), vdc);
            b.div(num, c)
        }
        // d(uᵉ) = e·u^(e−1)·du.
        Op::Powf(u, e) => {
            let p = b.powf(u, e - 1.0);
            let ce = b.constant(e);
            let q = b.mul(ce, p);
            b.mul(q, d(u))
        }
        Op::Unary(fun, u) => fun_tangent(b, fun, u, v, d(u)),
        // d atan2(y, x) = (x·dy − y·dx)/(x² + y²).
        Op::Atan2(y, x) => {
            let p = b.mul(x, d(y));
            let q = b.mul(y, d(x));
            let num = b.sub(p, q);
            let xx = b.mul(x, x);
            let yy = b.mul(y, y);
            let den = b.add(xx, yy);
            b.div(num, den)
        }
        Op::Input(_) | Op::Param(_) | Op::Const(_) | Op::Solve { .. } | Op::SolveOut(..) => {
            // Handled by the caller; the constant 0 keeps this total.
            b.constant(0.0)
        }
    }
}

/// d φ(u) = φ′(u)·du for the node v = φ(u).
pub(crate) fn fun_tangent(b: &mut Builder, fun: Fun, u: Id, v: Id, du: Id) -> Id {
    let one = b.constant(1.0);
    match fun {
        // du/(2v).
        Fun::Sqrt => {
            let two = b.constant(2.0);
            let den = b.mul(two, v);
            b.div(du, den)
        }
        // du/(3v²).
        Fun::Cbrt => {
            let three = b.constant(3.0);
            let vv = b.mul(v, v);
            let den = b.mul(three, vv);
            b.div(du, den)
        }
        // v·du.
        Fun::Exp => b.mul(v, du),
        // (v + 1)·du.
        Fun::ExpM1 => {
            let e = b.add(v, one);
            b.mul(e, du)
        }
        // du/u.
        Fun::Ln => b.div(du, u),
        // du/(1 + u).
        Fun::Ln1p => {
            let den = b.add(one, u);
            b.div(du, den)
        }
        // cos u·du.
        Fun::Sin => {
            let c = b.unary(Fun::Cos, u);
            b.mul(c, du)
        }
        // −sin u·du.
        Fun::Cos => {
            let s = b.unary(Fun::Sin, u);
            let p = b.mul(s, du);
            b.neg(p)
        }
        // (1 + v²)·du.
        Fun::Tan => {
            let vv = b.mul(v, v);
            let q = b.add(one, vv);
            b.mul(q, du)
        }
        // ±du/√(1 − u²).
        Fun::Asin | Fun::Acos => {
            let uu = b.mul(u, u);
            let w = b.sub(one, uu);
            let den = b.unary(Fun::Sqrt, w);
            let q = b.div(du, den);
            if fun == Fun::Acos { b.neg(q) } else { q }
        }
        // du/(1 + u²).
        Fun::Atan => {
            let uu = b.mul(u, u);
            let den = b.add(one, uu);
            b.div(du, den)
        }
        // cosh u·du.
        Fun::Sinh => {
            let c = b.unary(Fun::Cosh, u);
            b.mul(c, du)
        }
        // sinh u·du.
        Fun::Cosh => {
            let s = b.unary(Fun::Sinh, u);
            b.mul(s, du)
        }
        // (1 − v²)·du.
        Fun::Tanh => {
            let vv = b.mul(v, v);
            let q = b.sub(one, vv);
            b.mul(q, du)
        }
        // du/√(u² + 1).
        Fun::Asinh => {
            let uu = b.mul(u, u);
            let w = b.add(uu, one);
            let den = b.unary(Fun::Sqrt, w);
            b.div(du, den)
        }
        // du/√(u² − 1).
        Fun::Acosh => {
            let uu = b.mul(u, u);
            let w = b.sub(uu, one);
            let den = b.unary(Fun::Sqrt, w);
            b.div(du, den)
        }
        // du/(1 − u²).
        Fun::Atanh => {
            let uu = b.mul(u, u);
            let den = b.sub(one, uu);
            b.div(du, den)
        }
        // (u/|u|)·du, with v = |u|.
        Fun::Abs => {
            let sign = b.div(u, v);
            b.mul(sign, du)
        }
    }
}

/// The tangent of the solve X = A⁻¹B at `head` (`args` = A row-major, then B row-major):
///
/// ```text
/// dX = A⁻¹(dB − dA·X),
/// ```
///
/// a new solve with the same A, its n·r entries row-major (all the constant 0 where neither A
/// nor B moves).
fn solve_tangent(
    b: &mut Builder,
    head: Id,
    n: usize,
    r: usize,
    args: &[Id],
    tangent: &[Id],
) -> Result<Vec<Id>> {
    let zero = b.constant(0.0);
    let (a, rhs) = args.split_at(n * n);
    let da: Vec<Id> = a.iter().map(|id| tangent[id.index()]).collect();
    let db: Vec<Id> = rhs.iter().map(|id| tangent[id.index()]).collect();
    let a_moves = da.iter().any(|&t| !is_zero(b, t));
    let b_moves = db.iter().any(|&t| !is_zero(b, t));
    if !a_moves && !b_moves {
        return Ok(vec![zero; n * r]);
    }
    // X's entries: the same solve again, which value numbering resolves to `head` and its
    // entries.
    let x = b.solve(n, a, rhs)?;
    debug_assert_eq!(x[0], head);
    let mut new_rhs = db;
    if a_moves {
        for i in 0..n {
            for k in 0..r {
                // (dA·X)_ik = Σⱼ dA_ij X_jk.
                let row = &da[i * n..(i + 1) * n];
                let column: Vec<Id> = (0..n).map(|j| x[j * r + k]).collect();
                let dax = b.dot(row, &column);
                new_rhs[i * r + k] = b.sub(new_rhs[i * r + k], dax);
            }
        }
    }
    if new_rhs.iter().all(|&t| is_zero(b, t)) {
        return Ok(vec![zero; n * r]);
    }
    b.solve(n, a, &new_rhs)
}
