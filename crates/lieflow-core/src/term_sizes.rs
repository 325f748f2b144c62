//! The size of the terms behind L_gⱼ L_f^k hᵢ: the scale against which the relative degree's
//! zero test reads a value.

use std::sync::{Arc, Mutex};

use lieflow_graph::magnitude::magnitudes;
use lieflow_graph::{Id, Program, jvp};
use nalgebra::DMatrix;

use crate::map::{check_point, check_table};
use crate::{LieError, Result, System};

/// L_gⱼ L_f^k hᵢ for k = 0..=order built in forward mode ([`jvp::lie_derivative`]) and the
/// term sizes of every entry ([`magnitudes`]), compiled once: output `(k·p + i)·m + j` is
/// m(L_gⱼ L_f^k hᵢ).
#[derive(Debug)]
pub(crate) struct TermSizes {
    order: usize,
    program: Program,
}

/// The table a system built last (shared by its clones), rebuilt for a higher order.
pub(crate) type TermSizesCache = Arc<Mutex<Option<Arc<TermSizes>>>>;

impl System {
    /// The size of the terms behind each L_gⱼ L_f^k hᵢ(x) (a p × m matrix for the one order
    /// k): the value carried through every operation of the forward-mode derivative with
    /// each sum replaced by the sum of its terms' sizes (the rules are in
    /// [`lieflow_graph::magnitude`]),
    ///
    /// ```text
    /// m(a ± b) = m(a) + m(b),   m(a·b) = m(a)·|b| + |a|·m(b),   m(φ(u)) = |φ(u)| + |φ′(u)|·m(u), …
    /// ```
    ///
    /// so that |L_gⱼ L_f^k hᵢ| / m(L_gⱼ L_f^k hᵢ) is of the order of the rounding unit when
    /// the entry vanishes identically, however its terms cancel, and does not depend on the
    /// units of states, inputs or time. The graph is built once per system and order (the
    /// highest asked for so far) and kept.
    ///
    /// # Errors
    /// As [`System::mixed_lie_derivatives`]; [`LieError::NonFinite`] where a size is not
    /// finite.
    pub fn mixed_lie_term_sizes(&self, x: &[f64], k: usize) -> Result<DMatrix<f64>> {
        let (m, p) = (self.signature().m(), self.signature().p());
        check_table(k, p * m)?;
        check_point(x, self.signature().n())?;
        let here = self.at(x)?;
        here.fields_at(x)?;
        let table = here.term_sizes(k)?;
        let sizes: Vec<f64> = table.program.eval_outputs(x, here.params())?;
        let entries = &sizes[k * p * m..(k + 1) * p * m];
        if entries.iter().any(|v| !v.is_finite()) {
            return Err(LieError::NonFinite {
                quantity: "term sizes of L_g L_f^k h",
                point: x.to_vec(),
            });
        }
        Ok(DMatrix::from_row_slice(p, m, entries))
    }

    /// The kept table, or one built for orders up to `order`.
    fn term_sizes(&self, order: usize) -> Result<Arc<TermSizes>> {
        let cache = self.term_sizes_cache();
        let mut kept = cache
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(table) = kept.as_ref().filter(|t| t.order >= order) {
            return Ok(Arc::clone(table));
        }
        let table = Arc::new(self.build_term_sizes(order)?);
        *kept = Some(Arc::clone(&table));
        Ok(table)
    }

    fn build_term_sizes(&self, order: usize) -> Result<TermSizes> {
        let (n, m) = (self.signature().n(), self.signature().m());
        let mut b = self.graph().extend();
        let mut lie: Vec<Id> = self.output_nodes().to_vec();
        let mut entries: Vec<Id> = Vec::with_capacity((order + 1) * lie.len() * m);
        for k in 0..=order {
            let along: Vec<Vec<Id>> = (0..m)
                .map(|j| jvp::lie_derivative(&mut b, &lie, &self.input_nodes()[j * n..(j + 1) * n]))
                .collect::<lieflow_graph::Result<_>>()?;
            for i in 0..lie.len() {
                entries.extend(along.iter().map(|column| column[i]));
            }
            if k < order {
                lie = jvp::lie_derivative(&mut b, &lie, self.drift_nodes())?;
            }
        }
        let sizes = magnitudes(&mut b, &entries)?;
        let program = Program::new(&b.finish(), &sizes)?;
        Ok(TermSizes { order, program })
    }
}
