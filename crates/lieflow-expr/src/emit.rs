//! A model's expressions compiled straight into the runtime graph.
//!
//! Every node of an expression's tree becomes a node of **one** [`Builder`], shared by the
//! defs and by f, g and h, so a def is computed once and the builder merges repeated
//! sub-expressions. The translation:
//!
//! | expression | graph |
//! |---|---|
//! | a number, `pi`, `e`, a state | `constant(c)`, `input(i)` |
//! | a parameter | `param(j)` (a graph parameter), or its value where it fixes an exponent |
//! | `-a`, `a + b`, `a - b`, `a * b`, `a / b` | `neg`, `add`, `sub`, `mul`, `div` |
//! | `a ^ c`, `pow(a, c)` with c free of the states | `powf(a, c)`: products by binary exponentiation for an integer c, `Powf` otherwise |
//! | `c ^ b` for a constant c > 0 | exp(b · ln c) |
//! | `a ^ b` | exp(ln a · b) |
//! | `f(a)` | the [`Fun`] of the same name; `log10(a)` is ln(a) / ln 10 (`f64::log10` of a constant) |
//! | `atan2(y, x)` | `atan2(y, x)` |
//!
//! **Exponents.** An exponent that does not depend on the states is a number when the file is
//! compiled: `x^2` is x·x, defined for every x, while the general aᵇ = exp(b ln a) is defined
//! for a > 0 only. So a parameter that appears in such an exponent (directly or through a
//! def) decides which operation the model applies; it is a *shape parameter*, compiled as its
//! value, and not a parameter of the graph. Every other parameter is a graph parameter,
//! whose value can change without compiling again ([`System::with_params`]).
//!
//! **Values.** Each node computes the `f64` operation of the expression it came from, with
//! three exceptions: `log10(a)` of a non-constant a is ln(a)/ln 10 (a unit or two in the
//! last place from `f64::log10`), a variable power is exp(ln a · b) (a rounding error of about |b ln a|·ε from
//! `f64::powf`), and an integer power is a product by binary exponentiation (what `f64::powi`
//! computes, with a rounding error that grows like log₂ n · ε). The builder's identities
//! (a·0 = 0, a − a = 0, …) hold for finite a, so `0*(1/x)` is 0 at x = 0 too.
//!
//! **Denominators.** A denominator that does not depend on the states and is 0 with the
//! parameters given (a literal 0, `p - 1.3` at p = 1.3, `x - x`) is refused at its line and
//! column ([`ErrorKind::ZeroDenominator`]). One that vanishes identically only by an
//! identity the builder does not apply (sin² x + cos² x − 1) is left to evaluation, where it
//! is a non-finite value.
//!
//! [`System::with_params`]: lieflow_core::System::with_params

use std::ops::Range;

use lieflow_core::graph::{Builder, Fun, Graph, Id};

use crate::ast::{BinaryOp, Expr, ExprKind};
use crate::compile::{Parsed, Resolved, Symbol};
use crate::error::{ErrorKind, Result};
use crate::function::{Binary, Function, Unary};
use crate::source::Source;

/// The nodes of a model's expressions in one graph under construction.
pub(crate) struct Emitted<'r> {
    /// Every expression with its node: the defs in dependency order, then f, g and h.
    pub(crate) labelled: Vec<(&'r Parsed, Id)>,
    /// The nodes of f (n), g (column-major) and h.
    pub(crate) fields: [Vec<Id>; 3],
    /// Every denominator.
    pub(crate) denominators: Denominators,
}

/// The offset in the file and the node of every denominator of a model, in the order of
/// [`Emitted::labelled`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Denominators(Vec<(usize, Id)>);

