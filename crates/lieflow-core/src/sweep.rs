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
//!
//! The rules are generic over the [`Coefficient`] they compute: lanes of `f64` for the sweep
//! itself, or traces, which record the sweep as a program ([`compiled_lie_series`], the
//! Taylor path of [`crate::CompiledBatch`]). Each rule is the same `f64` operations in the
//! same order on both, so the program's values are the sweep's, bit for bit.

use std::cell::RefCell;

use num_traits::Zero;

use crate::SmoothMap;
use crate::compiled::{self, Program};
use crate::trace::{Op, Purpose, Tape, Trace, Traced, record};

/// Points swept together by [`lie_series_swept_batch`]: every coefficient rule runs on this
/// many lanes at once, which the compiler vectorizes.
pub(crate) const LANES: usize = 8;

/// The buffers of the sweeps, kept per thread so that a call allocates nothing once warm.
#[derive(Debug, Default)]
struct Buffers {
    /// Recordings to reuse, one per lane.
    recs: Vec<Recording>,
    /// The coefficients, `[node][k][lane]`.
    coeffs: Vec<f64>,
}

thread_local! {
    static BUFFERS: RefCell<Buffers> = RefCell::new(Buffers::default());
}

/// One point's recording: the tape, and what f and h returned on it.
#[derive(Debug, Default)]
struct Recording {
    tape: Tape,
    fx: Vec<Traced>,
    hx: Vec<Traced>,
    /// Buffers for the traces of x, f(x) and h(x).
    states: Vec<Trace>,
    ft: Vec<Trace>,
    ht: Vec<Trace>,
}

impl Recording {
    /// Records f and h at `x` (see [`record`]), keeping the primal rules if `to_replay`;
    /// `false` if the recording cannot be used.
    fn record(
        &mut self,
        f: &impl SmoothMap,
        h: &impl SmoothMap,
        x: &[f64],
        to_replay: bool,
    ) -> bool {
        let Self {
            tape,
            fx,
            hx,
            states,
            ft,
            ht,
        } = self;
        ft.clear();
        ft.resize(x.len(), Trace::zero());
        ht.clear();
        ht.resize(h.dim_out(), Trace::zero());
        let purpose = if to_replay {
            Purpose::Replay
        } else {
            Purpose::Sweep
        };
        let ok = record(tape, states, x, purpose, |x| {
            f.eval(x, ft);
            h.eval(x, ht);
        });
        fx.clear();
        fx.extend(ft.iter().map(|t| t.traced()));
        hx.clear();
        hx.extend(ht.iter().map(|t| t.traced()));
        ok
    }

    /// This recording replayed at `x` into `other` (see [`Tape::replay_into`]): for a
    /// replayable tape, the nodes and results that recording at `x` would give, without
    /// running the model (`other` keeps no primal rules: it is swept, not replayed).
    fn replay_into(&self, x: &[f64], other: &mut Recording) {
        self.tape.replay_into(x, &mut other.tape.nodes);
        other.fx.clone_from(&self.fx);
        other.hx.clone_from(&self.hx);
    }
}

/// Whether two traced results are the same node, or both constants (of any value).
fn same_kind(a: &[Traced], b: &[Traced]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| match (x, y) {
            (Traced::Node(i), Traced::Node(j)) => i == j,
            (Traced::Const(_), Traced::Const(_)) => true,
            _ => false,
        })
}

/// Whether two recordings have the same operations (their primal values may differ), so that
/// one sweep serves both.
fn same_shape(a: &Recording, b: &Recording) -> bool {
    a.tape.nodes.len() == b.tape.nodes.len()
        && a.tape
            .nodes
            .iter()
            .zip(&b.tape.nodes)
            .all(|((x, _), (y, _))| x == y)
        && same_kind(&a.fx, &b.fx)
        && same_kind(&a.hx, &b.hx)
}

/// A Taylor coefficient as the sweep computes it: one per lane (`[f64; L]`), or a trace of
/// one (`Trace`, when the sweep itself is compiled). Every method is one `f64` operation per
/// lane, so both compute the same bits.
pub(crate) trait Coefficient: Copy {
    /// 0.
    fn zeros() -> Self;
    /// a + b.
    fn add(self, b: Self) -> Self;
    /// a − b.
    fn sub(self, b: Self) -> Self;
    /// a·b.
    fn mul(self, b: Self) -> Self;
    /// a/b.
    fn div(self, b: Self) -> Self;
    /// a·s.
    fn scale(self, s: f64) -> Self;
    /// a/s.
    fn quot(self, s: f64) -> Self;
    /// −a.
    fn neg(self) -> Self;
}

