//! The mass matrix M(q) = ∂²K/∂q̇² by hyper-dual numbers.

use lieflow_core::Scalar;
use nalgebra::DMatrix;
use num_dual::HyperDual;

use crate::MechanicalSystem;

/// M(q) = ∂²K/∂q̇² (q, q̇), the Hessian of the kinetic energy in the velocities.
///
/// Entry (i, j) is the ε₁ε₂ part of K(q, q̇ + ε₁ eᵢ + ε₂ eⱼ) with hyper-dual ε₁, ε₂ — exact,
/// n(n + 1)/2 evaluations of K. For a kinetic energy quadratic in q̇ the result does not depend
/// on q̇; the pipeline evaluates it at q̇ = 0 through [`mass_matrix`] and at the actual q̇ here.
pub fn mass_matrix_at<Sys: MechanicalSystem, S: Scalar>(
    system: &Sys,
    q: &[S],
    q_dot: &[S],
) -> DMatrix<S> {
    let n = q.len();
    let q_h: Vec<HyperDual<S>> = q.iter().map(|&v| HyperDual::from_re(v)).collect();
    let mut m = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in i..n {
            let v: Vec<HyperDual<S>> = q_dot
                .iter()
                .enumerate()
                .map(|(l, &v)| {
                    let e1 = if l == i { S::one() } else { S::zero() };
                    let e2 = if l == j { S::one() } else { S::zero() };
                    HyperDual::new(v, e1, e2, S::zero())
                })
                .collect();
            let k = system.kinetic_energy(&q_h, &v);
            m[(i, j)] = k.eps1eps2;
            m[(j, i)] = k.eps1eps2;
        }
    }
    m
}

/// M(q) = ∂²K/∂q̇² at q̇ = 0 (for a quadratic kinetic energy, at every q̇).
pub fn mass_matrix<Sys: MechanicalSystem, S: Scalar>(system: &Sys, q: &[S]) -> DMatrix<S> {
    let zero = vec![S::zero(); q.len()];
    mass_matrix_at(system, q, &zero)
}