impl Resolved {
    /// Appends every def (in dependency order) and every entry of f, g and h to `builder`,
    /// whose inputs are the states and whose parameters are the
    /// [graph parameters](Resolved::graph_params).
    pub(crate) fn emit<'r>(&'r self, source: &Source<'_>, builder: &mut Builder) -> Emitted<'r> {
        let mut emitter = Emitter {
            resolved: self,
            builder,
            defs: vec![None; self.defs.len()],
            denominators: Denominators::default(),
        };
        let mut labelled =
            Vec::with_capacity(self.defs.len() + self.f.len() + self.g.len() + self.h.len());
        for &d in &self.def_order {
            let node = emitter.parsed(source, &self.defs[d]);
            emitter.defs[d] = Some(node);
            labelled.push((&self.defs[d], node));
        }
        let fields = [&self.f, &self.g, &self.h].map(|part| {
            part.iter()
                .map(|parsed| {
                    let node = emitter.parsed(source, parsed);
                    labelled.push((parsed, node));
                    node
                })
                .collect()
        });
        Emitted {
            labelled,
            fields,
            denominators: emitter.denominators,
        }
    }
}

impl Denominators {
    /// Refuses the first denominator that reads no state and is 0 at the parameters
    /// `params`, at its line and column. `graph` is the finished graph of the builder the
    /// nodes were emitted into.
    pub(crate) fn check(&self, source: &Source<'_>, graph: &Graph, params: &[f64]) -> Result<()> {
        let mut reads_state = vec![false; graph.len()];
        for (k, op) in graph.nodes().iter().enumerate() {
            reads_state[k] = matches!(op, lieflow_core::graph::Op::Input(_))
                || op
                    .operands()
                    .as_slice()
                    .iter()
                    .any(|a| reads_state[a.index()]);
        }
        // The nodes that read no state have the same value at every point: evaluate at 0.
        let zeros = vec![0.0; graph.n_inputs()];
        let Ok(values) = lieflow_core::graph::eval(graph, &zeros, params) else {
            return Ok(());
        };
        match self
            .0
            .iter()
            .find(|(_, node)| !reads_state[node.index()] && values[node.index()] == 0.0)
        {
            Some(&(offset, _)) => Err(source.error_at(offset, ErrorKind::ZeroDenominator)),
            None => Ok(()),
        }
    }
}

/// The translation of one model's expressions into a builder.
struct Emitter<'r, 'b> {
    resolved: &'r Resolved,
    builder: &'b mut Builder,
    /// The node of each def emitted so far.
    defs: Vec<Option<Id>>,
    denominators: Denominators,
}

impl Emitter<'_, '_> {
    fn parsed(&mut self, source: &Source<'_>, parsed: &Parsed) -> Id {
        let at =
            |span: &Range<usize>| source.offset_in_string(&parsed.span, &parsed.text, span.start);
        self.expr(&parsed.expr, &at)
    }

    /// The node of `expr` (the tree's height is bounded by the parser, so the recursion is
    /// shallow; a long sum is one [`ExprKind::Chain`]). Names were checked by
    /// [`Resolved::new`]; `at` maps a span of the expression to an offset in the file.
    fn expr(&mut self, expr: &Expr, at: &dyn Fn(&Range<usize>) -> usize) -> Id {
        match &expr.kind {
            ExprKind::Number(v) => self.builder.constant(*v),
            ExprKind::Name(name) => match self.resolved.symbol(name) {
                Some(Symbol::State(i)) => self.builder.input(i),
                Some(Symbol::Param(j)) => self.builder.param(j),
                Some(Symbol::Value(v)) => self.builder.constant(v),
                Some(Symbol::Def(k)) => match self.defs.get(k).copied().flatten() {
                    Some(node) => node,
                    None => self.builder.constant(f64::NAN),
                },
                None => self.builder.constant(f64::NAN),
            },
            ExprKind::Neg(a) => {
                let a = self.expr(a, at);
                self.builder.neg(a)
            }
            ExprKind::Binary(op, a, b) => {
                let a = self.expr(a, at);
                self.arithmetic(*op, a, b, at)
            }
            ExprKind::Chain(first, rest) => {
                let mut acc = self.expr(first, at);
                for (op, b) in rest {
                    acc = self.arithmetic(*op, acc, b, at);
                }
                acc
            }
            ExprKind::Call { name, args, .. } => match (Function::named(name), args.as_slice()) {
                (Some(Function::Unary(f)), [a]) => {
                    let a = self.expr(a, at);
                    self.unary(f, a)
                }
                (Some(Function::Binary(Binary::Pow)), [a, b]) => {
                    let a = self.expr(a, at);
                    self.pow(a, b, at)
                }
                (Some(Function::Binary(Binary::Atan2)), [y, x]) => {
                    let (y, x) = (self.expr(y, at), self.expr(x, at));
                    self.builder.atan2(y, x)
                }
                _ => self.builder.constant(f64::NAN),
            },
        }
    }

