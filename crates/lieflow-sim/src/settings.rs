//! The integration method and its settings, validated when they are built.

use serde::Serialize;

use crate::error::positive;
use crate::{Result, SimError};

/// The integration methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Method {
    /// Dormand–Prince 5(4), explicit, with dense output of order 4: the default for
    /// non-stiff closed loops.
    Dopri5,
    /// The classical Runge–Kutta method of order 4, fixed step.
    Rk4,
    /// The Rosenbrock pair 2(3) of Shampine & Reichelt (`ode23s`), linearly implicit and
    /// L-stable, with the exact Jacobian by dual numbers: for stiff systems.
    Rosenbrock23,
}

impl Method {
    /// The method's name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Rk4 => "rk4",
            Method::Rosenbrock23 => "rosenbrock23",
        }
    }

    /// The order p of the method's solution (global error O(hᵖ)).
    pub fn order(self) -> u32 {
        match self {
            Method::Dopri5 => 5,
            Method::Rk4 => 4,
            Method::Rosenbrock23 => 2,
        }
    }
}

/// How the step size is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Stepping {
    /// Error control: a step is accepted when its scaled error
    /// ‖e‖ = √(mean (eᵢ / (atol + rtol max(|x₀ᵢ|, |x₁ᵢ|)))²) ≤ 1, and the next one is
    /// h · min(5, max(0.2, 0.9 ‖e‖^(−1/q))) (q = 5 for Dormand–Prince, 3 for Rosenbrock).
    Adaptive {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// Equal steps h (the last one shortened to end on the span).
    Fixed {
        /// The step.
        step: f64,
    },
}

/// Where the trajectory is recorded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum OutputGrid {
    /// At every accepted step.
    Steps,
    /// At t₀, t₀ + Δ, t₀ + 2Δ, … by dense output, and at the end.
    Every(f64),
}

/// The settings of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Settings {
    method: Method,
    stepping: Stepping,
    output: OutputGrid,
    initial_step: Option<f64>,
    min_step: Option<f64>,
    max_step: Option<f64>,
    max_steps: usize,
}

impl Settings {
    /// The default cap on the number of steps.
    pub const DEFAULT_MAX_STEPS: usize = 200_000;

    /// The step-size floor relative to the length of the span, when none is set.
    pub const DEFAULT_MIN_STEP_FRACTION: f64 = 1e-10;

    /// An adaptive method (Dormand–Prince or Rosenbrock) with tolerances in (0, 1) and ≥ 0
    /// (`rtol` finite in (0, 1), `atol` finite and positive).
    pub fn adaptive(method: Method, rtol: f64, atol: f64) -> Result<Self> {
        if method == Method::Rk4 {
            return Err(SimError::InvalidSetting {
                what: "method for error control (rk4 has no error estimate)",
                value: f64::NAN,
                rule: "use dopri5 or rosenbrock23",
            });
        }
        if !(rtol.is_finite() && rtol > 0.0 && rtol < 1.0) {
            return Err(SimError::InvalidSetting {
                what: "rtol",
                value: rtol,
                rule: "must be finite and in (0, 1)",
            });
        }
        positive("atol", atol)?;
        Ok(Self::with(method, Stepping::Adaptive { rtol, atol }))
    }

    /// Dormand–Prince 5(4) with error control.
    pub fn dopri5(rtol: f64, atol: f64) -> Result<Self> {
        Self::adaptive(Method::Dopri5, rtol, atol)
    }

    /// Any method with equal steps h (finite, positive): RK4, or the other two without
    /// error control (for convergence studies).
    pub fn fixed(method: Method, step: f64) -> Result<Self> {
        positive("step", step)?;
        Ok(Self::with(method, Stepping::Fixed { step }))
    }

    fn with(method: Method, stepping: Stepping) -> Self {
        Self {
            method,
            stepping,
            output: OutputGrid::Steps,
            initial_step: None,
            min_step: None,
            max_step: None,
            max_steps: Self::DEFAULT_MAX_STEPS,
        }
    }

    /// Record the trajectory every Δ (finite, positive) by dense output.
    pub fn with_output_every(self, delta: f64) -> Result<Self> {
        positive("output interval", delta)?;
        Ok(Self {
            output: OutputGrid::Every(delta),
            ..self
        })
    }

    /// The first step (adaptive methods; otherwise Hairer's estimate from F and F′).
    pub fn with_initial_step(self, h: f64) -> Result<Self> {
        Ok(Self {
            initial_step: Some(positive("initial step", h)?),
            ..self
        })
    }

    /// The step-size floor: an adaptive run that needs a smaller step stops with a report.
    pub fn with_min_step(self, h: f64) -> Result<Self> {
        Ok(Self {
            min_step: Some(positive("minimum step", h)?),
            ..self
        })
    }

    /// The largest step of an adaptive run.
    pub fn with_max_step(self, h: f64) -> Result<Self> {
        Ok(Self {
            max_step: Some(positive("maximum step", h)?),
            ..self
        })
    }

    /// The cap on the number of steps (≥ 1).
    pub fn with_max_steps(self, steps: usize) -> Result<Self> {
        if steps == 0 {
            return Err(SimError::InvalidSetting {
                what: "maximum number of steps",
                value: 0.0,
                rule: "must be at least 1",
            });
        }
        Ok(Self {
            max_steps: steps,
            ..self
        })
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The stepping.
    pub fn stepping(&self) -> Stepping {
        self.stepping
    }

    /// The output grid.
    pub fn output(&self) -> OutputGrid {
        self.output
    }

    pub(crate) fn initial_step(&self) -> Option<f64> {
        self.initial_step
    }

    pub(crate) fn min_step(&self, span: f64) -> f64 {
        self.min_step
            .unwrap_or(span * Self::DEFAULT_MIN_STEP_FRACTION)
    }

    pub(crate) fn max_step(&self, span: f64) -> f64 {
        self.max_step.unwrap_or(span)
    }

    pub(crate) fn max_steps(&self) -> usize {
        self.max_steps
    }
}
