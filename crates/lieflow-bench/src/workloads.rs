//! The workloads of `WORKLOADS.md` §8 as per-point computations through lieflow's public API.
//!
//! Every computation writes one point's results into a slice in the layout of §8 (the layout
//! of `lieflow_arrays.json`), so a batch is a loop over points and nothing is kept between
//! calls.

use lieflow_core::taylor::IteratedBracket;
use lieflow_core::{
    CompiledBatch, CompiledWords, ControlAffine, Drift, GraphBatch, InputField, LieBracket,
    LieWord, Path, SmoothMap, System, SystemFields, ad_sequence, eval_at, lie_derivatives,
    mixed_lie_derivatives,
};
use nalgebra::SMatrix;
use std::cell::RefCell;
use std::ops::RangeInclusive;

use crate::generated::{self, Around, Finish, GeneratedTable};
use crate::models::{Family, Robot, RobotModel, RobotOutput};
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
/// The orders of the growth study W1_k (the nested path stops at 8).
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
    /// The seconds the preparation took (compiling a [`CompiledBatch`] or [`CompiledWords`],
    /// part of the setup).
    pub setup_s: f64,
    /// The prepared computation at a run of points, one point included (the latency of §10,
    /// like a lambdified or jitted function's).
    pub work: PointFn<'a>,
    /// One point through the single-point API (`lie_derivatives`, …), which prepares nothing
    /// and records the computation again at every call.
    pub single: PointFn<'a>,
    /// The instructions of the compiled program, where the preparation is one.
    pub instructions: Option<usize>,
}

thread_local! {
    /// Each thread's buffer for the whole tables of a batch, of which a workload keeps some
    /// entries in its output (the output array itself is fresh per call, as §10 asks).
    static TABLES: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// The tables of `prepared` at the points `xs`, handed to `keep`, through
/// [`CompiledBatch::eval_into`] and this thread's [`TABLES`] (for a workload whose output is
/// not a table's layout).
fn with_tables<Sys: ControlAffine>(
    prepared: &CompiledBatch<'_, Sys>,
    xs: &[f64],
    keep: impl FnOnce(&[f64]),
) -> lieflow_core::Result<()> {
    let n = prepared.system().signature().n();
    let len = xs.len() / n.max(1) * prepared.width();
    with_buffer(len, |tables| prepared.eval_into(xs, tables), keep)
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

/// L_f^k h of `system` for k in `orders`, layout `[k - lo][i]`, at all points of a call with
/// one [`CompiledBatch::eval_into`] of the table prepared at `at`, straight into the output
/// (and one point through the single-point [`lie_derivatives`]).
fn lie_batch<'a, Sys: ControlAffine + Sync>(
    system: &'a Sys,
    orders: RangeInclusive<usize>,
    path: Path,
    at: &[f64],
) -> lieflow_core::Result<Prepared<'a>> {
    let (lo, hi) = (*orders.start(), *orders.end());
    let (setup_s, prepared) = timed(|| CompiledBatch::lie_derivatives(system, orders, path, at));
    let prepared = prepared?;
    let instructions = prepared.instructions();
    let single: PointFn<'a> = Box::new(move |x, out| {
        let table = lie_derivatives(system, x, hi, path)?;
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

/// The generated path of `table` ([`generated::prepare`]), its function run at each point of a
/// call into the workload's `out_width` values per point; a point the function refuses, and
/// the single-point call, go to `nested`, the nested path's preparation of the same table in
/// the workload's layout, whose bits the function has. `finish` turns the table's values at a
/// point into the workload's (W3 adds det A); without it they are the workload's.
pub fn generated<'a>(
    table: GeneratedTable,
    out_width: usize,
    nested: Prepared<'a>,
    finish: Option<Finish>,
) -> crate::error::Result<Prepared<'a>> {
    let (setup_s, batch) = generated::prepare(table)?;
    let Prepared {
        work: fallback,
        single,
        ..
    } = nested;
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

/// The graph path of L_f^k h for k in `orders` (W1, W1_k, W5), layout `[k - lo][i]`: the
/// table compiled from the runtime graph of `system` ([`GraphBatch`]), and one point through
/// [`System::lie_derivatives`].
pub fn graph_lie(
    system: &System,
    orders: RangeInclusive<usize>,
) -> lieflow_core::Result<Prepared<'_>> {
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

