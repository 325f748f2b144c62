//! The runtime form of a control-affine system: a [`Signature`] and one recorded graph with
//! the nodes of f, of the columns of g and of h.

use std::borrow::Cow;
use std::fmt;
use std::sync::{Arc, OnceLock};

use lieflow_graph::record::{Recording, Var, record};
use lieflow_graph::{Builder, Graph, Id, Program, eval, jvp, taylor};
use nalgebra::DMatrix;
use num_dual::Dual;

use crate::map::{check_point, check_table};
use crate::term_sizes::TermSizesCache;
use crate::{ControlAffine, LieError, Result, Scalar, Signature};

/// Records the model again at a point (for graphs with guards or value reads).
type Rerecord = dyn Fn(&[f64]) -> Result<System> + Send + Sync;

/// Where a graph computes its model exactly.
#[derive(Debug, Clone, PartialEq)]
enum Validity {
    /// Everywhere it is defined: the recording read no value.
    Everywhere,
    /// Where its guards hold.
    Guards,
    /// Only at the recording point: the model read a value in a way a guard cannot state.
    At(Vec<f64>),
}

/// The programs a system evaluates, built on first use.
#[derive(Debug)]
struct Programs {
    /// f then h: the Taylor sweep's program.
    flow: Program,
    /// f, then g (column-major), then h.
    fields: Program,
}

/// A derivative table of a [`System`] as a graph of its own, whose inputs are the states:
/// the table's entries as functions of x ([`System::lie_table_graph`],
/// [`System::mixed_table_graph`], [`System::ad_table_graph`]), and the nodes of f, g and h in
/// it, which a point must find finite (as the single-point functions check them). Its
/// parameters, if it has any, are the system's ([`System::params`]); the recorded tables have
/// theirs folded in as constants.
#[derive(Debug, Clone)]
pub struct TableGraph {
    /// The graph.
    pub graph: Graph,
    /// The entries of the table, in the layout of its [`crate::GraphBatch`].
    pub entries: Vec<Id>,
    /// f (n nodes), g (n·m, column-major) and h (p).
    pub fields: Vec<Id>,
}

/// A control-affine system ẋ = f(x) + Σⱼ gⱼ(x) uⱼ, y = h(x) as data: one recorded [`Graph`]
/// of `f64` operations, shared (`Arc`), and the nodes of f (n), of g (n·m, column-major:
/// entry `j·n + i` is the i-th component of gⱼ) and of h (p). Parameters are graph inputs
/// with values held here.
///
/// Every derivative the engine takes is a function of the graph, at orders chosen at run
/// time: [`System::lie_derivatives`] and [`System::mixed_lie_derivatives`] by Taylor
/// propagation along the flow of f (L_f^k h(x₀) = k!·[h(x(t))]_k, cost polynomial in k),
/// [`System::ad`] by brackets built as graphs. Feedback laws and extensions build new systems
/// of the same form ([`System::compose`]). `System` is `Send + Sync` and cheap to clone.
///
/// A model that branched while it was recorded (a comparison) holds only where its
/// [`lieflow_graph::Guard`]s do; at a point on the other side, or for a model that read a
/// value in another way, the system records the model again there.
#[derive(Clone)]
pub struct System {
    signature: Signature,
    graph: Arc<Graph>,
    f: Vec<Id>,
    g: Vec<Id>,
    h: Vec<Id>,
    params: Vec<f64>,
    /// Where the graph is exact.
    validity: Validity,
    /// Records the model again where the graph is not exact (a recorded model keeps it; a
    /// composed system has none).
    rerecord: Option<Arc<Rerecord>>,
    programs: Arc<OnceLock<std::result::Result<Programs, lieflow_graph::GraphError>>>,
    /// The term sizes of L_g L_f^k h, built on first use ([`System::mixed_lie_term_sizes`]).
    term_sizes: TermSizesCache,
}

