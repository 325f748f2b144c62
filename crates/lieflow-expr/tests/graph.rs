//! A model file compiled into its graph ([`ExprModel::system`]) computes what its
//! expressions say. The reference is an interpreter written here: it reads the file with the
//! `toml` crate, parses each expression with the crate's parser, and evaluates the tree
//! directly on any scalar, by the grammar's rules (docs/model-format.md) — no graph, no
//! builder, no folding. Then:
//!
//! - f, g and h agree at 20 seeded random points of the domain — bit for bit (up to the sign
//!   of a zero) for models without `log10` and variable powers aᵇ, which the graph computes
//!   as ln(a)/ln 10 and exp(ln a · b), and to 1e-15 relative otherwise;
//! - L_f^k h (k ≤ 4) and L_g L_f^k h (k ≤ 3) of the graph agree with those of the interpreter
//!   (a Rust model generic over the scalar, recorded as any Rust model is: another route to a
//!   graph) to 1e-12 relative, with an absolute floor of 1e-12 × the largest entry of the
//!   order's table.
//!
//! Points where the values or derivatives are not finite are skipped (each check still needs
//! most of its points). The models are every file of `models/` and inline models that,
//! between them, use every function and every kind of operation of the grammar.

use std::collections::BTreeSet;
use std::path::PathBuf;

use lieflow_core::graph::Op;
use lieflow_core::{
    ControlAffine, Domain, LieError, Scalar, Signature, lie_derivatives, mixed_lie_derivatives,
};
use lieflow_expr::ExprModel;
use lieflow_expr::ast::{BinaryOp, Expr, ExprKind};
use lieflow_expr::parse::parse_expression;

type TestResult = Result<(), Box<dyn std::error::Error>>;
type Error = Box<dyn std::error::Error>;

/// Sample points per model.
const POINTS: usize = 20;
/// The seed of the sample points.
const SEED: u64 = 0x5eed_6a9f;

/// Every function of the grammar (all 17 names: `log` and `ln` are one function), with
/// arguments inside each function's domain on the box below.
const FUNCTIONS: &str = r#"
name = "functions"
states = ["x", "y", "z"]
inputs = ["u1", "u2"]
outputs = ["a", "b"]
f = [
    "sin(z)*cos(x) + tan(0.5*x)",
    "asin(x) - acos(0.5*x) + atan(z)",
    "sinh(0.3*z) + cosh(x) - tanh(y)",
]
g = [
    ["exp(-x) + log(y)", "ln(1 + x^2)", "log10(y)"],
    ["sqrt(y)", "abs(z)", "atan2(z, y - 1)"],
]
h = ["pow(y, x) + 2^z", "x*y/(1 + z^2) + log10(x + y)*abs(x - 0.5)"]
domain = { x = [0.1, 0.9], y = [0.5, 2.0], z = [-2.0, 2.0] }
"#;

/// Every kind of operation but a power with an exponent that reads a state (which
/// `FUNCTIONS` has: `pow(y, x)`, `2^z`), so that this model is compared bit for bit:
/// constants (numbers, `pi`, `e`), parameters (graph parameters, also as the base of a
/// power, and a shape parameter `n`, in exponents), states, the five arithmetic operations,
/// integer powers (positive, negative, zero), real powers, functions and atan2; defs shared
/// between f, g and h.
const OPERATIONS: &str = r#"
name = "operations"
states = ["x", "y", "z"]
inputs = ["u"]
params = { k = 1.5, c = 3.0, n = 3 }
f = ["-x + s", "y / r - t", "x * w - pi*e"]
g = [["1", "-r", "x^0 + z*y"]]
h = ["r", "z^5 - 2*z^n + k*z", "atan2(y, x) - s"]
domain = { x = [0.5, 1.5], y = [0.2, 1.8], z = [-1.0, 1.0] }

[defs]
r = "x^2 + y^2"
s = "r^1.5"
t = "c^2 * z"
w = "x^-n"
"#;