impl<const L: usize> Coefficient for [f64; L] {
    #[inline(always)]
    fn zeros() -> Self {
        [0.0; L]
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        std::array::from_fn(|l| self[l] + b[l])
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        std::array::from_fn(|l| self[l] - b[l])
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        std::array::from_fn(|l| self[l] * b[l])
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        std::array::from_fn(|l| self[l] / b[l])
    }
    #[inline(always)]
    fn scale(self, s: f64) -> Self {
        std::array::from_fn(|l| self[l] * s)
    }
    #[inline(always)]
    fn quot(self, s: f64) -> Self {
        std::array::from_fn(|l| self[l] / s)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        std::array::from_fn(|l| -self[l])
    }
}

impl Coefficient for Trace {
    fn zeros() -> Self {
        <Trace as Zero>::zero()
    }
    fn add(self, b: Self) -> Self {
        self + b
    }
    fn sub(self, b: Self) -> Self {
        self - b
    }
    fn mul(self, b: Self) -> Self {
        self * b
    }
    fn div(self, b: Self) -> Self {
        self / b
    }
    fn scale(self, s: f64) -> Self {
        self * s
    }
    fn quot(self, s: f64) -> Self {
        self / s
    }
    fn neg(self) -> Self {
        -self
    }
}

/// The per-lane values of a traced result: coefficient k of its node, or of the constant
/// `value(lane)` (which has only coefficient 0).
#[inline(always)]
fn lanes_of<const L: usize>(
    t: Traced,
    c: &[[f64; L]],
    at: usize,
    k: usize,
    value: impl Fn(usize) -> f64,
) -> [f64; L] {
    match t {
        Traced::Node(m) => c[m as usize * at + k],
        Traced::Const(_) if k == 0 => std::array::from_fn(value),
        Traced::Const(_) => [0.0; L],
    }
}

/// Σ_{j=lo}^{hi} a_j b_{k−j}, in increasing j starting from the first term (the order of the
/// jets' `conv`); 0 for an empty range.
#[inline(always)]
fn conv<C: Coefficient>(a: &[C], b: &[C], k: usize, lo: usize, hi: usize) -> C {
    if lo > hi {
        return C::zeros();
    }
    let mut terms = a[lo..=hi].iter().zip(b[k - hi..=k - lo].iter().rev());
    let Some((&x, &y)) = terms.next() else {
        return C::zeros();
    };
    let mut acc = x.mul(y);
    for (&x, &y) in terms {
        acc = acc.add(x.mul(y));
    }
    acc
}

/// Σ_{j=lo}^{hi} j·a_j b_{k−j}, in increasing j starting from the first term (the order of
/// the jets' `conv_weighted`); 0 for an empty range.
#[inline(always)]
fn conv_weighted<C: Coefficient>(a: &[C], b: &[C], k: usize, lo: usize, hi: usize) -> C {
    if lo > hi {
        return C::zeros();
    }
    let mut terms = a[lo..=hi]
        .iter()
        .zip(b[k - hi..=k - lo].iter().rev())
        .zip(lo..);
    let Some(((&x, &y), j)) = terms.next() else {
        return C::zeros();
    };
    let mut acc = x.mul(y).scale(j as f64);
    for ((&x, &y), j) in terms {
        acc = acc.add(x.mul(y).scale(j as f64));
    }
    acc
}

