//! The nested-dual path: derivatives of runtime order k by k static levels of
//! [`num_dual::Dual`].
//!
//! Closures cannot be generic and a runtime order cannot choose a type, so the levels are a
//! type-level counter: `Up<L>` handles order k by one dual level on top of `L`, which handles
//! k − 1, down to `Base`. `MaxNesting` has [`NESTED_MAX_ORDER`] levels. Every order is exact;
//! a scalar at level k has 2ᵏ parts, so the cost of order k grows exponentially, which is
//! what the Taylor path ([`crate::taylor`]) avoids.

use std::marker::PhantomData;

use nalgebra::DMatrix;
use num_dual::Dual;

use crate::map::{self, check_drift_on, check_field_and_map, check_finite, vector_field_dim};
use crate::scratch::with_zeros;
use crate::{FieldFamily, LieWord, Result, Scalar, SmoothMap};

/// The largest order of the nested-dual path (k levels for L_f^k h and ad_f^k g).
pub const NESTED_MAX_ORDER: usize = 8;

/// A static number of dual levels, able to evaluate derivatives of any runtime order up to it.
pub(crate) trait Nesting {
    /// L_f^j h(x) for j = 0..=k into `out` ((k + 1)·p values, row-major `[j][i]`),
    /// `k <= levels`.
    fn lie<S: Scalar, F: SmoothMap, H: SmoothMap>(f: &F, h: &H, k: usize, x: &[S], out: &mut [S]);
    /// ad_f^j g(x) for j = 0..=k into `out` ((k + 1)·n values, `[j][i]`), `k <= levels`.
    fn ad<S: Scalar, F: SmoothMap, G: SmoothMap>(f: &F, g: &G, k: usize, x: &[S], out: &mut [S]);
    /// The value of a Lie word of depth `<= levels`.
    fn word<S: Scalar, Fam: FieldFamily>(family: &Fam, w: &LieWord, x: &[S], out: &mut [S]);
}

/// No dual level: order 0 only.
pub(crate) struct Base;

/// One dual level on top of `L`.
pub(crate) struct Up<L>(PhantomData<L>);

/// [`NESTED_MAX_ORDER`] = 8 levels (also [`crate::NATIVE_WORD_DEPTH`]).
pub(crate) type MaxNesting = Up<Up<Up<Up<Up<Up<Up<Up<Base>>>>>>>>;

impl Nesting for Base {
    fn lie<S: Scalar, F: SmoothMap, H: SmoothMap>(_: &F, h: &H, _: usize, x: &[S], out: &mut [S]) {
        h.eval(x, out);
    }
    fn ad<S: Scalar, F: SmoothMap, G: SmoothMap>(_: &F, g: &G, _: usize, x: &[S], out: &mut [S]) {
        g.eval(x, out);
    }
    fn word<S: Scalar, Fam: FieldFamily>(family: &Fam, w: &LieWord, x: &[S], out: &mut [S]) {
        match w {
            LieWord::Generator(i) => family.eval(*i, x, out),
            // Unreachable: callers check the depth first. Poison rather than panic.
            LieWord::Bracket(..) => out.fill(S::from(f64::NAN)),
        }
    }
}

impl<L: Nesting> Nesting for Up<L> {
    fn lie<S: Scalar, F: SmoothMap, H: SmoothMap>(f: &F, h: &H, k: usize, x: &[S], out: &mut [S]) {
        if k == 0 {
            return h.eval(x, out);
        }
        // L_f^j h(x + ε f(x)) = L_f^j h(x) + ε L_f^{j+1} h(x) for j < k: the real parts of the
        // lowest order and the dual parts of all give every order up to k in one call, at the
        // cost of order k alone.
        let (n, p) = (x.len(), out.len() / (k + 1));
        with_zeros(n, |fx: &mut [S]| {
            f.eval(x, fx);
            with_zeros(n + k * p, |duals: &mut [Dual<S>]| {
                let (point, values) = duals.split_at_mut(n);
                seed_into(point, x, fx.iter().copied());
                L::lie(f, h, k - 1, point, values);
                let (lowest, higher) = out.split_at_mut(p);
                for (o, v) in lowest.iter_mut().zip(values.iter()) {
                    *o = v.re;
                }
                for (o, v) in higher.iter_mut().zip(values.iter()) {
                    *o = v.eps;
                }
            });
        });
    }

    fn ad<S: Scalar, F: SmoothMap, G: SmoothMap>(f: &F, g: &G, k: usize, x: &[S], out: &mut [S]) {
        if k == 0 {
            return g.eval(x, out);
        }
        // ad_f^k g = [f, Y] = DY·f − Df·Y with Y = ad_f^{k-1} g. The orders below k are the
        // real parts of ad_f^j g(x + ε f(x)), j < k, which also give DY·f: one recursive call
        // per level, for all orders at once. The top block of `out` holds f(x) until the
        // result overwrites it; one buffer holds the duals.
        let n = x.len();
        let (lower, top) = out.split_at_mut(k * n);
        f.eval(x, top);
        with_zeros((k + 2) * n, |duals: &mut [Dual<S>]| {
            let (point, rest) = duals.split_at_mut(n);
            let (along_f, df_y) = rest.split_at_mut(k * n);
            seed_into(point, x, top.iter().copied());
            L::ad(f, g, k - 1, point, along_f);
            for (o, v) in lower.iter_mut().zip(along_f.iter()) {
                *o = v.re;
            }
            let dy_f = &along_f[(k - 1) * n..];
            seed_into(point, x, dy_f.iter().map(|v| v.re));
            f.eval(point, df_y);
            for ((o, a), b) in top.iter_mut().zip(dy_f.iter()).zip(df_y.iter()) {
                *o = a.eps - b.eps;
            }
        });
    }

