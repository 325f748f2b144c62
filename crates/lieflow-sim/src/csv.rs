//! Trajectories as CSV: a header `t,<column names>`, one row per recorded time.

use std::path::Path;

use crate::{Result, SimError, Trajectory};

/// A column name as a CSV field: quoted (with doubled quotes) when it holds a comma, a quote
/// or a line break.
fn field(name: &str) -> String {
    if name.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_string()
    }
}

/// The trajectory as CSV text: the header `t,name₁,…` (states, then observables and added
/// columns), then each row with its numbers in Rust's shortest round-trip form, so that
/// reading the file back gives the same f64 values bit for bit.
pub fn to_csv(trajectory: &Trajectory) -> String {
    let mut out = String::from("t");
    for name in &trajectory.names {
        out.push(',');
        out.push_str(&field(name));
    }
    out.push('\n');
    for (t, row) in trajectory.times.iter().zip(&trajectory.rows) {
        out.push_str(&format!("{t:?}"));
        for v in row {
            out.push_str(&format!(",{v:?}"));
        }
        out.push('\n');
    }
    out
}

/// Writes [`to_csv`] of the trajectory to `path`.
pub fn write_csv(path: impl AsRef<Path>, trajectory: &Trajectory) -> Result<()> {
    let path = path.as_ref();
    std::fs::write(path, to_csv(trajectory)).map_err(|e| SimError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
