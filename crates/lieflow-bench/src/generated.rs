//! The generated path: the tables of [`GeneratedTable::all`], written out as Rust by
//! [`CompiledBatch::rust_source`](lieflow_core::CompiledBatch::rust_source) when the bench is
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

/// A generated function on slices: the table at the point `x` into `out`, `Some(false)` where
/// the point is to be computed by lieflow, `None` if `x` or `out` has the wrong length.
pub type SliceFn = fn(&[f64], &mut [f64]) -> Option<bool>;

/// The functions `build.rs` generated.
mod functions {
    use super::SliceFn;

    include!(concat!(env!("OUT_DIR"), "/generated.rs"));
}

/// The function of `table` compiled into the bench, and its setup (s): writing its source now
/// (which must be the one compiled in) and compiling that source.
pub fn prepare(table: GeneratedTable) -> Result<(f64, SliceFn)> {
    let (write_s, function, source) = compiled_in(table)?;
    let compile_s = compile_time(&table.name(), &source)?;
    Ok((write_s + compile_s, function))
}

/// The function of `table` compiled into the bench, its source, and the seconds that writing
/// the source took now; an error unless the source compiled in is that one.
fn compiled_in(table: GeneratedTable) -> Result<(f64, SliceFn, String)> {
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
        for table in GeneratedTable::all() {
            let (_, function, source) = compiled_in(table)?;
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
            assert_eq!(function(&x, &mut out), Some(true), "{table:?}");
            assert!(out.iter().all(|v| v.is_finite()), "{table:?}");
            assert_eq!(
                function(&x, &mut out[1..]),
                None,
                "{table:?}: a short output"
            );
        }
        Ok(())
    }
}
