//! Long sums and products are not nesting: a flat sum of 600 terms (as an exported polynomial
//! is) and one of 100 000 terms parse, compile and evaluate exactly, while real nesting stays
//! bounded.

use lieflow_core::{ControlAffine, Output, eval_at, lie_derivatives};
use lieflow_expr::ExprModel;

type TestResult = Result<(), Box<dyn std::error::Error>>;

/// A one-state model ẋ₁ = 1 with output `h`.
fn model(h: &str) -> Result<ExprModel, Box<dyn std::error::Error>> {
    let text = format!(
        "name = \"long\"\nstates = [\"x1\"]\ninputs = []\nf = [\"1\"]\ng = []\nh = [\"{h}\"]\n"
    );
    Ok(ExprModel::parse(&text, "long.toml")?)
}

#[test]
fn an_exported_polynomial_of_600_terms_is_one_expression() -> TestResult {
    // h = Σ_{k<600} (k + 1) x₁ᵏ, written as `1*x1^0 + 2*x1^1 + …`.
    let terms: Vec<String> = (0..600).map(|k| format!("{}*x1^{k}", k + 1)).collect();
    let m = model(&terms.join(" + "))?;
    let x = 0.5f64;
    // The same sum in plain f64, left to right, and its derivative L_f h = dh/dx₁.
    let h: f64 = (0..600).map(|k| f64::from(k + 1) * x.powi(k)).sum();
    let dh: f64 = (1..600)
        .map(|k| f64::from(k + 1) * f64::from(k) * x.powi(k - 1))
        .sum();
    let value = eval_at(&Output(&m), &[x])?[0];
    assert!((value - h).abs() <= 1e-14 * h, "{value} against {h}");
    // The finite geometric series Σ (k + 1) qᵏ = (1 − 601q⁶⁰⁰ + 600q⁶⁰¹)/(1 − q)² ≈ 4.
    assert!((value - 4.0).abs() < 1e-12, "{value}");
    let lie = lie_derivatives(&m, &[x], 1)?;
    assert!(
        (lie[(1, 0)] - dh).abs() <= 1e-13 * dh,
        "{} against {dh}",
        lie[(1, 0)]
    );
    Ok(())
}

#[test]
fn a_sum_and_a_product_of_100_000_terms_parse_and_evaluate() -> TestResult {
    let n = 100_000;
    let sum = vec!["0.25*x1"; n].join(" - ");
    let m = model(&sum)?;
    // 0.25x − 0.25x − … in f64, left to right, as the model computes it.
    let x = 0.75f64;
    let want = (1..n).fold(0.25 * x, |acc, _| acc - 0.25 * x);
    assert_eq!(eval_at(&Output(&m), &[x])?[0], want);
    assert_eq!(m.signature().n(), 1);
    let product = format!("{} * x1", vec!["1.0000001"; n].join(" * "));
    let m = model(&product)?;
    let want = (1..n).fold(1.0000001f64, |acc, _| acc * 1.0000001) * x;
    let value = eval_at(&Output(&m), &[x])?[0];
    assert!(
        (value - want).abs() <= 1e-12 * want,
        "{value} against {want}"
    );
    Ok(())
}

#[test]
fn nesting_is_still_bounded() {
    // 70 nested parentheses: refused with a message, not a stack overflow.
    let deep = format!("{}x1{}", "(".repeat(70), ")".repeat(70));
    let error = model(&deep)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(error.contains("less nesting"), "{error}");
}
