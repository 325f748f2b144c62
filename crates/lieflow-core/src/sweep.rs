//! The coefficient-at-a-time Taylor sweep of L_f^k h (the classic Taylor-series ODE method).
//!
//! f and h are recorded once at x₀ on [`Trace`] scalars (see [`crate::trace`]). The flow
//! x(t) = x₀ + ∫ f(x) dt then gets its coefficients one order at a time:
//!
//! ```text
//! for k = 1..=K:   x_k = f_{k−1} / k                      (the states, from the last order)
//!                  v_k = rule(coefficients 0..k of the operands)   for every tape node v
//! L_f^k h(x₀) = k! · h_k
//! ```
//!
//! Every node computes only its new coefficient from the coefficients it already has, so an
//! order costs O(k) per product-like node and the whole series O(K²) per node, where the
//! Picard passes of [`crate::taylor`] re-evaluate f on jets at every degree (O(K³)). The
//! coefficients are those of the same truncated Taylor arithmetic as the jets, summed in the
//! same order, so the results agree with the Picard path to round-off.

use std::cell::RefCell;

use num_traits::Zero;

use crate::SmoothMap;
use crate::trace::{Op, Tape, Trace, Traced, record};

/// The buffers of one sweep, kept per thread so that a call allocates nothing once warm.
#[derive(Debug, Default)]
struct Buffers {
    tape: Tape,
    coeffs: Vec<f64>,
}

thread_local! {
    static BUFFERS: RefCell<Buffers> = RefCell::new(Buffers::default());
}

/// Σ_{j=lo}^{hi} a_j b_{k−j} in increasing j, starting from the first term (the order of the
/// jets' `conv`); 0 for an empty range.
#[inline(always)]
fn conv(a: &[f64], b: &[f64], k: usize, lo: usize, hi: usize) -> f64 {
    if lo > hi {
        return 0.0;
    }
    let mut terms = a[lo..=hi].iter().zip(b[k - hi..=k - lo].iter().rev());
    match terms.next() {
        Some((x, y)) => terms.fold(x * y, |acc, (x, y)| acc + x * y),
        None => 0.0,
    }
}

/// Σ_{j=lo}^{hi} j·a_j b_{k−j} in increasing j, starting from the first term (the order of
/// the jets' `conv_weighted`); 0 for an empty range.
#[inline(always)]
fn conv_weighted(a: &[f64], b: &[f64], k: usize, lo: usize, hi: usize) -> f64 {
    if lo > hi {
        return 0.0;
    }
    let mut terms = a[lo..=hi]
        .iter()
        .zip(b[k - hi..=k - lo].iter().rev())
        .zip(lo..)
        .map(|((x, y), j)| x * y * j as f64);
    match terms.next() {
        Some(t) => terms.fold(t, |acc, t| acc + t),
        None => 0.0,
    }
}