/// Coefficient k ≥ 1 of node `i` with rule `op`, from the coefficients before it. `c` holds
/// `stride` coefficients per node, node-major; `flow` gives x_k for the states.
#[inline]
pub(crate) fn coefficient<C: Coefficient>(
    op: Op,
    i: usize,
    k: usize,
    c: &[C],
    stride: usize,
    flow: impl Fn(usize) -> C,
) -> C {
    // Coefficients 0..=k of node n, and coefficient k alone.
    let row = |n: u32| {
        let at = n as usize * stride;
        &c[at..=at + k]
    };
    let top = |n: u32| c[n as usize * stride + k];
    let own = &c[i * stride..=i * stride + k];
    match op {
        Op::Var(s) => flow(s),
        Op::Copy(a) => top(a),
        Op::Scale(a, s) => top(a).scale(s),
        Op::Quot(a, s) => top(a).quot(s),
        Op::Add(a, b) => top(a).add(top(b)),
        Op::Sub(a, b) => top(a).sub(top(b)),
        Op::Mul(a, b) => conv(row(a), row(b), k, 0, k),
        Op::Div(a, b) => {
            let (ak, b) = (top(a), row(b));
            ak.sub(conv(b, own, k, 1, k)).div(b[0])
        }
        Op::Recip(b) => {
            let b = row(b);
            conv(b, own, k, 1, k).neg().div(b[0])
        }
        Op::Sqrt(u) => top(u)
            .sub(conv(own, own, k, 1, k - 1))
            .div(own[0].scale(2.0)),
        Op::PowF(u, a) => {
            let u = row(u);
            let mut s = C::zeros();
            for j in 0..k {
                let w = a * (k - j) as f64 - j as f64;
                let t = u[k - j].mul(own[j]).scale(w);
                s = if j == 0 { t } else { s.add(t) };
            }
            s.div(u[0].scale(k as f64))
        }
        Op::Ln(u) => {
            let u = row(u);
            let s = conv_weighted(own, u, k, 1, k - 1);
            u[k].sub(s.quot(k as f64)).div(u[0])
        }
        Op::Integral { u, q, s } => {
            // One division per node and order, not per lane.
            let t = conv_weighted(row(u), row(q), k, 1, k);
            t.scale(s / k as f64)
        }
    }
}

/// Sweeps the `L` recordings (which share their shape) to `order` and writes each one's
/// L_f^k h, row-major `[k][i]`, to its block of `out` (`(order + 1)·p` values per lane).
fn sweep<const L: usize>(recs: &[Recording], order: usize, coeffs: &mut Vec<f64>, out: &mut [f64]) {
    let nodes = recs[0].tape.nodes.len();
    let stride = order + 1;
    // No rule reads a coefficient before it is written (coefficient k of a node reads
    // coefficients ≤ k of earlier nodes and < k of itself and of later nodes), so the buffer
    // of the last sweep is reused without clearing it.
    let len = nodes * stride * L;
    if coeffs.len() < len {
        coeffs.resize(len, 0.0);
    }
    let (c, _) = coeffs[..len].as_chunks_mut::<L>();
    for (l, rec) in recs.iter().enumerate() {
        for (i, &(_, v)) in rec.tape.nodes.iter().enumerate() {
            c[i * stride][l] = v;
        }
    }
    let (fx, hx) = (&recs[0].fx, &recs[0].hx);
    let fconst = |s: usize, l: usize| match recs[l].fx[s] {
        Traced::Const(v) => v,
        Traced::Node(_) => 0.0,
    };
    for k in 1..=order {
        let per_k = (k as f64).recip();
        for (i, &(op, _)) in recs[0].tape.nodes.iter().enumerate() {
            // x_k = f_{k−1}/k, as f_{k−1}·(1/k): one division per order, not per lane.
            let flow = |s: usize| lanes_of(fx[s], c, stride, k - 1, |l| fconst(s, l)).scale(per_k);
            let v = coefficient(op, i, k, c, stride, flow);
            c[i * stride + k] = v;
        }
    }
    let p = hx.len();
    let width = stride * p;
    let mut kf = 1.0;
    for k in 0..=order {
        if k > 0 {
            kf *= k as f64;
        }
        for (i, &y) in hx.iter().enumerate() {
            let hk = lanes_of(y, c, stride, k, |l| match recs[l].hx[i] {
                Traced::Const(v) => v,
                Traced::Node(_) => 0.0,
            });
            for (l, v) in hk.iter().enumerate() {
                out[l * width + k * p + i] = v * kf;
            }
        }
    }
}

