//! Reference trajectories y_d(t), generic over the scalar type, so that their derivatives
//! y_d^(k) come exactly from Taylor jets.

use lieflow_core::{Jet, Scalar};

/// The highest derivative of a reference the tracking laws take (the jets' capacity − 1).
pub const MAX_REFERENCE_ORDER: usize = 7;

/// A reference y_d: ℝ → ℝᵖ written once, generically over the [`Scalar`] type. Evaluated on a
/// Taylor [`Jet`] in t it yields all its derivatives exactly (no finite differences).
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

/// y_d^(k)(t) for k = 0..=order, row-major `[k][i]` (length (order+1)·p): the Taylor
/// coefficients of y_d(t + τ) in τ times k!. Orders above [`MAX_REFERENCE_ORDER`] are clamped.
pub fn reference_derivatives<R: Reference, S: Scalar>(reference: &R, t: S, order: usize) -> Vec<S> {
    let order = order.min(MAX_REFERENCE_ORDER);
    let p = reference.dim();
    let tau = Jet::<S, { MAX_REFERENCE_ORDER + 1 }>::variable(t, order);
    let mut y = vec![Jet::<S, { MAX_REFERENCE_ORDER + 1 }>::constant(S::zero()); p];
    reference.eval(tau, &mut y);
    let mut out = Vec::with_capacity((order + 1) * p);
    let mut factorial = 1.0;
    for k in 0..=order {
        if k > 0 {
            factorial *= k as f64;
        }
        out.extend(y.iter().map(|yi| yi.coeff(k) * factorial));
    }
    out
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
    /// aᵢ.
    pub amplitudes: Vec<f64>,
    /// ωᵢ.
    pub frequencies: Vec<f64>,
}

impl Reference for Cosines {
    fn dim(&self) -> usize {
        self.amplitudes.len()
    }
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]) {
        for (i, yi) in y.iter_mut().enumerate() {
            let w = self.frequencies.get(i).copied().unwrap_or(0.0);
            *yi = (t * w).cos() * self.amplitudes[i];
        }
    }
}
