//! A runtime system printed as a model file: [`ModelFile::from_system`], the inverse of
//! [`ExprModel::system`](crate::ExprModel::system).
//!
//! The printer walks the nodes of f, g and h in the system's graph. A node that one other
//! node (or one entry of f, g or h) reads is written inline into its reader's expression; a
//! node read more than once becomes a named def (`t1`, `t2`, …), computed once, and so does
//! an expression that would grow too deep for the grammar's limits. Parentheses keep the
//! graph's order of operations (`a + (b + c)` stays as it is), numbers are written as the
//! shortest text that reads back as the same `f64` (`2`, `0.25`, `1e-300`), and every graph function has
//! the grammar's function of the same name. The file therefore compiles back into the same
//! graph, and f, g and h evaluate to the same values.
//!
//! Not every graph is a model file: a linear solve ([`Op::Solve`]), a function the grammar
//! lacks (`cbrt`, `exp_m1`, `ln_1p`, `asinh`, `acosh`, `atanh`), a recording that branched
//! (guards) and names that are not identifiers are reported as a [`PrintError`].

use std::collections::HashSet;

use lieflow_core::System;
use lieflow_core::graph::{Id, Op};

use crate::ModelFile;
use crate::function::{Function, constant};

/// Inlined expressions deeper than this become defs: the grammar nests at most 64 levels
/// (see `docs/model-format.md`), and each level of the graph adds at most one.
const MAX_INLINE_DEPTH: usize = 24;

/// Why a system cannot be written as a model file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PrintError {
    /// The graph holds a linear solve X = A⁻¹B, which the grammar cannot state.
    #[error("{system}: node {node} is a linear solve (X = A⁻¹B), which a model file cannot state")]
    Solve {
        /// The system's name.
        system: String,
        /// The node's index.
        node: usize,
    },
    /// The graph applies a function the grammar does not have.
    #[error("{system}: node {node} applies `{function}`, which the model-file grammar lacks")]
    Function {
        /// The system's name.
        system: String,
        /// The node's index.
        node: usize,
        /// The function's name.
        function: &'static str,
    },
    /// The recording branched: the graph holds only where its guards do.
    #[error(
        "{system}: the graph was recorded through {count} branch(es) and holds only on the \
         recorded side; a model file has no branches"
    )]
    Guards {
        /// The system's name.
        system: String,
        /// How many guards the graph has.
        count: usize,
    },
    /// A constant of the graph is not finite (a model file's numbers are).
    #[error("{system}: node {node} is the constant {value}, which a model file cannot state")]
    NonFiniteConstant {
        /// The system's name.
        system: String,
        /// The node's index.
        node: usize,
        /// Its value.
        value: f64,
    },
    /// A name of the signature is not a model file's name.
    #[error(
        "{system}: the {what} name {name:?} is not an identifier of a model file, or is \
         reserved or repeated"
    )]
    Name {
        /// The system's name.
        system: String,
        /// `state`, `input` or `output`.
        what: &'static str,
        /// The name.
        name: String,
    },
}

/// An expression being printed and how tightly it binds: 1 for a sum or difference, 2 for
/// a product or quotient, 3 for a sign, 4 for a power, 5 for a name, a number or a call.
struct Printed {
    text: String,
    binds: u8,
}

impl Printed {
    fn atom(text: String) -> Self {
        Self { text, binds: 5 }
    }

    /// The text, in parentheses unless it binds at least as tightly as `binds`; an operand
    /// that is not the first of its expression gets them too when it starts with a sign.
    fn at(&self, binds: u8, first: bool) -> String {
        if self.binds < binds || (!first && self.text.starts_with('-')) {
            format!("({})", self.text)
        } else {
            self.text.clone()
        }
    }
}

/// The graph walked by the printer: which nodes are defs, and their names.
struct Printer<'a> {
    system: &'a System,
    /// The text of `Input(i)` and `Param(j)`.
    states: &'a [String],
    params: Vec<String>,
    /// `Some(name)` for the nodes written as defs.
    def_names: Vec<Option<String>>,
}

