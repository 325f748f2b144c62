//! The generated path: the tables of [`GeneratedTable::all`], written out as Rust by
//! [`GraphBatch::rust_source`](lieflow_core::GraphBatch::rust_source) when the bench is
//! built (`build.rs`) and compiled into it, as a user who generates code compiles it into
//! their program.
//!
//! Its setup is what that costs: preparing the table and writing its source, and compiling the
//! source with `rustc -C opt-level=3` (timed here, on the source alone, with a caller that
//! keeps rustc from dropping it). Before measuring, the bench checks that the function compiled
//! into it has exactly the source the table has now.

use std::path::PathBuf;
use std::process::Command;

use crate::error::{BenchError, Result};
pub use crate::generated_tables::GeneratedTable;
use crate::runner::timed;
use crate::workloads::PointFn;

/// How a workload turns a generated table's values at a point into its own (W3 adds det A).
pub type Finish = fn(&[f64], &mut [f64]);

/// What a generated batch does besides running its function.
pub struct Around<'r> {
    /// The workload's values per point.
    pub out_width: usize,
    /// The step that turns the table's values at a point into the workload's; without it the
    /// table's values are the workload's.
    pub finish: Option<Finish>,
    /// The computation of a point the function refuses: the graph path's, whose bits the
    /// function has.
    pub fallback: &'r PointFn<'r>,
}