/// A linear system whose g and h are constants (a graph whose outputs are constant nodes),
/// and a drift with a def shared by f, g and h.
const SHARED: &str = r#"
name = "shared"
states = ["x1", "x2"]
inputs = ["u"]
defs = { m = "sin(x1)*cos(x2)" }
f = ["x2 + m", "-x1 - m^2"]
g = [["0", "1 + m"]]
h = ["m", "3", "x1"]
domain = { x1 = [-2.0, 2.0], x2 = [-2.0, 2.0] }
"#;

/// A model file read by the `toml` crate and evaluated by walking its expression trees.
struct Interpreter {
    signature: Signature,
    states: Vec<String>,
    params: Vec<(String, f64)>,
    defs: Vec<(String, Expr)>,
    f: Vec<Expr>,
    /// Column-major.
    g: Vec<Expr>,
    h: Vec<Expr>,
}

/// What a name is bound to while an expression is evaluated.
enum Binding<'a, S> {
    Value(S),
    Def(&'a Expr),
}

impl Interpreter {
    fn new(text: &str) -> Result<Self, Error> {
        let table: toml::Table = text.parse()?;
        let strings = |key: &str| -> Result<Vec<String>, Error> {
            let Some(list) = table.get(key).and_then(|v| v.as_array()) else {
                return Ok(Vec::new());
            };
            list.iter()
                .map(|v| {
                    v.as_str()
                        .map(str::to_string)
                        .ok_or_else(|| "a string".into())
                })
                .collect()
        };
        let expr = |text: &str| parse_expression(text).map_err(|e| format!("{text}: {e:?}"));
        let states = strings("states")?;
        let inputs = strings("inputs")?;
        let h_text = strings("h")?;
        let outputs = match strings("outputs")? {
            names if names.is_empty() => (1..=h_text.len()).map(|i| format!("y{i}")).collect(),
            names => names,
        };
        let number = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
        let params = match table.get("params").and_then(|v| v.as_table()) {
            Some(t) => t
                .iter()
                .map(|(k, v)| Ok((k.clone(), number(v).ok_or("a number")?)))
                .collect::<Result<_, Error>>()?,
            None => Vec::new(),
        };
        let defs = match table.get("defs").and_then(|v| v.as_table()) {
            Some(t) => t
                .iter()
                .map(|(k, v)| Ok((k.clone(), expr(v.as_str().ok_or("a string")?)?)))
                .collect::<Result<_, Error>>()?,
            None => Vec::new(),
        };
        let (mut lo, mut hi) = (vec![-1.0; states.len()], vec![1.0; states.len()]);
        if let Some(domain) = table.get("domain").and_then(|v| v.as_table()) {
            for (name, interval) in domain {
                let i = states.iter().position(|s| s == name).ok_or("a state")?;
                let pair = interval.as_array().ok_or("an interval")?;
                lo[i] = number(&pair[0]).ok_or("a number")?;
                hi[i] = number(&pair[1]).ok_or("a number")?;
            }
        }
        let mut g = Vec::new();
        for column in table.get("g").and_then(|v| v.as_array()).ok_or("g")? {
            for entry in column.as_array().ok_or("a column")? {
                g.push(expr(entry.as_str().ok_or("a string")?)?);
            }
        }
        let name = table.get("name").and_then(|v| v.as_str()).unwrap_or("");
        let signature = Signature::from_names(
            name.to_string(),
            states.clone(),
            inputs,
            outputs,
            Domain::new(lo, hi)?,
        )?;
        Ok(Self {
            signature,
            params,
            defs,
            f: strings("f")?
                .iter()
                .map(|t| expr(t))
                .collect::<Result<_, _>>()?,
            g,
            h: h_text.iter().map(|t| expr(t)).collect::<Result<_, _>>()?,
            states,
        })
    }