    /// a ∘ b, noting a denominator.
    fn arithmetic(
        &mut self,
        op: BinaryOp,
        a: Id,
        b_expr: &Expr,
        at: &dyn Fn(&Range<usize>) -> usize,
    ) -> Id {
        match op {
            BinaryOp::Pow => self.pow(a, b_expr, at),
            BinaryOp::Div => {
                let b = self.expr(b_expr, at);
                self.denominators.0.push((at(&b_expr.span), b));
                self.builder.div(a, b)
            }
            BinaryOp::Add | BinaryOp::Sub | BinaryOp::Mul => {
                let b = self.expr(b_expr, at);
                match op {
                    BinaryOp::Add => self.builder.add(a, b),
                    BinaryOp::Sub => self.builder.sub(a, b),
                    _ => self.builder.mul(a, b),
                }
            }
        }
    }

    /// aᵇ: `powf(a, c)` for an exponent whose node is a constant c (an exponent free of the
    /// states is: its parameters are shape parameters), exp(b · ln c) for a constant base
    /// c > 0, exp(ln a · b) otherwise.
    fn pow(&mut self, a: Id, b: &Expr, at: &dyn Fn(&Range<usize>) -> usize) -> Id {
        let exponent = self.expr(b, at);
        if let Some(c) = self.builder.constant_value(exponent) {
            return self.builder.powf(a, c);
        }
        match self.builder.constant_value(a) {
            Some(c) if c > 0.0 => {
                let ln_c = self.builder.constant(c.ln());
                let product = self.builder.mul(exponent, ln_c);
                self.builder.unary(Fun::Exp, product)
            }
            _ => {
                let ln_a = self.builder.unary(Fun::Ln, a);
                let product = self.builder.mul(ln_a, exponent);
                self.builder.unary(Fun::Exp, product)
            }
        }
    }

    /// f(a): the [`Fun`] of the same name, or an exact expression through them.
    fn unary(&mut self, f: Unary, a: Id) -> Id {
        let fun = match f {
            Unary::Sin => Fun::Sin,
            Unary::Cos => Fun::Cos,
            Unary::Tan => Fun::Tan,
            Unary::Asin => Fun::Asin,
            Unary::Acos => Fun::Acos,
            Unary::Atan => Fun::Atan,
            Unary::Sinh => Fun::Sinh,
            Unary::Cosh => Fun::Cosh,
            Unary::Tanh => Fun::Tanh,
            Unary::Exp => Fun::Exp,
            Unary::Ln => Fun::Ln,
            Unary::Sqrt => Fun::Sqrt,
            // The branch +a at a = 0 (derivative +1), on values and on Taylor series.
            Unary::Abs => Fun::Abs,
            Unary::Log10 => {
                if let Some(c) = self.builder.constant_value(a) {
                    return self.builder.constant(c.log10());
                }
                let ln_a = self.builder.unary(Fun::Ln, a);
                let ln_10 = self.builder.constant(std::f64::consts::LN_10);
                return self.builder.div(ln_a, ln_10);
            }
        };
        self.builder.unary(fun, a)
    }
}
