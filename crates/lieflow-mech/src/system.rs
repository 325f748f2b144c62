//! A mechanical system with Pfaffian constraints, stated as generic functions.

use lieflow_core::{Domain, Scalar};

use crate::{MechError, Result};

/// The names and sizes of a mechanical system: n generalized coordinates q, m inputs τ,
/// k constraint rows, and the box of configurations on which generic checks sample.
#[derive(Debug, Clone, PartialEq)]
pub struct MechSignature {
    name: String,
    coordinates: Vec<String>,
    inputs: Vec<String>,
    constraints: usize,
    configurations: Domain,
}

impl MechSignature {
    /// A signature with distinct coordinate and input names, `constraints < n` rows and a box
    /// with one side per coordinate.
    pub fn new(
        name: impl Into<String>,
        coordinates: &[&str],
        inputs: &[&str],
        constraints: usize,
        configurations: Domain,
    ) -> Result<Self> {
        let owned = |v: &[&str]| v.iter().map(|s| (*s).to_string()).collect::<Vec<_>>();
        Self::from_names(
            name,
            owned(coordinates),
            owned(inputs),
            constraints,
            configurations,
        )
    }

    /// As [`MechSignature::new`], from owned names.
    pub fn from_names(
        name: impl Into<String>,
        coordinates: Vec<String>,
        inputs: Vec<String>,
        constraints: usize,
        configurations: Domain,
    ) -> Result<Self> {
        for (what, names) in [("coordinate", &coordinates), ("input", &inputs)] {
            for (i, a) in names.iter().enumerate() {
                if names[..i].contains(a) {
                    return Err(MechError::InvalidIndex {
                        what,
                        index: i,
                        count: names.len(),
                    });
                }
            }
        }
        let n = coordinates.len();
        if n == 0 {
            return Err(MechError::DimensionMismatch {
                what: "generalized coordinates (at least one)",
                expected: 1,
                found: 0,
            });
        }
        if constraints >= n {
            return Err(MechError::DimensionMismatch {
                what: "constraint rows (fewer than the coordinates)",
                expected: n - 1,
                found: constraints,
            });
        }
        if configurations.dim() != n {
            return Err(MechError::DimensionMismatch {
                what: "configuration box",
                expected: n,
                found: configurations.dim(),
            });
        }
        Ok(Self {
            name: name.into(),
            coordinates,
            inputs,
            constraints,
            configurations,
        })
    }

    /// The system's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// n, the number of generalized coordinates.
    pub fn n(&self) -> usize {
        self.coordinates.len()
    }
    /// m, the number of inputs.
    pub fn m(&self) -> usize {
        self.inputs.len()
    }
    /// k, the number of constraint rows of A(q).
    pub fn k(&self) -> usize {
        self.constraints
    }
    /// The coordinate names.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }
    /// The input names.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// The box of configurations q sampled by generic checks.
    pub fn configurations(&self) -> &Domain {
        &self.configurations
    }
}

/// A mechanical system with Pfaffian constraints, whose equations of motion are the
/// Lagrange equations
///
/// ```text
/// d/dt ∂K/∂q̇ − ∂K/∂q + ∂P/∂q = Q(q, q̇) + E(q) τ − A(q)ᵀ λ,     A(q) q̇ = 0,
/// ```
///
/// with kinetic energy K(q, q̇), potential P(q), generalized forces Q (friction, springs
/// not in P), input matrix E (n × m) and constraint matrix A (k × n). Every function is
/// generic over the [`Scalar`], so the pipeline differentiates them exactly (M = ∂²K/∂q̇²
/// by hyper-dual numbers, V by hyper-duals and duals); nothing is written by hand.
///
/// The methods may assume slices of the right length: `q`, `q_dot` of length n, `e` of
/// length n·m, `a` of length k·n, `forces` of length n.
pub trait MechanicalSystem {
    /// Names, sizes and the configuration box.
    fn signature(&self) -> &MechSignature;

    /// The kinetic energy K(q, q̇) (quadratic in q̇ for a mechanical system; the pipeline
    /// uses only its derivatives).
    fn kinetic_energy<S: Scalar>(&self, q: &[S], q_dot: &[S]) -> S;

    /// The potential energy P(q); zero unless overridden.
    fn potential_energy<S: Scalar>(&self, _q: &[S]) -> S {
        S::zero()
    }

    /// Generalized forces Q(q, q̇) not derived from P and not inputs; zero unless overridden.
    fn generalized_forces<S: Scalar>(&self, _q: &[S], _q_dot: &[S], forces: &mut [S]) {
        forces.fill(S::zero());
    }

    /// The input matrix E(q), column-major: `e[j * n + i]` is the force on coordinate i of a
    /// unit input j.
    fn input_matrix<S: Scalar>(&self, q: &[S], e: &mut [S]);

    /// The constraint matrix A(q), row-major: `a[r * n + i]` multiplies q̇ᵢ in constraint r.
    /// Systems with k = 0 rows, or that state only a basis, need not override it.
    fn constraint_matrix<S: Scalar>(&self, _q: &[S], a: &mut [S]) {
        a.fill(S::zero());
    }

    /// Whether [`MechanicalSystem::constraint_matrix`] states A(q) (the default). A system that
    /// states its admissible velocities only through a basis S(q) (a
    /// [`NullSpaceBasis`](crate::NullSpaceBasis) of its own, with k = n − columns) returns
    /// false: then A is neither checked nor used, and there are no multipliers.
    fn states_constraints(&self) -> bool {
        true
    }
}

impl<T: MechanicalSystem + ?Sized> MechanicalSystem for &T {
    fn signature(&self) -> &MechSignature {
        (**self).signature()
    }
    fn kinetic_energy<S: Scalar>(&self, q: &[S], q_dot: &[S]) -> S {
        (**self).kinetic_energy(q, q_dot)
    }
    fn potential_energy<S: Scalar>(&self, q: &[S]) -> S {
        (**self).potential_energy(q)
    }
    fn generalized_forces<S: Scalar>(&self, q: &[S], q_dot: &[S], forces: &mut [S]) {
        (**self).generalized_forces(q, q_dot, forces);
    }
    fn input_matrix<S: Scalar>(&self, q: &[S], e: &mut [S]) {
        (**self).input_matrix(q, e);
    }
    fn constraint_matrix<S: Scalar>(&self, q: &[S], a: &mut [S]) {
        (**self).constraint_matrix(q, a);
    }
    fn states_constraints(&self) -> bool {
        (**self).states_constraints()
    }
}