    fn binding<S: Scalar>(&self, name: &str, x: &[S]) -> Option<Binding<'_, S>> {
        if let Some(i) = self.states.iter().position(|s| s == name) {
            return Some(Binding::Value(x[i]));
        }
        if let Some((_, v)) = self.params.iter().find(|(p, _)| p == name) {
            return Some(Binding::Value(S::from(*v)));
        }
        if let Some((_, e)) = self.defs.iter().find(|(d, _)| d == name) {
            return Some(Binding::Def(e));
        }
        match name {
            "pi" => Some(Binding::Value(S::from(std::f64::consts::PI))),
            "e" => Some(Binding::Value(S::from(std::f64::consts::E))),
            _ => None,
        }
    }

    /// Whether `e` reads a state, directly or through a def.
    fn reads_state(&self, e: &Expr) -> bool {
        match &e.kind {
            ExprKind::Number(_) => false,
            ExprKind::Name(name) => {
                self.states.contains(name)
                    || self
                        .defs
                        .iter()
                        .any(|(d, body)| d == name && self.reads_state(body))
            }
            ExprKind::Neg(a) => self.reads_state(a),
            ExprKind::Binary(_, a, b) => self.reads_state(a) || self.reads_state(b),
            ExprKind::Chain(first, rest) => {
                self.reads_state(first) || rest.iter().any(|(_, e)| self.reads_state(e))
            }
            ExprKind::Call { args, .. } => args.iter().any(|a| self.reads_state(a)),
        }
    }

    /// aᵇ by the grammar's rule: an exponent free of the states is a number (an integer one
    /// an integer power, defined for a < 0 too), any other exponent exp(b ln a).
    fn pow<S: Scalar>(&self, a: S, b: &Expr, x: &[S]) -> S {
        if self.reads_state(b) {
            return a.powd(self.eval(b, x));
        }
        let c = self.eval(b, x).re();
        if c.fract() == 0.0 && c.abs() <= f64::from(i32::MAX) {
            a.powi(c as i32)
        } else {
            a.powf(c)
        }
    }

    fn eval<S: Scalar>(&self, e: &Expr, x: &[S]) -> S {
        let nan = S::from(f64::NAN);
        match &e.kind {
            ExprKind::Number(v) => S::from(*v),
            ExprKind::Name(name) => match self.binding(name, x) {
                Some(Binding::Value(v)) => v,
                Some(Binding::Def(body)) => self.eval(body, x),
                None => nan,
            },
            ExprKind::Neg(a) => -self.eval(a, x),
            ExprKind::Binary(op, a, b) => self.binary(*op, self.eval(a, x), b, x),
            ExprKind::Chain(first, rest) => {
                rest.iter().fold(self.eval(first, x), |acc, (op, b)| {
                    self.binary(*op, acc, b, x)
                })
            }
            ExprKind::Call { name, args, .. } => {
                let a = self.eval(&args[0], x);
                match name.as_str() {
                    "sin" => a.sin(),
                    "cos" => a.cos(),
                    "tan" => a.tan(),
                    "asin" => a.asin(),
                    "acos" => a.acos(),
                    "atan" => a.atan(),
                    "sinh" => a.sinh(),
                    "cosh" => a.cosh(),
                    "tanh" => a.tanh(),
                    "exp" => a.exp(),
                    "log" | "ln" => a.ln(),
                    "log10" => a.log10(),
                    "sqrt" => a.sqrt(),
                    "abs" if a.re() < 0.0 => -a,
                    "abs" => a,
                    "atan2" => a.atan2(self.eval(&args[1], x)),
                    "pow" => self.pow(a, &args[1], x),
                    _ => nan,
                }
            }
        }
    }

    fn binary<S: Scalar>(&self, op: BinaryOp, a: S, b: &Expr, x: &[S]) -> S {
        match op {
            BinaryOp::Add => a + self.eval(b, x),
            BinaryOp::Sub => a - self.eval(b, x),
            BinaryOp::Mul => a * self.eval(b, x),
            BinaryOp::Div => a / self.eval(b, x),
            BinaryOp::Pow => self.pow(a, b, x),
        }
    }

    /// Every operation and function the file's expressions use: `powi`, `powf` or `pow`
    /// for a power by the kind of its exponent, a function by its name.
    fn operations(&self) -> BTreeSet<String> {
        let mut found = BTreeSet::new();
        let mut stack: Vec<&Expr> = self
            .defs
            .iter()
            .map(|(_, e)| e)
            .chain(&self.f)
            .chain(&self.g)
            .chain(&self.h)
            .collect();
        let power = |found: &mut BTreeSet<String>, b: &Expr| {
            let kind = if self.reads_state(b) {
                "pow".to_string()
            } else {
                let c: f64 = self.eval(b, &vec![0.0; self.states.len()]);
                match c {
                    c if c.fract() != 0.0 => "powf".to_string(),
                    c if c < 0.0 => "powi<0".to_string(),
                    0.0 => "powi0".to_string(),
                    _ => "powi>0".to_string(),
                }
            };
            found.insert(kind);
        };
        while let Some(e) = stack.pop() {
            match &e.kind {
                ExprKind::Number(_) => {
                    found.insert("number".into());
                }
                ExprKind::Name(name) => {
                    let kind = if self.states.contains(name) {
                        "state"
                    } else if self.params.iter().any(|(p, _)| p == name) {
                        "param"
                    } else if self.defs.iter().any(|(d, _)| d == name) {
                        "def"
                    } else {
                        "constant"
                    };
                    found.insert(kind.into());
                }
                ExprKind::Neg(a) => {
                    found.insert("neg".into());
                    stack.push(a);
                }
                ExprKind::Binary(op, a, b) => {
                    if *op == BinaryOp::Pow {
                        power(&mut found, b);
                    } else {
                        found.insert(op.symbol().to_string());
                    }
                    stack.push(a);
                    stack.push(b);
                }
                ExprKind::Chain(first, rest) => {
                    for (op, b) in rest {
                        found.insert(op.symbol().to_string());
                        stack.push(b);
                    }
                    stack.push(first);
                }
                ExprKind::Call { name, args, .. } => {
                    if name == "pow" {
                        power(&mut found, &args[1]);
                    }
                    found.insert(format!("{name}()"));
                    stack.extend(args);
                }
            }
        }
        found
    }
}

