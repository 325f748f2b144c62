//! A model file compiled straight into the runtime graph ([`ExprModel::to_system`]) is the
//! same system as the model file evaluated on its tapes:
//!
//! - f, g and h agree at 20 seeded random points of the domain — bit for bit (up to the sign
//!   of a zero) for models without `log10` and variable powers aᵇ, which the graph computes
//!   as ln(a)/ln 10 and exp(b ln a), and to 1e-15 relative otherwise;
//! - L_f^k h (k ≤ 4) and L_g L_f^k h (k ≤ 3) of the system (Taylor propagation on the graph)
//!   agree with those of the model's tapes recorded as any Rust model is (`lie_derivatives`
//!   of the model: its generic evaluation run on the recording scalar, a graph built by
//!   another route) to 1e-12 relative, with an absolute floor of 1e-12 × the largest entry of
//!   the order's table.
//!
//! Points where the model's values or derivatives are not finite are skipped (each check
//! still needs most of its points). The models are every file of `models/` and inline models
//! that, between them, use every function of the grammar and every kind of tape instruction.

use std::collections::BTreeSet;
use std::path::PathBuf;

use lieflow_core::graph::{Builder, Op};
use lieflow_core::{ControlAffine, LieError, System, lie_derivatives, mixed_lie_derivatives};
use lieflow_expr::ExprModel;
use lieflow_expr::function::Unary;
use lieflow_expr::tape::{Instr, Tape};

type TestResult = Result<(), Box<dyn std::error::Error>>;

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

/// Every kind of instruction but aᵇ (which `FUNCTIONS` has, as `pow`), so that this model is
/// compared bit for bit: constants (numbers, parameters, `pi`, `e`), states, the five
/// arithmetic operations, integer powers (positive, negative, zero), real powers, cᵇ for a
/// constant c > 0, functions and atan2; defs shared between f, g and h.
const INSTRUCTIONS: &str = r#"
name = "instructions"
states = ["x", "y", "z"]
inputs = ["u"]
params = { k = 1.5, c = 3.0 }
f = ["-x + s", "y / r - t", "x * w - pi*e"]
g = [["1", "-r", "x^0 + z*y"]]
h = ["r", "z^5 - 2*z^3 + k*z", "atan2(y, x) - s"]
domain = { x = [0.5, 1.5], y = [0.2, 1.8], z = [-1.0, 1.0] }

[defs]
r = "x^2 + y^2"
s = "r^1.5"
t = "c^z"
w = "x^-3"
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

fn catalogue() -> Result<Vec<(String, ExprModel)>, Box<dyn std::error::Error>> {
    let dir: PathBuf = [env!("CARGO_MANIFEST_DIR"), "..", "..", "models"]
        .iter()
        .collect();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .map(|entry| entry.map(|e| e.path()))
        .collect::<Result<_, _>>()?;
    files.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    files.sort();
    files
        .iter()
        .map(|p| Ok((p.display().to_string(), ExprModel::load(p, &[])?)))
        .collect()
}

fn inline_models() -> Result<Vec<(String, ExprModel)>, Box<dyn std::error::Error>> {
    [
        ("functions", FUNCTIONS),
        ("instructions", INSTRUCTIONS),
        ("shared", SHARED),
    ]
    .iter()
    .map(|(name, text)| Ok((name.to_string(), ExprModel::parse(text, name)?)))
    .collect()
}

/// Whether the graph computes the model's values with the same `f64` operations: no `log10`
/// and no variable power.
fn same_operations(model: &ExprModel) -> bool {
    model.tapes().iter().all(|tape| {
        tape.instructions()
            .iter()
            .all(|i| !matches!(i, Instr::Pow(..) | Instr::Unary(Unary::Log10, _)))
    })
}

