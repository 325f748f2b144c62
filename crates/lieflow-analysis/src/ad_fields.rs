//! The fields ad_f^k g_l (k < n) of a runtime system and their pairwise brackets as nodes of
//! its graph, with the parts that give the sizes of their terms.

use lieflow_core::graph::{Builder, Graph, Id, Program, jvp};
use lieflow_core::{LieError, System, bracket_from_parts, check_scales};
use nalgebra::DMatrix;

/// A bracket's value at a point and the sizes of its terms.
type BracketValue = (Vec<f64>, Vec<f64>);

/// One bracket [X, Y] = DY·X − DX·Y as nodes: X, Y and the two directional derivatives.
#[derive(Debug, Clone)]
struct BracketNodes {
    parts: [Vec<Id>; 4],
}

impl BracketNodes {
    fn new(b: &mut Builder, x: &[Id], y: &[Id]) -> std::result::Result<Self, LieError> {
        let dy_x = jvp::jvp(b, y, x)?;
        let dx_y = jvp::jvp(b, x, y)?;
        Ok(Self {
            parts: [x.to_vec(), y.to_vec(), dy_x, dx_y],
        })
    }

    /// The nodes of [X, Y].
    fn value(&self, b: &mut Builder) -> Vec<Id> {
        let [_, _, dy_x, dx_y] = &self.parts;
        dy_x.iter().zip(dx_y).map(|(&p, &q)| b.sub(p, q)).collect()
    }
}

/// ad_f^k g_l for k < n, column c = k·m + l, on the graph of a system: column c > m is the
/// bracket [f, ad_f^(k−1) g_l] with its parts, so that its value and the sizes of its terms
/// ([`bracket_from_parts`]) come from one evaluation.
pub(crate) struct AdFields {
    graph: Graph,
    /// The nodes of each column.
    fields: Vec<Vec<Id>>,
    /// The program: g (n·m), then the four parts of every bracket column.
    columns: Program,
    n: usize,
    m: usize,
}

impl AdFields {
    /// The columns of `system` (ad_f^k g for k < n).
    pub(crate) fn new(system: &System) -> std::result::Result<Self, LieError> {
        let s = system.signature();
        let (n, m) = (s.n(), s.m());
        let mut b = system.graph().extend();
        let (f, g) = (system.drift_nodes(), system.input_nodes());
        let mut fields: Vec<Vec<Id>> = (0..m).map(|l| g[l * n..(l + 1) * n].to_vec()).collect();
        let mut outputs: Vec<Id> = g.to_vec();
        for c in m..n * m {
            let bracket = BracketNodes::new(&mut b, f, &fields[c - m])?;
            outputs.extend(bracket.parts.iter().flatten());
            fields.push(bracket.value(&mut b));
        }
        let graph = b.finish();
        let columns = Program::new(&graph, &outputs)?;
        Ok(Self {
            graph,
            fields,
            columns,
            n,
            m,
        })
    }

    /// The columns at x and the sizes of their terms (n × n·m each): |g| for the inputs, the
    /// sizes of [`bracket_from_parts`] for the brackets.
    pub(crate) fn columns_at(
        &self,
        x: &[f64],
        params: &[f64],
        scales: &[f64],
    ) -> std::result::Result<(DMatrix<f64>, DMatrix<f64>), LieError> {
        let (n, m) = (self.n, self.m);
        check_scales(scales, n)?;
        let values: Vec<f64> = self.columns.eval_outputs(x, params)?;
        let mut columns = DMatrix::zeros(n, n * m);
        let mut terms = DMatrix::zeros(n, n * m);
        let (g, brackets) = values.split_at(n * m);
        if g.iter().any(|v| !v.is_finite()) {
            return Err(LieError::NonFinite {
                quantity: "input field",
                point: x.to_vec(),
            });
        }
        for c in 0..m {
            let v = &g[c * n..(c + 1) * n];
            columns.column_mut(c).copy_from_slice(v);
            terms
                .column_mut(c)
                .iter_mut()
                .zip(v)
                .for_each(|(t, a)| *t = a.abs());
        }
        for (c, parts) in (m..n * m).zip(brackets.chunks(4 * n.max(1))) {
            let [p0, p1, p2, p3] = [0, 1, 2, 3].map(|i| &parts[i * n..(i + 1) * n]);
            let (v, t) = bracket_from_parts([p0, p1, p2, p3], x, scales)?;
            columns.column_mut(c).copy_from_slice(&v);
            terms.column_mut(c).copy_from_slice(&t);
        }
        Ok((columns, terms))
    }

    /// The brackets [column a, column b] for the pairs `pairs` at x, with the sizes of their
    /// terms, each as (value, terms).
    pub(crate) fn pairs_at(
        &self,
        pairs: &[(usize, usize)],
        x: &[f64],
        params: &[f64],
        scales: &[f64],
    ) -> std::result::Result<Vec<BracketValue>, LieError> {
        let n = self.n;
        let mut b = self.graph.extend();
        let mut outputs = Vec::with_capacity(pairs.len() * 4 * n);
        for &(a, c) in pairs {
            let bracket = BracketNodes::new(&mut b, &self.fields[a], &self.fields[c])?;
            outputs.extend(bracket.parts.iter().flatten());
        }
        let values: Vec<f64> = Program::new(&b.finish(), &outputs)?.eval_outputs(x, params)?;
        values
            .chunks(4 * n.max(1))
            .take(pairs.len())
            .map(|parts| {
                let [p0, p1, p2, p3] = [0, 1, 2, 3].map(|i| &parts[i * n..(i + 1) * n]);
                bracket_from_parts([p0, p1, p2, p3], x, scales)
            })
            .collect()
    }
}