impl Printer<'_> {
    /// A node as its readers see it: a def's name, or the node's expression.
    fn operand(&self, id: Id) -> Printed {
        match &self.def_names[id.index()] {
            Some(name) => Printed::atom(name.clone()),
            None => self.expression(id),
        }
    }

    /// The expression of a node (its operands inlined or named).
    fn expression(&self, id: Id) -> Printed {
        let binary = |a: Id, op: &str, b: Id, binds: u8| Printed {
            text: format!(
                "{}{op}{}",
                self.operand(a).at(binds, true),
                self.operand(b).at(binds + 1, false)
            ),
            binds,
        };
        match self.system.graph().op(id) {
            Op::Input(i) => Printed::atom(self.states[*i as usize].clone()),
            Op::Param(j) => Printed::atom(self.params[*j as usize].clone()),
            Op::Const(c) => number(*c),
            Op::Add(a, b) => binary(*a, " + ", *b, 1),
            Op::Sub(a, b) => binary(*a, " - ", *b, 1),
            Op::Mul(a, b) => binary(*a, "*", *b, 2),
            Op::Div(a, b) => binary(*a, "/", *b, 2),
            Op::Neg(a) => Printed {
                text: format!("-{}", self.operand(*a).at(4, false)),
                binds: 3,
            },
            Op::Powf(u, c) => Printed {
                text: format!(
                    "{}^{}",
                    self.operand(*u).at(5, true),
                    number(*c).at(5, false)
                ),
                binds: 4,
            },
            Op::Unary(fun, a) => {
                Printed::atom(format!("{}({})", fun.name(), self.operand(*a).text))
            }
            Op::Atan2(y, x) => Printed::atom(format!(
                "atan2({}, {})",
                self.operand(*y).text,
                self.operand(*x).text
            )),
            // Refused by `check_node` before printing starts.
            Op::Solve { .. } | Op::SolveOut(..) => Printed::atom("nan".to_string()),
        }
    }
}

/// A finite number as the shortest text that reads back as the same `f64`: an integer of
/// fewer than 16 digits without a decimal point (`2`, `-1`), any other number as `{:?}` writes
/// it (`0.25`, `1e-300`).
fn number(c: f64) -> Printed {
    let text = if c.fract() == 0.0 && c.abs() < 1e15 {
        format!("{c}")
    } else {
        format!("{c:?}")
    };
    let binds = if text.starts_with('-') { 3 } else { 5 };
    Printed { text, binds }
}

/// Whether a node can be written in a model file.
fn check_node(system: &System, id: Id) -> Result<(), PrintError> {
    let name = || system.signature().name().to_string();
    match system.graph().op(id) {
        Op::Solve { .. } | Op::SolveOut(..) => Err(PrintError::Solve {
            system: name(),
            node: id.index(),
        }),
        Op::Unary(fun, _) if !matches!(Function::named(fun.name()), Some(Function::Unary(_))) => {
            Err(PrintError::Function {
                system: name(),
                node: id.index(),
                function: fun.name(),
            })
        }
        Op::Const(c) if !c.is_finite() => Err(PrintError::NonFiniteConstant {
            system: name(),
            node: id.index(),
            value: *c,
        }),
        _ => Ok(()),
    }
}

/// Checks the names of one namespace: identifiers, unique, and (for names that expressions
/// use) neither a function nor a constant.
fn check_names(
    system: &System,
    what: &'static str,
    names: &[String],
    in_expressions: bool,
) -> Result<(), PrintError> {
    let mut seen = HashSet::new();
    for name in names {
        let mut chars = name.chars();
        let identifier = chars
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
        let reserved =
            in_expressions && (Function::named(name).is_some() || constant(name).is_some());
        if !identifier || reserved || !seen.insert(name.as_str()) {
            return Err(PrintError::Name {
                system: system.signature().name().to_string(),
                what,
                name: name.clone(),
            });
        }
    }
    Ok(())
}

/// `prefix1`, `prefix2`, … : the next name with this prefix that is not taken (and takes it).
fn fresh(prefix: &str, counter: &mut usize, taken: &mut HashSet<String>) -> String {
    loop {
        *counter += 1;
        let name = format!("{prefix}{counter}");
        if taken.insert(name.clone()) {
            return name;
        }
    }
}

