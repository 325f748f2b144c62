//! The reduced dynamics SᵀMSη̇ + SᵀMṠη + SᵀV = SᵀEτ and the state-space form (28).

use lieflow_core::{ControlAffine, Domain, Scalar, Signature};
use nalgebra::{DMatrix, DVector};
use num_dual::linalg::LU;

use crate::basis::{basis_matrix, basis_rate, checked_basis};
use crate::bias::bias_forces;
use crate::inertia::mass_matrix_at;
use crate::linalg::{check_finite, check_point, check_tolerance, conditioning, input_matrix};
use crate::{DEFAULT_SINGULAR_RTOL, MechError, MechanicalSystem, NullSpaceBasis, Result};

/// The terms of the reduced dynamics at one point, generic over the scalar.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedTerms<S: Scalar> {
    /// S(q), n × r.
    pub basis: DMatrix<S>,
    /// q̇ = S(q) η.
    pub q_dot: DVector<S>,
    /// M(q) = ∂²K/∂q̇², n × n.
    pub mass: DMatrix<S>,
    /// V(q, q̇).
    pub bias: DVector<S>,
    /// Ṡ(q) η.
    pub basis_rate: DVector<S>,
    /// E(q), n × m.
    pub inputs: DMatrix<S>,
    /// SᵀMS, r × r.
    pub reduced_inertia: DMatrix<S>,
    /// SᵀMṠη + SᵀV.
    pub reduced_bias: DVector<S>,
    /// SᵀE, r × m.
    pub reduced_inputs: DMatrix<S>,
}

/// A constrained mechanical system in the state-space form (28) of Yun & Yamamoto, for any
/// [`MechanicalSystem`] and [`NullSpaceBasis`]:
///
/// ```text
/// x = (q, η),   q̇ = S(q) η,
/// SᵀMS η̇ + SᵀMṠη + SᵀV = SᵀE τ        (the Lagrange equations times Sᵀ: SᵀAᵀ = 0),
/// f(x) = (S η, −(SᵀMS)⁻¹ (SᵀMṠη + SᵀV)),   g(x) = (0, (SᵀMS)⁻¹ SᵀE),
/// ```
///
/// with M = ∂²K/∂q̇² and V from [`bias_forces`](crate::bias_forces), both at q̇ = S η, and
/// Ṡη from [`basis_rate`]. It is a [`ControlAffine`] system generic over the scalar, so the
/// engine differentiates through M, V and S (nested duals, Taylor jets). The output is the
/// configuration, y = q.
///
/// Where SᵀMS or the block A_D of a computed basis is singular the fields evaluate to NaN
/// (the engine reports the point); [`ConstrainedDynamics::terms_at`] says which matrix failed.
#[derive(Debug, Clone)]
pub struct ConstrainedDynamics<Sys, B> {
    system: Sys,
    basis: B,
    signature: Signature,
    tol: f64,
}

impl<Sys: MechanicalSystem, B: NullSpaceBasis<Sys>> ConstrainedDynamics<Sys, B> {
    /// The state-space form of `system` with speeds η defined by `basis`, sampled over the
    /// configuration box times `speeds` (one side per speed; the speeds are named
    /// `eta1`, `eta2`, …).
    pub fn new(system: Sys, basis: B, speeds: &Domain) -> Result<Self> {
        let sig = system.signature();
        let (n, k) = (sig.n(), sig.k());
        let r = basis.columns(&system);
        if r + k != n {
            return Err(MechError::DimensionMismatch {
                what: "basis columns (n − k)",
                expected: n - k,
                found: r,
            });
        }
        if speeds.dim() != r {
            return Err(MechError::DimensionMismatch {
                what: "speed box",
                expected: r,
                found: speeds.dim(),
            });
        }
        let conf = sig.configurations();
        let domain = Domain::new(
            conf.lo().iter().chain(speeds.lo()).copied().collect(),
            conf.hi().iter().chain(speeds.hi()).copied().collect(),
        )?;
        let mut states = sig.coordinates().to_vec();
        states.extend((1..=r).map(|j| format!("eta{j}")));
        let signature = Signature::from_names(
            sig.name(),
            states,
            sig.inputs().to_vec(),
            sig.coordinates().to_vec(),
            domain,
        )?;
        Ok(Self {
            system,
            basis,
            signature,
            tol: DEFAULT_SINGULAR_RTOL,
        })
    }

    /// The same system with another relative tolerance for the singular-matrix decisions of
    /// the checked evaluations (default [`DEFAULT_SINGULAR_RTOL`]).
    pub fn with_tolerance(self, tol: f64) -> Result<Self> {
        check_tolerance(tol)?;
        Ok(Self { tol, ..self })
    }

    /// The mechanical system.
    pub fn system(&self) -> &Sys {
        &self.system
    }

