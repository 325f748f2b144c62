//! Property tests: the parser and the compiler are total (no input panics), and the compiled
//! graph agrees with a direct evaluation of the same formula and with finite differences.

use lieflow_core::SmoothMap;
use lieflow_expr::parse::parse_expression;
use lieflow_expr::{ExprMap, ExprModel};
use num_dual::Dual64;
use proptest::prelude::*;

/// A random formula of (x, y), smooth except where an atan2 is taken at (0, 0), as text and as a
/// direct f64 evaluation.
#[derive(Debug, Clone)]
enum Tree {
    X,
    Y,
    Const(f64),
    Neg(Box<Tree>),
    Add(Box<Tree>, Box<Tree>),
    Sub(Box<Tree>, Box<Tree>),
    Mul(Box<Tree>, Box<Tree>),
    /// a / (1 + b²): never divides by zero.
    SafeDiv(Box<Tree>, Box<Tree>),
    Square(Box<Tree>),
    Sin(Box<Tree>),
    Cos(Box<Tree>),
    Atan(Box<Tree>),
    Tanh(Box<Tree>),
    /// sqrt(1 + a²)
    Hypot1(Box<Tree>),
    /// log(1 + a²)
    Log1Sq(Box<Tree>),
    /// exp(sin a)
    ExpSin(Box<Tree>),
    Atan2(Box<Tree>, Box<Tree>),
}

impl Tree {
    fn text(&self) -> String {
        use Tree::*;
        match self {
            X => "x".into(),
            Y => "y".into(),
            Const(c) => format!("{c:?}"),
            Neg(a) => format!("-({})", a.text()),
            Add(a, b) => format!("({}) + ({})", a.text(), b.text()),
            Sub(a, b) => format!("({}) - ({})", a.text(), b.text()),
            Mul(a, b) => format!("({})*({})", a.text(), b.text()),
            SafeDiv(a, b) => format!("({}) / (1 + ({})^2)", a.text(), b.text()),
            Square(a) => format!("({})^2", a.text()),
            Sin(a) => format!("sin({})", a.text()),
            Cos(a) => format!("cos({})", a.text()),
            Atan(a) => format!("atan({})", a.text()),
            Tanh(a) => format!("tanh({})", a.text()),
            Hypot1(a) => format!("sqrt(1 + ({})^2)", a.text()),
            Log1Sq(a) => format!("ln(1 + pow({}, 2))", a.text()),
            ExpSin(a) => format!("exp(sin({}))", a.text()),
            Atan2(a, b) => format!("atan2({}, {})", a.text(), b.text()),
        }
    }

    fn eval(&self, x: f64, y: f64) -> f64 {
        use Tree::*;
        match self {
            X => x,
            Y => y,
            Const(c) => *c,
            Neg(a) => -a.eval(x, y),
            Add(a, b) => a.eval(x, y) + b.eval(x, y),
            Sub(a, b) => a.eval(x, y) - b.eval(x, y),
            Mul(a, b) => a.eval(x, y) * b.eval(x, y),
            SafeDiv(a, b) => a.eval(x, y) / (1.0 + b.eval(x, y).powi(2)),
            Square(a) => a.eval(x, y).powi(2),
            Sin(a) => a.eval(x, y).sin(),
            Cos(a) => a.eval(x, y).cos(),
            Atan(a) => a.eval(x, y).atan(),
            Tanh(a) => a.eval(x, y).tanh(),
            Hypot1(a) => (1.0 + a.eval(x, y).powi(2)).sqrt(),
            Log1Sq(a) => (1.0 + a.eval(x, y).powi(2)).ln(),
            ExpSin(a) => a.eval(x, y).sin().exp(),
            Atan2(a, b) => a.eval(x, y).atan2(b.eval(x, y)),
        }
    }

    /// Whether the formula is differentiable at (x, y): no atan2 of it is taken at (0, 0).
    fn differentiable_at(&self, x: f64, y: f64) -> bool {
        use Tree::*;
        match self {
            X | Y | Const(_) => true,
            Neg(a) | Square(a) | Sin(a) | Cos(a) | Atan(a) | Tanh(a) | Hypot1(a) | Log1Sq(a)
            | ExpSin(a) => a.differentiable_at(x, y),
            Add(a, b) | Sub(a, b) | Mul(a, b) | SafeDiv(a, b) => {
                a.differentiable_at(x, y) && b.differentiable_at(x, y)
            }
            Atan2(a, b) => {
                (a.eval(x, y), b.eval(x, y)) != (0.0, 0.0)
                    && a.differentiable_at(x, y)
                    && b.differentiable_at(x, y)
            }
        }
    }
}

