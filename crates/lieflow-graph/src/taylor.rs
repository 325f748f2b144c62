//! Univariate Taylor propagation over a [`Program`] at an order chosen at run time.
//!
//! Along the flow ẋ = f(x), x(0) = x₀, every node v of the program is a function v(t) of time
//! with Taylor coefficients v_k = v⁽ᵏ⁾(0)/k!, and for an output h,
//!
//! ```text
//! L_f^k h(x₀) = k!·[h(x(t))]_k.
//! ```
//!
//! The coefficients are computed one order at a time (Griewank–Walther, the classic Taylor
//! series method for ODEs): coefficient 0 of every node is its value at x₀, computed with the
//! same operations as [`crate::eval()`] (so it agrees with it bit for bit), and for
//! k = 1, 2, …, K
//!
//! ```text
//! x_{i,k} = f_{i,k−1} / k                                    (the states, from order k − 1)
//! v_k     = rule(coefficients 0..=k of the operands, 0..k of v)   for every node in order
//! ```
//!
//! Every node adds only its new coefficient, so order k costs O(k) per product-like node and
//! the whole series O(K²) per node (O(K²·n²·r) for a solve), with nothing allocated after the
//! buffers are set up. The rules, with σ a sign and Σ_{j=lo}^{hi} empty when lo > hi:
//!
//! ```text
//! a ± b, −a:    v_k = a_k ± b_k, −a_k                  (constants and parameters: k = 0 only)
//! a·b:          v_k = Σ_{j=0}^{k} a_j b_{k−j}
//! a/b:          v_k = (a_k − Σ_{j=1}^{k} b_j v_{k−j}) / b_0
//! uᵃ (and ∛u):  v_k = (1/(k u_0)) Σ_{j=0}^{k−1} (a(k−j) − j) u_{k−j} v_j
//! √u:           v_k = (u_k − Σ_{j=1}^{k−1} v_j v_{k−j}) / (2 v_0)
//! ln u:         v_k = (u_k − (1/k) Σ_{j=1}^{k−1} j v_j u_{k−j}) / u_0     (ln(1+u): 1 + u_0)
//! v′ = u′·q:    v_k = (1/k) Σ_{j=1}^{k} j u_j q_{k−j}
//!     exp: q = v; exp_m1: q = 1 + v;
//!     sin/cos, sinh/cosh: q = the partner c (kept as an auxiliary series, c′ = σ u′ v);
//!     tan, tanh: q = w = 1 ± v² (auxiliary, w_k = ±Σ_{j=0}^{k} v_j v_{k−j});
//! r·v′ = s·u′:  v_k = (s u_k − (1/k) Σ_{j=1}^{k−1} j v_j r_{k−j}) / r_0
//!     asin, acos (s = ±1): r = √(1 − u²), r′ = ∓u v′;  asinh, acosh: r = √(u² ± 1), r′ = u v′
//!     (r auxiliary, r_k = σ (1/k) Σ_{j=1}^{k} j v_j u_{k−j}, σ = −1 for asin, +1 otherwise);
//!     atan, atanh: r = 1 ± u² (auxiliary, r_k = ±Σ_{j=0}^{k} u_j u_{k−j}).
//! atan2(y, x):  w v′ = x y′ − y x′ with w = x² + y² (auxiliary):
//!               v_k = (Σ_{j=1}^{k} j (y_j x_{k−j} − x_j y_{k−j}) − Σ_{j=1}^{k−1} j v_j w_{k−j}) / (k w_0)
//! |u|:          v_k = sign(u_0)·u_k                     (+ at u_0 = 0, as the evaluation)
//! X = A⁻¹B:     X_k = A_0⁻¹ (B_k − Σ_{j=1}^{k} A_j X_{k−j}), one LU factorization of A_0 per call
//! ```
//!
//! The coefficients are generic over the number type: `f64` for the Lie derivatives, and
//! [`Dual64`] with x₀ seeded x₀ + εv for their directional derivatives
//! d(L_f^k h)(x₀)·v = L_v L_f^k h(x₀) (a tangent over the Taylor coefficients). A solve's LU
//! factorization pivots on the real parts, as [`crate::eval()`] does.

use num_dual::{Dual64, DualNum};