impl fmt::Debug for System {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("System")
            .field("signature", &self.signature)
            .field("nodes", &self.graph.len())
            .field("params", &self.params)
            .field("guards", &self.graph.guards().len())
            .finish()
    }
}

impl System {
    /// A system from a graph and the nodes of f (n), g (n·m, column-major) and h (p), with the
    /// parameter values `params` (one per graph parameter). The graph's inputs are the n states.
    pub fn from_graph(
        signature: Signature,
        graph: Arc<Graph>,
        f: Vec<Id>,
        g: Vec<Id>,
        h: Vec<Id>,
        params: Vec<f64>,
    ) -> Result<Self> {
        let (n, m, p) = (signature.n(), signature.m(), signature.p());
        let checks = [
            ("graph inputs (states)", n, graph.n_inputs()),
            ("graph parameters", graph.n_params(), params.len()),
            ("drift nodes", n, f.len()),
            ("input-field nodes (n·m)", n * m, g.len()),
            ("output nodes", p, h.len()),
        ];
        for (what, expected, found) in checks {
            if expected != found {
                return Err(LieError::DimensionMismatch {
                    what,
                    expected,
                    found,
                });
            }
        }
        if let Some(id) = f
            .iter()
            .chain(&g)
            .chain(&h)
            .find(|id| id.index() >= graph.len())
        {
            return Err(LieError::IndexOutOfRange {
                what: "graph node",
                index: id.index(),
                count: graph.len(),
            });
        }
        if let Some((index, &value)) = params.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(LieError::NonFiniteEntry {
                what: "parameters",
                index,
                value,
            });
        }
        let graph_guards = !graph.guards().is_empty();
        Ok(Self {
            signature,
            graph,
            f,
            g,
            h,
            params,
            validity: if graph_guards {
                Validity::Guards
            } else {
                Validity::Everywhere
            },
            rerecord: None,
            programs: Arc::new(OnceLock::new()),
            term_sizes: TermSizesCache::default(),
        })
    }

    /// Records a model written generically over the scalar (a [`ControlAffine`] type) into
    /// its graph, once, at the centre of its domain. A model that branches is recorded again
    /// at the points on the other side of a branch (see the type's docs), so it is kept.
    pub fn record<Sys: ControlAffine + Send + Sync + 'static>(model: Sys) -> Result<Self> {
        let centre = domain_centre(model.signature());
        let model = Arc::new(model);
        let again: Arc<Rerecord> = {
            let model = Arc::clone(&model);
            Arc::new(move |x: &[f64]| record_model(&*model, x, None))
        };
        record_model(&*model, &centre, Some(again))
    }

    /// Records a borrowed model once, at the centre of its domain. Unlike [`System::record`]
    /// it keeps no way to record again, so where the model branched the system holds only on
    /// the recorded side (elsewhere its functions return [`LieError::OutsideRecording`]). A
    /// runtime system is returned as it is.
    pub fn snapshot<Sys: ControlAffine>(model: &Sys) -> Result<Self> {
        if let Some(system) = model.as_system() {
            return Ok(system.clone());
        }
        record_model(model, &domain_centre(model.signature()), None)
    }

    /// Records a borrowed model once, at the point x: the graph holds at x whichever way the
    /// model branches there (and, like [`System::snapshot`], only on that side of a branch).
    pub fn recorded_at<Sys: ControlAffine + ?Sized>(model: &Sys, x: &[f64]) -> Result<Self> {
        check_point(x, model.signature().n())?;
        record_model(model, x, None)
    }

    /// The runtime form of `model`: the model itself when it is a [`System`] (borrowed),
    /// otherwise its [`System::snapshot`]. This is where a generic entry point of the
    /// analyses meets the graph: the model's fields are compiled once, on the recording
    /// scalar, and everything after runs on the graph.
    pub fn of<Sys: ControlAffine + ?Sized>(model: &Sys) -> Result<Cow<'_, Self>> {
        match model.as_system() {
            Some(system) => Ok(Cow::Borrowed(system)),
            None => Ok(Cow::Owned(record_model(
                model,
                &domain_centre(model.signature()),
                None,
            )?)),
        }
    }

    /// Whether the graph computes the model at every point where it is defined (it has no
    /// guards and read no value while it was recorded).
    pub fn holds_everywhere(&self) -> bool {
        self.validity == Validity::Everywhere
    }

    /// Names, dimensions and sampling box.
    pub fn signature(&self) -> &Signature {
        &self.signature
    }

    /// The recorded graph.
    pub fn graph(&self) -> &Arc<Graph> {
        &self.graph
    }

    /// The nodes of f(x).
    pub fn drift_nodes(&self) -> &[Id] {
        &self.f
    }

    /// The nodes of g(x), column-major (entry `j·n + i` is the i-th component of gⱼ).
    pub fn input_nodes(&self) -> &[Id] {
        &self.g
    }

    /// The nodes of h(x).
    pub fn output_nodes(&self) -> &[Id] {
        &self.h
    }

    /// The kept table of [`System::mixed_lie_term_sizes`].
    pub(crate) fn term_sizes_cache(&self) -> &TermSizesCache {
        &self.term_sizes
    }

    /// The values of the graph's parameters.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// The same system with other parameter values (one per graph parameter, finite).
    pub fn with_params(&self, params: Vec<f64>) -> Result<Self> {
        let mut next = Self::from_graph(
            self.signature.clone(),
            Arc::clone(&self.graph),
            self.f.clone(),
            self.g.clone(),
            self.h.clone(),
            params,
        )?;
        next.validity.clone_from(&self.validity);
        next.rerecord.clone_from(&self.rerecord);
        Ok(next)
    }

    /// The same system with another signature (same dimensions: new names or domain).
    pub fn with_signature(&self, signature: Signature) -> Result<Self> {
        let s = &self.signature;
        if (signature.n(), signature.m(), signature.p()) != (s.n(), s.m(), s.p()) {
            return Err(LieError::DimensionMismatch {
                what: "signature (n + m + p)",
                expected: s.n() + s.m() + s.p(),
                found: signature.n() + signature.m() + signature.p(),
            });
        }
        let mut next = self.clone();
        next.signature = signature;
        Ok(next)
    }

    /// A system built from this one's graph: `build` receives a builder holding this graph
    /// (its node ids unchanged, with `n_inputs` inputs: the states of the new system) and
    /// returns the nodes of the new f, g (column-major) and h, which must fit `signature`,
    /// and anything else it built (nodes of a feedback law, say). This is how feedback laws,
    /// extensions and changes of output are composed: graph → graph, no type nests.
    pub fn compose<T>(
        &self,
        signature: Signature,
        n_inputs: usize,
        build: impl FnOnce(&mut Builder, &Self) -> Result<(Vec<Id>, Vec<Id>, Vec<Id>, T)>,
    ) -> Result<(Self, T)> {
        let mut b = self.graph.extend_with_inputs(n_inputs);
        let (f, g, h, extra) = build(&mut b, self)?;
        let mut composed = Self::from_graph(
            signature,
            Arc::new(b.finish()),
            f,
            g,
            h,
            self.params.clone(),
        )?;
        if let Validity::At(x) = &self.validity {
            composed.validity = Validity::At(x.clone());
        }
        Ok((composed, extra))
    }

    /// The system at x: this one where its graph holds there, otherwise the model recorded
    /// again at x ([`LieError::OutsideRecording`] where it cannot be).
    pub fn at(&self, x: &[f64]) -> Result<Cow<'_, Self>> {
        let holds = match &self.validity {
            Validity::Everywhere => true,
            Validity::At(recorded_at) => recorded_at.as_slice() == x,
            Validity::Guards => {
                let values = eval(&self.graph, x, &self.params)?;
                self.graph
                    .guards()
                    .iter()
                    .all(|guard| guard.holds(values[guard.node.index()]))
            }
        };
        match (&self.rerecord, holds) {
            (_, true) => Ok(Cow::Borrowed(self)),
            (Some(again), false) => Ok(Cow::Owned(again(x)?)),
            (None, false) => Err(LieError::OutsideRecording {
                system: self.signature.name().to_string(),
                point: x.to_vec(),
            }),
        }
    }

    /// The system at x (see [`System::at`]) and its fields there, checked: the point has n
    /// finite components and f, g, h are finite at it. The model is recorded again at most
    /// once per call.
    #[expect(
        clippy::type_complexity,
        reason = "the system and its three fields, private"
    )]
    fn checked_at(&self, x: &[f64]) -> Result<(Cow<'_, Self>, (Vec<f64>, DMatrix<f64>, Vec<f64>))> {
        check_point(x, self.signature.n())?;
        let here = self.at(x)?;
        let fields = here.fields_at(x)?;
        Ok((here, fields))
    }

    /// The nodes of f, then g (column-major), then h.
    fn field_nodes(&self) -> Vec<Id> {
        self.f
            .iter()
            .chain(&self.g)
            .chain(&self.h)
            .copied()
            .collect()
    }

    fn programs(&self) -> Result<&Programs> {
        let built = self.programs.get_or_init(|| {
            let flow_nodes: Vec<Id> = self.f.iter().chain(&self.h).copied().collect();
            Ok(Programs {
                flow: Program::new(&self.graph, &flow_nodes)?,
                fields: Program::new(&self.graph, &self.field_nodes())?,
            })
        });
        built.as_ref().map_err(|e| LieError::from(e.clone()))
    }

    /// f(x), g(x) (n × m, column j is gⱼ) and h(x) at a point, checked finite.
    pub fn fields_at(&self, x: &[f64]) -> Result<(Vec<f64>, DMatrix<f64>, Vec<f64>)> {
        let s = &self.signature;
        let (n, m, p) = (s.n(), s.m(), s.p());
        check_point(x, n)?;
        let here = self.at(x)?;
        let program = &here.programs()?.fields;
        let out: Vec<f64> = program.eval_outputs(x, &here.params)?;
        check_finite(&out[..n], "drift", x)?;
        check_finite(&out[n..n + n * m], "input field", x)?;
        check_finite(&out[n + n * m..], "output", x)?;
        let g = DMatrix::from_column_slice(n, m, &out[n..n + n * m]);
        Ok((out[..n].to_vec(), g, out[n + n * m..n + n * m + p].to_vec()))
    }

    /// The values at x of some nodes of this system's graph (the nodes of a feedback law
    /// built by [`System::compose`], say), checked finite.
    pub fn eval_nodes(&self, x: &[f64], nodes: &[Id]) -> Result<Vec<f64>> {
        check_point(x, self.signature.n())?;
        let program = Program::new(&self.graph, nodes)?;
        let out: Vec<f64> = program.eval_outputs(x, &self.params)?;
        check_finite(&out, "graph nodes", x)?;
        Ok(out)
    }

    /// L_f^k h(x) for k = 0..=order: row k, column i is L_f^k hᵢ(x), by Taylor propagation
    /// along the flow of f (L_f^k h(x₀) = k!·[h(x(t))]_k), any order.
    pub fn lie_derivatives(&self, x: &[f64], order: usize) -> Result<DMatrix<f64>> {
        let p = self.signature.p();
        check_table(order, p)?;
        let (here, _) = self.checked_at(x)?;
        let rows = taylor::lie_derivatives(&here.programs()?.flow, x, &here.params, order)?;
        check_finite(&rows, "Lie derivatives", x)?;
        // `rows` is p × (order + 1), row-major.
        Ok(DMatrix::from_fn(order + 1, p, |k, i| {
            rows[i * (order + 1) + k]
        }))
    }

    /// L_gⱼ L_f^k hᵢ(x) for k = 0..=order: entry k is the p × m matrix `[L_gⱼ L_f^k hᵢ]`,
    /// the derivative of L_f^k h along gⱼ(x) (a tangent carried through the Taylor
    /// propagation), any order.
    pub fn mixed_lie_derivatives(&self, x: &[f64], order: usize) -> Result<Vec<DMatrix<f64>>> {
        let (m, p) = (self.signature.m(), self.signature.p());
        check_table(order, p * m)?;
        let (here, (_, g, _)) = self.checked_at(x)?;
        let flow = &here.programs()?.flow;
        let mut tables = vec![DMatrix::zeros(p, m); order + 1];
        for j in 0..m {
            let gj: Vec<f64> = g.column(j).iter().copied().collect();
            let rows = taylor::directional_lie_derivatives(flow, x, &gj, &here.params, order)?;
            check_finite(&rows, "mixed Lie derivatives", x)?;
            for (k, table) in tables.iter_mut().enumerate() {
                for i in 0..p {
                    table[(i, j)] = rows[i * (order + 1) + k];
                }
            }
        }
        Ok(tables)
    }

    /// Partial derivatives of the Lie derivatives: entry k (k = 0..orders−1) is the
    /// p × `states.len()` matrix whose column c is ∂(L_f^k h)/∂x_s, s = `states[c]`, at x, one Taylor
    /// propagation with a tangent per state asked for. (`states` = 0..n gives the gradients;
    /// the zero tests of the relative degree need only the states the input fields move.)
    pub fn lie_gradients(
        &self,
        x: &[f64],
        orders: usize,
        states: &[usize],
    ) -> Result<Vec<DMatrix<f64>>> {
        let (n, p) = (self.signature.n(), self.signature.p());
        check_table(orders, p * states.len())?;
        let (here, _) = self.checked_at(x)?;
        if let Some(&l) = states.iter().find(|&&l| l >= n) {
            return Err(LieError::IndexOutOfRange {
                what: "state",
                index: l,
                count: n,
            });
        }
        if orders == 0 {
            return Ok(Vec::new());
        }
        let flow = &here.programs()?.flow;
        let order = orders - 1;
        let mut tables = vec![DMatrix::zeros(p, states.len()); orders];
        let mut e = vec![0.0; n];
        for (c, &l) in states.iter().enumerate() {
            e[l] = 1.0;
            let rows = taylor::directional_lie_derivatives(flow, x, &e, &here.params, order)?;
            e[l] = 0.0;
            check_finite(&rows, "gradients of Lie derivatives", x)?;
            for (k, table) in tables.iter_mut().enumerate() {
                for i in 0..p {
                    table[(i, c)] = rows[i * (order + 1) + k];
                }
            }
        }
        Ok(tables)
    }

    /// The graph of ad_f^k gⱼ for k = 0..=order: entry `[k][j]` holds the n nodes of
    /// ad_f^k gⱼ, with ad_f^0 g = g and ad_f^{k+1} g = [f, ad_f^k g], the bracket
    /// [X, Y] = (∂Y/∂x)X − (∂X/∂x)Y built as a graph.
    pub fn ad_graph(&self, order: usize) -> Result<(Graph, Vec<Vec<Vec<Id>>>)> {
        let (n, m) = (self.signature.n(), self.signature.m());
        check_table(order, n * m)?;
        let mut b = self.graph.extend();
        let mut levels = Vec::with_capacity(order + 1);
        let mut current: Vec<Vec<Id>> = (0..m)
            .map(|j| self.g[j * n..(j + 1) * n].to_vec())
            .collect();
        for _ in 0..order {
            let next = current
                .iter()
                .map(|y| jvp::lie_bracket(&mut b, &self.f, y))
                .collect::<lieflow_graph::Result<_>>()?;
            levels.push(std::mem::replace(&mut current, next));
        }
        levels.push(current);
        Ok((b.finish(), levels))
    }

    /// ad_f^k gⱼ(x) for k = 0..=order: entry k is the n × m matrix whose column j is
    /// ad_f^k gⱼ(x) (see [`System::ad_graph`]).
    pub fn ad(&self, x: &[f64], order: usize) -> Result<Vec<DMatrix<f64>>> {
        let (n, m) = (self.signature.n(), self.signature.m());
        let (here, _) = self.checked_at(x)?;
        let (graph, levels) = here.ad_graph(order)?;
        let nodes: Vec<Id> = levels.iter().flatten().flatten().copied().collect();
        let program = Program::new(&graph, &nodes)?;
        let out: Vec<f64> = program.eval_outputs(x, &here.params)?;
        check_finite(&out, "ad_f^k g", x)?;
        Ok((0..=order)
            .map(|k| DMatrix::from_column_slice(n, m, &out[k * n * m..(k + 1) * n * m]))
            .collect())
    }

    /// L_f^k hᵢ for k = 0..=order as a graph: entry `k·p + i` is L_f^k hᵢ(x) = k!·[hᵢ(x(t))]_k,
    /// the Taylor sweep of [`System::lie_derivatives`] run once on the recording scalar
    /// [`Var`] (the coefficients as functions of x₀), so that its nodes are the sweep's own
    /// operations.
    ///
    /// # Errors
    /// [`LieError::NoTableGraph`] where the system's graph does not hold everywhere or the
    /// sweep reads a value (see there).
    pub fn lie_table_graph(&self, order: usize) -> Result<TableGraph> {
        let p = self.signature.p();
        self.record_table("L_f^k h", |programs, x, _| {
            let series = taylor::flow_series::<Var>(&programs.flow, x, &self.params, order)?;
            let mut entries = vec![Var::from(0.0); (order + 1) * p];
            for (i, row) in series.chunks(order + 1).enumerate() {
                for_factorials(row, |k, c, factorial| entries[k * p + i] = c * factorial);
            }
            Ok(entries)
        })
    }

    /// L_gⱼ L_f^k hᵢ for k = 0..=order as a graph: entry `(k·p + i)·m + j` is
    /// L_gⱼ L_f^k hᵢ(x), the tangent sweep of [`System::mixed_lie_derivatives`] (x seeded
    /// x + ε gⱼ(x), on duals of the recording scalar) recorded once.
    ///
    /// # Errors
    /// As [`System::lie_table_graph`].
    pub fn mixed_table_graph(&self, order: usize) -> Result<TableGraph> {
        let (n, m, p) = (self.signature.n(), self.signature.m(), self.signature.p());
        self.record_table("L_g L_f^k h", |programs, x, fields| {
            let g = &fields[n..n + n * m];
            let mut entries = vec![Var::from(0.0); (order + 1) * p * m];
            for (j, gj) in g.chunks(n.max(1)).enumerate().take(m) {
                let seeded: Vec<Dual<Var>> = x
                    .iter()
                    .zip(gj)
                    .map(|(&xi, &gi)| Dual::new(xi, gi))
                    .collect();
                let series =
                    taylor::flow_series::<Dual<Var>>(&programs.flow, &seeded, &self.params, order)?;
                for (i, row) in series.chunks(order + 1).enumerate() {
                    for_factorials(row, |k, c, factorial| {
                        entries[(k * p + i) * m + j] = c.eps * factorial;
                    });
                }
            }
            Ok(entries)
        })
    }

    /// ad_f^k gⱼ for k = 0..=order as a graph: entry `(k·m + j)·n + l` is the l-th component
    /// of ad_f^k gⱼ(x), the brackets of [`System::ad_graph`].
    ///
    /// # Errors
    /// [`LieError::NoTableGraph`] where the system's graph does not hold everywhere.
    pub fn ad_table_graph(&self, order: usize) -> Result<TableGraph> {
        self.check_everywhere("ad_f^k g")?;
        let (graph, levels) = self.ad_graph(order)?;
        Ok(TableGraph {
            graph,
            entries: levels.into_iter().flatten().flatten().collect(),
            fields: self.field_nodes(),
        })
    }

    /// L_f^k hᵢ for k = 0..=order (or, if `mixed`, L_gⱼ L_f^k hᵢ) as a graph by forward mode
    /// ([`jvp::lie_derivative`]): L_f^{k+1} h = (∂L_f^k h/∂x)·f and L_gⱼ L_f^k h =
    /// (∂L_f^k h/∂x)·gⱼ, in the entries' layout of [`System::lie_table_graph`] (resp.
    /// [`System::mixed_table_graph`]). The graphs of forward mode grow fast with the order on
    /// long models, so `None` once the graph has more than `max_nodes` nodes beyond the
    /// system's (or where the system's graph does not hold everywhere).
    pub(crate) fn jvp_table_graph(
        &self,
        mixed: bool,
        order: usize,
        max_nodes: usize,
    ) -> Option<TableGraph> {
        self.check_everywhere("L_f^k h").ok()?;
        let (n, m) = (self.signature.n(), self.signature.m());
        let mut b = self.graph.extend();
        let limit = b.len().saturating_add(max_nodes);
        let mut level = self.h.clone();
        let mut entries = Vec::new();
        for k in 0..=order {
            if mixed {
                let per_input: Vec<Vec<Id>> = (0..m)
                    .map(|j| jvp::lie_derivative(&mut b, &level, &self.g[j * n..(j + 1) * n]))
                    .collect::<lieflow_graph::Result<_>>()
                    .ok()?;
                for i in 0..level.len() {
                    entries.extend(per_input.iter().map(|l| l[i]));
                }
            } else {
                entries.extend_from_slice(&level);
            }
            if b.len() > limit {
                return None;
            }
            if k < order {
                level = jvp::lie_derivative(&mut b, &level, &self.f).ok()?;
            }
        }
        Some(TableGraph {
            graph: b.finish(),
            entries,
            fields: self.field_nodes(),
        })
    }

    /// Errors unless the graph holds at every point.
    fn check_everywhere(&self, table: &'static str) -> Result<()> {
        let reason = match self.validity {
            Validity::Everywhere => return Ok(()),
            Validity::Guards => "the model branched while it was recorded",
            Validity::At(_) => "the model read a value while it was recorded",
        };
        Err(LieError::NoTableGraph {
            system: self.signature.name().to_string(),
            table,
            reason,
        })
    }

    /// Records `table` — given the flow and field programs, the states and the values of f,
    /// g and h, all on the recording scalar — at the centre of the domain, into a
    /// [`TableGraph`].
    fn record_table(
        &self,
        name: &'static str,
        table: impl FnOnce(&Programs, &[Var], &[Var]) -> Result<Vec<Var>>,
    ) -> Result<TableGraph> {
        self.check_everywhere(name)?;
        let programs = self.programs()?;
        let centre = domain_centre(&self.signature);
        let mut built = Ok(0);
        let recording = record(&centre, &[], |x, _| {
            let run = || -> Result<(Vec<Var>, usize)> {
                let fields = &programs.fields;
                let at: Vec<Var> = fields.eval_outputs(x, &self.params)?;
                let mut out = table(programs, x, &at)?;
                let count = out.len();
                out.extend(at);
                Ok((out, count))
            };
            match run() {
                Ok((out, count)) => {
                    built = Ok(count);
                    out
                }
                Err(e) => {
                    built = Err(e);
                    Vec::new()
                }
            }
        })?;
        let count = built?;
        if recording.reads_values || !recording.graph.guards().is_empty() {
            return Err(LieError::NoTableGraph {
                system: self.signature.name().to_string(),
                table: name,
                reason: "its Taylor sweep reads values (|u| or a linear solve)",
            });
        }
        let Recording {
            graph, mut outputs, ..
        } = recording;
        let fields = outputs.split_off(count);
        Ok(TableGraph {
            graph,
            entries: outputs,
            fields,
        })
    }

    /// Evaluates the program part `range` of the fields at a generic scalar point.
    fn eval_part<S: Scalar>(&self, x: &[S], range: std::ops::Range<usize>, out: &mut [S]) {
        // A graph that holds everywhere is evaluated without looking at the point, so that a
        // recording of this evaluation (a family of its fields, say) reads no value.
        let here = match self.validity {
            Validity::Everywhere => Ok(Cow::Borrowed(self)),
            _ => self.at(&x.iter().map(|v| v.re()).collect::<Vec<f64>>()),
        };
        let result = here.and_then(|here| {
            let program = &here.programs()?.fields;
            let values = eval(program.graph(), x, &here.params)?;
            for (o, id) in out.iter_mut().zip(&program.outputs()[range.clone()]) {
                *o = values[id.index()];
            }
            Ok(())
        });
        if result.is_err() {
            out.fill(S::from(f64::NAN));
        }
    }
}