/// The graph path of W2: ad_f^k g_j for k = 1..4 compiled from the bracket graphs of the
/// runtime `system` ([`GraphBatch::ad`], whose layout is W2's), and one point through
/// [`System::ad`].
pub fn graph_w2(system: &System) -> lieflow_core::Result<Prepared<'_>> {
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

/// The graph path of W3: A = [L_gj L_f h_i] compiled from the recorded tangent sweep of the
/// runtime `system` ([`GraphBatch::mixed_lie_derivatives`]) and det A, and one point through
/// [`System::mixed_lie_derivatives`].
pub fn graph_w3(system: &System) -> lieflow_core::Result<Prepared<'_>> {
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

/// The lowercase name of an engine path, as in the records.
pub fn path_key(path: Path) -> &'static str {
    match path {
        Path::Taylor => "taylor",
        Path::Nested => "nested",
    }
}

/// W1: L_f^k h_i for k = 1..8, layout `[k-1][i]` (16 values), of the robot or of the same
/// model read from a model file; the points of a call go through one
/// [`CompiledBatch`].
pub fn w1<'a, Sys: ControlAffine + Sync>(
    robot: &'a Sys,
    path: Path,
    at: &[f64],
) -> lieflow_core::Result<Prepared<'a>> {
    lie_batch(robot, 1..=W1_ORDER, path, at)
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

/// W1_k: L_f^k h_i for one k, layout `[i]` (2 values), through a [`CompiledBatch`].
pub fn w1_k<'a>(
    robot: &'a Robot,
    k: usize,
    path: Path,
    at: &[f64],
) -> lieflow_core::Result<Prepared<'a>> {
    lie_batch(robot, k..=k, path, at)
}

/// W2: ad_f^k g_j for k = 1..4, j = 1, 2, layout `[k-1][j-1][component]` (48 values), through
/// a [`CompiledBatch`] prepared at `at` (one point through [`ad_sequence`]).
pub fn w2<'a>(robot: &'a Robot, path: Path, at: &[f64]) -> lieflow_core::Result<Prepared<'a>> {
    let single = move |x: &[f64], out: &mut [f64]| {
        let tables = ad_sequence(robot, x, W2_ORDER, path)?;
        for (k, table) in tables.iter().enumerate().skip(1) {
            out[(k - 1) * 12..k * 12].copy_from_slice(table.as_slice());
        }
        Ok(())
    };
    // Per point the tables k = 1..=4, column-major: W2's layout.
    let orders = 1..=W2_ORDER;
    let (setup_s, prepared) = timed(|| CompiledBatch::ad_sequence(robot, orders, path, at));
    let prepared = prepared?;
    let instructions = prepared.instructions();
    Ok(Prepared {
        setup_s,
        instructions,
        work: Box::new(move |xs, out| prepared.eval_into(xs, out)),
        single: Box::new(single),
    })
}

/// The decoupling matrix A\[i\]\[j\] = L_gj L_f h_i (row-major, 4 values of `a`) and det A
/// into `out` (5 values).
pub fn decoupling_into(a: &[f64], out: &mut [f64]) {
    out[..4].copy_from_slice(a);
    out[4] = a[0] * a[3] - a[1] * a[2];
}

/// W3: the decoupling matrix A\[i\]\[j\] = L_gj L_f h_i (row-major) and det A (5 values),
/// through a [`CompiledBatch`] prepared at `at` (one point through [`mixed_lie_derivatives`]).
pub fn w3<'a>(robot: &'a Robot, path: Path, at: &[f64]) -> lieflow_core::Result<Prepared<'a>> {
    let single = move |x: &[f64], out: &mut [f64]| {
        let tables = mixed_lie_derivatives(robot, x, 1, path)?;
        let a = &tables[1];
        decoupling_into(&[a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)]], out);
        Ok(())
    };
    // Per point the table k = 1, row-major: A.
    let (setup_s, prepared) =
        timed(|| CompiledBatch::mixed_lie_derivatives(robot, 1..=1, path, at));
    let prepared = prepared?;
    let instructions = prepared.instructions();
    let batch = move |xs: &[f64], out: &mut [f64]| {
        with_tables(&prepared, xs, |all| {
            for (a, o) in all.chunks(4).zip(out.chunks_mut(5)) {
                decoupling_into(a, o);
            }
        })
    };
    Ok(Prepared {
        setup_s,
        instructions,
        work: Box::new(batch),
        single: Box::new(single),
    })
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