/// f, g (column-major) and h of the model on its tapes, or `None` where one is not finite.
fn model_fields(model: &ExprModel, x: &[f64]) -> Option<Vec<f64>> {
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

/// Checks one model at its sample points; returns how many points were compared.
fn check_model(name: &str, model: &ExprModel) -> Result<usize, Box<dyn std::error::Error>> {
    let system = model.to_system()?;
    let s = model.signature();
    assert_eq!(system.signature(), s, "{name}: signature");
    assert!(
        system.params().is_empty(),
        "{name}: parameters are constants"
    );
    assert_eq!(system.graph().n_params(), 0, "{name}");
    assert!(system.graph().guards().is_empty(), "{name}: no guards");
    let (n, m) = (s.n(), s.m());
    let exact = same_operations(model);
    let mut compared = 0;
    for x in s.domain().sample(POINTS, SEED)? {
        let Some(want) = model_fields(model, &x) else {
            continue;
        };
        let (f, g, h) = system.fields_at(&x)?;
        let got: Vec<f64> = f.iter().chain(g.as_slice()).chain(&h).copied().collect();
        assert_eq!(got.len(), want.len(), "{name}");
        for (k, (a, b)) in got.iter().zip(&want).enumerate() {
            let what = match k {
                k if k < n => format!("f[{k}]"),
                k if k < n + n * m => format!("g[{}][{}]", (k - n) / n, (k - n) % n),
                k => format!("h[{}]", k - n - n * m),
            };
            assert!(
                same_value(*a, *b, exact),
                "{name}: {what} at {x:?}: graph {a:e} vs tape {b:e} (exact: {exact})"
            );
        }
        // The reference: the model's tapes on nested duals.
        let lie = lie_derivatives(model, &x, 4);
        let mixed = mixed_lie_derivatives(model, &x, 3);
        let (lie, mixed) = match (lie, mixed) {
            (Ok(lie), Ok(mixed)) => (lie, mixed),
            (Err(LieError::NonFinite { .. }), _) | (_, Err(LieError::NonFinite { .. })) => continue,
            (Err(e), _) | (_, Err(e)) => return Err(e.into()),
        };
        let got_lie = system.lie_derivatives(&x, 4)?;
        assert!(
            got_lie.shape() == lie.shape() && close_tables(got_lie.as_slice(), lie.as_slice()),
            "{name}: L_f^k h at {x:?}:\ngraph {got_lie}\nnested {lie}"
        );
        let got_mixed = system.mixed_lie_derivatives(&x, 3)?;
        assert_eq!(got_mixed.len(), mixed.len(), "{name}");
        for (k, (a, b)) in got_mixed.iter().zip(&mixed).enumerate() {
            assert!(
                a.shape() == b.shape() && close_tables(a.as_slice(), b.as_slice()),
                "{name}: L_g L_f^{k} h at {x:?}:\ngraph {a}\nnested {b}"
            );
        }
        compared += 1;
    }
    Ok(compared)
}

#[test]
fn every_catalogue_file_is_the_same_system_as_a_graph() -> TestResult {
    let models = catalogue()?;
    assert!(
        models.len() >= 13,
        "the catalogue has {} files",
        models.len()
    );
    for (name, model) in &models {
        let compared = check_model(name, model)?;
        assert!(
            compared >= POINTS / 2,
            "{name}: only {compared} finite points"
        );
    }
    Ok(())
}

#[test]
fn every_function_and_instruction_is_the_same_as_a_graph() -> TestResult {
    for (name, model) in &inline_models()? {
        assert_eq!(
            same_operations(model),
            name != "functions",
            "{name}: only `functions` has log10 and aᵇ"
        );
        let compared = check_model(name, model)?;
        assert!(
            compared >= POINTS / 2,
            "{name}: only {compared} finite points"
        );
    }
    Ok(())
}

/// The inline models really use every kind of instruction and every function (the matches
/// are exhaustive: a new variant must be added to a model here).
#[test]
fn the_inline_models_cover_every_instruction_and_function() -> TestResult {
    let mut kinds = BTreeSet::new();
    let mut functions = BTreeSet::new();
    for (_, model) in &inline_models()? {
        for tape in model.tapes() {
            for instr in tape.instructions() {
                kinds.insert(match instr {
                    Instr::Const(_) => "const",
                    Instr::State(_) => "state",
                    Instr::Neg(_) => "neg",
                    Instr::Add(..) => "add",
                    Instr::Sub(..) => "sub",
                    Instr::Mul(..) => "mul",
                    Instr::Div(..) => "div",
                    Instr::PowI(_, n) if *n < 0 => "powi<0",
                    Instr::PowI(_, 0) => "powi0",
                    Instr::PowI(..) => "powi>0",
                    Instr::PowF(..) => "powf",
                    Instr::ExpScaled(..) => "exp_scaled",
                    Instr::Pow(..) => "pow",
                    Instr::Unary(f, _) => {
                        functions.insert(match f {
                            Unary::Sin => "sin",
                            Unary::Cos => "cos",
                            Unary::Tan => "tan",
                            Unary::Asin => "asin",
                            Unary::Acos => "acos",
                            Unary::Atan => "atan",
                            Unary::Sinh => "sinh",
                            Unary::Cosh => "cosh",
                            Unary::Tanh => "tanh",
                            Unary::Exp => "exp",
                            Unary::Ln => "ln",
                            Unary::Log10 => "log10",
                            Unary::Sqrt => "sqrt",
                            Unary::Abs => "abs",
                        });
                        "unary"
                    }
                    Instr::Atan2(..) => "atan2",
                });
            }
        }
    }
    assert_eq!(kinds.len(), 15, "{kinds:?}");
    assert_eq!(functions.len(), 14, "{functions:?}");
    Ok(())
}

#[test]
fn the_three_tapes_share_one_graph() -> TestResult {
    let model = ExprModel::parse(SHARED, "shared.toml")?;
    // Each tape computes the def `m` for itself …
    let sines: usize = model
        .tapes()
        .iter()
        .map(|t| {
            t.instructions()
                .iter()
                .filter(|i| matches!(i, Instr::Unary(Unary::Sin, _)))
                .count()
        })
        .sum();
    assert_eq!(sines, 3);
    // … the graph once.
    let system = System::try_from(&model)?;
    let graph = system.graph();
    let count = |pred: fn(&Op) -> bool| graph.nodes().iter().filter(|op| pred(op)).count();
    assert_eq!(
        count(|op| matches!(op, Op::Unary(..))),
        2,
        "sin x1 and cos x2"
    );
    assert_eq!(count(|op| matches!(op, Op::Input(_))), 2);
    // h₀ = m is the same node as the m inside f.
    let (f, h) = (system.drift_nodes(), system.output_nodes());
    assert!(matches!(graph.op(f[0]), Op::Add(a, b) if *a == h[0] || *b == h[0]));
    assert!(matches!(graph.op(h[1]), Op::Const(c) if *c == 3.0));
    Ok(())
}

#[test]
fn a_tape_reading_a_state_the_graph_lacks_is_an_error() {
    let mut tape = Tape::new();
    let x = tape.state(2);
    tape.push_output(x);
    let mut builder = Builder::new(2, 0);
    let error = tape.build(&mut builder).unwrap_err();
    assert!(
        matches!(
            error,
            LieError::IndexOutOfRange {
                what: "state",
                index: 2,
                count: 2
            }
        ),
        "{error}"
    );
}

/// Parameter overrides are folded into the graph as they are into the tapes.
#[test]
fn overridden_parameters_are_constants_of_the_graph() -> TestResult {
    let text = "name = \"p\"\nstates = [\"x\"]\ninputs = []\nparams = { a = 2.0 }\n\
                f = [\"a*x\"]\ng = []\nh = [\"x\"]\n";
    let model = ExprModel::parse_with(text, "p.toml", &[("a".to_string(), 5.0)])?;
    let system = model.to_system()?;
    let lie = system.lie_derivatives(&[0.5], 2)?;
    assert_eq!(lie[(1, 0)], 2.5);
    assert_eq!(lie[(2, 0)], 12.5);
    Ok(())
}