    fn word<S: Scalar, Fam: FieldFamily>(family: &Fam, w: &LieWord, x: &[S], out: &mut [S]) {
        let (a, b) = match w {
            LieWord::Generator(i) => return family.eval(*i, x, out),
            LieWord::Bracket(a, b) => (a, b),
        };
        // [A, B] = DB·A − DA·B; B(x) is the real part of B(x + ε A(x)).
        // `out` holds A(x) until the result overwrites it; one buffer holds the duals.
        let n = x.len();
        L::word(family, a, x, out);
        with_zeros(3 * n, |duals: &mut [Dual<S>]| {
            let (point, rest) = duals.split_at_mut(n);
            let (db_a, da_b) = rest.split_at_mut(n);
            seed_into(point, x, out.iter().copied());
            L::word(family, b, point, db_a);
            seed_into(point, x, db_a.iter().map(|v| v.re));
            L::word(family, a, point, da_b);
            for ((o, p), q) in out.iter_mut().zip(db_a.iter()).zip(da_b.iter()) {
                *o = p.eps - q.eps;
            }
        });
    }
}

/// Writes the dual point x + ε v into `point`.
fn seed_into<S: Scalar>(point: &mut [Dual<S>], x: &[S], v: impl IntoIterator<Item = S>) {
    for ((p, &xi), vi) in point.iter_mut().zip(x).zip(v) {
        *p = Dual::new(xi, vi);
    }
}

fn check_order(order: usize) -> Result<()> {
    map::check_order(order, NESTED_MAX_ORDER, "nested")
}

/// L_f^k h(x) for k = 0..=order by nested duals; row k, column i is L_f^k hᵢ(x).
pub fn lie_derivatives_nested(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    x: &[f64],
    order: usize,
) -> Result<DMatrix<f64>> {
    check_drift_on(f, h, x)?;
    check_order(order)?;
    let p = h.dim_out();
    let mut values = vec![0.0; (order + 1) * p];
    MaxNesting::lie(f, h, order, x, &mut values);
    check_finite(&values, "Lie derivative (nested path)", x)?;
    Ok(DMatrix::from_row_slice(order + 1, p, &values))
}

/// L_g L_f^k h(x) for k = 0..=order by nested duals; row k, column i is L_g L_f^k hᵢ(x).
pub fn mixed_lie_derivatives_nested(
    f: &impl SmoothMap,
    g: &impl SmoothMap,
    h: &impl SmoothMap,
    x: &[f64],
    order: usize,
) -> Result<DMatrix<f64>> {
    check_drift_on(f, h, x)?;
    check_field_and_map(g, h, "the input field")?;
    check_order(order)?;
    let mut table = DMatrix::zeros(order + 1, h.dim_out());
    with_zeros(x.len(), |gx: &mut [f64]| {
        g.eval(x, gx);
        check_finite(gx, "input field", x)?;
        mixed_series_into(f, h, x, gx, order, |k, i, v| table[(k, i)] = v)
    })?;
    Ok(table)
}

/// Hands L_g L_f^k hᵢ(x), k = 0..=order, to `put(k, i, value)`, checking each value, for the
/// input field with the value `gx` = g(x) at x. The caller has checked the dimensions, the
/// order, x, f(x) and g(x) (so a system's m input fields share one check of the drift and one
/// evaluation of the fields).
pub(crate) fn mixed_series_into(
    f: &impl SmoothMap,
    h: &impl SmoothMap,
    x: &[f64],
    gx: &[f64],
    order: usize,
    mut put: impl FnMut(usize, usize, f64),
) -> Result<()> {
    let (n, p) = (x.len(), h.dim_out());
    // L_g L_f^k h(x) = d/dε L_f^k h(x + ε g(x)): the point and the duals of every order, one
    // buffer, one call.
    with_zeros(n + (order + 1) * p, |duals: &mut [Dual<f64>]| {
        let (seeded, values) = duals.split_at_mut(n);
        seed_into(seeded, x, gx.iter().copied());
        MaxNesting::lie(f, h, order, seeded, values);
        for (k, row) in values.chunks(p.max(1)).enumerate() {
            for (i, v) in row.iter().enumerate() {
                check_finite(&[v.eps], "mixed Lie derivative (nested path)", x)?;
                put(k, i, v.eps);
            }
        }
        Ok(())
    })
}

/// ad_f^k g(x) for k = 0..=order by nested duals; column k is ad_f^k g(x).
pub fn ad_nested(
    f: &impl SmoothMap,
    g: &impl SmoothMap,
    x: &[f64],
    order: usize,
) -> Result<DMatrix<f64>> {
    let n = check_drift_on(f, g, x)?;
    vector_field_dim(g, "the bracketed field")?;
    check_order(order)?;
    // Column k of an n × (order + 1) matrix is block k of the series, [k][i].
    let mut series = vec![0.0; (order + 1) * n];
    MaxNesting::ad(f, g, order, x, &mut series);
    check_finite(&series, "ad_f^k g (nested path)", x)?;
    Ok(DMatrix::from_column_slice(n, order + 1, &series))
}