impl ModelFile {
    /// The model file of a runtime system: its names, its sampling box, its graph's
    /// parameters (named `p1`, `p2`, … with their values; a recorded model has none, its
    /// numbers are constants) and f, g and h written from its graph: nodes read once inlined,
    /// nodes read more than once as defs. The description is left empty.
    ///
    /// ```
    /// use lieflow_expr::{ExprModel, ModelFile};
    ///
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// let text = r#"
    ///     name = "pendulum"
    ///     states = ["theta", "omega"]
    ///     inputs = ["tau"]
    ///     f = ["omega", "-2*sin(theta) + sin(theta)*omega"]
    ///     g = [["0", "1"]]
    ///     h = ["theta"]
    /// "#;
    /// let system = ExprModel::parse(text, "pendulum.toml")?.system().clone();
    /// let file = ModelFile::from_system(&system)?;
    /// // sin(theta) is read twice: it is a def.
    /// assert_eq!(file.defs, [("t1".to_string(), "sin(theta)".to_string())]);
    /// let back = ExprModel::parse(&file.to_toml(), "back.toml")?.system().clone();
    /// assert_eq!(back.fields_at(&[0.3, 0.2])?, system.fields_at(&[0.3, 0.2])?);
    /// # Ok(())
    /// # }
    /// ```
    pub fn from_system(system: &System) -> Result<Self, PrintError> {
        let s = system.signature();
        let graph = system.graph();
        if !graph.guards().is_empty() {
            return Err(PrintError::Guards {
                system: s.name().to_string(),
                count: graph.guards().len(),
            });
        }
        check_names(system, "state", s.states(), true)?;
        check_names(system, "input", s.inputs(), false)?;
        check_names(system, "output", s.outputs(), false)?;
        let roots: Vec<Id> = system
            .drift_nodes()
            .iter()
            .chain(system.input_nodes())
            .chain(system.output_nodes())
            .copied()
            .collect();

        // The nodes f, g and h need, and how often each is read.
        let mut reads = vec![0usize; graph.len()];
        let mut needed = vec![false; graph.len()];
        for id in &roots {
            reads[id.index()] += 1;
            needed[id.index()] = true;
        }
        for k in (0..graph.len()).rev() {
            if needed[k] {
                let id = Id(k as u32);
                check_node(system, id)?;
                for operand in graph.op(id).operands().as_slice() {
                    reads[operand.index()] += 1;
                    needed[operand.index()] = true;
                }
            }
        }

        // Defs: nodes read more than once, and expressions that grow too deep.
        let mut taken: HashSet<String> = s.states().iter().cloned().collect();
        let mut counter = 0;
        let params: Vec<String> = (0..graph.n_params())
            .map(|_| fresh("p", &mut counter, &mut taken))
            .collect();
        let mut counter = 0;
        let mut def_names: Vec<Option<String>> = vec![None; graph.len()];
        let mut depth = vec![0usize; graph.len()];
        let mut defs = Vec::new();
        for k in 0..graph.len() {
            let op = graph.op(Id(k as u32));
            if !needed[k] || matches!(op, Op::Input(_) | Op::Param(_) | Op::Const(_)) {
                continue;
            }
            depth[k] = 1 + op
                .operands()
                .as_slice()
                .iter()
                .map(|a| depth[a.index()])
                .max()
                .unwrap_or(0);
            if reads[k] > 1 || depth[k] > MAX_INLINE_DEPTH {
                def_names[k] = Some(fresh("t", &mut counter, &mut taken));
                depth[k] = 0;
                defs.push(Id(k as u32));
            }
        }

        let printer = Printer {
            system,
            states: s.states(),
            params,
            def_names,
        };
        let text = |id: &Id| printer.operand(*id).text;
        let (n, m) = (s.n(), s.m());
        let domain = s.domain();
        Ok(ModelFile {
            name: s.name().to_string(),
            description: String::new(),
            states: s.states().to_vec(),
            inputs: s.inputs().to_vec(),
            outputs: s.outputs().to_vec(),
            params: printer
                .params
                .iter()
                .cloned()
                .zip(system.params().iter().copied())
                .collect(),
            defs: defs
                .iter()
                .map(|id| {
                    let name = printer.def_names[id.index()].clone().unwrap_or_default();
                    (name, printer.expression(*id).text)
                })
                .collect(),
            f: system.drift_nodes().iter().map(text).collect(),
            g: (0..m)
                .map(|j| {
                    system.input_nodes()[j * n..(j + 1) * n]
                        .iter()
                        .map(text)
                        .collect()
                })
                .collect(),
            h: system.output_nodes().iter().map(text).collect(),
            domain: domain
                .lo()
                .iter()
                .copied()
                .zip(domain.hi().iter().copied())
                .collect(),
        })
    }
}
