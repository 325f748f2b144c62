//! Static input-output linearization and decoupling: the closed loop under
//! u = A(x)⁻¹ (v − b(x)), which is again a runtime system.

use lieflow_core::{ControlAffine, LieError, System};

use crate::feedback::{FeedbackLaw, decoupling_nodes, regular_feedback, solve_law};
use crate::{AnalysisError, Result};

/// The system under the decoupling feedback u = α(x) + β(x) v with
///
/// ```text
/// α(x) = −A(x)⁻¹ b(x),   β(x) = A(x)⁻¹,
/// ẋ = f(x) + g(x) α(x) + g(x) β(x) v,   y = h(x),
/// ```
///
/// so that yᵢ^(rᵢ) = vᵢ (Isidori 1995, §5.3). The closed loop is a graph → graph
/// composition: A = [L_gⱼ L_f^(rᵢ−1) hᵢ] and b = [L_f^rᵢ hᵢ] are built as nodes of the
/// system's graph and A⁻¹[−b | I] is one linear-solve node, so the closed loop
/// ([`StaticDecoupling::system`]) is a [`System`] of the same form, differentiated, analysed
/// and simulated like any other. Where A(x) is singular its fields are not finite, which
/// every engine function reports as a non-finite value at that point.
#[derive(Debug, Clone)]
pub struct StaticDecoupling {
    closed: System,
    degrees: Vec<usize>,
    law: FeedbackLaw,
}

impl StaticDecoupling {
    /// The decoupled closed loop of a square system with relative degrees `degrees` (each
    /// in 1..=n).
    pub fn new(system: &impl ControlAffine, degrees: &[usize]) -> Result<Self> {
        Self::of(&*System::of(system)?, degrees)
    }

    /// [`StaticDecoupling::new`] on the runtime form.
    fn of(system: &System, degrees: &[usize]) -> Result<Self> {
        let s = system.signature();
        if s.p() != s.m() {
            return Err(AnalysisError::NotSquare {
                outputs: s.p(),
                inputs: s.m(),
            });
        }
        if degrees.len() != s.p() {
            return Err(LieError::DimensionMismatch {
                what: "relative degrees",
                expected: s.p(),
                found: degrees.len(),
            }
            .into());
        }
        if let Some(i) = degrees.iter().position(|&r| r == 0 || r > s.n()) {
            return Err(AnalysisError::NoRelativeDegree {
                output: i,
                name: s.outputs()[i].clone(),
            });
        }
        let inputs: Vec<String> = (1..=s.m()).map(|j| format!("v{j}")).collect();
        let signature = s.with_inputs(format!("{}_decoupled", s.name()), inputs)?;
        let (closed, law) = regular_feedback(system, signature, |b, sys| {
            let fields = (sys.drift_nodes(), sys.input_nodes(), sys.output_nodes());
            let (a, drift_terms) = decoupling_nodes(b, fields, degrees)?;
            solve_law(b, &a, &drift_terms)
        })?;
        Ok(Self {
            closed,
            degrees: degrees.to_vec(),
            law,
        })
    }

    /// The relative degrees the feedback was built for.
    pub fn relative_degree(&self) -> &[usize] {
        &self.degrees
    }

    /// The closed loop ẋ = f + gα + gβ v, y = h.
    pub fn system(&self) -> &System {
        &self.closed
    }

    /// α(x) (m) and β(x) (m × m, column-major: entry `k·m + j` is ∂uⱼ/∂v_k), or `None`
    /// where A(x) is singular (or the model is not finite).
    pub fn feedback(&self, x: &[f64]) -> Result<Option<(Vec<f64>, Vec<f64>)>> {
        let nodes: Vec<_> = self
            .law
            .alpha
            .iter()
            .chain(&self.law.beta)
            .copied()
            .collect();
        match self.closed.eval_nodes(x, &nodes) {
            Ok(mut values) => {
                let beta = values.split_off(self.law.alpha.len());
                Ok(Some((values, beta)))
            }
            Err(LieError::NonFinite { .. }) => Ok(None),
            Err(e) => Err(e.into()),
        }
    }

    /// The nodes of α and β in the closed loop's graph (see [`StaticDecoupling::feedback`]).
    pub fn feedback_nodes(&self) -> (&[lieflow_core::graph::Id], &[lieflow_core::graph::Id]) {
        (&self.law.alpha, &self.law.beta)
    }
}

crate::feedback::closed_loop_is_a_system!(StaticDecoupling);
