//! The normal form: coordinates z = (ξ, η) with ξ = (hᵢ, L_f hᵢ, …, L_f^(rᵢ−1) hᵢ) and
//! complementary coordinates η, the internal dynamics and the zero dynamics.

use std::fmt;

use lieflow_core::taylor::LieSeries;
use lieflow_core::{
    ControlAffine, Drift, LieError, Output, Scalar, SmoothMap, eval_at, jacobian, majority,
    numerical_rank,
};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::samples::{SingularSample, over_samples};
use crate::{AnalysisConfig, AnalysisError, Result, StaticDecoupling};

/// The map T(x) = (ξ(x), η(x)): for each output i the rᵢ coordinates hᵢ, L_f hᵢ, …,
/// L_f^(rᵢ−1) hᵢ, then the complementary coordinates η = (x_c₁, …, x_c_(n−Σr)) chosen among
/// the states (Isidori 1995, Prop. 5.1.2).
#[derive(Debug, Clone)]
pub struct NormalCoordinates<'a, Sys> {
    system: &'a Sys,
    degrees: Vec<usize>,
    complement: Vec<usize>,
}

impl<'a, Sys: ControlAffine> NormalCoordinates<'a, Sys> {
    /// The coordinates for relative degrees `degrees` (Σ rᵢ ≤ n) and the states `complement`
    /// (n − Σ rᵢ distinct state indices).
    pub fn new(system: &'a Sys, degrees: &[usize], complement: &[usize]) -> Result<Self> {
        let s = system.signature();
        let n = s.n();
        if degrees.len() != s.p() {
            return Err(LieError::DimensionMismatch {
                what: "relative degrees",
                expected: s.p(),
                found: degrees.len(),
            }
            .into());
        }
        let total: usize = degrees.iter().sum();
        if let Some(i) = degrees.iter().position(|&r| r == 0) {
            return Err(AnalysisError::NoRelativeDegree {
                output: i,
                name: s.outputs()[i].clone(),
            });
        }
        if total > n || complement.len() != n - total {
            return Err(AnalysisError::ComplementCount {
                expected: n.saturating_sub(total),
                found: complement.len(),
            });
        }
        for (k, &c) in complement.iter().enumerate() {
            if c >= n || complement[..k].contains(&c) {
                return Err(LieError::IndexOutOfRange {
                    what: "complementary state (distinct, below n)",
                    index: c,
                    count: n,
                }
                .into());
            }
        }
        Ok(Self {
            system,
            degrees: degrees.to_vec(),
            complement: complement.to_vec(),
        })
    }

    /// The relative degrees.
    pub fn relative_degree(&self) -> &[usize] {
        &self.degrees
    }

    /// The complementary states.
    pub fn complement(&self) -> &[usize] {
        &self.complement
    }

    /// Σ rᵢ, the number of linearizing coordinates ξ.
    pub fn linear_dim(&self) -> usize {
        self.degrees.iter().sum()
    }
}

impl<Sys: ControlAffine> SmoothMap for NormalCoordinates<'_, Sys> {
    fn dim_in(&self) -> usize {
        self.system.signature().n()
    }
    fn dim_out(&self) -> usize {
        self.system.signature().n()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let p = self.degrees.len();
        let r_max = self.degrees.iter().copied().max().unwrap_or(1);
        let series = lieflow_core::taylor::lie_series(
            &Drift(self.system),
            &Output(self.system),
            x,
            r_max - 1,
        );
        let mut at = 0;
        for (i, &r) in self.degrees.iter().enumerate() {
            for k in 0..r {
                out[at] = series[k * p + i];
                at += 1;
            }
        }
        for &c in &self.complement {
            out[at] = x[c];
            at += 1;
        }
    }
}

/// The normal-form coordinates decided over samples: is T a local diffeomorphism?
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NormalFormReport {
    /// The relative degrees.
    pub relative_degree: Vec<usize>,
    /// The names of the complementary states η.
    pub complement: Vec<String>,
    /// The generic rank of ∂T/∂x.
    pub jacobian_rank: usize,
    /// rank ∂T/∂x = n at generic points.
    pub local_diffeomorphism: bool,
    /// Samples where ∂T/∂x loses rank (value: the rank there).
    pub singular_samples: Vec<SingularSample>,
    /// dim of the zero dynamics, n − Σ rᵢ.
    pub zero_dynamics_dim: usize,
    /// Samples drawn.
    pub samples: usize,
    /// Samples skipped.
    pub skipped: usize,
    /// The settings the verdict was decided with (samples, seed, tolerances).
    pub config: AnalysisConfig,
}

