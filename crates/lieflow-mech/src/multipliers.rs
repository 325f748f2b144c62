//! The Lagrange multipliers λ: the constraint forces, on demand.

use nalgebra::DVector;

use crate::linalg::{check_point, constraint_matrix};
use crate::{ConstrainedDynamics, MechError, MechanicalSystem, NullSpaceBasis, Result};

/// The constraint forces at one point under given inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintForces {
    /// η̇ = (SᵀMS)⁻¹ (SᵀEτ − SᵀMṠη − SᵀV).
    pub speed_rates: DVector<f64>,
    /// q̈ = S η̇ + Ṡ η.
    pub accelerations: DVector<f64>,
    /// λ = (A Aᵀ)⁻¹ A (E τ − V − M q̈), k components.
    pub multipliers: DVector<f64>,
    /// ‖Eτ − V − Mq̈ − Aᵀλ‖ / (‖Eτ‖ + ‖V‖ + ‖Mq̈‖): how far the Lagrange equations (21) miss
    /// with this λ (round-off when the basis spans the null space of A).
    pub residual: f64,
}

/// The multipliers λ of M q̈ + V = E τ − Aᵀ λ at x = (q, η) under τ: with η̇ from the reduced
/// dynamics, Aᵀλ = Eτ − V − Mq̈ is the part of the forces the constraints absorb, so
/// λ = (A Aᵀ)⁻¹ A (Eτ − V − Mq̈) (A has full rank k, checked).
pub fn constraint_forces<Sys, B>(
    dynamics: &ConstrainedDynamics<Sys, B>,
    x: &[f64],
    tau: &[f64],
) -> Result<ConstraintForces>
where
    Sys: MechanicalSystem,
    B: NullSpaceBasis<Sys>,
{
    let system = dynamics.system();
    let n = system.signature().n();
    if system.signature().k() == 0 || !system.states_constraints() {
        return Err(MechError::NoConstraints);
    }
    let speed_rates = dynamics.speed_rates_at(x, tau)?;
    let t = dynamics.terms_at(x)?;
    check_point(tau, system.signature().m(), "inputs τ")?;
    let accelerations = &t.basis * &speed_rates + &t.basis_rate;
    let a = constraint_matrix(system, &x[..n]);
    let applied = &t.inputs * DVector::from_column_slice(tau);
    let inertial = &t.mass * &accelerations;
    let absorbed = &applied - &t.bias - &inertial;
    let gram = &a * a.transpose();
    let Some(gram_inv) = gram.try_inverse() else {
        return Err(MechError::DependentConstraints {
            rank: 0,
            rows: a.nrows(),
            point: x[..n].to_vec(),
        });
    };
    let multipliers = gram_inv * (&a * &absorbed);
    let scale = applied.norm() + t.bias.norm() + inertial.norm();
    let miss = (&absorbed - a.transpose() * &multipliers).norm();
    let residual = if scale > 0.0 { miss / scale } else { miss };
    Ok(ConstraintForces {
        speed_rates,
        accelerations,
        multipliers,
        residual,
    })
}