/// The centre of a signature's sampling box: where models are recorded.
fn domain_centre(signature: &Signature) -> Vec<f64> {
    let domain = signature.domain();
    domain
        .lo()
        .iter()
        .zip(domain.hi())
        .map(|(lo, hi)| 0.5 * (lo + hi))
        .collect()
}

/// Calls `put(k, c_k, k!)` for the coefficients c_0, c_1, … of `row`, with k! computed as
/// [`taylor::lie_derivatives`] computes it (1·1·2·3⋯k in `f64`).
fn for_factorials<C: Copy>(row: &[C], mut put: impl FnMut(usize, C, f64)) {
    let mut factorial = 1.0;
    for (k, &c) in row.iter().enumerate() {
        if k > 0 {
            factorial *= k as f64;
        }
        put(k, c, factorial);
    }
}

/// The graph's values, checked finite.
fn check_finite(values: &[f64], quantity: &'static str, x: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(LieError::NonFinite {
            quantity,
            point: x.to_vec(),
        })
    }
}

/// Records f, g and h of `model` at `x`; keeps `again` where the graph is exact only near x.
fn record_model<Sys: ControlAffine + ?Sized>(
    model: &Sys,
    x: &[f64],
    again: Option<Arc<Rerecord>>,
) -> Result<System> {
    let signature = model.signature().clone();
    let (n, m, p) = (signature.n(), signature.m(), signature.p());
    let Recording {
        graph,
        outputs,
        reads_values,
    } = record(x, &[], |vars, _| {
        let mut out = vec![Var::from(0.0); n + n * m + p];
        let (f, rest) = out.split_at_mut(n);
        let (g, h) = rest.split_at_mut(n * m);
        model.drift(vars, f);
        model.input_fields(vars, g);
        model.output(vars, h);
        out
    })?;
    let mut system = System::from_graph(
        signature,
        Arc::new(graph),
        outputs[..n].to_vec(),
        outputs[n..n + n * m].to_vec(),
        outputs[n + n * m..].to_vec(),
        Vec::new(),
    )?;
    if reads_values {
        system.validity = Validity::At(x.to_vec());
    }
    system.rerecord = again;
    Ok(system)
}

/// A system evaluates its graph on any scalar, so every generic algorithm runs on it.
impl ControlAffine for System {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn as_system(&self) -> Option<&System> {
        Some(self)
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.eval_part(x, 0..self.f.len(), f);
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let n = self.f.len();
        self.eval_part(x, n..n + self.g.len(), g);
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        let start = self.f.len() + self.g.len();
        self.eval_part(x, start..start + self.h.len(), y);
    }
}
