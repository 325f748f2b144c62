//! L_f^0..k h and ad_f^0..k g level by level: the calls of each order's computation, recorded
//! once, give the next order's.
//!
//! The nested-dual path computes L_f^0..k h on a scalar S by one dual level on top of the
//! computation of order k − 1 ([`crate::nested`]):
//!
//!   L_f^j h(x + ε f(x)) = L_f^j h(x) + ε L_f^{j+1} h(x),   j < k,
//!
//! with the order k − 1 run on `Dual<S>`; ad_f^k g likewise runs ad_f^{k−1} g on `Dual<S>` at
//! x + ε f(x), and f at x + ε ad_f^{k−1} g(x). Recorded as it runs, that is k nested levels, 2ᵏ
//! dual parts and some 3ᵏ operations per product. Here the computation of order k − 1 is
//! recorded once as the calls it makes of its scalar ([`Calls`], on [`CallTrace`]), and order k
//! evaluates those calls on `Dual<S>`. num-dual's `Dual<S>` makes the same calls of its parts
//! whatever their type, so that makes on S the calls, in their order, that running order k − 1
//! on `Dual<S>` makes. Each level's recording keeps its distinct calls only, so the cost of
//! order k grows with the size of those recordings instead of 3ᵏ, and the values are those of
//! the nested duals, up to the sign of a zero.

use num_dual::Dual;
use num_traits::Zero;

use crate::calls::{self, CallTrace, Calls};
use crate::{Scalar, SmoothMap};

/// The calls of L_f^0..k h at the point `at` ((k + 1)·p outputs, row-major `[j][i]` as
/// [`crate::nested`] writes them), recorded level by level. `None` if a level's recording
/// failed (the model looked at a value, or called a function without a rule in [`calls`]).
pub(crate) fn lie_calls<F: SmoothMap, H: SmoothMap>(
    f: &F,
    h: &H,
    k: usize,
    at: &[f64],
) -> Option<Calls> {
    by_level(
        at,
        h.dim_out(),
        k,
        |x, out| h.eval(x, out),
        |lower, x, out| {
            lie_step(f, lower, x, out);
        },
    )
}

/// The calls of a table of orders 0..=k at `at`, `width` values per order, recorded level by
/// level: `base` computes order 0, and `step` orders 0..=j from the calls of orders 0..j.
fn by_level(
    at: &[f64],
    width: usize,
    k: usize,
    base: impl FnOnce(&[CallTrace], &mut [CallTrace]),
    step: impl Fn(&Calls, &[CallTrace], &mut [CallTrace]),
) -> Option<Calls> {
    let mut calls = calls::record(at, width, base)?;
    for order in 1..=k {
        calls = calls::record(at, (order + 1) * width, |x, out| step(&calls, x, out))?;
    }
    Some(calls)
}

/// L_f^0..k h(x) into `out` ((k + 1)·p values) from `lower`, the calls of L_f^0..k−1 h (k·p
/// outputs), evaluated on `Dual<S>` at x + ε f(x): L_f^0 h(x) is the real part of its first
/// p outputs, and L_f^1..k h(x) are the dual parts of all of them.
pub(crate) fn lie_step<S: Scalar, F: SmoothMap>(f: &F, lower: &Calls, x: &[S], out: &mut [S]) {
    let mut fx = vec![S::zero(); x.len()];
    f.eval(x, &mut fx);
    let point: Vec<Dual<S>> = x
        .iter()
        .zip(fx)
        .map(|(&xi, fi)| Dual::new(xi, fi))
        .collect();
    let mut values = vec![Dual::<S>::zero(); lower.outputs()];
    lower.eval(&point, &mut values);
    let (lowest, higher) = out.split_at_mut(out.len() - values.len());
    for (o, v) in lowest.iter_mut().zip(&values) {
        *o = v.re;
    }
    for (o, v) in higher.iter_mut().zip(&values) {
        *o = v.eps;
    }
}

/// The calls of ad_f^0..k g at the point `at` ((k + 1)·n outputs, `[j][i]` as
/// [`crate::nested`] writes them), recorded level by level. `None` if a level's recording
/// failed.
pub(crate) fn ad_calls<F: SmoothMap, G: SmoothMap>(
    f: &F,
    g: &G,
    k: usize,
    at: &[f64],
) -> Option<Calls> {
    by_level(
        at,
        g.dim_out(),
        k,
        |x, out| g.eval(x, out),
        |lower, x, out| {
            ad_step(f, lower, x, out);
        },
    )
}

