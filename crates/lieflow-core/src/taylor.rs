//! The Taylor-mode path: derivatives of high runtime order at polynomial cost.
//!
//! Instead of nesting one dual level per order, the flow x(t) of the drift from x₀ is expanded
//! as a truncated Taylor series with [`Jet`] scalars (Röbenack & Reinschke 1998; Griewank &
//! Walther, *Evaluating Derivatives*, ch. 13):
//!
//! ```text
//! x(t) = x₀ + ∫₀ᵗ f(x(s)) ds          (Picard step: one more exact coefficient per pass)
//! L_f^k h(x₀) = k! · [h(x(t))]_k       (the k-th Taylor coefficient)
//! L_g L_f^k h(x₀) = d/dε L_f^k h(x₀ + ε g(x₀))           (one dual level on the jet)
//! ad_f^k g(x₀) = k! · [(∂φ_t/∂x₀)⁻¹ g(φ_t(x₀))]_k       (the pull-back of g by the flow)
//! ```
//!
//! The last identity holds with the bracket convention [f, g] = (∂g/∂x) f − (∂f/∂x) g:
//! d/dt (φ_t)^* g = (φ_t)^* [f, g]. The inverse Jacobian of the flow Z(t) = (∂φ_t/∂x₀)⁻¹
//! solves the adjoint variational equation Ż = −Z · ∂f/∂x(x(t)), Z(0) = I, whose Taylor
//! coefficients follow from those of ∂f/∂x along the flow (n dual evaluations of f on the
//! flow's jets) without inverting a series, so no cancellation grows with the order.
//!
//! One jet operation at working degree d costs O(d²), and the k-th Picard pass works at
//! degree k, so L_f^0..K h costs O(K³) elementary operations at most — against ~2ᴷ for the
//! nested path. All functions here are generic over the coefficient scalar `T`, so they can be
//! evaluated inside differentiated code (a jet of duals, or duals of jets).

use nalgebra::DMatrix;
use num_dual::Dual;
use num_traits::Zero;

use crate::bracket::seed;
use crate::map::{
    self, check_drift_on, check_field_and_map, check_finite, check_point, check_value_at,
    vector_field_dim,
};
use crate::{Jet, LieError, Result, Scalar, SmoothMap};

/// The largest order of the Taylor path (jets hold up to 32 coefficients).
pub const TAYLOR_MAX_ORDER: usize = 31;

/// Runs `$body` with `$cap` bound to a jet capacity of at least `$order + 1` coefficients,
/// choosing among a few capacities so the models are compiled only a few times.
///
/// The capacities keep the jets the paths use most — `Jet<f64, N>` to order 11 and
/// `Jet<Dual64, N>` (mixed derivatives, ad_f^k g) to order 6 — within 128 bytes, which the
/// compiler moves with inline loads and stores; larger jets are moved by calls to `memcpy`,
/// which dominated the cost of a jet operation at 136 bytes (N = 16 for order 8 before).
macro_rules! with_capacity {
    ($order:expr, $cap:ident => $body:expr) => {
        match $order {
            0..=3 => {
                const $cap: usize = 4;
                $body
            }
            4..=6 => {
                const $cap: usize = 7;
                $body
            }
            7..=11 => {
                const $cap: usize = 12;
                $body
            }
            12..=15 => {
                const $cap: usize = 16;
                $body
            }
            _ => {
                const $cap: usize = 32;
                $body
            }
        }
    };
}

