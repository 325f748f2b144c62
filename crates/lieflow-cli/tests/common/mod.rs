//! Running the built `lieflow` binary from the tests.

use std::path::PathBuf;
use std::process::Command;

/// The repository's root (the commands run there, so `models/…` paths resolve).
pub fn root() -> PathBuf {
    [env!("CARGO_MANIFEST_DIR"), "..", ".."].iter().collect()
}

/// What a run of `lieflow` gave.
#[derive(Debug)]
pub struct Run {
    /// The exit code.
    pub code: i32,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

/// Runs `lieflow ARGS…` in the repository's root.
pub fn lieflow(args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_lieflow"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap_or_else(|e| panic!("cannot run lieflow: {e}"));
    let run = Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(
        !run.stderr.contains("panicked"),
        "lieflow {args:?} panicked: {}",
        run.stderr
    );
    run
}

/// Runs `lieflow ARGS…`, which must succeed, and parses its JSON output.
pub fn json(args: &[&str]) -> serde_json::Value {
    let run = lieflow(args);
    assert_eq!(run.code, 0, "lieflow {args:?}: {}", run.stderr);
    serde_json::from_str(&run.stdout)
        .unwrap_or_else(|e| panic!("lieflow {args:?} printed no JSON ({e}): {}", run.stdout))
}

/// Whether two JSON values are equal, numbers to `rtol` relative (to max(1, |b|)).
pub fn close(a: &serde_json::Value, b: &serde_json::Value, rtol: f64) -> Result<(), String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            if (x - y).abs() <= rtol * y.abs().max(1.0) {
                Ok(())
            } else {
                Err(format!("{x} vs {y}"))
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                return Err(format!("arrays of {} and {} entries", x.len(), y.len()));
            }
            for (k, (u, v)) in x.iter().zip(y).enumerate() {
                close(u, v, rtol).map_err(|e| format!("[{k}]: {e}"))?;
            }
            Ok(())
        }
        (Value::Object(x), Value::Object(y)) => {
            let (kx, ky): (Vec<&String>, Vec<&String>) = (x.keys().collect(), y.keys().collect());
            if kx != ky {
                return Err(format!("keys {kx:?} vs {ky:?}"));
            }
            for (k, u) in x {
                close(u, &y[k], rtol).map_err(|e| format!(".{k}: {e}"))?;
            }
            Ok(())
        }
        _ if a == b => Ok(()),
        _ => Err(format!("{a} vs {b}")),
    }
}
