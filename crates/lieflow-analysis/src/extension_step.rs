//! One step of the dynamic extension as a graph → graph composition: the regular static
//! feedback that decouples the pivot outputs, and integrators on the inputs that still reach
//! the others.

use lieflow_core::graph::{Id, jvp};
use lieflow_core::{Domain, Signature, System};

use crate::Result;
use crate::feedback::lie_chain;

/// The pivots of one step: outputs I (`rows`) and inputs J (`columns`) with A_IJ generically
/// invertible, and the slots s < ρ = |I| whose new input w_s gets an integrator.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Pivots {
    pub(crate) rows: Vec<usize>,
    pub(crate) columns: Vec<usize>,
    pub(crate) integrated: Vec<usize>,
}

/// The original system's input as an affine function of the current system's inputs,
/// u = c(z) + d(z) w, as nodes of the current graph (`d` column-major, m₀ × m).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Compensator {
    pub(crate) c: Vec<Id>,
    pub(crate) d: Vec<Id>,
}

/// The step on `base` with relative degrees `degrees` and `pivots` (Descusse & Moog 1985):
///
/// ```text
/// u_J = A_IJ(x)⁻¹ (w_I − b_I(x) − A_IK(x) w_K),    u_K = w_K,
/// ```
///
/// with A = [L_gⱼ L_f^(rᵢ−1) hᵢ], b = [L_f^rᵢ hᵢ] built as graphs and A_IJ⁻¹ one solve node.
/// The new inputs are m slots: slot s < ρ is w_{I_s}, slot ρ + k is u_{K_k}. Each integrated
/// slot s gets a state ξ_q = w_s with ξ̇_q = v_s: the extended state is z = (x, ξ), its drift
/// F = (f + Gα + Σ_integrated Gβ_s ξ_q, 0), its input fields e_{n+q} for integrated slots and
/// (Gβ_s, 0) for the others; the outputs stay h(x). `step` numbers the new names
/// (`xi<step>_<slot>`, `v<step>_<slot>`); `carried` expresses the original input through the
/// base's inputs (`None`: they are the original inputs) and is carried to the new ones.
pub(crate) fn extension_step(
    base: &System,
    degrees: &[usize],
    pivots: &Pivots,
    step: usize,
    carried: Option<&Compensator>,
    xi_half_width: f64,
) -> Result<(System, Compensator)> {
    let s = base.signature();
    let (n, m) = (s.n(), s.m());
    let q = pivots.integrated.len();
    let rho = pivots.rows.len();
    let others: Vec<usize> = (0..m).filter(|j| !pivots.columns.contains(j)).collect();

    let mut states: Vec<String> = s.states().to_vec();
    states.extend(
        pivots
            .integrated
            .iter()
            .map(|slot| format!("xi{step}_{}", slot + 1)),
    );
    let inputs: Vec<String> = (0..m).map(|k| format!("v{step}_{}", k + 1)).collect();
    let mut lo = s.domain().lo().to_vec();
    let mut hi = s.domain().hi().to_vec();
    lo.extend(std::iter::repeat_n(-xi_half_width, q));
    hi.extend(std::iter::repeat_n(xi_half_width, q));
    let signature = Signature::from_names(
        format!("{}+{q}", s.name()),
        states,
        inputs,
        s.outputs().to_vec(),
        Domain::new(lo, hi)?,
    )?;

    let composed = base.compose(signature, n + q, |b, sys| {
        let (g, h) = (sys.input_nodes(), sys.output_nodes());
        // The base's fields as fields on (x, ξ) that do not move ξ (the builder's inputs are
        // already the extended state).
        let zero = b.constant(0.0);
        let padded = |v: &[Id]| -> Vec<Id> {
            v.iter()
                .copied()
                .chain(std::iter::repeat_n(zero, q))
                .collect()
        };
        let f = &padded(sys.drift_nodes());
        let columns: Vec<Vec<Id>> = (0..m).map(|j| padded(&g[j * n..(j + 1) * n])).collect();
        let column = |j: usize| columns[j].as_slice();
        // A_ij and b_i of the pivot rows, as graphs.
        let mut a_rows = Vec::with_capacity(rho);
        let mut b_pivot = Vec::with_capacity(rho);
        for &i in &pivots.rows {
            let chain = lie_chain(b, f, h[i], degrees[i])?;
            let reach = chain[degrees[i] - 1];
            let row: Vec<Id> = (0..m)
                .map(|j| Ok(jvp::lie_derivative(b, &[reach], column(j))?[0]))
                .collect::<lieflow_core::Result<_>>()?;
            a_rows.push(row);
            b_pivot.push(chain[degrees[i]]);
        }
        // X = A_IJ⁻¹ [−b_I | I | −A_IK], one solve.
        let a_ij: Vec<Id> = a_rows
            .iter()
            .flat_map(|row| pivots.columns.iter().map(|&j| row[j]))
            .collect();
        let width = 1 + rho + others.len();
        let one = b.constant(1.0);
        let mut rhs = Vec::with_capacity(rho * width);
        for (r, row) in a_rows.iter().enumerate() {
            rhs.push(b.neg(b_pivot[r]));
            rhs.extend((0..rho).map(|c| if c == r { one } else { zero }));
            for &k in &others {
                rhs.push(b.neg(row[k]));
            }
        }
        let x = b.solve(rho, &a_ij, &rhs)?;
        // α (m) and β (m × m, column-major) with u = α + β w.
        let mut alpha = vec![zero; m];
        let mut beta = vec![zero; m * m];
        for (c, &j) in pivots.columns.iter().enumerate() {
            alpha[j] = x[c * width];
            for slot in 0..rho + others.len() {
                beta[slot * m + j] = x[c * width + 1 + slot];
            }
        }
        for (k, &uk) in others.iter().enumerate() {
            beta[(rho + k) * m + uk] = one;
        }
        // w̄: ξ for integrated slots; the drift sees α + Σ_integrated β_s ξ_q.
        let xi: Vec<Id> = (0..q).map(|k| b.input(n + k)).collect();
        let mut u_free = alpha.clone();
        for (k, &slot) in pivots.integrated.iter().enumerate() {
            for i in 0..m {
                let t = b.mul(beta[slot * m + i], xi[k]);
                u_free[i] = b.add(u_free[i], t);
            }
        }
        let mut drift = Vec::with_capacity(n + q);
        for i in 0..n {
            let terms: Vec<Id> = (0..m).map(|j| b.mul(g[j * n + i], u_free[j])).collect();
            let gu = b.sum(&terms);
            drift.push(b.add(f[i], gu));
        }
        drift.extend(std::iter::repeat_n(zero, q));
        let mut fields = Vec::with_capacity((n + q) * m);
        for slot in 0..m {
            match pivots.integrated.iter().position(|&s| s == slot) {
                Some(k) => fields.extend((0..n + q).map(|i| if i == n + k { one } else { zero })),
                None => {
                    for i in 0..n {
                        let terms: Vec<Id> = (0..m)
                            .map(|j| b.mul(g[j * n + i], beta[slot * m + j]))
                            .collect();
                        fields.push(b.sum(&terms));
                    }
                    fields.extend(std::iter::repeat_n(zero, q));
                }
            }
        }
        // The original input: u₀ = c + d w = c + d(α + Σ_int β_s ξ_q + Σ_other β_s w_s).
        let identity = Compensator {
            c: vec![zero; m],
            d: (0..m * m)
                .map(|k| if k % (m + 1) == 0 { one } else { zero })
                .collect(),
        };
        let carried = carried.unwrap_or(&identity);
        let m0 = carried.c.len();
        let c: Vec<Id> = (0..m0)
            .map(|r| {
                let terms: Vec<Id> = (0..m)
                    .map(|k| b.mul(carried.d[k * m0 + r], u_free[k]))
                    .collect();
                let s = b.sum(&terms);
                b.add(carried.c[r], s)
            })
            .collect();
        let mut d = vec![zero; m0 * m];
        for slot in 0..m {
            if pivots.integrated.contains(&slot) {
                continue;
            }
            for r in 0..m0 {
                let terms: Vec<Id> = (0..m)
                    .map(|k| b.mul(carried.d[k * m0 + r], beta[slot * m + k]))
                    .collect();
                d[slot * m0 + r] = b.sum(&terms);
            }
        }
        Ok((drift, fields, h.to_vec(), Compensator { c, d }))
    })?;
    Ok(composed)
}
