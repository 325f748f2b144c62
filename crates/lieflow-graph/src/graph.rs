//! The graph: a list of [`Op`] nodes in topological order, built by a [`Builder`] that merges
//! repeated nodes and folds constants.

use std::collections::HashMap;
use std::sync::Arc;

use crate::error::{GraphError, Result};
use crate::guard::Guard;
use crate::op::{Fun, Id, Op};

/// A recorded computation: nodes in topological order (operands before the nodes that read
/// them), `n_inputs` inputs and `n_params` parameters, and the [`Guard`]s under which it holds.
/// A graph names no outputs: the system or program that uses it lists the nodes it reads.
/// Immutable once built; share it with [`Arc`].
#[derive(Debug, Clone, PartialEq)]
pub struct Graph {
    nodes: Vec<Op>,
    n_inputs: usize,
    n_params: usize,
    guards: Vec<Guard>,
}

impl Graph {
    /// The nodes, in topological order.
    pub fn nodes(&self) -> &[Op] {
        &self.nodes
    }

    /// The node `id`.
    pub fn op(&self, id: Id) -> &Op {
        &self.nodes[id.index()]
    }

    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// The number of parameters.
    pub fn n_params(&self) -> usize {
        self.n_params
    }

    /// The branch conditions the recording took (empty for a graph without branches).
    pub fn guards(&self) -> &[Guard] {
        &self.guards
    }

    /// A builder that extends this graph (its nodes keep their ids).
    pub fn extend(&self) -> Builder {
        let mut builder = Builder::new(self.n_inputs, self.n_params);
        for op in &self.nodes {
            builder.push_verbatim(op.clone());
        }
        builder.guards = self.guards.clone();
        builder
    }

    /// A builder that extends this graph with more inputs (`n_inputs ≥` this graph's): the
    /// nodes keep their ids, the new inputs follow the old ones.
    pub fn extend_with_inputs(&self, n_inputs: usize) -> Builder {
        let mut builder = self.extend();
        builder.n_inputs = builder.n_inputs.max(n_inputs);
        builder
    }

    /// The graph shared.
    pub fn into_shared(self) -> Arc<Self> {
        Arc::new(self)
    }
}

/// The hash key of a node: its operation with constants compared bit for bit.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Key {
    Input(u32),
    Param(u32),
    Const(u64),
    Add(Id, Id),
    Sub(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Neg(Id),
    Powf(Id, u64),
    Unary(Fun, Id),
    Atan2(Id, Id),
    Solve(u32, u32, Arc<[Id]>),
    SolveOut(Id, u32),
}

impl Key {
    fn of(op: &Op) -> Self {
        match op {
            Op::Input(i) => Key::Input(*i),
            Op::Param(j) => Key::Param(*j),
            Op::Const(c) => Key::Const(c.to_bits()),
            Op::Add(a, b) => Key::Add(*a.min(b), *a.max(b)),
            Op::Sub(a, b) => Key::Sub(*a, *b),
            Op::Mul(a, b) => Key::Mul(*a.min(b), *a.max(b)),
            Op::Div(a, b) => Key::Div(*a, *b),
            Op::Neg(a) => Key::Neg(*a),
            Op::Powf(a, e) => Key::Powf(*a, e.to_bits()),
            Op::Unary(f, a) => Key::Unary(*f, *a),
            Op::Atan2(y, x) => Key::Atan2(*y, *x),
            Op::Solve { n, r, args } => Key::Solve(*n, *r, args.clone()),
            Op::SolveOut(s, k) => Key::SolveOut(*s, *k),
        }
    }
}

/// Builds a [`Graph`] node by node. Every node is merged with an equal earlier one (value
/// numbering; sums and products are commutative), operations on constants are folded in
/// `f64`, and the exact identities a + 0 = a, a·1 = a, a·(−1) = −a, a·0 = 0, a/1 = a,
/// a − a = 0, −(−a) = a are applied, so that the graphs the transforms build (derivatives are
/// full of zeros and ones) stay small. a·0 = 0 and a − a = 0 hold for finite a: a system
/// checks that f, g and h are finite at a point before it differentiates there. Nothing is
/// folded through a division (0/b stays, so that b = 0 still gives NaN).
#[derive(Debug, Clone)]
pub struct Builder {
    nodes: Vec<Op>,
    index: HashMap<Key, Id>,
    n_inputs: usize,
    n_params: usize,
    guards: Vec<Guard>,
}

impl Builder {
    /// An empty graph of `n_inputs` inputs and `n_params` parameters.
    pub fn new(n_inputs: usize, n_params: usize) -> Self {
        Self {
            nodes: Vec::new(),
            index: HashMap::new(),
            n_inputs,
            n_params,
            guards: Vec::new(),
        }
    }

    /// The graph built so far.
    pub fn finish(self) -> Graph {
        Graph {
            nodes: self.nodes,
            n_inputs: self.n_inputs,
            n_params: self.n_params,
            guards: self.guards,
        }
    }

