//! [`GraphBatch`]: a derivative table of a runtime [`System`], compiled once from the system's
//! graph and evaluated at any number of points.

use std::ops::RangeInclusive;

use crate::batch::{MIN_COMPILED_POINTS, Table, check_identifier, check_output, eval_prepared};
use crate::compiled::Program;
use crate::graph_system::TableGraph;
use crate::map::check_table;
use crate::{LieError, Result, System};

/// How many times the nodes of a table's Taylor-route graph its forward-mode graph may have
/// before that route is abandoned (see [`GraphBatch::shorter_program`]).
const JVP_GROWTH: usize = 4;

/// The most nodes a forward-mode table graph may add where the Taylor route has no graph.
const JVP_MAX_NODES: usize = 1 << 16;

/// A derivative table of a [`System`] for the orders k = lo..=hi — L_f^k h, L_gⱼ L_f^k h or
/// ad_f^k gⱼ — compiled once from the system's graph into a straight-line `f64` program and
/// then evaluated at many points with [`GraphBatch::eval`]. `Send + Sync`: threads can share
/// one and evaluate disjoint chunks of a batch.
///
/// The table is a graph first ([`TableGraph`]):
/// - L_f^k h(x) = k!·[h(x(t))]_k: the Taylor sweep of [`System::lie_derivatives`] recorded
///   once on the recording scalar ([`System::lie_table_graph`]);
/// - L_gⱼ L_f^k h: the same sweep on duals seeded x + ε gⱼ(x) ([`System::mixed_table_graph`]);
/// - ad_f^k gⱼ: the bracket graphs of [`System::ad_graph`] ([`System::ad_table_graph`]).
///
/// L_f^k h and L_g L_f^k h also have a forward-mode graph, L_f^{k+1} h = (∂L_f^k h/∂x)·f and
/// L_gⱼ L_f^k h = (∂L_f^k h/∂x)·gⱼ, short on small models at low orders (the robot's
/// kinematics) and fast-growing on long ones; both are compiled where the second stays within
/// a few times the first's size, and the shorter program is kept.
///
/// That graph — whose builder has merged repeated nodes and folded constants — is compiled
/// by lieflow's program compiler: value numbering again (the system's parameters become
/// constants), dead values dropped, products fused into the sums that alone read them, slots
/// reused, 64 or 128 points per instruction in the processor's vector instructions. Each node
/// is the `f64` operation the graph's evaluation applies, in the graph's order, so the values
/// equal those of the single-point functions ([`System::lie_derivatives`],
/// [`System::mixed_lie_derivatives`], [`System::ad`]) to round-off: on the Taylor route and
/// for ad_f^k g bit for bit up to the sign of a zero, since the single-point functions compute
/// the same operations, of which the recording folded only those with an exactly known result
/// (a + 0, a·1, a·0 for finite a); on the forward-mode route by other sums of the same terms.
///
/// A point whose state, f, g, h or results are not finite is computed by the single-point
/// function, whose error is the batch's. A system whose graph does not hold at every point
/// (it branched or read a value while it was recorded), a table whose sweep reads values (|u|,
/// whose rule takes the sign of u; a linear solve, whose pivots are chosen by the values at
/// each point) and a graph with a linear solve are not compiled
/// ([`GraphBatch::is_compiled`] is `false`): their points go one by one through the
/// single-point function.
///
/// Per point the table has (hi−lo+1) blocks of one order each: L_f^k h has p values (value
/// `(k−lo)·p + i` is L_f^k hᵢ), L_g L_f^k h p·m (`((k−lo)·p + i)·m + j`, row-major) and
/// ad_f^k g n·m (`((k−lo)·m + j)·n + l`, column by column) — the layouts of the batch
/// functions ([`crate::lie_derivatives_batch`], …).
#[derive(Debug, Clone)]
pub struct GraphBatch {
    system: System,
    table: Table,
    /// The lowest order of the table, lo.
    lowest: usize,
    /// The highest order of the table, hi.
    order: usize,
    program: Option<Program>,
}

impl GraphBatch {
    /// L_f^k hᵢ for k = lo..=hi (`orders`), compiled.
    pub fn lie_derivatives(system: &System, orders: RangeInclusive<usize>) -> Result<Self> {
        Self::new(system, Table::Lie, orders, true)
    }

    /// L_gⱼ L_f^k hᵢ for k = lo..=hi (`orders`), compiled (at k = rᵢ − 1, row i is row i of the
    /// decoupling matrix).
    pub fn mixed_lie_derivatives(system: &System, orders: RangeInclusive<usize>) -> Result<Self> {
        Self::new(system, Table::Mixed, orders, true)
    }

    /// ad_f^k gⱼ for k = lo..=hi (`orders`), compiled.
    pub fn ad(system: &System, orders: RangeInclusive<usize>) -> Result<Self> {
        Self::new(system, Table::Ad, orders, true)
    }