fn tree() -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        Just(Tree::X),
        Just(Tree::Y),
        (-3.0..3.0f64).prop_map(Tree::Const),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        let b = |t: Tree| Box::new(t);
        prop_oneof![
            inner.clone().prop_map(move |a| Tree::Neg(b(a))),
            (inner.clone(), inner.clone()).prop_map(move |(a, c)| Tree::Add(b(a), b(c))),
            (inner.clone(), inner.clone()).prop_map(move |(a, c)| Tree::Sub(b(a), b(c))),
            (inner.clone(), inner.clone()).prop_map(move |(a, c)| Tree::Mul(b(a), b(c))),
            (inner.clone(), inner.clone()).prop_map(move |(a, c)| Tree::SafeDiv(b(a), b(c))),
            inner.clone().prop_map(move |a| Tree::Square(b(a))),
            inner.clone().prop_map(move |a| Tree::Sin(b(a))),
            inner.clone().prop_map(move |a| Tree::Cos(b(a))),
            inner.clone().prop_map(move |a| Tree::Atan(b(a))),
            inner.clone().prop_map(move |a| Tree::Tanh(b(a))),
            inner.clone().prop_map(move |a| Tree::Hypot1(b(a))),
            inner.clone().prop_map(move |a| Tree::Log1Sq(b(a))),
            inner.clone().prop_map(move |a| Tree::ExpSin(b(a))),
            (inner.clone(), inner).prop_map(move |(a, c)| Tree::Atan2(b(a), b(c))),
        ]
    })
}

/// Text built from the tokens of the language, to reach deep into the grammar.
fn token_soup() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        Just("x"),
        Just("y"),
        Just("1"),
        Just("2.5"),
        Just("1e-3"),
        Just("e"),
        Just("pi"),
        Just("+"),
        Just("-"),
        Just("*"),
        Just("/"),
        Just("^"),
        Just("("),
        Just(")"),
        Just(","),
        Just(" "),
        Just("sin"),
        Just("atan2"),
        Just("sqrt"),
        Just("pow"),
        Just("."),
        Just("E"),
        Just("1e999"),
        Just("é"),
        Just("\""),
        Just("\\"),
        Just("\n"),
    ];
    prop::collection::vec(token, 0..40).prop_map(|t| t.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn the_parser_never_panics_on_any_string(s in any::<String>()) {
        let _ = parse_expression(&s);
    }

    #[test]
    fn the_parser_never_panics_on_token_soup(s in token_soup()) {
        let _ = parse_expression(&s);
        let _ = ExprMap::new(&["x", "y"], &[&s]);
    }

    #[test]
    fn model_files_never_panic(expr in token_soup(), junk in any::<String>()) {
        let file = format!(
            "name = \"m\"\nstates = [\"x\", \"y\"]\ninputs = [\"u\"]\nf = [{expr:?}, \"y\"]\ng = [[\"0\", \"1\"]]\nh = [\"x\"]\n"
        );
        if let Ok(model) = ExprModel::parse(&file, "m.toml") {
            let _ = model.diagnose(&[0.0, 0.0]);
            let _ = lieflow_core::lie_derivatives(&model, &[0.1, 0.2], 3);
        }
        let _ = ExprModel::parse(&junk, "junk.toml");
        let _ = ExprModel::parse(&format!("{file}{junk}"), "m.toml");
    }

    #[test]
    fn the_graph_equals_direct_evaluation(t in tree(), x in -2.0..2.0f64, y in -2.0..2.0f64) {
        let map = ExprMap::new(&["x", "y"], &[&t.text()]).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let mut out = [0.0];
        map.eval(&[x, y], &mut out);
        let direct = t.eval(x, y);
        prop_assert!((out[0] - direct).abs() <= 1e-13 * direct.abs().max(1.0), "{}: {} vs {direct}", t.text(), out[0]);
    }

    #[test]
    fn graph_derivatives_match_finite_differences(t in tree(), x in -2.0..2.0f64, y in -2.0..2.0f64) {
        // atan2 has no derivative at (0, 0), where the graph's is NaN.
        prop_assume!(t.differentiable_at(x, y));
        let map = ExprMap::new(&["x", "y"], &[&t.text()]).map_err(|e| TestCaseError::fail(e.to_string()))?;
        for (dir, at) in [(0, [x, y]), (1, [x, y])] {
            let seeded: Vec<Dual64> = at.iter().enumerate().map(|(i, &v)| Dual64::new(v, if i == dir { 1.0 } else { 0.0 })).collect();
            let mut out = [Dual64::from(0.0)];
            map.eval(&seeded, &mut out);
            let h = 1e-6;
            let (mut plus, mut minus) = (at, at);
            plus[dir] += h;
            minus[dir] -= h;
            let fd = (t.eval(plus[0], plus[1]) - t.eval(minus[0], minus[1])) / (2.0 * h);
            // atan2 jumps by 2π across its branch cut: skip points that straddle it.
            if (t.eval(plus[0], plus[1]) - t.eval(minus[0], minus[1])).abs() > 1.0 {
                continue;
            }
            prop_assert!((out[0].eps - fd).abs() <= 1e-5 * fd.abs().max(1.0), "{} d/d{dir}: {} vs {fd}", t.text(), out[0].eps);
        }
    }
}
