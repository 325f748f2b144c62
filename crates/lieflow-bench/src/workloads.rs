//! The workloads of `WORKLOADS.md` §8 as per-point computations through lieflow's public API.
//!
//! Every workload runs on the runtime form of its model, a [`System`] recorded once (part of
//! the setup): its tables compiled from the system's graph ([`GraphBatch`]), W4's columns as
//! one [`CompiledWords`] of the system's fields. Every computation writes one point's results
//! into a slice in the layout of §8 (the layout of `lieflow_arrays.json`), so a batch is a
//! loop over points and nothing is kept between calls.

use lieflow_core::{CompiledWords, ControlAffine, GraphBatch, LieWord, System, SystemFields};
use nalgebra::SMatrix;
use std::cell::RefCell;
use std::ops::RangeInclusive;

use crate::generated::{self, Around, Finish, GeneratedTable};
use crate::models::{Robot, RobotModel, RobotOutput};
use crate::runner::timed;

/// The rank threshold of §9: singular values `> 1e-9 · σ_max` count.
pub const RANK_RTOL: f64 = 1e-9;

/// The highest order of W1.
pub const W1_ORDER: usize = 8;
/// The highest order of W2.
pub const W2_ORDER: usize = 4;
/// The orders of W5.
pub const W5_ORDERS: RangeInclusive<usize> = 1..=6;
/// The dimensions of W5.
pub const W5_DIMS: [usize; 4] = [6, 12, 24, 48];
/// The orders of the growth study W1_k.
pub const W1K_ORDERS: [usize; 6] = [1, 2, 4, 8, 16, 24];

/// The per-point width of W4's output: sv_d2 (4), sv_aug (6), rank_d2, rank_aug.
pub const W4_WIDTH: usize = 12;

/// A computation over a run of points: the points (n values each, one after the other), then
/// the slice their results go to (the workload's width per point, point by point).
pub type PointFn<'a> =
    Box<dyn Fn(&[f64], &mut [f64]) -> lieflow_core::Result<()> + Sync + Send + 'a>;

/// A [`PointFn`] that computes one point at a time with `f` (n values in, `width` out).
fn per_point<'a>(
    n: usize,
    width: usize,
    f: impl Fn(&[f64], &mut [f64]) -> lieflow_core::Result<()> + Sync + Send + 'a,
) -> PointFn<'a> {
    Box::new(move |xs, out| {
        for (x, o) in xs.chunks(n).zip(out.chunks_mut(width)) {
            f(x, o)?;
        }
        Ok(())
    })
}

/// A prepared computation, and the same computation without preparation.
pub struct Prepared<'a> {
    /// The seconds the preparation took (compiling a [`GraphBatch`] or [`CompiledWords`],
    /// part of the setup).
    pub setup_s: f64,
    /// The prepared computation at a run of points, one point included (the latency of §10,
    /// like a lambdified or jitted function's).
    pub work: PointFn<'a>,
    /// One point through the single-point functions of the recorded system
    /// ([`System::lie_derivatives`], …, [`LieWord::eval_at`]), which prepare nothing: each
    /// call runs the Taylor propagation or builds the bracket graphs again.
    pub single: PointFn<'a>,
    /// The instructions of the compiled program, where the preparation is one.
    pub instructions: Option<usize>,
}

thread_local! {
    /// Each thread's buffer for the whole tables of a batch, of which a workload keeps some
    /// entries in its output (the output array itself is fresh per call, as §10 asks).
    static TABLES: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// The `len` values `fill` writes, handed to `keep`, through this thread's [`TABLES`].
fn with_buffer(
    len: usize,
    fill: impl FnOnce(&mut [f64]) -> lieflow_core::Result<()>,
    keep: impl FnOnce(&[f64]),
) -> lieflow_core::Result<()> {
    TABLES.with_borrow_mut(|tables| {
        tables.resize(len, 0.0);
        fill(tables)?;
        keep(tables);
        Ok(())
    })
}

/// The generated path of `table` ([`generated::prepare`]), its function run at each point of a
/// call into the workload's `out_width` values per point; a point the function refuses, and
/// the single-point call, go to `graph`, the graph path's preparation of the same table in
/// the workload's layout, whose bits the function has. `finish` turns the table's values at a
/// point into the workload's (W3 adds det A); without it they are the workload's.
pub fn generated<'a>(
    table: GeneratedTable,
    out_width: usize,
    graph: Prepared<'a>,
    finish: Option<Finish>,
) -> crate::error::Result<Prepared<'a>> {
    let (setup_s, batch) = generated::prepare(table)?;
    let Prepared {
        work: fallback,
        single,
        ..
    } = graph;
    let work = move |xs: &[f64], out: &mut [f64]| {
        let around = Around {
            out_width,
            finish,
            fallback: &fallback,
        };
        batch(xs, out, &around)
    };
    Ok(Prepared {
        setup_s,
        instructions: None,
        work: Box::new(work),
        single,
    })
}