    /// The table of orders 0..=order for the batch `points` of the batch functions: compiled
    /// when there are at least [`MIN_COMPILED_POINTS`] points (recording and compiling cost
    /// some tens of evaluations at one point), otherwise point by point.
    fn for_batch(system: &System, table: Table, order: usize, points: &[f64]) -> Result<Self> {
        let count = points.len() / system.signature().n().max(1);
        Self::new(system, table, 0..=order, count >= MIN_COMPILED_POINTS)
    }

    fn new(
        system: &System,
        table: Table,
        orders: RangeInclusive<usize>,
        compile: bool,
    ) -> Result<Self> {
        let (lowest, order) = orders.into_inner();
        if lowest > order {
            return Err(LieError::EmptyOrders {
                lowest,
                highest: order,
            });
        }
        let per_order = match table {
            Table::Lie => system.signature().p(),
            Table::Mixed => system.signature().p() * system.signature().m(),
            Table::Ad => system.signature().n() * system.signature().m(),
        };
        check_table(order, per_order)?;
        let mut batch = Self {
            system: system.clone(),
            table,
            lowest,
            order,
            program: None,
        };
        if compile {
            batch.program = batch.shorter_program();
        }
        Ok(batch)
    }

    /// The shorter of the table's programs on its two routes: the Taylor route (the sweep
    /// recorded, [`GraphBatch::table_graph`]) and, for L_f^k h and L_g L_f^k h, forward mode
    /// (L_f^{k+1} h = (∂L_f^k h/∂x)·f as a graph), which is shorter on small models at low
    /// orders and grows fast on long ones (it is abandoned beyond [`JVP_GROWTH`] times the
    /// Taylor route's nodes). `None` if neither compiles: the table then goes point by point
    /// (whose errors, if any, are the batch's).
    fn shorter_program(&self) -> Option<Program> {
        let taylor = self.table_graph().ok();
        let budget = taylor
            .as_ref()
            .map_or(JVP_MAX_NODES, |t| t.graph.len().saturating_mul(JVP_GROWTH));
        let taylor = taylor.and_then(|t| self.compile(&t));
        let mixed = match self.table {
            Table::Lie => false,
            Table::Mixed => true,
            Table::Ad => return taylor,
        };
        let jvp = self
            .system
            .jvp_table_graph(mixed, self.order, budget)
            .and_then(|t| self.compile(&t));
        match (taylor, jvp) {
            (Some(t), Some(j)) if j.instructions() < t.instructions() => Some(j),
            (Some(t), _) => Some(t),
            (None, j) => j,
        }
    }

    /// The table of orders 0..=hi as a graph.
    fn table_graph(&self) -> Result<TableGraph> {
        match self.table {
            Table::Lie => self.system.lie_table_graph(self.order),
            Table::Mixed => self.system.mixed_table_graph(self.order),
            Table::Ad => self.system.ad_table_graph(self.order),
        }
    }

    /// The program of the orders lo..=hi of `table`, with f, g and h checked.
    fn compile(&self, table: &TableGraph) -> Option<Program> {
        let skipped = self.lowest * self.per_order();
        let outputs: Vec<_> = table.entries[skipped..]
            .iter()
            .chain(&table.fields)
            .copied()
            .collect();
        let program = lieflow_graph::Program::new(&table.graph, &outputs).ok()?;
        Program::compile_graph(&program, self.system.params(), self.width())
            .filter(|p| p.results() == self.width())
    }

    /// The system.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// The orders lo..=hi of the table.
    pub fn orders(&self) -> RangeInclusive<usize> {
        self.lowest..=self.order
    }

    /// Values per point: (hi−lo+1) times the values of one order.
    pub fn width(&self) -> usize {
        (self.order + 1 - self.lowest) * self.per_order()
    }

    /// Values per point of one order: p, p·m or n·m.
    fn per_order(&self) -> usize {
        let s = self.system.signature();
        match self.table {
            Table::Lie => s.p(),
            Table::Mixed => s.p() * s.m(),
            Table::Ad => s.n() * s.m(),
        }
    }

    /// Whether the table was compiled (otherwise [`GraphBatch::eval`] goes point by point).
    pub fn is_compiled(&self) -> bool {
        self.program.is_some()
    }

    /// The number of instructions of the compiled program (checks included), if compiled.
    pub fn instructions(&self) -> Option<usize> {
        self.program.as_ref().map(Program::instructions)
    }