/// ad_f^0..k g(x) into `out` ((k + 1)·n values) from `lower`, the calls of ad_f^0..k−1 g
/// (k·n outputs, k ≥ 1), as one level of the nested duals: with Y = ad_f^{k−1} g, the orders
/// below k are the real parts of ad_f^j g(x + ε f(x)), j < k, whose dual parts give DY·f, and
/// ad_f^k g = [f, Y] = DY·f − Df·Y, with Df·Y the dual part of f(x + ε Y(x)).
pub(crate) fn ad_step<S: Scalar, F: SmoothMap>(f: &F, lower: &Calls, x: &[S], out: &mut [S]) {
    let n = x.len();
    let (below, top) = out.split_at_mut(lower.outputs());
    f.eval(x, top);
    let mut point: Vec<Dual<S>> = x
        .iter()
        .zip(&*top)
        .map(|(&xi, &fi)| Dual::new(xi, fi))
        .collect();
    let mut along_f = vec![Dual::<S>::zero(); lower.outputs()];
    lower.eval(&point, &mut along_f);
    for (o, v) in below.iter_mut().zip(&along_f) {
        *o = v.re;
    }
    let dy_f = &along_f[along_f.len() - n..];
    for ((p, &xi), y) in point.iter_mut().zip(x).zip(dy_f) {
        *p = Dual::new(xi, y.re);
    }
    let mut df_y = vec![Dual::<S>::zero(); n];
    f.eval(&point, &mut df_y);
    for ((o, a), b) in top.iter_mut().zip(dy_f).zip(&df_y) {
        *o = a.eps - b.eps;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nested::{MaxNesting, NESTED_MAX_ORDER, Nesting};

    /// A drift on ℝ³ with every call [`calls`] has a rule for: both kinds of arithmetic with
    /// constants (a scalar constant and a number, on either side), −a, powers, logarithms,
    /// every function and `sin_cos`, and exact zeros to fold.
    struct Drift3;

    impl SmoothMap for Drift3 {
        fn dim_in(&self) -> usize {
            3
        }
        fn dim_out(&self) -> usize {
            3
        }
        fn eval<S: Scalar>(&self, x: &[S], f: &mut [S]) {
            let (a, b, c) = (x[0], x[1], x[2]);
            let (s, co) = (a * 0.5).sin_cos();
            let zero = S::zero();
            let p = a * a + 1.0;
            f[0] = s * b + co.recip() / 4.0 - S::from(3.0) / p + zero * c + (b * 0.3).tanh()
                - (c * 0.2).sinh() * (a * 0.1).cosh()
                + (b * 0.4).tan()
                // Functions and quotients of constants: on duals their real parts are computed
                // otherwise (uⁿ as u^{n−3}·u·u·u, a/b as a·(1/b)).
                + S::from(3.0) / S::from(10.0) * a
                + S::from(0.7).powi(5) * b
                + S::from(0.3).sin() * c
                + S::from(2.0).sqrt() * a * b;
            f[1] = -(b * 0.5).exp() + (c * 0.3).exp2() * 0.5 - (a * 0.25).exp_m1()
                + p.ln() * 0.5
                + p.log(3.0)
                + (b * b + 1.0).log2()
                - (c * c + 1.0).log10()
                + (a * 0.5).ln_1p()
                + S::from(0.5) * zero.sin();
            f[2] = p.sqrt() + (b * b + 2.0).cbrt() + (c * c + 1.0).powf(-1.5) - (a * 0.5).powi(3)
                + (b * b + 1.0).powi(-2)
                + (a * 0.4).asin() * (b * 0.3).acos()
                + c.atan()
                + c.asinh()
                - (c * c + 2.0).acosh()
                + (a * 0.3).atanh()
                + (S::one() - b) / S::from(5.0)
                + zero / p;
        }
    }

    /// h = (a·sin b + c, cos(a² + c)).
    struct Output2;

    impl SmoothMap for Output2 {
        fn dim_in(&self) -> usize {
            3
        }
        fn dim_out(&self) -> usize {
            2
        }
        fn eval<S: Scalar>(&self, x: &[S], y: &mut [S]) {
            y[0] = x[0] * x[1].sin() + x[2];
            y[1] = (x[0] * x[0] + x[2]).cos();
        }
    }

    /// h = |a| (a value read).
    struct Abs;

    impl SmoothMap for Abs {
        fn dim_in(&self) -> usize {
            3
        }
        fn dim_out(&self) -> usize {
            1
        }
        fn eval<S: Scalar>(&self, x: &[S], y: &mut [S]) {
            y[0] = x[0].abs();
        }
    }

    #[test]
    fn the_calls_of_every_order_are_the_nested_duals_bit_for_bit() {
        let at = [0.3, -0.2, 0.4];
        let points = [[0.3, -0.2, 0.4], [-0.55, 0.61, -0.17], [0.12, 0.0, -0.7]];
        for k in 0..=NESTED_MAX_ORDER {
            let calls = lie_calls(&Drift3, &Output2, k, &at).expect("a smooth model records");
            assert_eq!(calls.outputs(), (k + 1) * 2);
            for x in points {
                let mut nested = vec![0.0; (k + 1) * 2];
                MaxNesting::lie(&Drift3, &Output2, k, &x, &mut nested);
                let mut levels = vec![0.0; (k + 1) * 2];
                calls.eval(&x, &mut levels);
                // Bit for bit: the same f64 operations, in the same order.
                let bits = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&levels), bits(&nested), "order {k} at {x:?}");
                // One level more: on duals, as the compiled recording evaluates them.
                let fx = {
                    let mut fx = [0.0; 3];
                    Drift3.eval(&x, &mut fx);
                    fx
                };
                let point: Vec<Dual<f64>> =
                    x.iter().zip(fx).map(|(&a, b)| Dual::new(a, b)).collect();
                let mut on_duals = vec![Dual::zero(); (k + 1) * 2];
                calls.eval(&point, &mut on_duals);
                let mut above = vec![Dual::zero(); (k + 1) * 2];
                MaxNesting::lie(&Drift3, &Output2, k, &point, &mut above);
                for (a, b) in on_duals.iter().zip(&above) {
                    assert_eq!(
                        (a.re.to_bits(), a.eps.to_bits()),
                        (b.re.to_bits(), b.eps.to_bits())
                    );
                }
            }
        }
    }

    /// g = (sin b, a·c, 1 + a²) on ℝ³.
    struct Field3;

    impl SmoothMap for Field3 {
        fn dim_in(&self) -> usize {
            3
        }
        fn dim_out(&self) -> usize {
            3
        }
        fn eval<S: Scalar>(&self, x: &[S], g: &mut [S]) {
            g[0] = x[1].sin();
            g[1] = x[0] * x[2];
            g[2] = x[0] * x[0] + 1.0;
        }
    }

    #[test]
    fn the_calls_of_every_ad_order_are_the_nested_duals_bit_for_bit() {
        let bits = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for k in 0..=6 {
            let calls = ad_calls(&Drift3, &Field3, k, &[0.3, -0.2, 0.4]).expect("records");
            assert_eq!(calls.outputs(), (k + 1) * 3);
            for x in [[0.3, -0.2, 0.4], [-0.55, 0.61, -0.17]] {
                let mut nested = vec![0.0; (k + 1) * 3];
                MaxNesting::ad(&Drift3, &Field3, k, &x, &mut nested);
                let mut levels = vec![0.0; (k + 1) * 3];
                calls.eval(&x, &mut levels);
                assert_eq!(bits(&levels), bits(&nested), "order {k} at {x:?}");
                if k > 0 {
                    let lower = ad_calls(&Drift3, &Field3, k - 1, &x).expect("records");
                    let mut step = vec![0.0; (k + 1) * 3];
                    ad_step(&Drift3, &lower, &x, &mut step);
                    assert_eq!(bits(&step), bits(&nested), "step to order {k} at {x:?}");
                }
            }
        }
    }

    #[test]
    fn a_level_keeps_each_distinct_call_once() {
        use crate::trace::{self, Purpose, Tape};
        // The operations of L_f^0..k h on nested duals, as a sweep recording keeps them (all
        // but those on constants), against the calls of the last level.
        let at = [0.3, -0.2, 0.4];
        for k in [6, 8] {
            let calls = lie_calls(&Drift3, &Output2, k, &at).expect("records");
            let (mut tape, mut states) = (Tape::default(), Vec::new());
            let mut out = vec![trace::Trace::from(0.0); (k + 1) * 2];
            assert!(trace::record(
                &mut tape,
                &mut states,
                &at,
                Purpose::Sweep,
                |x| {
                    MaxNesting::lie(&Drift3, &Output2, k, x, &mut out);
                }
            ));
            // Some 470 000 operations at k = 8, 120 000 distinct calls (without merging, 355 000).
            assert!(
                3 * calls.len() < tape.nodes.len(),
                "k = {k}: {} calls, {} operations",
                calls.len(),
                tape.nodes.len()
            );
        }
    }

    #[test]
    fn a_value_read_fails_the_recording() {
        assert!(lie_calls(&Drift3, &Abs, 2, &[0.3, -0.2, 0.4]).is_none());
        // A recording inside a recording is refused.
        let inner = calls::record(&[1.0], 1, |x, out| {
            out[0] = x[0];
            assert!(calls::record(&[1.0], 1, |_, _| {}).is_none());
        });
        assert!(inner.is_some());
    }
}