/// The Taylor coefficients of the flow of `f` from `x0` to degree `order`, as jets.
///
/// Each pass x ← x₀ + ∫ f(x) dt fixes one more coefficient; all jets are kept at the working
/// degree so that products of low-degree polynomials are not truncated early.
///
/// Taylor arithmetic is causal — coefficient j of f(x(t)) depends only on coefficients 0..=j
/// of x(t) — so pass k reproduces coefficients 0..k of the previous pass exactly and only its
/// coefficient k is new: x_{k+1} = f_k / (k + 1) is appended, and nothing else is rewritten.
pub(crate) fn flow_jets<T: Scalar, const N: usize>(
    f: &impl SmoothMap,
    x0: &[T],
    order: usize,
) -> Vec<Jet<T, N>> {
    let mut x: Vec<Jet<T, N>> = x0.iter().map(|&v| Jet::constant(v)).collect();
    let mut fx = vec![Jet::<T, N>::zero(); x0.len()];
    for k in 0..order.min(N - 1) {
        f.eval(&x, &mut fx);
        for (xi, fi) in x.iter_mut().zip(&fx) {
            xi.push_integral_coeff(fi.coeff(k));
        }
    }
    x
}

/// k! for the conversion of Taylor coefficients into derivatives.
fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

/// L_f^k h(x₀) for k = 0..=order, row-major `[k][i]` (length (order+1)·p), generic over `T`.
///
/// **Unchecked**: this is the kernel that runs inside differentiated code (a model's generic
/// `eval`), where no error can be returned. The caller guarantees `f: ℝⁿ → ℝⁿ`,
/// `h: ℝⁿ → ℝᵖ` and `x0.len() == n`; orders above [`TAYLOR_MAX_ORDER`] are clamped. The
/// checked entry points are [`lie_derivatives`] and [`LieSeries`].
pub fn lie_series<T: Scalar>(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    x0: &[T],
    order: usize,
) -> Vec<T> {
    let order = order.min(TAYLOR_MAX_ORDER);
    with_capacity!(order, N => lie_series_in::<T, N>(f, h, x0, order))
}

/// [`lie_series`] in jets of one fixed capacity N (orders up to N − 1; larger orders are
/// clamped). Feedback laws nested inside other differentiated code use one small capacity,
/// so that each nesting level compiles once instead of once per capacity.
pub fn lie_series_in<T: Scalar, const N: usize>(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    x0: &[T],
    order: usize,
) -> Vec<T> {
    let order = order.min(N - 1);
    let x = flow_jets::<T, N>(f, x0, order);
    let mut y = vec![Jet::<T, N>::zero(); h.dim_out()];
    h.eval(&x, &mut y);
    let mut out = Vec::with_capacity((order + 1) * y.len());
    for k in 0..=order {
        let kf = factorial(k);
        out.extend(y.iter().map(|yi| yi.coeff(k) * kf));
    }
    out
}

/// L_g L_f^k h(x₀) for k = 0..=order, row-major `[k][i]`, generic over `T`: the Taylor path
/// run on dual numbers seeded with g(x₀). **Unchecked** like [`lie_series`]; the checked entry
/// point is [`mixed_lie_derivatives`].
pub fn mixed_series<T: Scalar>(
    f: &impl SmoothMap,
    g: &impl SmoothMap,
    h: &impl SmoothMap,
    x0: &[T],
    order: usize,
) -> Vec<T> {
    let order = order.min(TAYLOR_MAX_ORDER);
    with_capacity!(order, N => mixed_series_in::<T, N>(f, g, h, x0, order))
}

/// [`mixed_series`] in jets of one fixed capacity N (see [`lie_series_in`]).
pub fn mixed_series_in<T: Scalar, const N: usize>(
    f: &impl SmoothMap,
    g: &impl SmoothMap,
    h: &impl SmoothMap,
    x0: &[T],
    order: usize,
) -> Vec<T> {
    let mut gx = vec![T::zero(); x0.len()];
    g.eval(x0, &mut gx);
    lie_series_in::<Dual<T>, N>(f, h, &seed(x0, &gx), order)
        .into_iter()
        .map(|v| v.eps)
        .collect()
}

