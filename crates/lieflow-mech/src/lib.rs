//! # lieflow-mech: constrained Lagrangian mechanics by automatic differentiation
//!
//! State a mechanical system once — coordinates $q \in \mathbb{R}^n$, a kinetic energy
//! $K(q, \dot q)$, optionally a potential $P(q)$ and generalized forces $Q(q, \dot q)$, an input
//! matrix $E(q)$ and Pfaffian constraints $A(q) \dot q = 0$ — as Rust functions generic over the
//! [`Scalar`](lieflow_core::Scalar) ([`MechanicalSystem`]). The pipeline derives, exactly and
//! without a computer-algebra system:
//!
//! 1. $M(q) = \partial^2 K / \partial \dot q^2$ by hyper-dual numbers ([`mass_matrix`]) and
//!    $V(q, \dot q) = \frac{\partial^2 K}{\partial \dot q \partial q} \dot q - \frac{\partial K}{\partial q} + \frac{\partial P}{\partial q} - Q$
//!    ([`bias_forces`]), so that the Lagrange equations read
//!    $M \ddot q + V = E \tau - A^\top \lambda$;
//! 2. a basis $S(q)$ of the null space of $A(q)$ ([`ConstraintNullSpace`], smooth wherever the
//!    block of the dependent velocities is regular; [`basis_report`] lists where it fails), or
//!    the user's own ([`NullSpaceBasis`]);
//! 3. the classification of the constraints by the involutive closure $\Delta^\ast$ of
//!    $\operatorname{span} S$ ([`classify_constraints`]: $k_h = n - \dim \Delta^\ast$ are holonomic,
//!    with the combination of the rows and whether it is linear), and the elimination of linear
//!    holonomic ones ([`HolonomicLeaf`]);
//! 4. the reduced dynamics $S^\top M S \dot\eta + S^\top M \dot S \eta + S^\top V = S^\top E \tau$ and
//!    the state-space form $\dot x = f(x) + g(x) \tau$ with $x = (q, \eta)$
//!    ([`ConstrainedDynamics`], a [`ControlAffine`](lieflow_core::ControlAffine) system the
//!    engine differentiates);
//! 5. the computed-torque feedback
//!    $\tau = (S^\top E)^{-1} (S^\top M \dot S \eta + S^\top V + S^\top M S \mu)$ and its closed loop
//!    $\dot x = (S \eta, \mu)$ ([`ComputedTorque`]);
//! 6. the Lagrange multipliers on demand ([`constraint_forces`]).
//!
//! ```
//! use lieflow_core::{Domain, Scalar};
//! use lieflow_mech::{ConstrainedDynamics, ConstraintNullSpace, MechSignature, MechanicalSystem};
//!
//! /// A vertical rolling disk (Bloch, *Nonholonomic Mechanics*, §1.4): q = (x, y, θ, φ).
//! struct Disk(MechSignature);
//! impl MechanicalSystem for Disk {
//!     fn signature(&self) -> &MechSignature { &self.0 }
//!     fn kinetic_energy<S: Scalar>(&self, _q: &[S], v: &[S]) -> S {
//!         (v[0] * v[0] + v[1] * v[1]) * 0.5 + v[2] * v[2] * 0.25 + v[3] * v[3] * 0.125
//!     }
//!     fn input_matrix<S: Scalar>(&self, _q: &[S], e: &mut [S]) {
//!         e.fill(S::zero());
//!         e[2] = S::one(); // τ₁ drives θ
//!         e[4 + 3] = S::one(); // τ₂ drives φ
//!     }
//!     fn constraint_matrix<S: Scalar>(&self, q: &[S], a: &mut [S]) {
//!         let (s, c) = q[3].sin_cos();
//!         a.copy_from_slice(&[S::one(), S::zero(), -c, S::zero(), S::zero(), S::one(), -s, S::zero()]);
//!     }
//! }
//!
//! # fn main() -> lieflow_mech::Result<()> {
//! let disk = Disk(MechSignature::new("disk", &["x", "y", "theta", "phi"], &["tau1", "tau2"], 2,
//!                                    Domain::cube(4, 3.0)?)?);
//! let basis = ConstraintNullSpace::automatic(&disk)?; // η = (θ̇, φ̇)
//! assert_eq!(basis.independent(), &[2, 3]);
//! let dynamics = ConstrainedDynamics::new(disk, basis, &Domain::cube(2, 2.0)?)?;
//! // m = 1, R = 1, I = 1/2, J = 1/4: (I + mR²) θ̈ = τ₁, so θ̈ = τ₁ / 1.5.
//! let rates = dynamics.speed_rates_at(&[0.1, 0.2, 0.3, 0.4, 1.0, -1.0], &[1.5, 0.0])?;
//! assert!((rates[0] - 1.0).abs() < 1e-14 && rates[1].abs() < 1e-14);
//! # Ok(())
//! # }
//! ```
//!
//! Matrices are column-major where they are fields (S, E: `s[j * n + i]`) and row-major for
//! the constraint rows (`a[r * n + i]`).

mod basis;
mod bias;
mod classification;
mod computed_torque;
mod dynamics;
mod error;
mod inertia;
mod leaf;
mod linalg;
mod multipliers;
mod system;

pub use basis::{
    BasisFields, BasisReport, ConstraintNullSpace, DEFAULT_SINGULAR_RTOL, NullSpaceBasis,
    basis_matrix, basis_rate, basis_report, checked_basis,
};
pub use bias::bias_forces;
pub use classification::{ConstraintClassification, classify_constraints};
pub use computed_torque::ComputedTorque;
pub use dynamics::{ConstrainedDynamics, ReducedTerms};
pub use error::{MechError, Result};
pub use inertia::{mass_matrix, mass_matrix_at};
pub use leaf::HolonomicLeaf;
pub use multipliers::{ConstraintForces, constraint_forces};
pub use system::{MechSignature, MechanicalSystem};
