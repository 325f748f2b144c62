//! Evaluation: precedence as in mathematics, the documented behaviour at the edges of the
//! functions' domains, and the expression named when a value is not finite.

use lieflow_core::{ControlAffine, LieError, SmoothMap, eval_at, lie_derivatives};
use lieflow_expr::{ExprMap, ExprModel};
use num_dual::Dual64;

type TestResult = Result<(), Box<dyn std::error::Error>>;

fn value(text: &str, x: f64) -> Result<f64, Box<dyn std::error::Error>> {
    Ok(eval_at(&ExprMap::new(&["x"], &[text])?, &[x])?[0])
}

fn derivative(text: &str, x: f64) -> Result<f64, Box<dyn std::error::Error>> {
    let map = ExprMap::new(&["x", "y"], &[text])?;
    let mut out = [Dual64::from(0.0)];
    map.eval(&[Dual64::new(x, 1.0), Dual64::from(0.5)], &mut out);
    Ok(out[0].eps)
}

#[test]
fn precedence_in_numbers() -> TestResult {
    assert_eq!(value("-x^2", 3.0)?, -9.0);
    assert_eq!(value("2^3^2", 0.0)?, 512.0);
    assert_eq!(value("(2^3)^2", 0.0)?, 64.0);
    assert_eq!(value("2^-1", 0.0)?, 0.5);
    assert_eq!(value("-2^2", 0.0)?, -4.0);
    assert_eq!(value("(-2)^2", 0.0)?, 4.0);
    assert_eq!(value("10 - 4 - 3", 0.0)?, 3.0);
    assert_eq!(value("8 / 4 / 2", 0.0)?, 1.0);
    assert_eq!(value("2 * x^2 + 1", 3.0)?, 19.0);
    assert_eq!(value("pow(x, 3)", 2.0)?, 8.0);
    assert_eq!(value("x^0.5", 4.0)?, 2.0);
    assert_eq!(value("e^x", 1.0)?, std::f64::consts::E);
    assert_eq!(value("ln(e)", 0.0)?, 1.0);
    assert_eq!(value("log(x)", 1.0)?, 0.0);
    assert_eq!(value("log10(1000)", 0.0)?, 3.0);
    assert_eq!(value("cos(pi)", 0.0)?, -1.0);
    assert_eq!(value("abs(-x)", 2.0)?, 2.0);
    Ok(())
}

#[test]
fn every_function_has_its_derivative() -> TestResult {
    // d/dx at x = 0.3, against the textbook formulas.
    let x: f64 = 0.3;
    let cases: [(&str, f64); 16] = [
        ("sin(x)", x.cos()),
        ("cos(x)", -x.sin()),
        ("tan(x)", 1.0 / x.cos().powi(2)),
        ("asin(x)", 1.0 / (1.0 - x * x).sqrt()),
        ("acos(x)", -1.0 / (1.0 - x * x).sqrt()),
        ("atan(x)", 1.0 / (1.0 + x * x)),
        ("sinh(x)", x.cosh()),
        ("cosh(x)", x.sinh()),
        ("tanh(x)", 1.0 - x.tanh().powi(2)),
        ("exp(x)", x.exp()),
        ("log(x)", 1.0 / x),
        ("log10(x)", 1.0 / (x * 10f64.ln())),
        ("sqrt(x)", 0.5 / x.sqrt()),
        ("abs(x)", 1.0),
        ("pow(x, y)", 0.5 * x.powf(-0.5)),
        ("atan2(y, x)", -0.5 / (x * x + 0.25)),
    ];
    for (text, expected) in cases {
        let d = derivative(text, x)?;
        assert!(
            (d - expected).abs() < 1e-14 * expected.abs().max(1.0),
            "{text}: {d} vs {expected}"
        );
    }
    Ok(())
}

#[test]
fn atan2_is_differentiable_on_the_axes() -> TestResult {
    // d/dx atan2(y, x) = −y / (x² + y²), finite at x = 0 (y = 0.5).
    assert!((derivative("atan2(y, x)", 0.0)? + 2.0).abs() < 1e-15);
    // Its value is f64's in every quadrant, and at the origin (0, ±π by the zeros' signs).
    let map = ExprMap::new(&["x", "y"], &["atan2(y, x)"])?;
    for (x, y) in [
        (0.0, 0.0),
        (-0.0, 0.0),
        (-0.0, -0.0),
        (1.0, 0.0),
        (0.0, 1.0),
        (-1.0, 1e-300),
        (-1.0, -0.5),
        (0.0, -2.0),
        (-3.0, 0.0),
    ] {
        assert_eq!(eval_at(&map, &[x, y])?[0], f64::atan2(y, x));
    }
    // Where it has no derivative, a dual number is NaN, not a silent value.
    let mut out = [Dual64::from(0.0)];
    map.eval(&[Dual64::new(0.0, 1.0), Dual64::from(0.0)], &mut out);
    assert!(out[0].re.is_nan() && out[0].eps.is_nan());
    Ok(())
}

#[test]
fn abs_at_zero_has_the_right_derivative_on_duals_and_on_the_graph() -> TestResult {
    // |x| at 0: the value decides the branch, x ≥ 0 gives +x, so d/dx |x| = +1 at 0 — on
    // dual numbers (the graph evaluated on them) and by Taylor propagation on the graph.
    assert_eq!(derivative("abs(x)", 0.0)?, 1.0);
    let text =
        "name = \"a\"\nstates = [\"x\"]\ninputs = []\nf = [\"1\"]\ng = []\nh = [\"abs(x)\"]\n";
    let model = ExprModel::parse(text, "a.toml")?;
    let lie = lie_derivatives(&model, &[0.0], 1)?;
    assert_eq!(lie[(1, 0)], 1.0);
    Ok(())
}

#[test]
fn non_finite_values_name_the_expression() -> TestResult {
    let text = r#"name = "edge"
states = ["x", "y"]
inputs = ["u"]
defs = { r = "sqrt(x)" }
f = ["r", "log(y)"]
g = [["0", "1"]]
h = ["x"]
"#;
    let model = ExprModel::parse(text, "edge.toml")?;
    // log(0) is −∞: the value of f.y is not finite.
    let culprit = model.diagnose(&[1.0, 0.0]).ok_or("no culprit")?;
    assert_eq!(
        (culprit.label.as_str(), culprit.derivative_along.as_deref()),
        ("f.y", None)
    );
    assert_eq!(
        culprit.to_string(),
        "edge.toml:5:11: f.y = \"log(y)\" is not finite at x = [1.0, 0.0]"
    );
    // sqrt at 0 is finite, its derivative is not: the def is named, with the direction.
    let culprit = model.diagnose(&[0.0, 1.0]).ok_or("no culprit")?;
    assert_eq!(culprit.label, "defs.r");
    assert_eq!(culprit.derivative_along.as_deref(), Some("x"));
    // The engine reports the point; the diagnosis explains it.
    let error = lie_derivatives(&model, &[0.0, 1.0], 2);
    assert!(
        matches!(error, Err(LieError::NonFinite { .. })),
        "{error:?}"
    );
    // Elsewhere everything is finite.
    assert_eq!(model.diagnose(&[1.0, 1.0]), None);
    let mut f = [0.0; 2];
    model.drift(&[4.0, 1.0], &mut f);
    assert_eq!(f, [2.0, 0.0]);
    Ok(())
}