/// ad_f^k g(x₀) for k = 0..=order, generic over `T`. `g` may hold several fields stacked
/// column by column (dim_out = n·m); the result is `[k][j][component]`, length
/// (order+1)·n·m. **Unchecked** like [`lie_series`] (a `dim_out` that is not a multiple of n
/// is truncated to whole fields); the checked entry point is [`ad`].
pub fn ad_series<T: Scalar>(
    f: &impl SmoothMap,
    g: &impl SmoothMap,
    x0: &[T],
    order: usize,
) -> Vec<T> {
    let order = order.min(TAYLOR_MAX_ORDER);
    let n = x0.len();
    if n == 0 {
        return Vec::new();
    }
    let width = g.dim_out() / n * n;
    with_capacity!(order, N => {
        let x = flow_jets::<T, N>(f, x0, order);
        // J(t) = ∂f/∂x (x(t)), column by column: f at the dual jets x(t) + ε e_l.
        let mut jac_cols: Vec<Vec<Jet<Dual<T>, N>>> = Vec::with_capacity(n);
        let mut fx = vec![Jet::<Dual<T>, N>::zero(); n];
        for l in 0..n {
            let seeded: Vec<Jet<Dual<T>, N>> = x
                .iter()
                .enumerate()
                .map(|(i, xi)| {
                    let lifted = xi.map(Dual::from_re);
                    if i == l { lifted + Jet::constant(Dual::new(T::zero(), T::one())) } else { lifted }
                })
                .collect();
            f.eval(&seeded, &mut fx);
            jac_cols.push(fx.clone());
        }
        let jac = |k: usize, r: usize, l: usize| jac_cols[l][r].coeff(k).eps;
        // Z(t) = (∂φ_t/∂x₀)⁻¹ solves Ż = −Z J(t), Z(0) = I:
        // z_{k+1} = −(1/(k+1)) Σ_{i=0..k} z_i J_{k−i}   (n × n, row-major).
        let mut z = vec![T::zero(); (order + 1) * n * n];
        for r in 0..n {
            z[r * n + r] = T::one();
        }
        for k in 0..order {
            let scale = -1.0 / (k + 1) as f64;
            for r in 0..n {
                for c in 0..n {
                    let mut acc = T::zero();
                    for i in 0..=k {
                        for l in 0..n {
                            acc += z[i * n * n + r * n + l] * jac(k - i, l, c);
                        }
                    }
                    z[(k + 1) * n * n + r * n + c] = acc * scale;
                }
            }
        }
        // w(t) = Z(t) g(x(t)); ad_f^k g = k! w_k.
        let mut gt = vec![Jet::<T, N>::zero(); g.dim_out()];
        g.eval(&x, &mut gt);
        let mut w = vec![T::zero(); (order + 1) * width];
        for k in 0..=order {
            let kf = factorial(k);
            for c in 0..width {
                let (j, r) = (c / n, c % n);
                let mut acc = T::zero();
                for i in 0..=k {
                    for l in 0..n {
                        acc += z[i * n * n + r * n + l] * gt[j * n + l].coeff(k - i);
                    }
                }
                w[k * width + c] = acc * kf;
            }
        }
        w
    })
}

fn check_order(order: usize) -> Result<()> {
    map::check_order(order, TAYLOR_MAX_ORDER, "taylor")
}

/// The lowest order at which [`lie_derivatives`] records the model and sweeps the
/// coefficients one order at a time instead of running the Picard passes. Recording costs
/// about two evaluations on jets, which the O(K³) → O(K²) saving repays from order 2 on.
/// Order 1 is swept too, because only the sweep compiles ([`crate::CompiledBatch`]): on the
/// robot (look-ahead output), a compiled table of L_f^1 h ran 26–38 ns per point for the
/// kinematics and 40–50 ns for the dynamics, against 259–370 and 649–825 ns point by point,
/// and 110–127 and 256–294 ns at one point. A single call at order 1 pays for it: 0.57–0.60
/// µs (kinematics) and 0.99–1.69 µs (dynamics) on the sweep, against 0.26–0.42 and 0.77–0.83
/// µs for the Picard passes (3 alternating rounds of a scratch binary, 2026-12-21).
pub(crate) const SWEEP_MIN_ORDER: usize = 1;