    /// The node `id` built so far.
    pub fn op(&self, id: Id) -> &Op {
        &self.nodes[id.index()]
    }

    /// The number of nodes built so far.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no node has been built.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// The number of parameters.
    pub fn n_params(&self) -> usize {
        self.n_params
    }

    /// Records a branch condition.
    pub fn guard(&mut self, guard: Guard) {
        if !self.guards.contains(&guard) {
            self.guards.push(guard);
        }
    }

    /// Which nodes below the highest of `outputs` the outputs depend on (an output itself, an
    /// operand of a node that is; a solve entry depends on its head, an operand). `outputs`
    /// must be nodes of the builder.
    pub(crate) fn live(&self, outputs: &[Id]) -> Vec<bool> {
        let limit = outputs.iter().map(|id| id.index() + 1).max().unwrap_or(0);
        let mut live = vec![false; limit];
        for id in outputs {
            live[id.index()] = true;
        }
        for i in (0..limit).rev() {
            if live[i] {
                for a in self.nodes[i].operands().as_slice() {
                    live[a.index()] = true;
                }
            }
        }
        live
    }

    /// The value of a constant node.
    pub fn constant_value(&self, id: Id) -> Option<f64> {
        match self.nodes[id.index()] {
            Op::Const(c) => Some(c),
            _ => None,
        }
    }

