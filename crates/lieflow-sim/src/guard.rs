//! Guards: scalar margins σ(t, x) whose approach to the singular set of a controller ends a
//! run cleanly, at the located crossing σ = threshold.

use std::fmt;

/// A named margin σ(t, x) and a threshold: the run stops at the first time σ(t, x) ≤
/// threshold, located on the dense output by bisection (e.g. σ = |cos φ| for the robot's
/// dynamic compensator, singular at cos φ = 0; σ = the forward speed, singular at 0).
pub struct Guard<'a> {
    name: String,
    threshold: f64,
    margin: Margin<'a>,
}

/// σ(t, x), shareable across the threads of a sweep.
type Margin<'a> = Box<dyn Fn(f64, &[f64]) -> f64 + Send + Sync + 'a>;

impl<'a> Guard<'a> {
    /// The guard σ(t, x) ≤ `threshold` (finite) named `name`.
    pub fn new(
        name: impl Into<String>,
        threshold: f64,
        margin: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'a,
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

impl fmt::Debug for Guard<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Guard({:?} <= {})", self.name, self.threshold)
    }
}

/// The guard on the nearness of the decoupling matrix A(x) = [L_gⱼ L_f^(rᵢ−1) hᵢ] of `system`
/// (square, relative degrees `degrees`) to singularity: the Hadamard ratio
///
/// ```text
/// σ(x) = |det A(x)| / Πᵢ ‖row i of A(x)‖  ∈ [0, 1],
/// ```
///
/// which is 1 for orthogonal rows, 0 where A is singular, and does not change when an output
/// is rescaled (a change of its unit). Points where A cannot be evaluated give σ = NaN, which
/// trips the guard. Only the first n states of the run's state are passed to the system.
pub fn decoupling_guard<'a, Sys: lieflow_core::ControlAffine + Sync>(
    system: &'a Sys,
    degrees: &[usize],
    threshold: f64,
) -> crate::Result<Guard<'a>> {
    let s = system.signature();
    if s.m() != s.p() || degrees.len() != s.p() {
        return Err(crate::SimError::DimensionMismatch {
            what: "relative degrees of a square system",
            expected: s.m(),
            found: degrees.len(),
        });
    }
    let n = s.n();
    let degrees = degrees.to_vec();
    Guard::new(
        "decoupling matrix |det A| / prod |rows|",
        threshold,
        move |_, x| match lieflow_analysis::decoupling_matrix(
            system,
            &degrees,
            &x[..n.min(x.len())],
        ) {
            Ok(at) => {
                let rows: f64 = at.a.row_iter().map(|r| r.norm()).product();
                if rows > 0.0 {
                    at.a.determinant().abs() / rows
                } else {
                    0.0
                }
            }
            Err(_) => f64::NAN,
        },
    )
}