impl ControlAffine for Interpreter {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        for (o, e) in f.iter_mut().zip(&self.f) {
            *o = self.eval(e, x);
        }
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        for (o, e) in g.iter_mut().zip(&self.g) {
            *o = self.eval(e, x);
        }
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        for (o, e) in y.iter_mut().zip(&self.h) {
            *o = self.eval(e, x);
        }
    }
}

/// Every model: the catalogue's files and the inline models, with their texts.
fn models() -> Result<Vec<(String, String)>, Error> {
    let dir: PathBuf = [env!("CARGO_MANIFEST_DIR"), "..", "..", "models"]
        .iter()
        .collect();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .map(|entry| entry.map(|e| e.path()))
        .collect::<Result<_, _>>()?;
    files.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    files.sort();
    assert!(files.len() >= 13, "the catalogue has {} files", files.len());
    let mut all: Vec<(String, String)> = files
        .iter()
        .map(|p| Ok((p.display().to_string(), std::fs::read_to_string(p)?)))
        .collect::<Result<_, Error>>()?;
    for (name, text) in [
        ("functions", FUNCTIONS),
        ("operations", OPERATIONS),
        ("shared", SHARED),
    ] {
        all.push((name.to_string(), text.to_string()));
    }
    Ok(all)
}

/// `got` equals `want`: exactly, or to 1e-15 relative.
fn same_value(got: f64, want: f64, exact: bool) -> bool {
    got == want || (!exact && (got - want).abs() <= 1e-15 * want.abs().max(got.abs()))
}