    /// Appends `op`, or returns the equal node already there.
    pub(crate) fn push_verbatim(&mut self, op: Op) -> Id {
        let key = Key::of(&op);
        if let Some(&id) = self.index.get(&key) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).unwrap_or(u32::MAX));
        self.nodes.push(op);
        self.index.insert(key, id);
        id
    }

    /// The input xᵢ. An index past the inputs declared extends them to i + 1, so that every
    /// input node of a graph is below [`Graph::n_inputs`] (a system built on the graph then
    /// reports the count that does not match its states).
    pub fn input(&mut self, i: usize) -> Id {
        self.n_inputs = self.n_inputs.max(i + 1);
        self.push_verbatim(Op::Input(i as u32))
    }

    /// The parameter pⱼ. An index past the parameters declared extends them to j + 1, as for
    /// [`Builder::input`].
    pub fn param(&mut self, j: usize) -> Id {
        self.n_params = self.n_params.max(j + 1);
        self.push_verbatim(Op::Param(j as u32))
    }

    /// The constant c.
    pub fn constant(&mut self, c: f64) -> Id {
        self.push_verbatim(Op::Const(c))
    }

    /// a + b.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.constant_value(a), self.constant_value(b)) {
            (Some(x), Some(y)) => self.constant(x + y),
            (Some(0.0), _) => b,
            (_, Some(0.0)) => a,
            _ => self.push_verbatim(Op::Add(a, b)),
        }
    }

    /// a − b.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        match (self.constant_value(a), self.constant_value(b)) {
            (Some(x), Some(y)) => self.constant(x - y),
            (Some(0.0), _) => self.neg(b),
            (_, Some(0.0)) => a,
            _ if a == b => self.constant(0.0),
            _ => self.push_verbatim(Op::Sub(a, b)),
        }
    }

    /// a·b.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.constant_value(a), self.constant_value(b)) {
            (Some(x), Some(y)) => self.constant(x * y),
            (Some(0.0), _) | (_, Some(0.0)) => self.constant(0.0),
            (Some(1.0), _) => b,
            (_, Some(1.0)) => a,
            (Some(-1.0), _) => self.neg(b),
            (_, Some(-1.0)) => self.neg(a),
            _ => self.push_verbatim(Op::Mul(a, b)),
        }
    }

    /// a/b.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.constant_value(a), self.constant_value(b)) {
            (Some(x), Some(y)) => self.constant(x / y),
            (_, Some(1.0)) => a,
            _ => self.push_verbatim(Op::Div(a, b)),
        }
    }

    /// −a.
    pub fn neg(&mut self, a: Id) -> Id {
        match self.nodes[a.index()] {
            Op::Const(c) => self.constant(-c),
            Op::Neg(inner) => inner,
            _ => self.push_verbatim(Op::Neg(a)),
        }
    }

    /// aⁿ as products by binary exponentiation (1/a^|n| for n < 0, the constant 1 for n = 0).
    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        if let Some(c) = self.constant_value(a) {
            return self.constant(c.powi(n));
        }
        let mut m = n.unsigned_abs();
        let mut acc: Option<Id> = None;
        let mut base = a;
        while m > 0 {
            if m & 1 == 1 {
                acc = Some(match acc {
                    Some(p) => self.mul(p, base),
                    None => base,
                });
            }
            m >>= 1;
            if m > 0 {
                base = self.mul(base, base);
            }
        }
        let one = self.constant(1.0);
        let p = acc.unwrap_or(one);
        if n < 0 { self.div(one, p) } else { p }
    }

    /// uᵃ: [`Builder::powi`] where a is an integer (within `i32`), [`Op::Powf`] otherwise.
    pub fn powf(&mut self, u: Id, a: f64) -> Id {
        if a.fract() == 0.0 && a.abs() <= f64::from(i32::MAX) {
            return self.powi(u, a as i32);
        }
        match self.constant_value(u) {
            Some(c) => self.constant(c.powf(a)),
            None => self.push_verbatim(Op::Powf(u, a)),
        }
    }

    /// φ(u).
    pub fn unary(&mut self, fun: Fun, u: Id) -> Id {
        match self.constant_value(u) {
            Some(c) => self.constant(fun.eval(c)),
            None => self.push_verbatim(Op::Unary(fun, u)),
        }
    }

    /// atan2(y, x).
    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        match (self.constant_value(y), self.constant_value(x)) {
            (Some(a), Some(b)) => self.constant(a.atan2(b)),
            _ => self.push_verbatim(Op::Atan2(y, x)),
        }
    }

    /// X = A⁻¹B for A n×n (`a`, row-major) and B n×r (`b`, row-major, r = b.len()/n): the
    /// n·r entries of X, row-major.
    ///
    /// # Errors
    ///
    /// [`GraphError::DimensionMismatch`] unless n ≥ 1, `a.len()` = n² and `b.len()` is a
    /// multiple of n; [`GraphError::NoSuchNode`] if an entry is not a node of the builder.
    pub fn solve(&mut self, n: usize, a: &[Id], b: &[Id]) -> Result<Vec<Id>> {
        if n == 0 || a.len() != n * n {
            return Err(GraphError::DimensionMismatch {
                what: "solve matrix (n·n entries, n ≥ 1)",
                expected: n * n,
                found: a.len(),
            });
        }
        if !b.len().is_multiple_of(n) {
            return Err(GraphError::DimensionMismatch {
                what: "solve right-hand side (a multiple of n entries)",
                expected: n * (b.len() / n + 1),
                found: b.len(),
            });
        }
        if let Some(id) = a.iter().chain(b).find(|id| id.index() >= self.len()) {
            return Err(GraphError::NoSuchNode {
                index: id.index(),
                len: self.len(),
            });
        }
        let r = b.len() / n;
        if r == 0 {
            return Ok(Vec::new());
        }
        let args: Arc<[Id]> = a.iter().chain(b).copied().collect();
        let head = self.push_verbatim(Op::Solve {
            n: n as u32,
            r: r as u32,
            args,
        });
        let mut out = Vec::with_capacity(n * r);
        out.push(head);
        for k in 1..n * r {
            out.push(self.push_verbatim(Op::SolveOut(head, k as u32)));
        }
        Ok(out)
    }

    /// Σ terms (0 for none).
    pub fn sum(&mut self, terms: &[Id]) -> Id {
        let zero = self.constant(0.0);
        terms.iter().fold(zero, |acc, &t| self.add(acc, t))
    }

    /// Σᵢ aᵢ bᵢ (0 for none).
    pub fn dot(&mut self, a: &[Id], b: &[Id]) -> Id {
        debug_assert_eq!(a.len(), b.len());
        let zero = self.constant(0.0);
        a.iter().zip(b).fold(zero, |acc, (&x, &y)| {
            let p = self.mul(x, y);
            self.add(acc, p)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_nodes_are_merged_and_constants_folded() {
        let mut b = Builder::new(2, 0);
        let (x, y) = (b.input(0), b.input(1));
        let s1 = b.add(x, y);
        let s2 = b.add(y, x);
        assert_eq!(s1, s2);
        let zero = b.constant(0.0);
        let one = b.constant(1.0);
        assert_eq!(b.mul(s1, one), s1);
        assert_eq!(b.mul(s1, zero), zero);
        assert_eq!(b.sub(s1, s1), zero);
        let two = b.constant(2.0);
        let three = b.constant(3.0);
        let five = b.add(two, three);
        assert_eq!(b.constant_value(five), Some(5.0));
        let nn = b.neg(x);
        assert_eq!(b.neg(nn), x);
    }

    #[test]
    fn integer_powers_are_products() {
        let mut b = Builder::new(1, 0);
        let x = b.input(0);
        let x5 = b.powi(x, 5);
        let g = b.finish();
        assert!(matches!(g.op(x5), Op::Mul(..)));
        assert!(!g.nodes().iter().any(|op| matches!(op, Op::Powf(..))));
    }

    #[test]
    fn a_solve_has_one_node_per_entry() {
        let mut b = Builder::new(4, 0);
        let a: Vec<Id> = (0..4).map(|i| b.input(i)).collect();
        let one = b.constant(1.0);
        let x = b.solve(2, &a, &[one, one]).expect("sizes");
        assert_eq!(x.len(), 2);
        assert!(matches!(b.op(x[1]), Op::SolveOut(h, 1) if *h == x[0]));
    }
}