/// L_f^k h for k in `orders` (W1: k = 1..8, W1_k and W5: one k), layout `[k - lo][i]`: the
/// table compiled from the runtime graph of `system` ([`GraphBatch`]), and one point through
/// [`System::lie_derivatives`].
pub fn lie(system: &System, orders: RangeInclusive<usize>) -> lieflow_core::Result<Prepared<'_>> {
    let (lo, hi) = (*orders.start(), *orders.end());
    let (setup_s, prepared) = timed(|| GraphBatch::lie_derivatives(system, orders));
    let prepared = prepared?;
    let instructions = prepared.instructions();
    let single: PointFn<'_> = Box::new(move |x, out| {
        let table = system.lie_derivatives(x, hi)?;
        let p = table.ncols();
        out.copy_from_slice(&table.transpose().as_slice()[lo * p..]);
        Ok(())
    });
    Ok(Prepared {
        setup_s,
        instructions,
        work: Box::new(move |xs, out| prepared.eval_into(xs, out)),
        single,
    })
}

/// W2: ad_f^k g_j for k = 1..4, j = 1, 2, layout `[k-1][j-1][component]` (48 values),
/// compiled from the bracket graphs of the runtime `system` ([`GraphBatch::ad`], whose layout
/// is W2's), and one point through [`System::ad`].
pub fn w2(system: &System) -> lieflow_core::Result<Prepared<'_>> {
    let (setup_s, prepared) = timed(|| GraphBatch::ad(system, 1..=W2_ORDER));
    let prepared = prepared?;
    let instructions = prepared.instructions();
    let single = move |x: &[f64], out: &mut [f64]| {
        let tables = system.ad(x, W2_ORDER)?;
        for (k, table) in tables.iter().enumerate().skip(1) {
            out[(k - 1) * 12..k * 12].copy_from_slice(table.as_slice());
        }
        Ok(())
    };
    Ok(Prepared {
        setup_s,
        instructions,
        work: Box::new(move |xs, out| prepared.eval_into(xs, out)),
        single: Box::new(single),
    })
}

/// W3: the decoupling matrix A\[i\]\[j\] = L_gj L_f h_i (row-major) and det A (5 values),
/// A compiled from the runtime `system` ([`GraphBatch::mixed_lie_derivatives`]), and one
/// point through [`System::mixed_lie_derivatives`].
pub fn w3(system: &System) -> lieflow_core::Result<Prepared<'_>> {
    let (setup_s, prepared) = timed(|| GraphBatch::mixed_lie_derivatives(system, 1..=1));
    let prepared = prepared?;
    let instructions = prepared.instructions();
    let single = move |x: &[f64], out: &mut [f64]| {
        let a = &system.mixed_lie_derivatives(x, 1)?[1];
        decoupling_into(&[a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)]], out);
        Ok(())
    };
    let n = system.signature().n();
    let batch = move |xs: &[f64], out: &mut [f64]| {
        let len = xs.len() / n.max(1) * prepared.width();
        with_buffer(
            len,
            |tables| prepared.eval_into(xs, tables),
            |all| {
                for (a, o) in all.chunks(4).zip(out.chunks_mut(5)) {
                    decoupling_into(a, o);
                }
            },
        )
    };
    Ok(Prepared {
        setup_s,
        instructions,
        work: Box::new(batch),
        single: Box::new(single),
    })
}

/// f(x) and h(x) on `f64`, the unit of the order-cost target: 8 values (f, then h).
pub fn f_and_h(robot: &Robot) -> PointFn<'_> {
    per_point(6, 8, move |x, out| {
        let (f, h) = out.split_at_mut(6);
        robot.drift(x, f);
        robot.output(x, h);
        Ok(())
    })
}

