//! The reference values of `expected_values.json` and the accuracy metric of §9.

use std::path::Path as FsPath;

use serde_json::Value;

use crate::error::{BenchError, Result};
use crate::points::PointSet;

/// The tolerance of exact methods (§9).
pub const TOLERANCE: f64 = 1e-9;

/// The parsed `expected_values.json`.
#[derive(Debug)]
pub struct Reference {
    root: Value,
}

/// The normwise relative error of §9: max |a − r| / max |r| over one quantity's components
/// (an absolute error where the reference quantity is exactly zero).
pub fn normwise(a: &[f64], r: &[f64]) -> f64 {
    let diff = a
        .iter()
        .zip(r)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let scale = r.iter().map(|y| y.abs()).fold(0.0, f64::max);
    if scale > 0.0 { diff / scale } else { diff }
}

/// The error of a determinant of §9: |det − det_ref| / (|A00 A11| + |A01 A10|), the scale
/// taken from the reference matrix (row-major).
pub fn det_error(det: f64, det_ref: f64, a_ref: &[f64]) -> f64 {
    let scale = (a_ref[0] * a_ref[3]).abs() + (a_ref[1] * a_ref[2]).abs();
    let diff = (det - det_ref).abs();
    if scale > 0.0 { diff / scale } else { diff }
}

/// Parses a C99 hexadecimal float such as `-0x1.e5e26a260f0c4p-1` (as Python's `float.hex`
/// writes them) exactly.
pub fn parse_hex_float(text: &str) -> Option<f64> {
    let (negative, rest) = match text.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, text.strip_prefix('+').unwrap_or(text)),
    };
    let rest = rest.strip_prefix("0x")?;
    let (mantissa, exponent) = rest.split_once('p')?;
    let exponent: i32 = exponent.parse().ok()?;
    let (lead, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let mut bits = u64::from_str_radix(lead, 16).ok()?;
    for digit in frac.chars() {
        bits = bits.checked_mul(16)? + u64::from(digit.to_digit(16)?);
    }
    let shift = exponent - 4 * i32::try_from(frac.len()).ok()?;
    // bits < 2^53 for a float64, so the conversion and the power of two are exact.
    let value = bits as f64 * 2f64.powi(shift);
    Some(if negative { -value } else { value })
}

/// All numbers of a (nested) JSON array, flattened row-major.
fn flatten(value: &Value, out: &mut Vec<f64>) -> Option<()> {
    match value {
        Value::Array(items) => items.iter().try_for_each(|v| flatten(v, out)),
        Value::Number(n) => {
            out.push(n.as_f64()?);
            Some(())
        }
        _ => None,
    }
}

impl Reference {
    /// Reads and parses the file.
    pub fn load(path: &FsPath) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| BenchError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let root = serde_json::from_str(&text).map_err(|source| BenchError::Json {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self { root })
    }

    fn node(&self, key: &str) -> Result<&Value> {
        key.split('/')
            .try_fold(&self.root, |v, part| v.get(part))
            .ok_or_else(|| BenchError::MissingReference {
                key: key.to_string(),
            })
    }

    /// The numbers under `key` (`W1/kin`, `W3/dyn/look/A`, …), flattened row-major.
    pub fn array(&self, key: &str) -> Result<Vec<f64>> {
        let mut out = Vec::new();
        flatten(self.node(key)?, &mut out).ok_or_else(|| BenchError::MissingReference {
            key: key.to_string(),
        })?;
        Ok(out)
    }

    /// Checks that the first points of `points` have exactly the bit patterns of
    /// `points/<set>/x_hex`.
    pub fn check_points(&self, set: &str, points: &PointSet) -> Result<()> {
        let key = format!("points/{set}/x_hex");
        let missing = || BenchError::MissingReference { key: key.clone() };
        let rows = self.node(&key)?.as_array().ok_or_else(missing)?;
        for (point, row) in rows.iter().enumerate() {
            let row = row.as_array().ok_or_else(missing)?;
            if point >= points.len() || row.len() != points.n {
                return Err(missing());
            }
            for (component, hex) in row.iter().enumerate() {
                let expected = hex.as_str().and_then(parse_hex_float).ok_or_else(missing)?;
                let found = points.point(point)[component];
                if found.to_bits() != expected.to_bits() {
                    return Err(BenchError::PointMismatch {
                        set: set.to_string(),
                        point,
                        component,
                        found,
                        expected,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Compares `computed` with `reference` quantity by quantity (`per_point` values per point,
/// split into quantities of `group` components) and returns the largest normwise error;
/// fails beyond [`TOLERANCE`] (or on NaN).
pub fn check_groups(
    key: &str,
    against: &'static str,
    computed: &[f64],
    reference: &[f64],
    per_point: usize,
    group: usize,
) -> Result<f64> {
    let mut worst: f64 = 0.0;
    for (q, (a, r)) in computed
        .chunks(group)
        .zip(reference.chunks(group))
        .enumerate()
    {
        let err = normwise(a, r);
        if err.is_nan() || err > TOLERANCE {
            return Err(BenchError::Mismatch {
                key: key.to_string(),
                against,
                point: q * group / per_point,
                quantity: (q * group % per_point) / group,
                err,
                tol: TOLERANCE,
            });
        }
        worst = worst.max(err);
    }
    Ok(worst)
}
