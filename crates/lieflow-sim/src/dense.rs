//! Dense output: the solution between the ends of an accepted step.

/// The continuous extension of one step from t₀ to t₀ + h, with θ = (t − t₀)/h ∈ [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Dense {
    /// Dormand–Prince's interpolant of order 4 (Hairer, Nørsett & Wanner, *Solving ODEs I*,
    /// §II.6): x(θ) = r₁ + θ (r₂ + (1−θ) (r₃ + θ (r₄ + (1−θ) r₅))).
    Dopri {
        /// t₀.
        t0: f64,
        /// h.
        h: f64,
        /// r₁ … r₅.
        r: [Vec<f64>; 5],
    },
    /// The cubic Hermite interpolant of the two ends and their slopes:
    /// x(θ) = (1−θ) x₀ + θ x₁ + θ(θ−1) ((1−2θ)(x₁−x₀) + (θ−1) h f₀ + θ h f₁).
    Hermite {
        /// t₀.
        t0: f64,
        /// h.
        h: f64,
        /// x₀, f₀ = F(t₀, x₀), x₁, f₁ = F(t₀ + h, x₁).
        ends: [Vec<f64>; 4],
    },
    /// The interpolant of the Rosenbrock 2(3) pair (Shampine & Reichelt 1997):
    /// x(θ) = x₀ + h (θ(1−θ)/(1−2d) k₁ + θ(θ−2d)/(1−2d) k₂).
    Rosenbrock {
        /// t₀.
        t0: f64,
        /// h.
        h: f64,
        /// x₀, k₁, k₂.
        parts: [Vec<f64>; 3],
    },
}

impl Dense {
    /// The interpolated state at time t (t₀ ≤ t ≤ t₀ + h).
    pub(crate) fn at(&self, t: f64) -> Vec<f64> {
        match self {
            Dense::Dopri { t0, h, r } => {
                let s = (t - t0) / h;
                let s1 = 1.0 - s;
                (0..r[0].len())
                    .map(|i| {
                        r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])))
                    })
                    .collect()
            }
            Dense::Hermite { t0, h, ends } => {
                let s = (t - t0) / h;
                let [x0, f0, x1, f1] = ends;
                (0..x0.len())
                    .map(|i| {
                        (1.0 - s) * x0[i]
                            + s * x1[i]
                            + s * (s - 1.0)
                                * ((1.0 - 2.0 * s) * (x1[i] - x0[i])
                                    + (s - 1.0) * h * f0[i]
                                    + s * h * f1[i])
                    })
                    .collect()
            }
            Dense::Rosenbrock { t0, h, parts } => {
                let s = (t - t0) / h;
                let d = crate::rosenbrock::D;
                let [x0, k1, k2] = parts;
                let w1 = s * (1.0 - s) / (1.0 - 2.0 * d);
                let w2 = s * (s - 2.0 * d) / (1.0 - 2.0 * d);
                (0..x0.len())
                    .map(|i| x0[i] + h * (w1 * k1[i] + w2 * k2[i]))
                    .collect()
            }
        }
    }
}