/// \[a, b\](x) as a lieflow [`LieBracket`] of two maps.
fn bracket_at(a: &impl SmoothMap, b: &impl SmoothMap, x: &[f64]) -> lieflow_core::Result<Vec<f64>> {
    eval_at(&LieBracket::new(a, b)?, x)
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

/// W4 at one point through the single-point API: on the nested path every column is a
/// [`LieWord`] of the system's fields; on the Taylor path ad_f g comes from [`ad_sequence`]
/// and the brackets are [`LieBracket`]s of the input fields and the Taylor-path
/// [`IteratedBracket`]s (one dual level on top of the Taylor path).
fn w4_single(robot: &Robot, path: Path) -> lieflow_core::Result<PointFn<'_>> {
    let (words, brackets) = w4_words();
    let g1 = InputField::new(robot, 0)?;
    let g2 = InputField::new(robot, 1)?;
    let ad1 = IteratedBracket::new(Drift(robot), InputField::new(robot, 0)?, 1)?;
    let ad2 = IteratedBracket::new(Drift(robot), InputField::new(robot, 1)?, 1)?;
    Ok(per_point(6, W4_WIDTH, move |x, out| {
        let mut columns: Vec<f64> = Vec::with_capacity(60);
        match path {
            Path::Nested => {
                let fields = SystemFields(robot);
                for word in words.iter().chain(&brackets) {
                    columns.extend(word.eval_at(&fields, x)?);
                }
            }
            Path::Taylor => {
                let tables = ad_sequence(robot, x, 1, Path::Taylor)?;
                for table in &tables {
                    columns.extend(table.iter());
                }
                for column in [
                    bracket_at(&g1, &g2, x)?,
                    bracket_at(&g1, &ad1, x)?,
                    bracket_at(&g1, &ad2, x)?,
                    bracket_at(&g2, &ad1, x)?,
                    bracket_at(&g2, &ad2, x)?,
                    bracket_at(&ad1, &ad2, x)?,
                ] {
                    columns.extend(column);
                }
            }
        }
        w4_from_columns(&columns, out);
        Ok(())
    }))
}

/// W4: D2 = [g1 g2 ad_f g1 ad_f g2] and Maug = [D2 | brackets], their singular values and
/// ranks; layout sv_d2 (4), sv_aug (6), rank_d2, rank_aug (12 values).
///
/// On the nested path the ten columns are one [`CompiledWords`] prepared at `at`, evaluated
/// at all points of a call at once; the Taylor path has nothing to prepare and goes point by
/// point ([`w4_single`]).
pub fn w4<'a>(robot: &'a Robot, path: Path, at: &[f64]) -> lieflow_core::Result<Prepared<'a>> {
    let (words, brackets) = w4_words();
    let all: Vec<LieWord> = words.into_iter().chain(brackets).collect();
    let (setup_s, work) = timed(|| -> lieflow_core::Result<PointFn<'a>> {
        match path {
            Path::Taylor => w4_single(robot, path),
            Path::Nested => {
                let columns = CompiledWords::new(SystemFields(robot), &all, at)?;
                let n = robot.signature().n();
                Ok(Box::new(move |xs, out| {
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
                }))
            }
        }
    });
    Ok(Prepared {
        setup_s,
        instructions: None,
        work: work?,
        single: w4_single(robot, path)?,
    })
}

/// W5: L_f^k h of the family member, for one k (1 value), through a [`CompiledBatch`].
pub fn w5<'a>(
    family: &'a Family,
    k: usize,
    path: Path,
    at: &[f64],
) -> lieflow_core::Result<Prepared<'a>> {
    lie_batch(family, k..=k, path, at)
}

/// The key of a robot workload in `lieflow_arrays.json`, e.g. `W1/kin`.
pub fn robot_key(workload: &str, model: RobotModel, output: Option<RobotOutput>) -> String {
    match output {
        Some(o) => format!("{workload}/{}/{}", model.key(), o.key()),
        None => format!("{workload}/{}", model.key()),
    }
}