/// Coefficient k ≥ 1 of node `i` with rule `op`, from the coefficients before it. `c` holds
/// `stride` coefficients per node, node-major; `flow` gives x_k for the states.
#[inline]
fn coefficient(
    op: Op,
    i: usize,
    k: usize,
    c: &[f64],
    stride: usize,
    flow: impl Fn(usize) -> f64,
) -> f64 {
    // Coefficients 0..=k of node n.
    let row = |n: u32| {
        let at = n as usize * stride;
        &c[at..=at + k]
    };
    let own = &c[i * stride..=i * stride + k];
    match op {
        Op::Var(s) => flow(s),
        Op::Copy(a) => c[a as usize * stride + k],
        Op::Scale(a, s) => c[a as usize * stride + k] * s,
        Op::Quot(a, s) => c[a as usize * stride + k] / s,
        Op::Add(a, b) => c[a as usize * stride + k] + c[b as usize * stride + k],
        Op::Sub(a, b) => c[a as usize * stride + k] - c[b as usize * stride + k],
        Op::Mul(a, b) => conv(row(a), row(b), k, 0, k),
        Op::Div(a, b) => {
            let b = row(b);
            (c[a as usize * stride + k] - conv(b, own, k, 1, k)) / b[0]
        }
        Op::Recip(b) => {
            let b = row(b);
            -conv(b, own, k, 1, k) / b[0]
        }
        Op::Sqrt(u) => (c[u as usize * stride + k] - conv(own, own, k, 1, k - 1)) / (own[0] * 2.0),
        Op::PowF(u, a) => {
            let u = row(u);
            let mut terms = (0..k).map(|j| u[k - j] * own[j] * (a * (k - j) as f64 - j as f64));
            let s = match terms.next() {
                Some(t) => terms.fold(t, |acc, t| acc + t),
                None => 0.0,
            };
            s / (u[0] * k as f64)
        }
        Op::Ln(u) => {
            let u = row(u);
            let s = conv_weighted(own, u, k, 1, k - 1) / k as f64;
            (u[k] - s) / u[0]
        }
        Op::Integral { u, q, s } => conv_weighted(row(u), row(q), k, 1, k) * s / k as f64,
    }
}

/// L_f^k h(x₀) for k = 0..=order, row-major `[k][i]` (length (order+1)·p), by one Taylor
/// sweep over the tape of f and h recorded at x₀ (see the module notes).
///
/// The caller guarantees `f: ℝⁿ → ℝⁿ`, `h: ℝⁿ → ℝᵖ` and `x0.len() == n`. Returns `None` when
/// the tape cannot be used — the model calls a function without a tape rule (the spherical
/// Bessel functions), or the engine is called on `f64` from inside a recording on this thread
/// — and the caller then uses the Picard path.
pub(crate) fn lie_series_swept(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    x0: &[f64],
    order: usize,
) -> Option<Vec<f64>> {
    let buffers = BUFFERS.with(|b| b.try_borrow_mut().ok().map(|mut b| std::mem::take(&mut *b)));
    let Buffers { tape, mut coeffs } = buffers?;
    let (n, p) = (x0.len(), h.dim_out());
    let recorded = record(tape, x0, |x| {
        let mut fx = vec![Trace::zero(); n];
        f.eval(x, &mut fx);
        let mut hx = vec![Trace::zero(); p];
        h.eval(x, &mut hx);
        let traced = |v: Vec<Trace>| v.into_iter().map(Trace::traced).collect::<Vec<_>>();
        (traced(fx), traced(hx))
    });
    let (tape, (fx, hx)) = match recorded {
        Ok(r) => r,
        Err(tape) => {
            BUFFERS.with(|b| *b.borrow_mut() = Buffers { tape, coeffs });
            return None;
        }
    };
    let stride = order + 1;
    coeffs.clear();
    coeffs.resize(tape.nodes.len() * stride, 0.0);
    for (i, &(_, v)) in tape.nodes.iter().enumerate() {
        coeffs[i * stride] = v;
    }
    for k in 1..=order {
        for (i, &(op, _)) in tape.nodes.iter().enumerate() {
            let flow = |s: usize| match fx[s] {
                Traced::Node(m) => coeffs[m as usize * stride + k - 1] / k as f64,
                Traced::Const(v) if k == 1 => v,
                Traced::Const(_) => 0.0,
            };
            let v = coefficient(op, i, k, &coeffs, stride, flow);
            coeffs[i * stride + k] = v;
        }
    }
    let mut out = Vec::with_capacity(stride * p);
    let mut kf = 1.0;
    for k in 0..=order {
        if k > 0 {
            kf *= k as f64;
        }
        out.extend(hx.iter().map(|&y| match y {
            Traced::Node(m) => coeffs[m as usize * stride + k] * kf,
            Traced::Const(v) if k == 0 => v,
            Traced::Const(_) => 0.0,
        }));
    }
    BUFFERS.with(|b| *b.borrow_mut() = Buffers { tape, coeffs });
    Some(out)
}