/// L_f^k h(x) for k = 0..=order on the Taylor path; row k, column i is L_f^k hᵢ(x) = k! [h(x(t))]ₖ.
///
/// From order 1 on (`SWEEP_MIN_ORDER`), f and h are recorded once at x and the flow's
/// coefficients are swept one order at a time (O(K²) per operation of the model, see
/// `sweep.rs`); lower orders, and models using a function without a tape rule (the spherical
/// Bessel functions), take the Picard passes of [`lie_series`].
pub fn lie_derivatives(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    x: &[f64],
    order: usize,
) -> Result<DMatrix<f64>> {
    let values = checked_lie_series(f, h, x, order)?;
    Ok(DMatrix::from_row_slice(order + 1, h.dim_out(), &values))
}

/// The values of [`lie_derivatives`], row-major `[k][i]`, with all its checks.
fn checked_lie_series(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    x: &[f64],
    order: usize,
) -> Result<Vec<f64>> {
    let n = check_field_and_map(f, h, "the drift")?;
    check_point(x, n)?;
    check_order(order)?;
    let swept = if order >= SWEEP_MIN_ORDER {
        let mut drift = vec![0.0; n];
        crate::sweep::lie_series_swept(f, h, x, order, &mut drift).map(|v| (v, drift))
    } else {
        None
    };
    let values = match swept {
        // The recording evaluated f at x on f64: its values are the drift's check.
        Some((values, drift)) => {
            check_finite(&drift, "drift", x)?;
            values
        }
        None => {
            check_value_at(f, x, "drift")?;
            lie_series(f, h, x, order)
        }
    };
    check_finite(&values, "Lie derivative (Taylor path)", x)?;
    Ok(values)
}

/// The points [`lie_derivatives_batch`] sweeps together: every coefficient rule runs on this
/// many lanes at once (eight: measured 10–17 % faster per point than four on the benchmark's
/// W1 and W5, and no faster with sixteen; see `docs/performance.md`).
pub const BATCH_LANES: usize = crate::sweep::LANES;

/// L_f^k h at many points on the Taylor path: `points` holds N points of ℝⁿ one after the
/// other (length N·n), and block j of the result (length (order+1)·p, row-major `[k][i]`) is
/// L_f^k hᵢ at point j, k = 0..=order — the values of [`lie_derivatives`] at that point, bit
/// for bit.
///
/// From order 1 on, the points go in groups of [`BATCH_LANES`], and a group is swept once, with
/// the coefficient rules running on one lane per point, which amortises the per-operation cost
/// of the sweep. The model runs once per group when it never looks at a value (no comparison,
/// `abs`, `re()`, …): its tape at the first point is replayed at the others, which gives their
/// own recordings bit for bit. Otherwise every point of the group is recorded, and the group is
/// swept together if the tapes have the same operations (the model took the same branches).
/// Other groups and the remaining points go one by one through [`lie_derivatives`].
/// Every point is checked as [`lie_derivatives`] checks it (length n and finite coordinates,
/// all points first; then, point by point, a finite drift and finite results). A batch needs
/// n ≥ 1 (with n = 0 the number of points is undefined: an error).
pub fn lie_derivatives_batch(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    points: &[f64],
    order: usize,
) -> Result<Vec<f64>> {
    let n = f.dim_in();
    let width = (order + 1) * h.dim_out();
    let mut out = vec![0.0; points.len() / n.max(1) * width];
    lie_derivatives_batch_into(f, h, points, order, &mut out)?;
    Ok(out)
}

