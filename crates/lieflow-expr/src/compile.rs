//! From a [`Document`] to expressions ready for the graph: names resolved, defs ordered,
//! shape parameters found (the compilation itself is [`crate::emit`]).

use std::collections::HashMap;
use std::ops::Range;

use crate::ast::{BinaryOp, Expr, ExprKind};
use crate::document::{Document, ExprText, Named};
use crate::error::{ErrorKind, Location, Result};
use crate::function::{self, Function};
use crate::parse::parse_expression;
use crate::source::Source;

/// What a name in an expression stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Symbol {
    /// The state xᵢ.
    State(usize),
    /// Graph parameter j.
    Param(usize),
    /// A shape parameter or a constant: its value.
    Value(f64),
    /// Def number k.
    Def(usize),
}

/// One expression of the file: where it is, what it says, and its tree.
#[derive(Debug, Clone)]
pub struct Parsed {
    /// The label of the expression: `defs.px`, `f.theta`, `g.v.theta`, `h.y1`.
    pub label: String,
    /// Its text.
    pub text: String,
    /// The span of its TOML value.
    pub span: Range<usize>,
    /// Its tree.
    pub expr: Expr,
}

/// A model file's expressions, parsed and resolved, ready to compile into a graph.
pub struct Resolved {
    symbols: HashMap<String, Symbol>,
    /// The parameters of the graph (those that fix no exponent), in the file's order, with
    /// their values.
    graph_params: Vec<(String, f64)>,
    /// Whether each def reads no state (directly or through other defs).
    def_state_free: Vec<bool>,
    /// The defs, in the file's order.
    pub defs: Vec<Parsed>,
    /// The defs in an order where each comes after the defs it uses.
    pub def_order: Vec<usize>,
    /// The defs each def uses.
    def_uses: Vec<Vec<usize>>,
    /// f, one per state.
    pub f: Vec<Parsed>,
    /// g, column-major: entry `j * n + i`.
    pub g: Vec<Parsed>,
    /// h.
    pub h: Vec<Parsed>,
}

/// Checks that `name` is an identifier.
fn check_identifier(source: &Source<'_>, named: &Named) -> Result<()> {
    let mut chars = named.name.chars();
    let ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(source.error_at(
            named.span.start,
            ErrorKind::InvalidName {
                name: named.name.clone(),
            },
        ))
    }
}

/// Records the names of one namespace, refusing duplicates (and, for names usable in
/// expressions, functions and constants).
struct Namespace<'s, 'a> {
    source: &'s Source<'a>,
    seen: HashMap<String, Location>,
    in_expressions: bool,
}

impl<'s, 'a> Namespace<'s, 'a> {
    fn new(source: &'s Source<'a>, in_expressions: bool) -> Self {
        Self {
            source,
            seen: HashMap::new(),
            in_expressions,
        }
    }

    fn add(&mut self, named: &Named) -> Result<()> {
        check_identifier(self.source, named)?;
        let at = named.span.start;
        if self.in_expressions
            && (Function::named(&named.name).is_some() || function::constant(&named.name).is_some())
        {
            return Err(self.source.error_at(
                at,
                ErrorKind::ReservedName {
                    name: named.name.clone(),
                },
            ));
        }
        if let Some(first) = self.seen.get(&named.name) {
            return Err(self.source.error_at(
                at,
                ErrorKind::DuplicateName {
                    name: named.name.clone(),
                    first: *first,
                },
            ));
        }
        self.seen
            .insert(named.name.clone(), self.source.location(at));
        Ok(())
    }
}

/// Checks the length of a list of entries.
fn check_count(
    source: &Source<'_>,
    what: String,
    span: &Range<usize>,
    expected: usize,
    found: usize,
) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(source.error_at(
            span.start,
            ErrorKind::WrongCount {
                what,
                expected,
                found,
            },
        ))
    }
}