    /// The compiled program as Rust source: one function
    ///
    /// ```text
    /// pub fn name(x: &[f64; n], out: &mut [f64; width]) -> bool
    /// ```
    ///
    /// with the program's operations written out one per line (the functions are `f64`'s own,
    /// so its values are the program's, `==`). It returns `false` where the program cannot
    /// vouch for the point (an input, a checked value or a result is not finite); compute such
    /// a point with [`GraphBatch::eval`], which falls back to the single-point function and
    /// reports its error. The source needs only `std`; it allows clippy's lints, since its
    /// literals and operations are the recording's, not a person's.
    ///
    /// # Errors
    /// [`LieError::NotCompiled`] for a table that is not compiled (see
    /// [`GraphBatch::is_compiled`]); [`LieError::InvalidIdentifier`] unless `name` is a Rust
    /// identifier.
    pub fn rust_source(&self, name: &str) -> Result<String> {
        let s = self.system.signature();
        let program = self.program.as_ref().ok_or_else(|| LieError::NotCompiled {
            what: format!("{} of {}", self.table.name(), s.name()),
        })?;
        check_identifier(name)?;
        let (lo, hi) = (self.lowest, self.order);
        let layout = match self.table {
            Table::Lie => format!("value (k−{lo})·{} + i is L_f^k h_i", s.p()),
            Table::Mixed => format!(
                "value ((k−{lo})·{p} + i)·{m} + j is L_g_j L_f^k h_i",
                p = s.p(),
                m = s.m()
            ),
            Table::Ad => format!(
                "value ((k−{lo})·{m} + j)·{n} + l is component l of ad_f^k g_j",
                m = s.m(),
                n = s.n()
            ),
        };
        let doc = [
            format!(
                "{} of `{}` for k = {lo}..={hi} at the point `x` ({}), into `out`: {layout}.",
                self.table.name(),
                s.name(),
                s.states().join(", ")
            ),
            String::new(),
            format!(
                "Generated by lieflow {} ({} instructions); equal to `GraphBatch::eval` where \
                 it returns `true`. `false`: an input, a checked value or a result is not \
                 finite here; compute this point with lieflow.",
                env!("CARGO_PKG_VERSION"),
                program.instructions()
            ),
        ];
        Ok(program.rust_source(name, &doc))
    }

    /// The table at every point of `points` (N states one after the other, length N·n):
    /// [`GraphBatch::width`] values per point, point by point.
    pub fn eval(&self, points: &[f64]) -> Result<Vec<f64>> {
        let n = self.system.signature().n();
        let mut out = vec![0.0; points.len() / n.max(1) * self.width()];
        self.eval_into(points, &mut out)?;
        Ok(out)
    }

    /// [`GraphBatch::eval`] into `out`, of length N·[`width`](GraphBatch::width), so that
    /// repeated batches need not allocate.
    pub fn eval_into(&self, points: &[f64], out: &mut [f64]) -> Result<()> {
        let n = self.system.signature().n();
        let width = self.width();
        check_output(points, n, width, out)?;
        let single = |x: &[f64], o: &mut [f64]| self.single(x, o);
        eval_prepared(self.program.as_ref(), n, width, points, out, single)
    }

    /// The table at one point by the single-point function, in the layout of a batch.
    fn single(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        let (system, lo, hi) = (&self.system, self.lowest, self.order);
        match self.table {
            Table::Lie => {
                // (hi + 1) × p: row k is L_f^k h.
                let table = system.lie_derivatives(x, hi)?;
                let p = table.ncols();
                for (k, block) in (lo..=hi).zip(out.chunks_mut(p.max(1))) {
                    for (i, v) in block.iter_mut().enumerate() {
                        *v = table[(k, i)];
                    }
                }
            }
            Table::Mixed => {
                let tables = system.mixed_lie_derivatives(x, hi)?;
                for (block, t) in out.chunks_mut(self.per_order().max(1)).zip(&tables[lo..]) {
                    block.copy_from_slice(t.transpose().as_slice());
                }
            }
            Table::Ad => {
                let tables = system.ad(x, hi)?;
                for (block, t) in out.chunks_mut(self.per_order().max(1)).zip(&tables[lo..]) {
                    block.copy_from_slice(t.as_slice());
                }
            }
        }
        Ok(())
    }
}

/// The batch functions of a runtime system: one table compiled for a batch of points (from
/// 256 points on; smaller batches go point by point) and evaluated there.
impl System {
    /// L_f^k hᵢ for k = 0..=order at every point of `points` (N states one after the other):
    /// per point (order + 1)·p values, value `k·p + i` is L_f^k hᵢ (see [`GraphBatch`]).
    pub fn lie_derivatives_batch(&self, points: &[f64], order: usize) -> Result<Vec<f64>> {
        GraphBatch::for_batch(self, Table::Lie, order, points)?.eval(points)
    }

    /// L_gⱼ L_f^k hᵢ for k = 0..=order at every point of `points`: per point (order + 1)·p·m
    /// values, value `(k·p + i)·m + j` is L_gⱼ L_f^k hᵢ (see [`GraphBatch`]).
    pub fn mixed_lie_derivatives_batch(&self, points: &[f64], order: usize) -> Result<Vec<f64>> {
        GraphBatch::for_batch(self, Table::Mixed, order, points)?.eval(points)
    }

    /// ad_f^k gⱼ for k = 0..=order at every point of `points`: per point (order + 1)·n·m
    /// values, value `(k·m + j)·n + l` is component l of ad_f^k gⱼ (see [`GraphBatch`]).
    pub fn ad_batch(&self, points: &[f64], order: usize) -> Result<Vec<f64>> {
        GraphBatch::for_batch(self, Table::Ad, order, points)?.eval(points)
    }
}