/// The decoupling matrix A\[i\]\[j\] = L_gj L_f h_i (row-major, 4 values of `a`) and det A
/// into `out` (5 values).
pub fn decoupling_into(a: &[f64], out: &mut [f64]) {
    out[..4].copy_from_slice(a);
    out[4] = a[0] * a[3] - a[1] * a[2];
}

/// The Lie words of W4 in the family (f, g1, g2): v = (g1, g2, ad_f g1, ad_f g2) and the
/// brackets \[v1,v2\], \[v1,v3\], \[v1,v4\], \[v2,v3\], \[v2,v4\], \[v3,v4\].
fn w4_words() -> ([LieWord; 4], [LieWord; 6]) {
    let v = [
        LieWord::Generator(1),
        LieWord::Generator(2),
        LieWord::ad(0, 1, 1),
        LieWord::ad(0, 1, 2),
    ];
    let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let brackets = pairs.map(|(a, b)| LieWord::bracket(v[a].clone(), v[b].clone()));
    (v, brackets)
}

/// The singular values `sv` sorted descending into `out`, and the rank of §9 (singular
/// values `> 1e-9 · σ_max`).
fn descending_with_rank(sv: &[f64], out: &mut [f64]) -> usize {
    out.copy_from_slice(sv);
    out.sort_by(|a, b| b.total_cmp(a));
    let max = out.first().copied().unwrap_or(0.0);
    out.iter().filter(|&&s| s > RANK_RTOL * max).count()
}

/// The 6 × C matrix whose column j is `columns[6j..6j + 6]`, on the stack (so that its SVD
/// allocates nothing).
fn stacked<const C: usize>(columns: &[f64]) -> SMatrix<f64, 6, C> {
    SMatrix::from_column_slice(&columns[..6 * C])
}

/// The singular values and ranks of W4 from the ten columns of D2 and the brackets (60
/// values, column after column) into `out` (12 values).
fn w4_from_columns(columns: &[f64], out: &mut [f64]) {
    let (sv, ranks) = out.split_at_mut(10);
    let (sv_d2, sv_aug) = sv.split_at_mut(4);
    let d2 = stacked::<4>(columns).singular_values();
    let aug = stacked::<10>(columns).singular_values();
    ranks[0] = descending_with_rank(d2.as_slice(), sv_d2) as f64;
    ranks[1] = descending_with_rank(aug.as_slice(), sv_aug) as f64;
}

/// W4: D2 = [g1 g2 ad_f g1 ad_f g2] and Maug = [D2 | brackets], their singular values and
/// ranks; layout sv_d2 (4), sv_aug (6), rank_d2, rank_aug (12 values). The ten columns are one
/// [`CompiledWords`] of the fields of `system`, prepared at `at` and evaluated at all points of
/// a call at once; one point goes word by word through [`LieWord::eval_at`].
pub fn w4<'a>(system: &'a System, at: &[f64]) -> lieflow_core::Result<Prepared<'a>> {
    let (words, brackets) = w4_words();
    let all: Vec<LieWord> = words.into_iter().chain(brackets).collect();
    let (setup_s, columns) = timed(|| CompiledWords::new(SystemFields(system), &all, at));
    let columns = columns?;
    let instructions = columns.instructions();
    let n = system.signature().n();
    let work = move |xs: &[f64], out: &mut [f64]| {
        let len = xs.len() / n * columns.width();
        with_buffer(
            len,
            |values| columns.eval_into(xs, values),
            |values| {
                for (v, o) in values.chunks(60).zip(out.chunks_mut(W4_WIDTH)) {
                    w4_from_columns(v, o);
                }
            },
        )
    };
    let single = move |x: &[f64], out: &mut [f64]| {
        let fields = SystemFields(system);
        let mut values: Vec<f64> = Vec::with_capacity(60);
        for word in &all {
            values.extend(word.eval_at(&fields, x)?);
        }
        w4_from_columns(&values, out);
        Ok(())
    };
    Ok(Prepared {
        setup_s,
        instructions,
        work: Box::new(work),
        single: Box::new(single),
    })
}

/// The key of a robot workload in `lieflow_arrays.json`, e.g. `W1/kin`.
pub fn robot_key(workload: &str, model: RobotModel, output: Option<RobotOutput>) -> String {
    match output {
        Some(o) => format!("{workload}/{}/{}", model.key(), o.key()),
        None => format!("{workload}/{}", model.key()),
    }
}
