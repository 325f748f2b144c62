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
use num_traits::Zero;

use crate::map::{self, check_drift_on, check_field_and_map, check_finite, vector_field_dim};
use crate::{FieldFamily, LieWord, Result, Scalar, SmoothMap};

/// The largest order of the nested-dual path (k levels for L_f^k h and ad_f^k g).
pub const NESTED_MAX_ORDER: usize = 8;

/// A static number of dual levels, able to evaluate derivatives of any runtime order up to it.
pub(crate) trait Nesting {
    /// L_f^k h(x), `k <= levels`.
    fn lie<S: Scalar, F: SmoothMap, H: SmoothMap>(f: &F, h: &H, k: usize, x: &[S], out: &mut [S]);
    /// ad_f^k g(x), `k <= levels`.
    fn ad<S: Scalar, F: SmoothMap, G: SmoothMap>(f: &F, g: &G, k: usize, x: &[S], out: &mut [S]);
    /// The value of a Lie word of depth `<= levels`.
    fn word<S: Scalar, Fam: FieldFamily>(family: &Fam, w: &LieWord, x: &[S], out: &mut [S]);
}

/// No dual level: order 0 only.
pub(crate) struct Base;

/// One dual level on top of `L`.
pub(crate) struct Up<L>(PhantomData<L>);

/// [`NESTED_MAX_ORDER`] = 8 levels (also [`crate::MAX_BRACKET_DEPTH`]).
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
        // L_f^k h(x) = d/dε L_f^{k-1} h(x + ε f(x)).
        let n = x.len();
        let mut fx = vec![S::zero(); n];
        f.eval(x, &mut fx);
        let mut duals = vec![Dual::<S>::zero(); n + out.len()];
        let (point, value) = duals.split_at_mut(n);
        seed_into(point, x, fx);
        L::lie(f, h, k - 1, point, value);
        for (o, v) in out.iter_mut().zip(value.iter()) {
            *o = v.eps;
        }
    }

    fn ad<S: Scalar, F: SmoothMap, G: SmoothMap>(f: &F, g: &G, k: usize, x: &[S], out: &mut [S]) {
        if k == 0 {
            return g.eval(x, out);
        }
        // ad_f^k g = [f, Y] = DY·f − Df·Y with Y = ad_f^{k-1} g.
        // Y(x) is the real part of Y(x + ε f(x)): one recursive call per level, not two.
        // `out` holds f(x) until the result overwrites it; one allocation holds the duals.
        let n = x.len();
        f.eval(x, out);
        let mut duals = vec![Dual::<S>::zero(); 3 * n];
        let (point, rest) = duals.split_at_mut(n);
        let (dy_f, df_y) = rest.split_at_mut(n);
        seed_into(point, x, out.iter().copied());
        L::ad(f, g, k - 1, point, dy_f);
        seed_into(point, x, dy_f.iter().map(|v| v.re));
        f.eval(point, df_y);
        for ((o, a), b) in out.iter_mut().zip(dy_f.iter()).zip(df_y.iter()) {
            *o = a.eps - b.eps;
        }
    }

    fn word<S: Scalar, Fam: FieldFamily>(family: &Fam, w: &LieWord, x: &[S], out: &mut [S]) {
        let (a, b) = match w {
            LieWord::Generator(i) => return family.eval(*i, x, out),
            LieWord::Bracket(a, b) => (a, b),
        };
        // [A, B] = DB·A − DA·B; B(x) is the real part of B(x + ε A(x)).
        // `out` holds A(x) until the result overwrites it; one allocation holds the duals.
        let n = x.len();
        L::word(family, a, x, out);
        let mut duals = vec![Dual::<S>::zero(); 3 * n];
        let (point, rest) = duals.split_at_mut(n);
        let (db_a, da_b) = rest.split_at_mut(n);
        seed_into(point, x, out.iter().copied());
        L::word(family, b, point, db_a);
        seed_into(point, x, db_a.iter().map(|v| v.re));
        L::word(family, a, point, da_b);
        for ((o, p), q) in out.iter_mut().zip(db_a.iter()).zip(da_b.iter()) {
            *o = p.eps - q.eps;
        }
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
    let mut table = DMatrix::zeros(order + 1, p);
    let mut row = vec![0.0; p];
    for k in 0..=order {
        MaxNesting::lie(f, h, k, x, &mut row);
        check_finite(&row, "Lie derivative (nested path)", x)?;
        table.row_mut(k).copy_from_slice(&row);
    }
    Ok(table)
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
    mixed_series_into(f, g, h, x, &mut table)?;
    Ok(table)
}

/// Fills row k of `table` ((order + 1) × p) with L_g L_f^k h(x), k = 0..=order, checking g(x)
/// and the results. The caller has checked the dimensions, the order, x and f(x) (so a
/// system's m input fields share one check of the drift).
pub(crate) fn mixed_series_into(
    f: &impl SmoothMap,
    g: &impl SmoothMap,
    h: &impl SmoothMap,
    x: &[f64],
    table: &mut DMatrix<f64>,
) -> Result<()> {
    let (n, p) = (x.len(), h.dim_out());
    let mut gx = vec![0.0; n];
    g.eval(x, &mut gx);
    check_finite(&gx, "input field", x)?;
    // L_g L_f^k h(x) = d/dε L_f^k h(x + ε g(x)): the point and one row of duals, one allocation.
    let mut duals = vec![Dual::<f64>::zero(); n + p];
    let (seeded, value) = duals.split_at_mut(n);
    seed_into(seeded, x, gx);
    for k in 0..table.nrows() {
        MaxNesting::lie(f, h, k, seeded, value);
        for (i, v) in value.iter().enumerate() {
            table[(k, i)] = v.eps;
        }
    }
    check_finite(table.as_slice(), "mixed Lie derivative (nested path)", x)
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
    let mut table = DMatrix::zeros(n, order + 1);
    let mut column = vec![0.0; n];
    for k in 0..=order {
        MaxNesting::ad(f, g, k, x, &mut column);
        check_finite(&column, "ad_f^k g (nested path)", x)?;
        table.column_mut(k).copy_from_slice(&column);
    }
    Ok(table)
}