/// Records the `L` points `xs` and sweeps them together, writing each point's L_f^k h to its
/// block of `out` and its drift f(x) (the primal values of the recording, exactly the `f64`
/// evaluation) to its block of `drift`; `false` (and nothing written) when a recording fails
/// or the tapes differ (the model branched differently).
///
/// The model runs once, at the first point, when its recording is replayable (it never looked
/// at a value): the others are replays of it, bit for bit their own recordings. Otherwise
/// every point is recorded, and their tapes are compared.
fn sweep_points<const L: usize>(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    xs: [&[f64]; L],
    order: usize,
    out: &mut [f64],
    drift: &mut [f64],
) -> bool {
    let Some(mut buffers) =
        BUFFERS.with(|b| b.try_borrow_mut().ok().map(|mut b| std::mem::take(&mut *b)))
    else {
        return false;
    };
    let at = buffers.recs.len().saturating_sub(L);
    let mut recs = buffers.recs.split_off(at);
    recs.resize_with(L, Recording::default);
    let mut ok = recs[0].record(f, h, xs[0], L > 1);
    if ok && recs[0].tape.replayable() {
        let (first, others) = recs.split_at_mut(1);
        for (rec, x) in others.iter_mut().zip(&xs[1..]) {
            first[0].replay_into(x, rec);
        }
    } else {
        for (l, x) in xs.into_iter().enumerate().skip(1) {
            ok = ok && recs[l].record(f, h, x, false) && same_shape(&recs[0], &recs[l]);
        }
    }
    if ok {
        sweep::<L>(&recs, order, &mut buffers.coeffs, out);
        let n = recs[0].fx.len().max(1);
        for (rec, d) in recs.iter().zip(drift.chunks_mut(n)) {
            for (v, &t) in d.iter_mut().zip(&rec.fx) {
                *v = match t {
                    Traced::Node(m) => rec.tape.nodes[m as usize].1,
                    Traced::Const(c) => c,
                };
            }
        }
    }
    buffers.recs.append(&mut recs);
    BUFFERS.with(|b| *b.borrow_mut() = buffers);
    ok
}

/// L_f^k h for k = lo..=order (row-major `[k][i]`) as a compiled program: the tape of f and h
/// recorded at `at` (which must be replayable: the model never looked at a value), its primal
/// values recomputed from the traced point by their rules, and the sweep run on traces, so
/// that the program makes, lane by lane, the `f64` operations of [`lie_series_swept`] in their
/// order. f(x) is among the values it checks, as the single-point function checks it. `None`
/// if the tape is not replayable or the program could not be compiled.
pub(crate) fn compiled_lie_series(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    at: &[f64],
    lo: usize,
    order: usize,
) -> Option<Program> {
    let mut rec = Recording::default();
    if !rec.record(f, h, at, true) || !rec.tape.replayable() {
        return None;
    }
    compiled::compile_at(at, |x, results, checked| {
        let stride = order + 1;
        let mut c = vec![<Trace as Zero>::zero(); rec.tape.nodes.len() * stride];
        for (i, v) in rec.tape.replay_on(x).into_iter().enumerate() {
            c[i * stride] = v;
        }
        // Coefficient k of a traced result.
        let of = |c: &[Trace], t: Traced, k: usize| match t {
            Traced::Node(m) => c[m as usize * stride + k],
            Traced::Const(v) if k == 0 => Trace::from(v),
            Traced::Const(_) => <Trace as Zero>::zero(),
        };
        checked.extend(rec.fx.iter().map(|&t| of(&c, t, 0)));
        for k in 1..=order {
            let per_k = (k as f64).recip();
            for (i, &(op, _)) in rec.tape.nodes.iter().enumerate() {
                let flow = |s: usize| of(&c, rec.fx[s], k - 1).scale(per_k);
                let v = coefficient(op, i, k, &c, stride, flow);
                c[i * stride + k] = v;
            }
        }
        let mut kf = 1.0;
        for k in 0..=order {
            if k > 0 {
                kf *= k as f64;
            }
            if k >= lo {
                results.extend(rec.hx.iter().map(|&y| of(&c, y, k).scale(kf)));
            }
        }
    })
}

/// L_f^k h(x₀) for k = 0..=order, row-major `[k][i]` (length (order+1)·p), by one Taylor
/// sweep over the tape of f and h recorded at x₀ (see the module notes); f(x₀) goes to
/// `drift`.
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
    drift: &mut [f64],
) -> Option<Vec<f64>> {
    let mut out = vec![0.0; (order + 1) * h.dim_out()];
    sweep_points::<1>(f, h, [x0], order, &mut out, drift).then_some(out)
}

/// [`lie_series_swept`] at [`LANES`] points at once, into `out` (`(order + 1)·p` values per
/// point, point by point) and `drift` (n values per point). The tapes of the points are the
/// first point's replayed, or their own recordings (see [`sweep_points`]); if they have the
/// same operations (the model took the same branches), one sweep computes all of them, with
/// the same operations in the same order per point as [`lie_series_swept`] (so the results are
/// the same bit for bit). Returns `false`, with nothing written, otherwise.
pub(crate) fn lie_series_swept_batch(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    xs: [&[f64]; LANES],
    order: usize,
    out: &mut [f64],
    drift: &mut [f64],
) -> bool {
    sweep_points::<LANES>(f, h, xs, order, out, drift)
}