/// Parses one expression, mapping a syntax error to its place in the file.
fn parse_one(source: &Source<'_>, label: String, text: &ExprText) -> Result<Parsed> {
    match parse_expression(&text.text) {
        Ok(expr) => Ok(Parsed {
            label,
            text: text.text.clone(),
            span: text.span.clone(),
            expr,
        }),
        Err(e) => Err(source.error_at(
            source.offset_in_string(&text.span, &text.text, e.offset),
            ErrorKind::Syntax {
                expected: e.expected,
                found: e.found,
            },
        )),
    }
}

impl Resolved {
    /// Checks names and counts, parses every expression and orders the defs. `params` are
    /// the parameter values after the overrides.
    pub fn new(source: &Source<'_>, doc: &Document, params: &[(String, f64)]) -> Result<Self> {
        let n = doc.states.len();
        let m = doc.inputs.len();
        // States, parameters and defs share the namespace of expressions.
        let mut names = Namespace::new(source, true);
        for s in &doc.states {
            names.add(s)?;
        }
        for (p, _) in &doc.params {
            names.add(p)?;
        }
        for (d, _) in &doc.defs {
            names.add(d)?;
        }
        let mut inputs = Namespace::new(source, false);
        for u in &doc.inputs {
            inputs.add(u)?;
        }
        // A name means one thing: an input may not be named like a state, a parameter or a
        // def either (the error at the later of the two in the file).
        let mut all: Vec<&Named> = doc
            .states
            .iter()
            .chain(doc.params.iter().map(|(p, _)| p))
            .chain(doc.defs.iter().map(|(d, _)| d))
            .chain(&doc.inputs)
            .collect();
        all.sort_by_key(|named| named.span.start);
        let mut everything = Namespace::new(source, false);
        for named in all {
            everything.add(named)?;
        }
        check_count(
            source,
            "`f` (one per state)".into(),
            &doc.f.span,
            n,
            doc.f.items.len(),
        )?;
        check_count(
            source,
            "`g` (one column per input)".into(),
            &doc.g.span,
            m,
            doc.g.columns.len(),
        )?;
        for (j, column) in doc.g.columns.iter().enumerate() {
            let what = format!("column {} of `g` (one entry per state)", j + 1);
            check_count(source, what, &column.span, n, column.items.len())?;
        }
        let outputs = output_names(source, doc)?;

        let mut symbols = HashMap::new();
        for (i, s) in doc.states.iter().enumerate() {
            symbols.insert(s.name.clone(), Symbol::State(i));
        }
        for (j, (name, _)) in params.iter().enumerate() {
            symbols.insert(name.clone(), Symbol::Param(j));
        }
        for (k, (d, _)) in doc.defs.iter().enumerate() {
            symbols.insert(d.name.clone(), Symbol::Def(k));
        }
        for c in ["pi", "e"] {
            if let Some(v) = function::constant(c) {
                symbols.insert(c.to_string(), Symbol::Value(v));
            }
        }

        let defs = doc
            .defs
            .iter()
            .map(|(d, text)| parse_one(source, format!("defs.{}", d.name), text))
            .collect::<Result<Vec<_>>>()?;
        let f = doc
            .f
            .items
            .iter()
            .zip(&doc.states)
            .map(|(text, s)| parse_one(source, format!("f.{}", s.name), text))
            .collect::<Result<Vec<_>>>()?;
        let mut g = Vec::with_capacity(n * m);
        for (column, u) in doc.g.columns.iter().zip(&doc.inputs) {
            for (text, s) in column.items.iter().zip(&doc.states) {
                g.push(parse_one(source, format!("g.{}.{}", u.name, s.name), text)?);
            }
        }
        let h = doc
            .h
            .items
            .iter()
            .zip(&outputs)
            .map(|(text, y)| parse_one(source, format!("h.{y}"), text))
            .collect::<Result<Vec<_>>>()?;

        let mut resolved = Self {
            symbols,
            graph_params: Vec::new(),
            def_state_free: Vec::new(),
            def_uses: Vec::new(),
            def_order: Vec::new(),
            defs,
            f,
            g,
            h,
        };
        for e in resolved.f.iter().chain(&resolved.g).chain(&resolved.h) {
            resolved.uses(source, e)?;
        }
        resolved.def_uses = resolved
            .defs
            .iter()
            .map(|d| resolved.uses(source, d))
            .collect::<Result<Vec<_>>>()?;
        resolved.def_order = resolved.order_defs(source, doc)?;
        resolved.def_state_free = vec![true; resolved.defs.len()];
        for k in resolved.def_order.clone() {
            resolved.def_state_free[k] = !resolved.reads_state(&resolved.defs[k].expr);
        }
        resolved.split_params(params);
        Ok(resolved)
    }