/// [`lie_derivatives_batch`] into `out`, which has the length of its result.
pub(crate) fn lie_derivatives_batch_into(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    points: &[f64],
    order: usize,
    out: &mut [f64],
) -> Result<()> {
    let n = check_field_and_map(f, h, "the drift")?;
    check_order(order)?;
    let width = (order + 1) * h.dim_out();
    if n == 0 || !points.len().is_multiple_of(n) {
        return Err(LieError::DimensionMismatch {
            what: "batch of points",
            expected: n,
            found: points.len(),
        });
    }
    for x in points.chunks(n) {
        check_point(x, n)?;
    }
    if width == 0 {
        // No output: only the drift at each point is checked.
        for x in points.chunks(n) {
            check_value_at(f, x, "drift")?;
        }
        return Ok(());
    }
    const L: usize = BATCH_LANES;
    let mut drift = [0.0; L].repeat(n);
    let mut groups = points.chunks_exact(n * L);
    let mut blocks = out.chunks_exact_mut(width * L);
    for (xs, block) in groups.by_ref().zip(blocks.by_ref()) {
        let lanes: [&[f64]; L] = std::array::from_fn(|l| &xs[l * n..(l + 1) * n]);
        let swept = order >= SWEEP_MIN_ORDER
            && crate::sweep::lie_series_swept_batch(f, h, lanes, order, block, &mut drift);
        if swept {
            for ((x, values), fx) in xs.chunks(n).zip(block.chunks(width)).zip(drift.chunks(n)) {
                check_finite(fx, "drift", x)?;
                check_finite(values, "Lie derivative (Taylor path)", x)?;
            }
        } else {
            for (x, values) in xs.chunks(n).zip(block.chunks_mut(width)) {
                values.copy_from_slice(&checked_lie_series(f, h, x, order)?);
            }
        }
    }
    for (x, values) in groups
        .remainder()
        .chunks(n)
        .zip(blocks.into_remainder().chunks_mut(width))
    {
        values.copy_from_slice(&checked_lie_series(f, h, x, order)?);
    }
    Ok(())
}

/// L_g L_f^k h(x) for k = 0..=order on the Taylor path; row k, column i is L_g L_f^k hᵢ(x).
pub fn mixed_lie_derivatives(
    f: &impl SmoothMap,
    g: &impl SmoothMap,
    h: &impl SmoothMap,
    x: &[f64],
    order: usize,
) -> Result<DMatrix<f64>> {
    let n = check_drift_on(f, h, x)?;
    check_field_and_map(g, h, "the input field")?;
    check_order(order)?;
    let mut gx = vec![0.0; n];
    g.eval(x, &mut gx);
    check_finite(&gx, "input field", x)?;
    let values = mixed_series(f, g, h, x, order);
    check_finite(&values, "mixed Lie derivative (Taylor path)", x)?;
    Ok(DMatrix::from_row_slice(order + 1, h.dim_out(), &values))
}

/// ad_f^k g(x) for k = 0..=order on the Taylor path; column k is ad_f^k g(x).
pub fn ad(f: &impl SmoothMap, g: &impl SmoothMap, x: &[f64], order: usize) -> Result<DMatrix<f64>> {
    let n = check_drift_on(f, g, x)?;
    vector_field_dim(g, "the bracketed field")?;
    let all = ad_stacked(f, g, x, order)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, order + 1));
    }
    Ok(DMatrix::from_fn(n, order + 1, |i, k| all[k][(i, 0)]))
}

/// ad_f^k gⱼ(x) for k = 0..=order of m fields stacked column by column in one map
/// (dim_out = n·m): entry k is the n × m matrix with columns ad_f^k gⱼ(x). The flow and its
/// Jacobian are shared among the m fields.
pub(crate) fn ad_stacked(
    f: &impl SmoothMap,
    g: &impl SmoothMap,
    x: &[f64],
    order: usize,
) -> Result<Vec<DMatrix<f64>>> {
    let n = check_drift_on(f, g, x)?;
    check_order(order)?;
    if n == 0 {
        return Ok(vec![DMatrix::zeros(0, 0); order + 1]);
    }
    if !g.dim_out().is_multiple_of(n) {
        return Err(LieError::DimensionMismatch {
            what: "stacked input fields",
            expected: n,
            found: g.dim_out(),
        });
    }
    let m = g.dim_out() / n;
    if m == 0 {
        return Ok(vec![DMatrix::zeros(n, 0); order + 1]);
    }
    let values = ad_series(f, g, x, order);
    check_finite(&values, "ad_f^k g (Taylor path)", x)?;
    Ok(values
        .chunks(n * m)
        .map(|c| DMatrix::from_column_slice(n, m, c))
        .collect())
}