/// Every entry of `got` equals `want`'s to 1e-12 relative, with the floor 1e-12 × the largest
/// entry of `want`.
fn close_tables(got: &[f64], want: &[f64]) -> bool {
    let scale = want.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    got.len() == want.len()
        && got
            .iter()
            .zip(want)
            .all(|(a, b)| (a - b).abs() <= 1e-12 * scale.max(b.abs()).max(a.abs()))
}

/// f, g (column-major) and h, or `None` where one is not finite.
fn fields(model: &impl ControlAffine, x: &[f64]) -> Option<Vec<f64>> {
    let s = model.signature();
    let (n, m, p) = (s.n(), s.m(), s.p());
    let mut out = vec![0.0; n + n * m + p];
    let (f, rest) = out.split_at_mut(n);
    let (g, h) = rest.split_at_mut(n * m);
    model.drift(x, f);
    model.input_fields(x, g);
    model.output(x, h);
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// Checks one model at its sample points; returns how many points were compared.
fn check_model(name: &str, text: &str) -> Result<usize, Error> {
    let model = ExprModel::parse(text, name)?;
    let reference = Interpreter::new(text)?;
    let system = model.system();
    assert_eq!(
        system.signature(),
        reference.signature(),
        "{name}: signature"
    );
    assert!(system.graph().guards().is_empty(), "{name}: no guards");
    let operations = reference.operations();
    let exact = !operations.contains("pow") && !operations.contains("log10()");
    let mut compared = 0;
    for x in reference.signature().domain().sample(POINTS, SEED)? {
        let Some(want) = fields(&reference, &x) else {
            continue;
        };
        let (f, g, h) = system.fields_at(&x)?;
        let got: Vec<f64> = f.iter().chain(g.as_slice()).chain(&h).copied().collect();
        assert_eq!(got.len(), want.len(), "{name}");
        for (k, (a, b)) in got.iter().zip(&want).enumerate() {
            assert!(
                same_value(*a, *b, exact),
                "{name}: entry {k} of (f, g, h) at {x:?}: graph {a:e} vs interpreter {b:e} \
                 (exact: {exact})"
            );
        }
        let lie = lie_derivatives(&reference, &x, 4);
        let mixed = mixed_lie_derivatives(&reference, &x, 3);
        let (lie, mixed) = match (lie, mixed) {
            (Ok(lie), Ok(mixed)) => (lie, mixed),
            (Err(LieError::NonFinite { .. }), _) | (_, Err(LieError::NonFinite { .. })) => continue,
            (Err(e), _) | (_, Err(e)) => return Err(e.into()),
        };
        let got_lie = system.lie_derivatives(&x, 4)?;
        assert!(
            got_lie.shape() == lie.shape() && close_tables(got_lie.as_slice(), lie.as_slice()),
            "{name}: L_f^k h at {x:?}:\ngraph {got_lie}\ninterpreter {lie}"
        );
        let got_mixed = system.mixed_lie_derivatives(&x, 3)?;
        assert_eq!(got_mixed.len(), mixed.len(), "{name}");
        for (k, (a, b)) in got_mixed.iter().zip(&mixed).enumerate() {
            assert!(
                a.shape() == b.shape() && close_tables(a.as_slice(), b.as_slice()),
                "{name}: L_g L_f^{k} h at {x:?}:\ngraph {a}\ninterpreter {b}"
            );
        }
        compared += 1;
    }
    Ok(compared)
}

#[test]
fn every_model_computes_what_its_expressions_say() -> TestResult {
    for (name, text) in models()? {
        let compared = check_model(&name, &text)?;
        assert!(
            compared >= POINTS / 2,
            "{name}: only {compared} finite points"
        );
    }
    Ok(())
}

/// The inline models use every operation and every function of the grammar, and only
/// `functions` has the two operations compared to round-off.
#[test]
fn the_inline_models_cover_every_operation_and_function() -> TestResult {
    let mut all = BTreeSet::new();
    for (name, text) in [
        ("functions", FUNCTIONS),
        ("operations", OPERATIONS),
        ("shared", SHARED),
    ] {
        let operations = Interpreter::new(text)?.operations();
        assert_eq!(
            operations.contains("pow") || operations.contains("log10()"),
            name == "functions",
            "{name}: {operations:?}"
        );
        all.extend(operations);
    }
    let functions = lieflow_expr::function::Function::NAMES;
    let missing: Vec<&str> = functions
        .iter()
        .copied()
        .filter(|f| !all.contains(&format!("{f}()")))
        .collect();
    assert!(missing.is_empty(), "functions not covered: {missing:?}");
    for kind in [
        "number", "state", "param", "def", "constant", "neg", "+", "-", "*", "/", "powi<0",
        "powi0", "powi>0", "powf", "pow",
    ] {
        assert!(all.contains(kind), "{kind} not covered: {all:?}");
    }
    Ok(())
}

#[test]
fn defs_shared_by_f_g_and_h_are_one_node() -> TestResult {
    let model = ExprModel::parse(SHARED, "shared.toml")?;
    let system = model.system();
    let graph = system.graph();
    let count = |pred: fn(&Op) -> bool| graph.nodes().iter().filter(|op| pred(op)).count();
    assert_eq!(
        count(|op| matches!(op, Op::Unary(..))),
        2,
        "sin x1 and cos x2, once each"
    );
    assert_eq!(count(|op| matches!(op, Op::Input(_))), 2);
    // h₀ = m is the same node as the m inside f.
    let (f, h) = (system.drift_nodes(), system.output_nodes());
    assert!(matches!(graph.op(f[0]), Op::Add(a, b) if *a == h[0] || *b == h[0]));
    assert!(matches!(graph.op(h[1]), Op::Const(c) if *c == 3.0));
    Ok(())
}

/// Parameters are parameters of the graph, but a shape parameter (one in an exponent free of
/// the states) is its value.
#[test]
fn parameters_are_graph_parameters_unless_they_fix_an_exponent() -> TestResult {
    let model = ExprModel::parse(OPERATIONS, "operations.toml")?;
    assert_eq!(model.graph_params(), ["k", "c"]);
    let system = model.system();
    assert_eq!(system.params(), [1.5, 3.0]);
    assert_eq!(system.graph().n_params(), 2);
    // z^n with n = 3 is z·z·z: a product, no exp(ln z · n), so it is defined at z < 0.
    assert!(
        !system
            .graph()
            .nodes()
            .iter()
            .any(|op| matches!(op, Op::Unary(lieflow_core::graph::Fun::Ln, _)))
    );
    Ok(())
}

/// A graph parameter changes without compiling again: the system with k = 4 is the file
/// compiled with the override k = 4.
#[test]
fn a_graph_parameter_changes_without_compiling_again() -> TestResult {
    let model = ExprModel::parse(OPERATIONS, "operations.toml")?;
    let changed = model.system().with_params(vec![4.0, 2.0])?;
    let overrides = [("k".to_string(), 4.0), ("c".to_string(), 2.0)];
    let compiled = ExprModel::parse_with(OPERATIONS, "operations.toml", &overrides)?;
    let x = [0.9, 1.1, -0.4];
    assert_eq!(changed.fields_at(&x)?, compiled.system().fields_at(&x)?);
    let (a, b) = (
        changed.lie_derivatives(&x, 3)?,
        compiled.system().lie_derivatives(&x, 3)?,
    );
    assert!(close_tables(a.as_slice(), b.as_slice()), "{a}\n{b}");
    // And the override of a shape parameter is compiled into the exponent.
    let cube = ExprModel::parse_with(OPERATIONS, "operations.toml", &[("n".to_string(), 2.0)])?;
    let (_, _, h) = cube.system().fields_at(&x)?;
    let z: f64 = -0.4;
    assert_eq!(h[1], z.powi(5) - 2.0 * z * z + 1.5 * z);
    Ok(())
}