    /// The null-space basis.
    pub fn basis(&self) -> &B {
        &self.basis
    }

    /// r = n − k, the number of speeds.
    pub fn speeds(&self) -> usize {
        self.basis.columns(&self.system)
    }

    /// The relative tolerance of the checked evaluations.
    pub fn tolerance(&self) -> f64 {
        self.tol
    }

    /// S, q̇, M, V, Ṡη, E, SᵀMS, SᵀMṠη + SᵀV and SᵀE at x = (q, η), generic.
    pub fn terms<S: Scalar>(&self, x: &[S]) -> ReducedTerms<S> {
        let n = self.system.signature().n();
        let (q, eta) = x.split_at(n);
        let s = basis_matrix(&self.system, &self.basis, q);
        let q_dot = &s * DVector::from_column_slice(eta);
        let mass = mass_matrix_at(&self.system, q, q_dot.as_slice());
        let bias = bias_forces(&self.system, q, q_dot.as_slice());
        let rate = basis_rate(&self.system, &self.basis, q, eta);
        let inputs = input_matrix(&self.system, q);
        let st = s.transpose();
        let reduced_inertia = &st * &mass * &s;
        let reduced_bias = &st * (&mass * &rate + &bias);
        let reduced_inputs = &st * &inputs;
        ReducedTerms {
            basis: s,
            q_dot,
            mass,
            bias,
            basis_rate: rate,
            inputs,
            reduced_inertia,
            reduced_bias,
            reduced_inputs,
        }
    }

    /// The terms at a plain point, checked: x has n + r finite components, S is a valid
    /// basis at q ([`checked_basis`]), every term is finite, and SᵀMS is regular
    /// (σ_min/σ_max ≥ tolerance), else the typed error.
    pub fn terms_at(&self, x: &[f64]) -> Result<ReducedTerms<f64>> {
        let n = self.system.signature().n();
        check_point(x, self.signature.n(), "state (q, η)")?;
        checked_basis(&self.system, &self.basis, &x[..n], self.tol)?;
        let t = self.terms(x);
        for (what, values) in [
            ("mass matrix", t.mass.as_slice()),
            ("bias forces V", t.bias.as_slice()),
            ("basis rate Ṡη", t.basis_rate.as_slice()),
            ("input matrix", t.inputs.as_slice()),
        ] {
            check_finite(values, what, x)?;
        }
        let ratio = conditioning(&t.reduced_inertia);
        if ratio < self.tol {
            return Err(MechError::SingularReducedInertia {
                ratio,
                tol: self.tol,
                point: x.to_vec(),
            });
        }
        Ok(t)
    }

    /// η̇ = (SᵀMS)⁻¹ (SᵀE τ − SᵀMṠη − SᵀV) at x = (q, η) under the inputs τ, checked.
    pub fn speed_rates_at(&self, x: &[f64], tau: &[f64]) -> Result<DVector<f64>> {
        let t = self.terms_at(x)?;
        let m = self.system.signature().m();
        check_point(tau, m, "inputs τ")?;
        let rhs = &t.reduced_inputs * DVector::from_column_slice(tau) - &t.reduced_bias;
        let lu = LU::new(t.reduced_inertia).map_err(|_| MechError::SingularReducedInertia {
            ratio: 0.0,
            tol: self.tol,
            point: x.to_vec(),
        })?;
        Ok(lu.solve(&rhs))
    }

    /// (SᵀMS)⁻¹ and the terms, or `None` where SᵀMS is exactly singular.
    fn solved<S: Scalar>(&self, x: &[S]) -> Option<(ReducedTerms<S>, DMatrix<S>)> {
        let t = self.terms(x);
        let inverse = LU::new(t.reduced_inertia.clone()).ok()?.inverse();
        Some((t, inverse))
    }
}

impl<Sys: MechanicalSystem, B: NullSpaceBasis<Sys>> ControlAffine for ConstrainedDynamics<Sys, B> {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let n = self.system.signature().n();
        let Some((t, inverse)) = self.solved(x) else {
            return f.fill(S::from(f64::NAN));
        };
        let eta_dot = -(inverse * &t.reduced_bias);
        f[..n].copy_from_slice(t.q_dot.as_slice());
        f[n..].copy_from_slice(eta_dot.as_slice());
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let (n, m) = (self.system.signature().n(), self.system.signature().m());
        let dim = self.signature.n();
        let Some((t, inverse)) = self.solved(x) else {
            return g.fill(S::from(f64::NAN));
        };
        let gain = inverse * &t.reduced_inputs;
        g.fill(S::zero());
        for j in 0..m {
            for i in 0..gain.nrows() {
                g[j * dim + n + i] = gain[(i, j)];
            }
        }
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        let n = self.system.signature().n();
        y.copy_from_slice(&x[..n]);
    }
}
