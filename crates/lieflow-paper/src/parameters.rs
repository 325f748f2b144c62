//! The robot's parameters as `name=value` settings, and their record in the report.

use lieflow_models::RobotParams;
use serde::Serialize;

use crate::{PaperError, Result};

/// The parameter names accepted by [`set_parameter`], as in Figure 1 of the paper.
pub const PARAMETER_NAMES: [&str; 9] = ["b", "d", "r", "m_c", "m_w", "I_c", "I_w", "I_m", "L"];

/// Sets the parameter `name` (one of [`PARAMETER_NAMES`]; case as printed, `look_ahead` is an
/// alias of `L`) from the text `value`. Lengths b and r and the platform mass m_c must be
/// positive, the other masses, inertias and d non-negative; the look-ahead distance L may be
/// any finite number (L = 0 is the centre point, L < 0 a point behind the axle).
pub fn set_parameter(params: &mut RobotParams, name: &str, value: &str) -> Result<()> {
    let invalid = |reason| PaperError::InvalidParameter {
        name: name.to_string(),
        value: value.to_string(),
        reason,
    };
    let x: f64 = value.trim().parse().map_err(|_| invalid("not a number"))?;
    if !x.is_finite() {
        return Err(invalid("not finite"));
    }
    let (slot, positive) = match name {
        "b" => (&mut params.b, true),
        "r" => (&mut params.r, true),
        "m_c" => (&mut params.m_c, true),
        "d" => (&mut params.d, false),
        "m_w" => (&mut params.m_w, false),
        "I_c" | "i_c" => (&mut params.i_c, false),
        "I_w" | "i_w" => (&mut params.i_w, false),
        "I_m" | "i_m" => (&mut params.i_m, false),
        "L" | "look_ahead" => {
            params.look_ahead = x;
            return Ok(());
        }
        _ => {
            return Err(PaperError::UnknownParameter {
                name: name.to_string(),
                known: PARAMETER_NAMES.join(", "),
            });
        }
    };
    if positive && x <= 0.0 {
        return Err(invalid("must be positive"));
    }
    if x < 0.0 {
        return Err(invalid("must not be negative"));
    }
    *slot = x;
    Ok(())
}

/// The parameters a report was computed with, with the derived c = r/(2b).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterRecord {
    /// Half the wheel track (m).
    pub b: f64,
    /// Axle centre to mass centre (m).
    pub d: f64,
    /// Wheel radius (m).
    pub r: f64,
    /// Platform mass (kg).
    pub m_c: f64,
    /// Wheel mass (kg).
    pub m_w: f64,
    /// Platform inertia about P₀ (kg m²).
    #[serde(rename = "I_c")]
    pub i_c: f64,
    /// Wheel inertia about its axle (kg m²).
    #[serde(rename = "I_w")]
    pub i_w: f64,
    /// Wheel inertia about a diameter (kg m²).
    #[serde(rename = "I_m")]
    pub i_m: f64,
    /// Look-ahead distance (m).
    #[serde(rename = "L")]
    pub look_ahead: f64,
    /// c = r / (2b).
    pub c: f64,
}

impl From<&RobotParams> for ParameterRecord {
    fn from(p: &RobotParams) -> Self {
        Self {
            b: p.b,
            d: p.d,
            r: p.r,
            m_c: p.m_c,
            m_w: p.m_w,
            i_c: p.i_c,
            i_w: p.i_w,
            i_m: p.i_m,
            look_ahead: p.look_ahead,
            c: p.c(),
        }
    }
}