/// A generated table's batch: the points `xs` into `out`, each point by the generated
/// function, inlined into the loop over the points ([`each_point`]).
pub type BatchFn = fn(&[f64], &mut [f64], &Around<'_>) -> lieflow_core::Result<()>;

/// The batch of the generated function `function` (n = N states in, W values out): the loop a
/// user writes over their points, with the function inlined into it. A point it refuses goes
/// to `around.fallback`; with `around.finish`, the table's values at a point go through it
/// into the workload's. An error if `xs` is not a whole number of points, or `out` does not
/// hold `around.out_width` values for each (W of them without a finishing step).
pub fn each_point<const N: usize, const W: usize>(
    function: impl Fn(&[f64; N], &mut [f64; W]) -> bool,
    xs: &[f64],
    out: &mut [f64],
    around: &Around<'_>,
) -> lieflow_core::Result<()> {
    let mismatch = |what, expected, found| lieflow_core::LieError::DimensionMismatch {
        what,
        expected,
        found,
    };
    let (points, rest) = xs.as_chunks::<N>();
    if !rest.is_empty() {
        return Err(mismatch("batch of points", N, xs.len()));
    }
    let width = match around.finish {
        Some(_) => around.out_width,
        None => W,
    };
    if width == 0 {
        return Err(lieflow_core::LieError::EmptyCount {
            what: "values per point of a generated batch",
        });
    }
    if out.len() != points.len() * width {
        return Err(mismatch(
            "generated batch's output",
            points.len() * width,
            out.len(),
        ));
    }
    let mut values = [0.0; W];
    for (x, o) in points.iter().zip(out.chunks_exact_mut(width)) {
        let computed = match around.finish {
            None => o.try_into().is_ok_and(|o| function(x, o)),
            Some(finish) => {
                let computed = function(x, &mut values);
                if computed {
                    finish(&values, o);
                }
                computed
            }
        };
        if !computed {
            (around.fallback)(x, o)?;
        }
    }
    Ok(())
}

/// The functions `build.rs` generated.
mod functions {
    use super::{BatchFn, each_point};

    include!(concat!(env!("OUT_DIR"), "/generated.rs"));
}

/// The function of `table` compiled into the bench, and its setup (s): writing its source now
/// (which must be the one compiled in) and compiling that source.
pub fn prepare(table: GeneratedTable) -> Result<(f64, BatchFn)> {
    let (write_s, function, source) = compiled_in(table)?;
    let compile_s = compile_time(&table.name(), &source)?;
    Ok((write_s + compile_s, function))
}

/// The function of `table` compiled into the bench, its source, and the seconds that writing
/// the source took now; an error unless the source compiled in is that one.
fn compiled_in(table: GeneratedTable) -> Result<(f64, BatchFn, String)> {
    let name = table.name();
    let problem = |problem| BenchError::Generated {
        name: name.clone(),
        problem,
    };
    let (write_s, source) = timed(|| table.source());
    let source = source?;
    let compiled = functions::SOURCES.iter().find(|(n, _)| *n == name);
    match compiled {
        None => return Err(problem("missing")),
        Some((_, compiled)) if *compiled != source => {
            return Err(problem("not the source of its table (a stale build)"));
        }
        Some(_) => {}
    }
    let function = functions::FUNCTIONS.iter().find(|(n, _)| *n == name);
    let function = function.ok_or_else(|| problem("missing"))?.1;
    Ok((write_s, function, source))
}

/// Seconds rustc takes to compile `source` (the function `name`) optimized into an object
/// file, with a caller that is not inlined, so that the function is compiled, not dropped.
fn compile_time(name: &str, source: &str) -> Result<f64> {
    let fail = |detail: String| BenchError::Rustc {
        name: name.to_string(),
        detail,
    };
    let dir = std::env::temp_dir().join(format!("lieflow-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| fail(format!("{}: {e}", dir.display())))?;
    let file: PathBuf = dir.join(format!("{name}.rs"));
    let caller = format!(
        "\n/// Keeps the function compiled.\npub fn call(x: &[f64], out: &mut [f64]) -> Option<bool> {{\n    Some({name}(x.try_into().ok()?, out.try_into().ok()?))\n}}\n"
    );
    std::fs::write(&file, format!("{source}{caller}"))
        .map_err(|e| fail(format!("{}: {e}", file.display())))?;
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let (seconds, run) = timed(|| {
        Command::new(&rustc)
            .args([
                "--edition",
                "2024",
                "--crate-type",
                "lib",
                "-C",
                "opt-level=3",
            ])
            .args(["--emit", "obj", "-o"])
            .arg(dir.join(format!("{name}.o")))
            .arg(&file)
            .output()
    });
    let _ = std::fs::remove_dir_all(&dir);
    let run = run.map_err(|e| fail(format!("{rustc}: {e}")))?;
    if !run.status.success() {
        return Err(fail(String::from_utf8_lossy(&run.stderr).into_owned()));
    }
    Ok(seconds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::PointSet;

    #[test]
    fn every_generated_function_is_its_table_and_computes_point_0() -> Result<()> {
        let robot = PointSet::robot(1);
        // The function must compute point 0 itself: its fallback fails.
        let refuse: PointFn<'_> = Box::new(|_, _| {
            Err(lieflow_core::LieError::NotCompiled {
                what: "the fallback".to_string(),
            })
        });
        let around = |out_width| Around {
            out_width,
            finish: None,
            fallback: &refuse,
        };
        for table in GeneratedTable::all() {
            let (_, batch, source) = compiled_in(table)?;
            let (x, width) = match table {
                GeneratedTable::W1(_) => (robot.data.clone(), 16),
                GeneratedTable::W2(_) => (robot.data.clone(), 48),
                GeneratedTable::W3(..) => (robot.data.clone(), 4),
                GeneratedTable::W5 { n, .. } => (PointSet::family(n, 1).data, 1),
            };
            assert!(
                source.contains(&format!("out: &mut [f64; {width}]")),
                "{table:?}"
            );
            let mut out = vec![0.0; width];
            batch(&x, &mut out, &around(width))?;
            assert!(out.iter().all(|v| v.is_finite()), "{table:?}");
            assert!(
                batch(&x, &mut out[1..], &around(width)).is_err(),
                "{table:?}: a short output"
            );
            assert!(
                batch(&x[1..], &mut out, &around(width)).is_err(),
                "{table:?}: a short point"
            );
        }
        Ok(())
    }

    #[test]
    fn a_refused_point_goes_to_the_fallback_and_a_finished_one_through_finish() -> Result<()> {
        let marked: PointFn<'_> = Box::new(|_, out| {
            out.fill(-1.0);
            Ok(())
        });
        let sum: Finish = |values, out| out[0] = values.iter().sum();
        let around = Around {
            out_width: 1,
            finish: Some(sum),
            fallback: &marked,
        };
        // x ↦ (x₀, 1/x₁), refused where 1/x₁ is not finite.
        let table = |x: &[f64; 2], out: &mut [f64; 2]| {
            *out = [x[0], x[1].recip()];
            out[1].is_finite()
        };
        let mut out = [0.0; 2];
        each_point(table, &[1.0, 0.5, 3.0, 0.0], &mut out, &around)?;
        assert_eq!(out, [3.0, -1.0]);
        Ok(())
    }
}