use crate::error::{GraphError, Result};
use crate::eval::apply;
use crate::lu::{lu_factor, lu_solve};
use crate::op::{Fun, Id, Op};
use crate::program::Program;

/// No auxiliary series.
const NONE: usize = usize::MAX;

/// The most memory the coefficients of one propagation may take, 8 GiB: a node holds
/// order + 1 coefficients, and a node with an auxiliary series (sin, √, …) as many again.
/// This bounds the order by memory only: a graph of 1 000 nodes propagates to order 500 000.
pub const MAX_SWEEP_BYTES: usize = 1 << 33;

/// Checks that a propagation of `order` over a graph of `nodes` nodes fits
/// [`MAX_SWEEP_BYTES`] with coefficients of type `C`.
fn check_order<C>(nodes: usize, order: usize) -> Result<()> {
    let per_order = 2 * nodes.max(1) * std::mem::size_of::<C>().max(1);
    let max = (MAX_SWEEP_BYTES / per_order).saturating_sub(1);
    if order > max {
        return Err(GraphError::OrderTooHigh { order, max });
    }
    Ok(())
}

/// Coefficients \[h_i\]_0..=\[h_i\]_K of h(x(t)) along the flow ẋ = f(x), x(0) = x₀, with
/// \[h\]_k = (1/k!) dᵏ/dtᵏ h(x(t)) at t = 0, for the parameters `p`.
///
/// `program` has `graph().n_inputs() == n` states; its outputs are f_0…f_{n−1} followed by
/// the q outputs h_0…h_{q−1}. Returns a row-major q × (order + 1) vector: entry
/// i·(order + 1) + k is \[h_i\]_k. Coefficient 0 is h(x₀) exactly as [`crate::eval()`] computes
/// it. Errors with [`GraphError::DimensionMismatch`] when `x0` or `p` do not have the graph's
/// lengths or the program has fewer than n outputs. Non-finite coefficients (a singular solve,
/// a function outside its domain) are returned as they are.
pub fn flow_series<C: DualNum<Primitive = f64> + Copy>(
    program: &Program,
    x0: &[C],
    p: &[f64],
    order: usize,
) -> Result<Vec<C>> {
    let graph = program.graph();
    let n = graph.n_inputs();
    check_len("point", n, x0.len())?;
    check_len("parameters", graph.n_params(), p.len())?;
    let outputs = program.outputs();
    if outputs.len() < n {
        return Err(GraphError::DimensionMismatch {
            what: "outputs (at least one per state)",
            expected: n,
            found: outputs.len(),
        });
    }
    check_order::<C>(graph.len(), order)?;
    let c = Sweep::new(program, order).run(x0, p);
    let stride = order + 1;
    let mut out = Vec::with_capacity((outputs.len() - n) * stride);
    for h in &outputs[n..] {
        let at = h.index() * stride;
        out.extend_from_slice(&c[at..at + stride]);
    }
    Ok(out)
}

/// L_f^k h_i(x₀) = k!·\[h_i\]_k for k = 0..=order (see [`flow_series`]), row-major
/// q × (order + 1) in `f64`: entry i·(order + 1) + k is L_f^k h_i(x₀).
pub fn lie_derivatives(program: &Program, x0: &[f64], p: &[f64], order: usize) -> Result<Vec<f64>> {
    let mut out = flow_series::<f64>(program, x0, p, order)?;
    for row in out.chunks_mut(order + 1) {
        let mut factorial = 1.0;
        for (k, v) in row.iter_mut().enumerate() {
            if k > 0 {
                factorial *= k as f64;
            }
            *v *= factorial;
        }
    }
    Ok(out)
}

