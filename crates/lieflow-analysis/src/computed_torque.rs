//! The preliminary feedback that makes m chosen states pure integrators of new inputs, as the
//! computed-torque feedback (29) of Yun & Yamamoto turns the dynamics (28) into (30).

use lieflow_core::graph::Id;
use lieflow_core::{ControlAffine, LieError, System};

use crate::Result;
use crate::feedback::{regular_feedback, solve_law};

/// The system under u = β(x) μ + α(x) with
///
/// ```text
/// β(x) = G_S(x)⁻¹,   α(x) = −G_S(x)⁻¹ f_S(x),
/// ```
///
/// where f_S and G_S are the rows of f and g of the m chosen states S. Then ẋ_S = μ: for a
/// mechanical system ẋ = (S(q)η, −(SᵀMS)⁻¹(SᵀMṠη + SᵀV)) + (0, (SᵀMS)⁻¹) τ with S = η this
/// is the computed-torque feedback τ = SᵀMṠη + SᵀV + SᵀMS μ of the paper's (29), and the
/// result is its (30). Input-state linearizability, relative degrees and decoupling are
/// invariant under such a regular feedback; it only simplifies the fields. The closed loop
/// is a graph composition with one linear-solve node for G_S⁻¹[−f_S | I]
/// ([`ComputedTorque::system`]); where G_S(x) is singular its fields are not finite.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    closed: System,
    states: Vec<usize>,
}

impl ComputedTorque {
    /// The feedback that makes the states `states` (m distinct indices) integrators of μ.
    pub fn new(system: &impl ControlAffine, states: &[usize]) -> Result<Self> {
        Self::of(&*System::of(system)?, states)
    }

    /// [`ComputedTorque::new`] on the runtime form.
    fn of(system: &System, states: &[usize]) -> Result<Self> {
        let s = system.signature();
        let (n, m) = (s.n(), s.m());
        if states.len() != m {
            return Err(LieError::DimensionMismatch {
                what: "integrator states (one per input)",
                expected: m,
                found: states.len(),
            }
            .into());
        }
        for (k, &i) in states.iter().enumerate() {
            if i >= n || states[..k].contains(&i) {
                return Err(LieError::IndexOutOfRange {
                    what: "integrator state (distinct, below n)",
                    index: i,
                    count: n,
                }
                .into());
            }
        }
        let inputs: Vec<String> = (1..=m).map(|j| format!("mu{j}")).collect();
        let signature = s.with_inputs(format!("{}_computed_torque", s.name()), inputs)?;
        let (closed, _) = regular_feedback(system, signature, |b, sys| {
            let (f, g) = (sys.drift_nodes(), sys.input_nodes());
            let g_s: Vec<Id> = states
                .iter()
                .flat_map(|&r| (0..m).map(move |j| g[j * n + r]))
                .collect();
            let f_s: Vec<Id> = states.iter().map(|&r| f[r]).collect();
            solve_law(b, &g_s, &f_s)
        })?;
        Ok(Self {
            closed,
            states: states.to_vec(),
        })
    }

    /// The states made integrators.
    pub fn states(&self) -> &[usize] {
        &self.states
    }

    /// The closed loop, ẋ_S = μ.
    pub fn system(&self) -> &System {
        &self.closed
    }
}

crate::feedback::closed_loop_is_a_system!(ComputedTorque);
