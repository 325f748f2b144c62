//! Reference trajectories y_d(t), generic over the scalar type, recorded into a graph of t so
//! that their derivatives y_d^(k) of any order come exactly from Taylor propagation.

use lieflow_core::Scalar;
use lieflow_core::graph::record::{Recording, Var, record};
use lieflow_core::graph::{Program, taylor};

use crate::{Result, SimError};

/// A reference y_d: ℝ → ℝᵖ written once, generically over the [`Scalar`] type. Recorded into a
/// graph of t ([`RecordedReference`]) it yields all its derivatives exactly (no finite
/// differences).
pub trait Reference {
    /// p, the number of components.
    fn dim(&self) -> usize;
    /// Writes y_d(t) into `y` (p entries).
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]);
}

impl<R: Reference + ?Sized> Reference for &R {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]) {
        (**self).eval(t, y);
    }
}

/// A reference recorded once into a graph of t (at t = 0): y_d(t + τ) = Σₖ \[y_d\]_k τᵏ along
/// the flow ṫ = 1, propagated coefficient by coefficient at any order, on `f64` or on the
/// stiff solvers' duals.
#[derive(Debug, Clone)]
pub struct RecordedReference {
    /// Outputs: ṫ = 1, then y_d(t).
    program: Program,
    p: usize,
}

impl RecordedReference {
    /// Records `reference`. A reference that branched or read a value while it was recorded
    /// holds only near t = 0: [`SimError::Branching`].
    pub fn record(reference: &impl Reference) -> Result<Self> {
        let p = reference.dim();
        let Recording {
            graph,
            outputs,
            reads_values,
        } = record(&[0.0], &[], |t, _| {
            let mut out = vec![Var::from(1.0); 1 + p];
            reference.eval(t[0], &mut out[1..]);
            out
        })
        .map_err(lieflow_core::LieError::from)?;
        if reads_values || !graph.guards().is_empty() {
            return Err(SimError::Branching {
                system: "the reference".to_string(),
            });
        }
        let program = Program::new(&graph, &outputs).map_err(lieflow_core::LieError::from)?;
        Ok(Self { program, p })
    }

    /// p, the number of components.
    pub fn dim(&self) -> usize {
        self.p
    }

    /// y_d^(k)(t) for k = 0..=order, row-major `[k][i]` (length (order+1)·p): the Taylor
    /// coefficients of y_d(t + τ) in τ times k! (NaN where they cannot be computed).
    pub fn derivatives<S: Scalar>(&self, t: S, order: usize) -> Vec<S> {
        let p = self.p;
        let Ok(series) = taylor::flow_series(&self.program, &[t], &[], order) else {
            return vec![S::from(f64::NAN); (order + 1) * p];
        };
        let mut out = vec![S::zero(); (order + 1) * p];
        let mut factorial = 1.0;
        for k in 0..=order {
            if k > 0 {
                factorial *= k as f64;
            }
            for i in 0..p {
                out[k * p + i] = series[i * (order + 1) + k] * factorial;
            }
        }
        out
    }
}

/// y_d^(k)(t) for k = 0..=order, row-major `[k][i]`: [`RecordedReference::derivatives`] of the
/// reference recorded for this call.
pub fn reference_derivatives<R: Reference, S: Scalar>(
    reference: &R,
    t: S,
    order: usize,
) -> Result<Vec<S>> {
    Ok(RecordedReference::record(reference)?.derivatives(t, order))
}

/// A point moving on a straight line at constant velocity: y_d(t) = y₀ + w t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightLine {
    /// y₀, the position at t = 0.
    pub start: [f64; 2],
    /// w, the velocity.
    pub velocity: [f64; 2],
}

impl Reference for StraightLine {
    fn dim(&self) -> usize {
        2
    }
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]) {
        for ((yi, &w), &y0) in y.iter_mut().zip(&self.velocity).zip(&self.start) {
            *yi = t * w + y0;
        }
    }
}

/// A circle traversed counter-clockwise for ω > 0:
/// y_d(t) = c + R (cos(ωt + ψ), sin(ωt + ψ)), with heading ωt + ψ + π/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// c, the centre.
    pub center: [f64; 2],
    /// R, the radius.
    pub radius: f64,
    /// ω, the angular speed (rad/s).
    pub angular_speed: f64,
    /// ψ, the angle at t = 0.
    pub phase: f64,
}

impl Reference for Circle {
    fn dim(&self) -> usize {
        2
    }
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]) {
        let (s, c) = (t * self.angular_speed + self.phase).sin_cos();
        y[0] = c * self.radius + self.center[0];
        y[1] = s * self.radius + self.center[1];
    }
}

/// A figure eight (the lemniscate of Gerono):
/// y_d(t) = c + a (sin(ωt + ψ), sin(ωt + ψ) cos(ωt + ψ)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureEight {
    /// c, the crossing point.
    pub center: [f64; 2],
    /// a, the half-width.
    pub size: f64,
    /// ω (rad/s): one loop takes 2π/ω.
    pub angular_speed: f64,
    /// ψ, the phase at t = 0.
    pub phase: f64,
}

impl Reference for FigureEight {
    fn dim(&self) -> usize {
        2
    }
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]) {
        let (s, c) = (t * self.angular_speed + self.phase).sin_cos();
        y[0] = s * self.size + self.center[0];
        y[1] = s * c * self.size + self.center[1];
    }
}

/// A constant reference y_d(t) = y₀ (regulation).
#[derive(Debug, Clone, PartialEq)]
pub struct Constant(pub Vec<f64>);

impl Reference for Constant {
    fn dim(&self) -> usize {
        self.0.len()
    }
    fn eval<S: Scalar>(&self, _t: S, y: &mut [S]) {
        for (yi, &v) in y.iter_mut().zip(&self.0) {
            *yi = S::from(v);
        }
    }
}

/// The cosine wave y_d,i(t) = aᵢ cos(ωᵢ t) per component: a reference whose k-th
/// derivative is aᵢ ωᵢᵏ cos(ωᵢ t + kπ/2).
#[derive(Debug, Clone, PartialEq)]
pub struct Cosines {
    amplitudes: Vec<f64>,
    frequencies: Vec<f64>,
}

impl Cosines {
    /// The wave with amplitudes aᵢ and frequencies ωᵢ (as many, all finite).
    pub fn new(amplitudes: Vec<f64>, frequencies: Vec<f64>) -> crate::Result<Self> {
        if amplitudes.len() != frequencies.len() {
            return Err(crate::SimError::DimensionMismatch {
                what: "frequencies (one per amplitude)",
                expected: amplitudes.len(),
                found: frequencies.len(),
            });
        }
        for &v in amplitudes.iter().chain(&frequencies) {
            crate::error::finite("amplitude or frequency", v)?;
        }
        Ok(Self {
            amplitudes,
            frequencies,
        })
    }
}

impl Reference for Cosines {
    fn dim(&self) -> usize {
        self.amplitudes.len()
    }
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]) {
        for ((yi, &a), &w) in y.iter_mut().zip(&self.amplitudes).zip(&self.frequencies) {
            *yi = (t * w).cos() * a;
        }
    }
}
