//! A regular static feedback u = α(x) + β(x) w as a graph → graph composition, and the
//! decoupling matrix as nodes of a graph.

use lieflow_core::graph::{Builder, Id, jvp};
use lieflow_core::{Signature, System};

use crate::Result;

/// The engine's `Result` (graph errors inside a composition).
type Built<T> = lieflow_core::Result<T>;

/// The nodes of a feedback law u = α(x) + β(x) w in the closed loop's graph: α (m) and β
/// (m × m, column-major: entry `k·m + j` is the coefficient of w_k in u_j).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FeedbackLaw {
    pub(crate) alpha: Vec<Id>,
    pub(crate) beta: Vec<Id>,
}

/// The nodes L_f^k hᵢ for k = 0..=r.
pub(crate) fn lie_chain(b: &mut Builder, f: &[Id], hi: Id, r: usize) -> Built<Vec<Id>> {
    let mut chain = vec![hi];
    for _ in 0..r {
        let last = chain[chain.len() - 1];
        chain.push(jvp::lie_derivative(b, &[last], f)?[0]);
    }
    Ok(chain)
}

/// A = [L_gⱼ L_f^(rᵢ−1) hᵢ] (p × m, row-major) and b = [L_f^rᵢ hᵢ] (p) as nodes, for the
/// fields f (n nodes), g (n·m, column-major) and h (p) of a graph.
pub(crate) fn decoupling_nodes(
    b: &mut Builder,
    (f, g, h): (&[Id], &[Id], &[Id]),
    degrees: &[usize],
) -> Built<(Vec<Id>, Vec<Id>)> {
    let n = f.len();
    let m = g.len() / n.max(1);
    let mut a = Vec::with_capacity(h.len() * m);
    let mut drift_terms = Vec::with_capacity(h.len());
    for (&hi, &r) in h.iter().zip(degrees) {
        let chain = lie_chain(b, f, hi, r)?;
        let reach = chain[r - 1];
        for j in 0..m {
            a.push(jvp::lie_derivative(b, &[reach], &g[j * n..(j + 1) * n])?[0]);
        }
        drift_terms.push(chain[r]);
    }
    Ok((a, drift_terms))
}

/// The law α = M⁻¹(−c), β = M⁻¹ for an m × m matrix M (row-major nodes) and a vector c:
/// one solve node for [−c | I].
pub(crate) fn solve_law(b: &mut Builder, matrix: &[Id], c: &[Id]) -> Built<FeedbackLaw> {
    let m = c.len();
    let (zero, one) = (b.constant(0.0), b.constant(1.0));
    let width = 1 + m;
    let mut rhs = Vec::with_capacity(m * width);
    for (r, &cr) in c.iter().enumerate() {
        rhs.push(b.neg(cr));
        rhs.extend((0..m).map(|k| if k == r { one } else { zero }));
    }
    let x = b.solve(m, matrix, &rhs)?;
    let mut beta = vec![zero; m * m];
    for j in 0..m {
        for k in 0..m {
            beta[k * m + j] = x[j * width + 1 + k];
        }
    }
    Ok(FeedbackLaw {
        alpha: (0..m).map(|j| x[j * width]).collect(),
        beta,
    })
}

/// The closed loop of `system` under u = α(x) + β(x) w, with the law built by `law` into
/// the system's graph:
///
/// ```text
/// f̃ = f + Σⱼ gⱼ αⱼ,   g̃ₖ = Σⱼ gⱼ βⱼₖ,   h̃ = h,
/// ```
///
/// on the same states, with the new inputs named by `signature`.
pub(crate) fn regular_feedback(
    system: &System,
    signature: Signature,
    law: impl FnOnce(&mut Builder, &System) -> Built<FeedbackLaw>,
) -> Result<(System, FeedbackLaw)> {
    let n = system.signature().n();
    let m = signature.m();
    Ok(system.compose(signature, n, |b, sys| {
        let (f, g) = (sys.drift_nodes(), sys.input_nodes());
        let law = law(b, sys)?;
        let m0 = law.alpha.len();
        let mut drift = Vec::with_capacity(n);
        for i in 0..n {
            let terms: Vec<Id> = (0..m0).map(|j| b.mul(g[j * n + i], law.alpha[j])).collect();
            let gu = b.sum(&terms);
            drift.push(b.add(f[i], gu));
        }
        let mut fields = Vec::with_capacity(n * m);
        for k in 0..m {
            for i in 0..n {
                let terms: Vec<Id> = (0..m0)
                    .map(|j| b.mul(g[j * n + i], law.beta[k * m0 + j]))
                    .collect();
                fields.push(b.sum(&terms));
            }
        }
        Ok((drift, fields, sys.output_nodes().to_vec(), law))
    })?)
}

/// `ControlAffine` for a feedback law whose closed loop is its field `closed` (a [`System`]):
/// every evaluation is the closed loop's, and its runtime form is that system.
macro_rules! closed_loop_is_a_system {
    ($law:ty) => {
        /// The closed loop is a system: its runtime form is the law's closed loop.
        impl lieflow_core::ControlAffine for $law {
            fn signature(&self) -> &lieflow_core::Signature {
                lieflow_core::ControlAffine::signature(&self.closed)
            }

            fn as_system(&self) -> Option<&lieflow_core::System> {
                Some(&self.closed)
            }

            fn drift<S: lieflow_core::Scalar>(&self, x: &[S], f: &mut [S]) {
                lieflow_core::ControlAffine::drift(&self.closed, x, f);
            }

            fn input_fields<S: lieflow_core::Scalar>(&self, x: &[S], g: &mut [S]) {
                lieflow_core::ControlAffine::input_fields(&self.closed, x, g);
            }

            fn output<S: lieflow_core::Scalar>(&self, x: &[S], y: &mut [S]) {
                lieflow_core::ControlAffine::output(&self.closed, x, y);
            }
        }
    };
}
pub(crate) use closed_loop_is_a_system;
