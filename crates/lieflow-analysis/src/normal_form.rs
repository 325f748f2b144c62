//! The normal form: coordinates z = (ξ, η) with ξ = (hᵢ, L_f hᵢ, …, L_f^(rᵢ−1) hᵢ) and
//! complementary coordinates η, the internal dynamics and the zero dynamics.

use std::fmt;

use lieflow_core::{
    ControlAffine, LieError, Scalar, Signature, SmoothMap, System, majority, numerical_rank,
};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::feedback::lie_chain;
use crate::samples::{SingularSample, over_samples};
use crate::{AnalysisConfig, AnalysisError, Result, StaticDecoupling};

/// The map T(x) = (ξ(x), η(x)): for each output i the rᵢ coordinates hᵢ, L_f hᵢ, …,
/// L_f^(rᵢ−1) hᵢ, then the complementary coordinates η = (x_c₁, …, x_c_(n−Σr)) chosen among
/// the states (Isidori 1995, Prop. 5.1.2). T is built as nodes of the system's graph: the
/// system with output z = T(x) ([`NormalCoordinates::map`]) is a runtime system like any
/// other, and T is a [`SmoothMap`] through it.
#[derive(Debug, Clone)]
pub struct NormalCoordinates {
    system: System,
    map: System,
    degrees: Vec<usize>,
    complement: Vec<usize>,
}

impl NormalCoordinates {
    /// The coordinates for relative degrees `degrees` (Σ rᵢ ≤ n) and the states `complement`
    /// (n − Σ rᵢ distinct state indices).
    pub fn new(
        system: &impl ControlAffine,
        degrees: &[usize],
        complement: &[usize],
    ) -> Result<Self> {
        Self::of(System::of(system)?.into_owned(), degrees, complement)
    }

    /// [`NormalCoordinates::new`] on the runtime form.
    fn of(system: System, degrees: &[usize], complement: &[usize]) -> Result<Self> {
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
        let names: Vec<String> = (1..=n).map(|k| format!("z{k}")).collect();
        let signature = Signature::from_names(
            format!("{}_normal_coordinates", s.name()),
            s.states().to_vec(),
            s.inputs().to_vec(),
            names,
            s.domain().clone(),
        )?;
        let (map, ()) = system.compose(signature, n, |b, sys| {
            let (f, h) = (sys.drift_nodes(), sys.output_nodes());
            let mut z = Vec::with_capacity(n);
            for (&hi, &r) in h.iter().zip(degrees) {
                z.extend_from_slice(&lie_chain(b, f, hi, r - 1)?);
            }
            z.extend(complement.iter().map(|&c| b.input(c)));
            Ok((f.to_vec(), sys.input_nodes().to_vec(), z, ()))
        })?;
        Ok(Self {
            system,
            map,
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

    /// The system whose coordinates these are.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// The system with the output z = T(x) (same f and g).
    pub fn map(&self) -> &System {
        &self.map
    }

    /// z = T(x), checked finite.
    pub fn at(&self, x: &[f64]) -> std::result::Result<Vec<f64>, LieError> {
        Ok(self.map.fields_at(x)?.2)
    }

    /// ∂T/∂x at x: the rows ∂(L_f^k hᵢ)/∂x by Taylor propagation with one tangent per state
    /// ([`System::lie_gradients`]), then the unit rows of η.
    pub fn jacobian_at(&self, x: &[f64]) -> std::result::Result<DMatrix<f64>, LieError> {
        let n = self.system.signature().n();
        let r_max = self.degrees.iter().copied().max().unwrap_or(0);
        let all: Vec<usize> = (0..n).collect();
        let gradients = self.system.lie_gradients(x, r_max, &all)?;
        let mut jac = DMatrix::zeros(n, n);
        let mut row = 0;
        for (i, &r) in self.degrees.iter().enumerate() {
            for gradient in &gradients[..r] {
                jac.row_mut(row).copy_from(&gradient.row(i));
                row += 1;
            }
        }
        for &c in &self.complement {
            jac[(row, c)] = 1.0;
            row += 1;
        }
        Ok(jac)
    }
}

impl SmoothMap for NormalCoordinates {
    fn dim_in(&self) -> usize {
        self.system.signature().n()
    }
    fn dim_out(&self) -> usize {
        self.system.signature().n()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        self.map.output(x, out);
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
pub fn normal_form_report(
    coordinates: &NormalCoordinates,
    config: &AnalysisConfig,
) -> Result<NormalFormReport> {
    let system = &coordinates.system;
    let s = system.signature();
    let n = s.n();
    let evaluated = over_samples(system, config, |x| {
        let jac = coordinates.jacobian_at(x)?;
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
pub fn automatic_normal_coordinates(
    system: &impl ControlAffine,
    degrees: &[usize],
    config: &AnalysisConfig,
) -> Result<(NormalCoordinates, NormalFormReport)> {
    let system = System::of(system)?.into_owned();
    let s = system.signature();
    let n = s.n();
    let total: usize = degrees.iter().sum();
    let r_max = degrees.iter().copied().max().unwrap_or(1);
    let scales = s.domain().scales();
    let all: Vec<usize> = (0..n).collect();
    // Gradients of ξ at every sample, as columns in state units.
    let evaluated = over_samples(&system, config, |x| {
        let gradients = system.lie_gradients(x, r_max, &all)?;
        let mut rows = Vec::with_capacity(total);
        for (i, &r) in degrees.iter().enumerate() {
            for gradient in &gradients[..r] {
                rows.push(gradient.row(i).clone_owned());
            }
        }
        Ok(DMatrix::from_fn(n, rows.len(), |l, c| {
            rows[c][l] * scales[l]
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
    let coordinates = NormalCoordinates::of(system, degrees, &complement)?;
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
pub struct InternalDynamics {
    coordinates: NormalCoordinates,
    closed_loop: StaticDecoupling,
}

impl InternalDynamics {
    /// The internal dynamics for the given normal-form coordinates.
    pub fn new(coordinates: NormalCoordinates) -> Result<Self> {
        let closed_loop = StaticDecoupling::new(&coordinates.system, &coordinates.degrees)?;
        Ok(Self {
            coordinates,
            closed_loop,
        })
    }

    /// η̇ at the state x with the new input v.
    pub fn at_state(&self, x: &[f64], v: &[f64]) -> Result<Vec<f64>> {
        let m = self.closed_loop.signature().m();
        if v.len() != m {
            return Err(LieError::DimensionMismatch {
                what: "new input v",
                expected: m,
                found: v.len(),
            }
            .into());
        }
        let (f, g, _) = self.closed_loop.system().fields_at(x)?;
        Ok(self
            .coordinates
            .complement
            .iter()
            .map(|&c| f[c] + (0..m).map(|j| g[(c, j)] * v[j]).sum::<f64>())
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
            let residual = DVector::from_vec(self.coordinates.at(x.as_slice())?) - &target;
            if residual.amax() <= 1e-13 * scale {
                return Ok(x.as_slice().to_vec());
            }
            let jac = self.coordinates.jacobian_at(x.as_slice())?;
            let step = jac
                .lu()
                .solve(&residual)
                .ok_or(AnalysisError::NotADiffeomorphism {
                    rank: n.saturating_sub(1),
                    n,
                })?;
            x -= step;
        }
        let residual = DVector::from_vec(self.coordinates.at(x.as_slice())?) - &target;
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
    pub fn coordinates(&self) -> &NormalCoordinates {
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
