//! The output files of `WORKLOADS.md` §11: `lieflow.json` and `lieflow_arrays.json`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path as FsPath;

use serde::Serialize;

use crate::error::{BenchError, Result};

/// One timed measurement.
#[derive(Debug, Clone, Serialize)]
pub struct Record {
    /// `W1`, `W1_k`, `W2`, `W3`, `W4` or `W5`.
    pub workload: &'static str,
    /// `kin` or `dyn` (robot workloads).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<&'static str>,
    /// `center` or `look` (W3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub output: Option<&'static str>,
    /// The order (W1_k, W5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k: Option<usize>,
    /// The dimension (W5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n: Option<usize>,
    /// The path: `graph` or `generated`.
    pub path: &'static str,
    /// Threads of the batch.
    pub threads: usize,
    /// One-off setup (building the model and the computation), s.
    pub setup_s: f64,
    /// One batch over all points, s (median).
    pub batch_s: f64,
    /// `batch_s / npts`.
    pub per_point_s: f64,
    /// One call at point 0 of the prepared computation, s (median, one thread).
    pub latency_s: f64,
    /// One call at point 0 through the single-point API, which prepares nothing, s (median,
    /// one thread).
    pub single_call_s: f64,
    /// Points in the batch.
    pub npts: usize,
}

/// The document `lieflow.json`.
#[derive(Debug, Serialize)]
pub struct Summary<'a> {
    /// Always `lieflow`.
    pub tool: &'static str,
    /// The lieflow version and build.
    pub version: String,
    /// The measurements.
    pub records: &'a [Record],
    /// What a reader needs to interpret them.
    pub notes: &'a [String],
}

/// One array of `lieflow_arrays.json`: its key, its shape and its values row-major.
#[derive(Debug)]
pub struct Array {
    /// The key, e.g. `W1/kin`.
    pub key: String,
    /// The shape, e.g. `[10000, 8, 2]`.
    pub shape: Vec<usize>,
    /// The values, row-major.
    pub data: Vec<f64>,
}

fn io_error(path: &FsPath) -> impl Fn(std::io::Error) -> BenchError + '_ {
    move |source| BenchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `summary` as pretty JSON.
pub fn write_summary(path: &FsPath, summary: &Summary<'_>) -> Result<()> {
    let file = File::create(path).map_err(io_error(path))?;
    let mut writer = BufWriter::new(file);
    serde_json::to_writer_pretty(&mut writer, summary).map_err(|source| BenchError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    writer.write_all(b"\n").map_err(io_error(path))?;
    writer.flush().map_err(io_error(path))
}

/// Writes `data` with `shape` as nested JSON lists (shortest round-trip floats).
fn write_nested(w: &mut impl Write, shape: &[usize], data: &[f64]) -> std::io::Result<()> {
    match shape.split_first() {
        None => match data.first() {
            Some(v) if v.is_finite() => write!(w, "{v:?}"),
            _ => write!(w, "null"),
        },
        Some((&len, rest)) => {
            let stride: usize = rest.iter().product();
            w.write_all(b"[")?;
            for i in 0..len {
                if i > 0 {
                    w.write_all(b",")?;
                }
                write_nested(w, rest, &data[i * stride..(i + 1) * stride])?;
            }
            w.write_all(b"]")
        }
    }
}

/// Writes the arrays as one JSON object `{key: nested list}`.
pub fn write_arrays(path: &FsPath, arrays: &[Array]) -> Result<()> {
    let file = File::create(path).map_err(io_error(path))?;
    let mut w = BufWriter::new(file);
    let mut write = || -> std::io::Result<()> {
        w.write_all(b"{")?;
        for (i, array) in arrays.iter().enumerate() {
            if i > 0 {
                w.write_all(b",\n")?;
            }
            write!(w, "\"{}\": ", array.key)?;
            write_nested(&mut w, &array.shape, &array.data)?;
        }
        w.write_all(b"}\n")?;
        w.flush()
    };
    write().map_err(io_error(path))
}
