//! The right-hand side ẋ = F(t, x) that every integrator takes.

use lieflow_core::Scalar;
use serde::Serialize;

/// Why F(t, x) cannot be evaluated: the point is a singular point of the controller (a
/// decoupling matrix without inverse, a compensator dividing by zero).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Singularity {
    /// What is singular there, e.g. "the decoupling matrix A(x) has no inverse".
    pub what: String,
}

impl Singularity {
    /// A singularity described by `what`.
    pub fn new(what: impl Into<String>) -> Self {
        Self { what: what.into() }
    }
}

/// An ordinary differential equation ẋ = F(t, x) on ℝⁿ, written once, generically over the
/// [`Scalar`] type, so that the implicit integrators take its Jacobian ∂F/∂(x, t) exactly by
/// dual numbers.
///
/// `rate` may assume `x.len() == dx.len() == dim()`; the integrators check the initial state
/// and every value it returns (a non-finite value ends the run with a report, never silently).
pub trait Dynamics {
    /// n, the dimension of the state.
    fn dim(&self) -> usize;

    /// The names of the states, for the trajectory's columns (n of them).
    fn state_names(&self) -> Vec<String>;

    /// Writes F(t, x) into `dx`, or reports why the controller is singular at (t, x).
    fn rate<S: Scalar>(&self, t: S, x: &[S], dx: &mut [S]) -> Result<(), Singularity>;

    /// The names of further quantities recorded along the trajectory (outputs, references,
    /// errors, controls); none by default.
    fn observable_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Writes the observables at (t, x) into `out` (one per name).
    fn observe(&self, _t: f64, _x: &[f64], _out: &mut [f64]) -> Result<(), Singularity> {
        Ok(())
    }
}

impl<D: Dynamics + ?Sized> Dynamics for &D {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn state_names(&self) -> Vec<String> {
        (**self).state_names()
    }
    fn rate<S: Scalar>(&self, t: S, x: &[S], dx: &mut [S]) -> Result<(), Singularity> {
        (**self).rate(t, x, dx)
    }
    fn observable_names(&self) -> Vec<String> {
        (**self).observable_names()
    }
    fn observe(&self, t: f64, x: &[f64], out: &mut [f64]) -> Result<(), Singularity> {
        (**self).observe(t, x, out)
    }
}

/// The linear system ẋ = A x with a constant n × n matrix A (row-major): the test bed of the
/// integrators, whose exact solution is x(t) = e^{At} x₀.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearOde {
    n: usize,
    a: Vec<f64>,
}

impl LinearOde {
    /// ẋ = A x with A given row-major (n² finite entries).
    pub fn new(n: usize, a: Vec<f64>) -> crate::Result<Self> {
        if a.len() != n * n || n == 0 {
            return Err(crate::SimError::DimensionMismatch {
                what: "A (n x n, row-major, n >= 1)",
                expected: (n * n).max(1),
                found: a.len(),
            });
        }
        for &v in &a {
            crate::error::finite("entry of A", v)?;
        }
        Ok(Self { n, a })
    }

    /// The harmonic oscillator q̈ = −ω² q as ẋ = A x with x = (q, q̇), A = [[0, 1], [−ω², 0]].
    pub fn harmonic_oscillator(omega: f64) -> crate::Result<Self> {
        crate::error::finite("omega", omega)?;
        Self::new(2, vec![0.0, 1.0, -omega * omega, 0.0])
    }
}

impl Dynamics for LinearOde {
    fn dim(&self) -> usize {
        self.n
    }
    fn state_names(&self) -> Vec<String> {
        (1..=self.n).map(|i| format!("x{i}")).collect()
    }
    fn rate<S: Scalar>(&self, _t: S, x: &[S], dx: &mut [S]) -> Result<(), Singularity> {
        for (dxi, row) in dx.iter_mut().zip(self.a.chunks_exact(self.n)) {
            *dxi = row
                .iter()
                .zip(x)
                .fold(S::zero(), |acc, (&aij, &xj)| acc + xj * aij);
        }
        Ok(())
    }
}