/// The rank of ∂T/∂x over the samples.
pub fn normal_form_report<Sys: ControlAffine>(
    coordinates: &NormalCoordinates<'_, Sys>,
    config: &AnalysisConfig,
) -> Result<NormalFormReport> {
    let system = coordinates.system;
    let s = system.signature();
    let n = s.n();
    let evaluated = over_samples(system, config, |x| {
        let jac = jacobian(coordinates, x)?;
        // The rows of ∂T/∂x are covectors: rank them as vectors, in the units of the states.
        let scales = s.domain().scales();
        let covectors = DMatrix::from_fn(n, n, |l, i| jac[(i, l)] * scales[l]);
        numerical_rank(&covectors, &vec![1.0; n], config.rank_policy())
    })?;
    let ranks: Vec<usize> = evaluated.values.iter().map(|(_, _, r)| r.rank).collect();
    let jacobian_rank = majority(&ranks);
    let singular_samples = evaluated
        .values
        .iter()
        .filter(|(_, _, r)| r.rank < jacobian_rank)
        .map(|(index, x, r)| SingularSample {
            index: *index,
            point: x.clone(),
            value: r.rank as f64,
        })
        .collect();
    Ok(NormalFormReport {
        relative_degree: coordinates.degrees.clone(),
        complement: coordinates
            .complement
            .iter()
            .map(|&c| s.states()[c].clone())
            .collect(),
        jacobian_rank,
        local_diffeomorphism: jacobian_rank == n,
        singular_samples,
        zero_dynamics_dim: n - coordinates.linear_dim(),
        samples: evaluated.total,
        skipped: evaluated.skipped,
        config: *config,
    })
}

/// Normal-form coordinates with the complement chosen automatically: states are added in
/// order whenever they raise the generic rank of ∂T/∂x, until it is n.
pub fn automatic_normal_coordinates<'a, Sys: ControlAffine>(
    system: &'a Sys,
    degrees: &[usize],
    config: &AnalysisConfig,
) -> Result<(NormalCoordinates<'a, Sys>, NormalFormReport)> {
    let s = system.signature();
    let n = s.n();
    let total: usize = degrees.iter().sum();
    let r_max = degrees.iter().copied().max().unwrap_or(1);
    let series = LieSeries::new(Drift(system), Output(system), r_max.saturating_sub(1))?;
    let scales = s.domain().scales();
    let p = s.p();
    // Gradients of ξ at every sample, as columns in state units.
    let evaluated = over_samples(system, config, |x| {
        let jac = jacobian(&series, x)?;
        let mut rows = Vec::with_capacity(total);
        for (i, &r) in degrees.iter().enumerate() {
            for k in 0..r {
                rows.push(k * p + i);
            }
        }
        Ok(DMatrix::from_fn(n, rows.len(), |l, c| {
            jac[(rows[c], l)] * scales[l]
        }))
    })?;
    let mut complement = Vec::new();
    let mut current: Vec<DMatrix<f64>> =
        evaluated.values.iter().map(|(_, _, m)| m.clone()).collect();
    let mut rank = generic_rank(&current, config)?;
    for l in 0..n {
        if complement.len() + total >= n {
            break;
        }
        let trial: Vec<DMatrix<f64>> = current
            .iter()
            .map(|m| {
                let c = m.ncols();
                let mut t = m.clone().insert_column(c, 0.0);
                t[(l, c)] = 1.0;
                t
            })
            .collect();
        let trial_rank = generic_rank(&trial, config)?;
        if trial_rank > rank {
            complement.push(l);
            current = trial;
            rank = trial_rank;
        }
    }
    let coordinates = NormalCoordinates::new(system, degrees, &complement)?;
    let report = normal_form_report(&coordinates, config)?;
    Ok((coordinates, report))
}

fn generic_rank(spans: &[DMatrix<f64>], config: &AnalysisConfig) -> Result<usize> {
    let ranks = spans
        .iter()
        .map(|m| Ok(numerical_rank(m, &vec![1.0; m.nrows()], config.rank_policy())?.rank))
        .collect::<Result<Vec<usize>>>()?;
    Ok(majority(&ranks))
}

/// The internal dynamics η̇ and the zero dynamics of a square system under its decoupling
/// feedback u = A⁻¹(v − b): with ξ̇ linear (yᵢ^(rᵢ) = vᵢ), what remains is
///
/// ```text
/// η̇ = ∂η/∂x · (f̃(x) + g̃(x) v)      (internal dynamics, x = T⁻¹(ξ, η)),
/// η̇ = ∂η/∂x · f̃(x)  on ξ = 0, v = 0   (zero dynamics, Isidori 1995 §4.3),
/// ```
///
/// with f̃ = f − g A⁻¹ b and g̃ = g A⁻¹ the closed loop of [`StaticDecoupling`]. Since η is a
/// set of states, ∂η/∂x · v picks their components.
#[derive(Debug, Clone)]
pub struct InternalDynamics<'a, Sys> {
    coordinates: NormalCoordinates<'a, Sys>,
    closed_loop: StaticDecoupling<'a, Sys>,
}

