//! Guards: scalar margins σ(t, x) whose approach to the singular set of a controller ends a
//! run cleanly, at the located crossing σ = threshold.

use std::fmt;

/// A named margin σ(t, x) and a threshold: the run stops at the first time σ(t, x) ≤
/// threshold, located on the dense output by bisection (e.g. σ = |cos φ| for the robot's
/// dynamic compensator, singular at cos φ = 0; σ = the forward speed, singular at 0).
pub struct Guard {
    name: String,
    threshold: f64,
    margin: Margin,
}

/// σ(t, x), shareable across the threads of a sweep.
type Margin = Box<dyn Fn(f64, &[f64]) -> f64 + Send + Sync>;

impl Guard {
    /// The guard σ(t, x) ≤ `threshold` (finite) named `name`.
    pub fn new(
        name: impl Into<String>,
        threshold: f64,
        margin: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static,
    ) -> crate::Result<Self> {
        crate::error::finite("guard threshold", threshold)?;
        Ok(Self {
            name: name.into(),
            threshold,
            margin: Box::new(margin),
        })
    }

    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The threshold.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// σ(t, x).
    pub fn margin(&self, t: f64, x: &[f64]) -> f64 {
        (self.margin)(t, x)
    }

    /// Whether (t, x) is on the stopping side: σ ≤ threshold, or σ is not a number.
    pub fn tripped(&self, t: f64, x: &[f64]) -> bool {
        let m = self.margin(t, x);
        m.is_nan() || m <= self.threshold
    }
}

impl fmt::Debug for Guard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Guard({:?} <= {})", self.name, self.threshold)
    }
}