/// The map x ↦ (h(x), L_f h(x), …, L_f^K h(x)) ∈ ℝ^{(K+1)p}, stacked order by order
/// (`[k][i]`), evaluated on the Taylor path: the observability map, and with K = r − 1 the
/// linearizing coordinates of a normal form. A [`SmoothMap`], so its Jacobian is one
/// [`crate::jacobian`] call.
#[derive(Debug, Clone, Copy)]
pub struct LieSeries<F, H> {
    f: F,
    h: H,
    order: usize,
}

impl<F: SmoothMap, H: SmoothMap> LieSeries<F, H> {
    /// (h, L_f h, …, L_f^order h); `order <= TAYLOR_MAX_ORDER`.
    pub fn new(f: F, h: H, order: usize) -> Result<Self> {
        check_field_and_map(&f, &h, "the drift")?;
        check_order(order)?;
        Ok(Self { f, h, order })
    }
}

impl<F: SmoothMap, H: SmoothMap> SmoothMap for LieSeries<F, H> {
    fn dim_in(&self) -> usize {
        self.h.dim_in()
    }
    fn dim_out(&self) -> usize {
        (self.order + 1) * self.h.dim_out()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out.copy_from_slice(&lie_series(&self.f, &self.h, x, self.order));
    }
}

/// L_f^k h as a map of runtime order k, evaluated on the Taylor path: a [`SmoothMap`] that can
/// be differentiated further (e.g. L_g L_f^{r−1} h as
/// `LieDerivative::new(&g, IteratedLieDerivative::new(&f, &h, r − 1)?)?`).
#[derive(Debug, Clone, Copy)]
pub struct IteratedLieDerivative<F, H>(LieSeries<F, H>);

impl<F: SmoothMap, H: SmoothMap> IteratedLieDerivative<F, H> {
    /// L_f^order h; `order <= TAYLOR_MAX_ORDER`.
    pub fn new(f: F, h: H, order: usize) -> Result<Self> {
        Ok(Self(LieSeries::new(f, h, order)?))
    }
}

impl<F: SmoothMap, H: SmoothMap> SmoothMap for IteratedLieDerivative<F, H> {
    fn dim_in(&self) -> usize {
        self.0.h.dim_in()
    }
    fn dim_out(&self) -> usize {
        self.0.h.dim_out()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let values = lie_series(&self.0.f, &self.0.h, x, self.0.order);
        out.copy_from_slice(&values[self.0.order * out.len()..]);
    }
}

/// ad_f^k g as a vector field of runtime order k, evaluated on the Taylor path.
#[derive(Debug, Clone, Copy)]
pub struct IteratedBracket<F, G> {
    f: F,
    g: G,
    order: usize,
}

impl<F: SmoothMap, G: SmoothMap> IteratedBracket<F, G> {
    /// ad_f^order g; both vector fields on the same ℝⁿ, `order <= TAYLOR_MAX_ORDER`.
    pub fn new(f: F, g: G, order: usize) -> Result<Self> {
        let n = vector_field_dim(&f, "the drift")?;
        let m = vector_field_dim(&g, "the bracketed field")?;
        if m != n {
            return Err(LieError::DimensionMismatch {
                what: "bracketed field",
                expected: n,
                found: m,
            });
        }
        check_order(order)?;
        Ok(Self { f, g, order })
    }
}

impl<F: SmoothMap, G: SmoothMap> SmoothMap for IteratedBracket<F, G> {
    fn dim_in(&self) -> usize {
        self.g.dim_in()
    }
    fn dim_out(&self) -> usize {
        self.g.dim_out()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let values = ad_series(&self.f, &self.g, x, self.order);
        out.copy_from_slice(&values[self.order * out.len()..]);
    }
}