impl<'a, Sys: ControlAffine> InternalDynamics<'a, Sys> {
    /// The internal dynamics for the given normal-form coordinates.
    pub fn new(coordinates: NormalCoordinates<'a, Sys>) -> Result<Self> {
        let closed_loop = StaticDecoupling::new(coordinates.system, &coordinates.degrees)?;
        Ok(Self {
            coordinates,
            closed_loop,
        })
    }

    /// η̇ at the state x with the new input v.
    pub fn at_state(&self, x: &[f64], v: &[f64]) -> Result<Vec<f64>> {
        let s = self.closed_loop.signature();
        let (n, m) = (s.n(), s.m());
        if v.len() != m {
            return Err(LieError::DimensionMismatch {
                what: "new input v",
                expected: m,
                found: v.len(),
            }
            .into());
        }
        let f = eval_at(&Drift(&self.closed_loop), x)?;
        let mut g = vec![0.0; n * m];
        self.closed_loop.input_fields(x, &mut g);
        if g.iter().any(|c| !c.is_finite()) {
            return Err(LieError::NonFinite {
                quantity: "decoupled input fields",
                point: x.to_vec(),
            }
            .into());
        }
        Ok(self
            .coordinates
            .complement
            .iter()
            .map(|&c| f[c] + (0..m).map(|j| g[j * n + c] * v[j]).sum::<f64>())
            .collect())
    }

    /// The state x = T⁻¹(z) near `guess`, by Newton's method on T(x) = z.
    pub fn state_of(&self, z: &[f64], guess: &[f64]) -> Result<Vec<f64>> {
        let n = self.coordinates.dim_in();
        if z.len() != n {
            return Err(LieError::DimensionMismatch {
                what: "normal-form coordinates",
                expected: n,
                found: z.len(),
            }
            .into());
        }
        let target = DVector::from_column_slice(z);
        let mut x = DVector::from_column_slice(guess);
        let scale = 1.0 + target.amax();
        for _ in 0..NEWTON_ITERATIONS {
            let residual = DVector::from_vec(eval_at(&self.coordinates, x.as_slice())?) - &target;
            if residual.amax() <= 1e-13 * scale {
                return Ok(x.as_slice().to_vec());
            }
            let jac = jacobian(&self.coordinates, x.as_slice())?;
            let step = jac
                .lu()
                .solve(&residual)
                .ok_or(AnalysisError::NotADiffeomorphism {
                    rank: n.saturating_sub(1),
                    n,
                })?;
            x -= step;
        }
        let residual = DVector::from_vec(eval_at(&self.coordinates, x.as_slice())?) - &target;
        Err(AnalysisError::NoConvergence {
            iterations: NEWTON_ITERATIONS,
            residual: residual.amax(),
        })
    }

    /// The zero dynamics at η: η̇ = ∂η/∂x · f̃(x*) with x* = T⁻¹(0, η) found from `guess`.
    pub fn zero_dynamics(&self, eta: &[f64], guess: &[f64]) -> Result<Vec<f64>> {
        let total = self.coordinates.linear_dim();
        let mut z = vec![0.0; total];
        z.extend_from_slice(eta);
        let x = self.state_of(&z, guess)?;
        self.at_state(&x, &vec![0.0; self.closed_loop.signature().m()])
    }

    /// The normal-form coordinates.
    pub fn coordinates(&self) -> &NormalCoordinates<'a, Sys> {
        &self.coordinates
    }
}

/// Newton iterations of [`InternalDynamics::state_of`].
const NEWTON_ITERATIONS: usize = 50;

impl fmt::Display for NormalFormReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "normal form: relative degrees {:?}, complementary coordinates ({}), rank ∂T/∂x = {} ({}), zero dynamics of dimension {}",
            self.relative_degree,
            self.complement.join(", "),
            self.jacobian_rank,
            if self.local_diffeomorphism {
                "a local diffeomorphism"
            } else {
                "NOT a diffeomorphism"
            },
            self.zero_dynamics_dim
        )?;
        writeln!(
            f,
            "  rank drops at {} of {} samples ({} skipped)",
            self.singular_samples.len(),
            self.samples,
            self.skipped
        )
    }
}
