//! The velocity and gravity terms V(q, q̇) of the Lagrange equations, by dual numbers.

use lieflow_core::Scalar;
use nalgebra::DVector;
use num_dual::{Dual, HyperDual};

use crate::MechanicalSystem;

/// V(q, q̇), everything of the Lagrange equations but M(q) q̈ and the inputs:
///
/// ```text
/// d/dt ∂K/∂q̇ − ∂K/∂q + ∂P/∂q − Q = M(q) q̈ + V(q, q̇),
/// Vᵢ = Σⱼ ∂²K/∂q̇ᵢ∂qⱼ q̇ⱼ − ∂K/∂qᵢ + ∂P/∂qᵢ − Qᵢ(q, q̇),
/// ```
///
/// the Coriolis and centrifugal terms, gravity and the other generalized forces. The first
/// sum is the ε₁ε₂ part of K(q + ε₂ q̇, q̇ + ε₁ eᵢ) (hyper-dual); ∂K/∂qᵢ and ∂P/∂qᵢ are the
/// ε parts of K(q + ε eᵢ, q̇) and P(q + ε eᵢ) (dual). Exact; 3n evaluations.
pub fn bias_forces<Sys: MechanicalSystem, S: Scalar>(
    system: &Sys,
    q: &[S],
    q_dot: &[S],
) -> DVector<S> {
    let n = q.len();
    let mut v = DVector::zeros(n);
    let q_along: Vec<HyperDual<S>> = q
        .iter()
        .zip(q_dot)
        .map(|(&x, &dx)| HyperDual::new(x, S::zero(), dx, S::zero()))
        .collect();
    for i in 0..n {
        let speeds: Vec<HyperDual<S>> = q_dot
            .iter()
            .enumerate()
            .map(|(l, &dx)| {
                let e = if l == i { S::one() } else { S::zero() };
                HyperDual::new(dx, e, S::zero(), S::zero())
            })
            .collect();
        let transport = system.kinetic_energy(&q_along, &speeds).eps1eps2;
        let q_i: Vec<Dual<S>> = q
            .iter()
            .enumerate()
            .map(|(l, &x)| Dual::new(x, if l == i { S::one() } else { S::zero() }))
            .collect();
        let q_dot_d: Vec<Dual<S>> = q_dot.iter().map(|&x| Dual::from_re(x)).collect();
        let dk_dq = system.kinetic_energy(&q_i, &q_dot_d).eps;
        let dp_dq = system.potential_energy(&q_i).eps;
        v[i] = transport - dk_dq + dp_dq;
    }
    let mut forces = vec![S::zero(); n];
    system.generalized_forces(q, q_dot, &mut forces);
    for (vi, fi) in v.iter_mut().zip(&forces) {
        *vi -= *fi;
    }
    v
}