    /// The parameters of the graph, in the file's order, with their values: every parameter
    /// but the shape parameters (see [`crate::emit`]).
    pub fn graph_params(&self) -> &[(String, f64)] {
        &self.graph_params
    }

    /// What `name` stands for.
    pub fn symbol(&self, name: &str) -> Option<Symbol> {
        self.symbols.get(name).copied()
    }

    /// Whether `expr` reads a state, directly or through a def (after the defs are ordered).
    pub fn reads_state(&self, expr: &Expr) -> bool {
        let mut stack = vec![expr];
        while let Some(e) = stack.pop() {
            match &e.kind {
                ExprKind::Number(_) => {}
                ExprKind::Name(name) => match self.symbols.get(name) {
                    Some(Symbol::State(_)) => return true,
                    Some(Symbol::Def(k))
                        if !self.def_state_free.get(*k).copied().unwrap_or(true) =>
                    {
                        return true;
                    }
                    _ => {}
                },
                _ => stack.extend(e.children()),
            }
        }
        false
    }

    /// Splits the parameters (`Symbol::Param` by their index in `params` until now) into
    /// shape parameters — those read, directly or through defs, by an exponent that reads no
    /// state — which become their values, and graph parameters, numbered in order.
    fn split_params(&mut self, params: &[(String, f64)]) {
        let mut shape = vec![false; params.len()];
        let mut seen_defs = vec![false; self.defs.len()];
        let mut exponents: Vec<&Expr> = Vec::new();
        let mut stack: Vec<&Expr> = self
            .defs
            .iter()
            .chain(&self.f)
            .chain(&self.g)
            .chain(&self.h)
            .map(|p| &p.expr)
            .collect();
        while let Some(e) = stack.pop() {
            let exponent = match &e.kind {
                ExprKind::Binary(BinaryOp::Pow, _, b) => Some(&**b),
                ExprKind::Call { name, args, .. } => match (Function::named(name), args.as_slice())
                {
                    (Some(Function::Binary(function::Binary::Pow)), [_, b]) => Some(b),
                    _ => None,
                },
                _ => None,
            };
            if let Some(b) = exponent.filter(|b| !self.reads_state(b)) {
                exponents.push(b);
            }
            stack.extend(e.children());
        }
        // The parameters the exponents read, through defs too (each def walked once).
        while let Some(e) = exponents.pop() {
            match &e.kind {
                ExprKind::Number(_) => {}
                ExprKind::Name(name) => match self.symbols.get(name) {
                    Some(Symbol::Param(j)) => shape[*j] = true,
                    Some(Symbol::Def(k)) if !seen_defs[*k] => {
                        seen_defs[*k] = true;
                        exponents.push(&self.defs[*k].expr);
                    }
                    _ => {}
                },
                _ => exponents.extend(e.children()),
            }
        }
        for (j, (name, value)) in params.iter().enumerate() {
            let symbol = if shape[j] {
                Symbol::Value(*value)
            } else {
                self.graph_params.push((name.clone(), *value));
                Symbol::Param(self.graph_params.len() - 1)
            };
            self.symbols.insert(name.clone(), symbol);
        }
    }