/// L_v L_f^k h_i(x₀) = d(L_f^k h_i)(x₀)·v for k = 0..=order, row-major q × (order + 1):
/// k! times the tangent (the ε part) of \[h_i\]_k computed on [`Dual64`] with x₀ seeded
/// x₀ + ε v (see [`flow_series`]). `v` is a constant direction, e.g. g_j(x₀), so that the
/// entries are the mixed derivatives L_{g_j} L_f^k h_i(x₀). Errors as [`flow_series`], and
/// when `v.len() != n`.
pub fn directional_lie_derivatives(
    program: &Program,
    x0: &[f64],
    v: &[f64],
    p: &[f64],
    order: usize,
) -> Result<Vec<f64>> {
    check_len("point", program.graph().n_inputs(), x0.len())?;
    check_len("direction", program.graph().n_inputs(), v.len())?;
    let seeded: Vec<Dual64> = x0.iter().zip(v).map(|(&x, &d)| Dual64::new(x, d)).collect();
    let series = flow_series::<Dual64>(program, &seeded, p, order)?;
    let mut out = Vec::with_capacity(series.len());
    for row in series.chunks(order + 1) {
        let mut factorial = 1.0;
        for (k, c) in row.iter().enumerate() {
            if k > 0 {
                factorial *= k as f64;
            }
            out.push(c.eps * factorial);
        }
    }
    Ok(out)
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(GraphError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

/// The buffers of one propagation: the coefficients of every node, the auxiliary series of
/// the nodes that need one, and the LU factors of the solves.
struct Sweep<'a, C> {
    program: &'a Program,
    /// Coefficients 0..=order of node i at `i·stride..(i + 1)·stride`.
    coeffs: Vec<C>,
    /// Per node, the offset of its auxiliary series in `aux` (or of its LU factors in `lu`
    /// for a solve), or [`NONE`].
    slot: Vec<usize>,
    /// The auxiliary series, `stride` coefficients each.
    aux: Vec<C>,
    /// The LU factors of every solve's A_0 (n² each, row-major; L unit lower, below the
    /// diagonal, with the row swaps applied step by step as [`crate::eval()`] applies them).
    lu: Vec<C>,
    /// The pivot row of each elimination step of every solve: n each, at the offset of the
    /// solve's factors in `lu`.
    pivots: Vec<usize>,
    /// A right-hand side (the largest n·r of the solves).
    rhs: Vec<C>,
    stride: usize,
}

impl<'a, C: DualNum<Primitive = f64> + Copy> Sweep<'a, C> {
    fn new(program: &'a Program, order: usize) -> Self {
        let graph = program.graph();
        let stride = order + 1;
        let mut slot = vec![NONE; graph.len()];
        let (mut n_aux, mut n_lu, mut n_rhs) = (0, 0, 0);
        for (i, op) in graph.nodes().iter().enumerate() {
            match op {
                Op::Unary(fun, _) if needs_aux(*fun) => {
                    slot[i] = n_aux * stride;
                    n_aux += 1;
                }
                Op::Atan2(..) => {
                    slot[i] = n_aux * stride;
                    n_aux += 1;
                }
                Op::Solve { n, r, .. } => {
                    let (n, r) = (*n as usize, *r as usize);
                    slot[i] = n_lu;
                    n_lu += n * n;
                    n_rhs = n_rhs.max(n * r);
                }
                _ => {}
            }
        }
        Self {
            program,
            coeffs: vec![C::zero(); graph.len() * stride],
            slot,
            aux: vec![C::zero(); n_aux * stride],
            lu: vec![C::zero(); n_lu],
            pivots: vec![0; n_lu],
            rhs: vec![C::zero(); n_rhs],
            stride,
        }
    }

    /// Runs the propagation and returns the coefficients of every node.
    fn run(mut self, x0: &[C], p: &[f64]) -> Vec<C> {
        let graph = self.program.graph();
        for (i, op) in graph.nodes().iter().enumerate() {
            self.primal(i, op, x0, p);
        }
        for k in 1..self.stride {
            for (i, op) in graph.nodes().iter().enumerate() {
                self.coefficient(i, op, k);
            }
        }
        self.coeffs
    }

    /// Coefficient `k` of node `n`.
    #[inline(always)]
    fn at(&self, n: Id, k: usize) -> C {
        self.coeffs[n.index() * self.stride + k]
    }

    /// Coefficients 0..=k of node `n`.
    #[inline(always)]
    fn row(&self, n: Id, k: usize) -> &[C] {
        let at = n.index() * self.stride;
        &self.coeffs[at..=at + k]
    }

    /// Coefficient 0 of node `i` (and of its auxiliary series, or its solve's factors): the
    /// operations of [`crate::eval()`].
    fn primal(&mut self, i: usize, op: &Op, x0: &[C], p: &[f64]) {
        let v = |id: &Id| self.at(*id, 0);
        let one = C::one();
        let (value, aux0) = match op {
            Op::Input(s) => (x0[*s as usize], None),
            Op::Param(j) => (C::from(p[*j as usize]), None),
            Op::Const(c) => (C::from(*c), None),
            Op::Add(a, b) => (v(a) + v(b), None),
            Op::Sub(a, b) => (v(a) - v(b), None),
            Op::Mul(a, b) => (v(a) * v(b), None),
            Op::Div(a, b) => (v(a) / v(b), None),
            Op::Neg(a) => (-v(a), None),
            Op::Powf(a, e) => (v(a).powf(*e), None),
            Op::Unary(fun, a) => {
                let u = v(a);
                let value = apply(*fun, u);
                let aux = match fun {
                    Fun::Sin => Some(u.cos()),
                    Fun::Cos => Some(u.sin()),
                    Fun::Sinh => Some(u.cosh()),
                    Fun::Cosh => Some(u.sinh()),
                    Fun::Tan => Some(one + value * value),
                    Fun::Tanh => Some(one - value * value),
                    Fun::Asin | Fun::Acos => Some(((one - u) * (one + u)).sqrt()),
                    Fun::Asinh => Some((u * u + one).sqrt()),
                    Fun::Acosh => Some(((u - one) * (u + one)).sqrt()),
                    Fun::Atan => Some(one + u * u),
                    Fun::Atanh => Some((one - u) * (one + u)),
                    _ => None,
                };
                (value, aux)
            }
            Op::Atan2(y, x) => {
                let (y, x) = (v(y), v(x));
                (y.atan2(x), Some(x * x + y * y))
            }
            Op::Solve { n, r, args } => {
                self.primal_solve(i, *n as usize, *r as usize, args);
                return;
            }
            // Written by the solve's head.
            Op::SolveOut(..) => return,
        };
        self.coeffs[i * self.stride] = value;
        if let Some(a) = aux0 {
            self.aux[self.slot[i]] = a;
        }
    }

    /// Factors A_0 of the solve at node `head` and writes X_0 = A_0⁻¹B_0 to its entries.
    fn primal_solve(&mut self, head: usize, n: usize, r: usize, args: &[Id]) {
        let at = self.slot[head];
        for (e, id) in args[..n * n].iter().enumerate() {
            self.lu[at + e] = self.at(*id, 0);
        }
        for (e, id) in args[n * n..].iter().enumerate() {
            self.rhs[e] = self.at(*id, 0);
        }
        lu_factor(
            n,
            &mut self.lu[at..at + n * n],
            &mut self.pivots[at..at + n],
        );
        self.solve_and_store(head, n, r, 0);
    }

    /// X_k = A_0⁻¹·rhs for the solve at node `head`, written as coefficient `k` of its
    /// entries (node head + e is entry e).
    fn solve_and_store(&mut self, head: usize, n: usize, r: usize, k: usize) {
        let at = self.slot[head];
        let b = &mut self.rhs[..n * r];
        lu_solve(n, r, &self.lu[at..at + n * n], &self.pivots[at..at + n], b);
        for (e, &x) in b.iter().enumerate() {
            self.coeffs[(head + e) * self.stride + k] = x;
        }
    }

    /// Coefficient `k ≥ 1` of node `i`, from the coefficients before it.
    #[inline]
    fn coefficient(&mut self, i: usize, op: &Op, k: usize) {
        let stride = self.stride;
        let kf = k as f64;
        let own_at = i * stride;
        let value = match op {
            Op::Input(s) => {
                let f = self.program.outputs()[*s as usize];
                self.at(f, k - 1) / kf
            }
            Op::Param(_) | Op::Const(_) | Op::SolveOut(..) => return,
            Op::Add(a, b) => self.at(*a, k) + self.at(*b, k),
            Op::Sub(a, b) => self.at(*a, k) - self.at(*b, k),
            Op::Neg(a) => -self.at(*a, k),
            Op::Mul(a, b) => conv(self.row(*a, k), self.row(*b, k), k, 0, k),
            Op::Div(a, b) => {
                let own = &self.coeffs[own_at..own_at + k];
                let b = self.row(*b, k);
                (self.at(*a, k) - conv(b, own, k, 1, k)) / b[0]
            }
            Op::Powf(u, e) => powf_rule(self.row(*u, k), &self.coeffs[own_at..own_at + k], *e, k),
            Op::Unary(fun, u) => {
                self.unary(i, *fun, *u, k);
                return;
            }
            Op::Atan2(y, x) => {
                let (y, x) = (self.row(*y, k), self.row(*x, k));
                let own = &self.coeffs[own_at..own_at + k];
                let aux_at = self.slot[i];
                let w = &self.aux[aux_at..=aux_at + k];
                let z = conv_weighted(y, x, k, 1, k) - conv_weighted(x, y, k, 1, k);
                let v = (z - conv_weighted(own, w, k, 1, k - 1)) / (w[0] * kf);
                // w_k = Σ x_j x_{k−j} + y_j y_{k−j}.
                self.aux[aux_at + k] = conv(x, x, k, 0, k) + conv(y, y, k, 0, k);
                v
            }
            Op::Solve { n, r, args } => {
                self.solve_coefficient(i, *n as usize, *r as usize, args, k);
                return;
            }
        };
        self.coeffs[own_at + k] = value;
    }

    /// Coefficient `k ≥ 1` of v = φ(u) at node `i` (and of its auxiliary series).
    #[inline]
    fn unary(&mut self, i: usize, fun: Fun, u: Id, k: usize) {
        let stride = self.stride;
        let kf = k as f64;
        let own_at = i * stride;
        let aux_at = self.slot[i];
        let u_at = u.index() * stride;
        let us = &self.coeffs[u_at..=u_at + k];
        // Coefficients 0..k of v (coefficient k is being computed).
        let own = &self.coeffs[own_at..own_at + k];
        let aux = if aux_at == NONE {
            &[][..]
        } else {
            &self.aux[aux_at..aux_at + stride]
        };
        // The rules r·v′ = s·u′ (r auxiliary): v_k = (s u_k − (1/k) Σ_{j=1}^{k−1} j v_j r_{k−j}) / r_0.
        let implicit = |s: f64| (us[k] * s - conv_weighted(own, aux, k, 1, k - 1) / kf) / aux[0];
        let (value, aux_k) = match fun {
            Fun::Sqrt => ((us[k] - conv(own, own, k, 1, k - 1)) / (own[0] * 2.0), None),
            Fun::Cbrt => (powf_rule(us, own, 1.0 / 3.0, k), None),
            Fun::Exp => (conv_weighted(us, own, k, 1, k) / kf, None),
            Fun::ExpM1 => (conv_weighted(us, own, k, 1, k) / kf + us[k], None),
            Fun::Ln => (
                (us[k] - conv_weighted(own, us, k, 1, k - 1) / kf) / us[0],
                None,
            ),
            Fun::Ln1p => (
                (us[k] - conv_weighted(own, us, k, 1, k - 1) / kf) / (us[0] + 1.0),
                None,
            ),
            // v′ = u′ c, c′ = ∓u′ v (sin/cos: c′ = −u′ s; cos: v = c, partner s).
            Fun::Sin | Fun::Sinh => {
                let sign = if fun == Fun::Sin { -1.0 } else { 1.0 };
                let v = conv_weighted(us, aux, k, 1, k) / kf;
                let c = conv_weighted(us, own, k, 1, k) * (sign / kf);
                (v, Some(c))
            }
            Fun::Cos | Fun::Cosh => {
                let sign = if fun == Fun::Cos { -1.0 } else { 1.0 };
                let v = conv_weighted(us, aux, k, 1, k) * (sign / kf);
                let s = conv_weighted(us, own, k, 1, k) / kf;
                (v, Some(s))
            }
            Fun::Tan | Fun::Tanh => {
                let v = conv_weighted(us, aux, k, 1, k) / kf;
                (v, None)
            }
            Fun::Asin | Fun::Asinh | Fun::Acosh => (implicit(1.0), None),
            Fun::Acos => (implicit(-1.0), None),
            Fun::Atan | Fun::Atanh => {
                let sign = if fun == Fun::Atan { 1.0 } else { -1.0 };
                let w = conv(us, us, k, 0, k) * sign;
                (implicit(1.0), Some(w))
            }
            Fun::Abs => (if us[0].re() < 0.0 { -us[k] } else { us[k] }, None),
        };
        self.coeffs[own_at + k] = value;
        if let Some(a) = aux_k {
            self.aux[aux_at + k] = a;
            return;
        }
        // The auxiliary series that need v_k.
        let own = &self.coeffs[own_at..=own_at + k];
        let us = &self.coeffs[u_at..=u_at + k];
        let aux_k = match fun {
            Fun::Tan => conv(own, own, k, 0, k),
            Fun::Tanh => -conv(own, own, k, 0, k),
            // r′ = σ u v′: r_k = σ (1/k) Σ_{j=1}^{k} j v_j u_{k−j}.
            Fun::Asin => -conv_weighted(own, us, k, 1, k) / kf,
            Fun::Acos | Fun::Asinh | Fun::Acosh => conv_weighted(own, us, k, 1, k) / kf,
            _ => return,
        };
        self.aux[aux_at + k] = aux_k;
    }

    /// Coefficient `k ≥ 1` of the solve at node `head`:
    /// X_k = A_0⁻¹ (B_k − Σ_{j=1}^{k} A_j X_{k−j}).
    fn solve_coefficient(&mut self, head: usize, n: usize, r: usize, args: &[Id], k: usize) {
        let stride = self.stride;
        let (a, b) = args.split_at(n * n);
        for row in 0..n {
            for col in 0..r {
                let mut s = self.at(b[row * r + col], k);
                for l in 0..n {
                    let a_at = a[row * n + l].index() * stride;
                    let x_at = (head + l * r + col) * stride;
                    // Σ_{j=1}^{k} A_j[row][l] X_{k−j}[l][col].
                    s -= conv(
                        &self.coeffs[a_at..=a_at + k],
                        &self.coeffs[x_at..x_at + k],
                        k,
                        1,
                        k,
                    );
                }
                self.rhs[row * r + col] = s;
            }
        }
        self.solve_and_store(head, n, r, k);
    }
}

/// Whether φ's rule needs an auxiliary series.
fn needs_aux(fun: Fun) -> bool {
    !matches!(
        fun,
        Fun::Sqrt | Fun::Cbrt | Fun::Exp | Fun::ExpM1 | Fun::Ln | Fun::Ln1p | Fun::Abs
    )
}

/// Σ_{j=lo}^{hi} a_j b_{k−j} (0 for an empty range); `a` has at least hi + 1 and `b` at least
/// k − lo + 1 entries.
#[inline(always)]
fn conv<C: DualNum<Primitive = f64> + Copy>(a: &[C], b: &[C], k: usize, lo: usize, hi: usize) -> C {
    let mut acc = C::zero();
    if lo > hi {
        return acc;
    }
    for (x, y) in a[lo..=hi].iter().zip(b[k - hi..=k - lo].iter().rev()) {
        acc += *x * *y;
    }
    acc
}

/// Σ_{j=lo}^{hi} j·a_j b_{k−j} (0 for an empty range).
#[inline(always)]
fn conv_weighted<C: DualNum<Primitive = f64> + Copy>(
    a: &[C],
    b: &[C],
    k: usize,
    lo: usize,
    hi: usize,
) -> C {
    let mut acc = C::zero();
    if lo > hi {
        return acc;
    }
    for ((x, y), j) in a[lo..=hi]
        .iter()
        .zip(b[k - hi..=k - lo].iter().rev())
        .zip(lo..)
    {
        acc += *x * *y * j as f64;
    }
    acc
}

/// v = uᵃ: v_k = (1/(k u_0)) Σ_{j=0}^{k−1} (a(k−j) − j) u_{k−j} v_j, from u_0..=u_k and
/// v_0..v_k.
#[inline(always)]
fn powf_rule<C: DualNum<Primitive = f64> + Copy>(u: &[C], v: &[C], a: f64, k: usize) -> C {
    let mut s = C::zero();
    for (j, &vj) in v[..k].iter().enumerate() {
        let w = a * (k - j) as f64 - j as f64;
        s += u[k - j] * vj * w;
    }
    s / (u[0] * k as f64)
}