    /// The defs an expression uses directly, after checking every name and call in it.
    fn uses(&self, source: &Source<'_>, parsed: &Parsed) -> Result<Vec<usize>> {
        let mut found = Vec::new();
        let at =
            |span: &Range<usize>| source.offset_in_string(&parsed.span, &parsed.text, span.start);
        let mut stack = vec![&parsed.expr];
        while let Some(e) = stack.pop() {
            match &e.kind {
                ExprKind::Number(_) => {}
                ExprKind::Name(name) => match self.symbols.get(name) {
                    Some(Symbol::Def(k)) => found.push(*k),
                    Some(_) => {}
                    None if Function::named(name).is_some() => {
                        return Err(source.error_at(
                            at(&e.span),
                            ErrorKind::MissingArguments { name: name.clone() },
                        ));
                    }
                    None => {
                        return Err(source
                            .error_at(at(&e.span), ErrorKind::UnknownName { name: name.clone() }));
                    }
                },
                ExprKind::Neg(a) => stack.push(a),
                ExprKind::Binary(_, a, b) => {
                    stack.push(b);
                    stack.push(a);
                }
                ExprKind::Chain(first, rest) => {
                    stack.extend(rest.iter().rev().map(|(_, e)| e));
                    stack.push(first);
                }
                ExprKind::Call {
                    name,
                    name_span,
                    args,
                } => {
                    let Some(function) = Function::named(name) else {
                        return Err(source.error_at(
                            at(name_span),
                            ErrorKind::UnknownFunction { name: name.clone() },
                        ));
                    };
                    if function.arity() != args.len() {
                        return Err(source.error_at(
                            at(name_span),
                            ErrorKind::WrongArity {
                                function: name.clone(),
                                expected: function.arity(),
                                found: args.len(),
                            },
                        ));
                    }
                    stack.extend(args.iter().rev());
                }
            }
        }
        Ok(found)
    }

    /// A topological order of the defs (iterative depth-first search), or the first cycle.
    fn order_defs(&self, source: &Source<'_>, doc: &Document) -> Result<Vec<usize>> {
        #[derive(Clone, Copy, PartialEq)]
        enum Mark {
            New,
            Open,
            Done,
        }
        let count = self.defs.len();
        let mut mark = vec![Mark::New; count];
        let mut order = Vec::with_capacity(count);
        for root in 0..count {
            if mark[root] != Mark::New {
                continue;
            }
            // (def, index of the next use to visit)
            let mut path: Vec<(usize, usize)> = vec![(root, 0)];
            mark[root] = Mark::Open;
            while let Some(&mut (d, ref mut next)) = path.last_mut() {
                if let Some(&u) = self.def_uses[d].get(*next) {
                    *next += 1;
                    match mark[u] {
                        Mark::New => {
                            mark[u] = Mark::Open;
                            path.push((u, 0));
                        }
                        Mark::Open => {
                            let start = path.iter().position(|&(p, _)| p == u).unwrap_or(0);
                            let mut cycle: Vec<String> = path[start..]
                                .iter()
                                .map(|&(p, _)| doc.defs[p].0.name.clone())
                                .collect();
                            cycle.push(doc.defs[u].0.name.clone());
                            return Err(source
                                .error_at(doc.defs[d].0.span.start, ErrorKind::Cycle { cycle }));
                        }
                        Mark::Done => {}
                    }
                } else {
                    mark[d] = Mark::Done;
                    order.push(d);
                    path.pop();
                }
            }
        }
        Ok(order)
    }
}

/// The names of the outputs: `outputs` if given (one per entry of `h`), else `y1`, `y2`, ….
pub fn output_names(source: &Source<'_>, doc: &Document) -> Result<Vec<String>> {
    match &doc.outputs {
        Some((names, span)) => {
            check_count(
                source,
                "`outputs` (one name per entry of `h`)".into(),
                span,
                doc.h.items.len(),
                names.len(),
            )?;
            let mut space = Namespace::new(source, false);
            for y in names {
                space.add(y)?;
            }
            Ok(names.iter().map(|y| y.name.clone()).collect())
        }
        None => Ok((1..=doc.h.items.len()).map(|i| format!("y{i}")).collect()),
    }
}
