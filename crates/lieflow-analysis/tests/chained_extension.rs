//! The dynamic extension as a loop of runtime steps, against
//! `tests/reference/chained_extension.json` (an independent SymPy derivation of the same
//! algorithm, `tests/reference/derive_chained_extension.py`): the chained forms with
//! n = 4…10 states need n − 2 steps of one integrator on u₁ each, and a three-input system
//! needs one step.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly on a broken fixture"
)]

use lieflow_analysis::{AnalysisConfig, ExtensionOutcome, decoupling_matrix, dynamic_extension};
use lieflow_core::{ControlAffine, Domain, Scalar, Signature, System};
use lieflow_models::ChainedForm;
use serde_json::Value;

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn reference() -> Value {
    serde_json::from_str(include_str!(
        "../../../tests/reference/chained_extension.json"
    ))
    .expect("chained_extension.json is valid JSON")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// |a − b| within 1e-12 of the larger magnitude (an absolute 1e-12 for zeros).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// The three-input system of the reference: ẋ₁ = u₁, ẋ₂ = u₂, ẋ₃ = u₃, ẋ₄ = x₂u₁, ẋ₅ = x₃u₁,
/// y = (x₁, x₄, x₅).
struct ThreeInputs(Signature);

impl ControlAffine for ThreeInputs {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, _x: &[S], f: &mut [S]) {
        f.fill(S::zero());
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        g.fill(S::zero());
        g[0] = S::one();
        g[3] = x[1];
        g[4] = x[2];
        g[5 + 1] = S::one();
        g[10 + 2] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y.copy_from_slice(&[x[0], x[3], x[4]]);
    }
}

/// Runs the algorithm and checks it step by step and at the reference points.
fn check(system: &impl ControlAffine, expected: &Value) -> Result<()> {
    let config = AnalysisConfig::default().with_samples(16)?;
    let result = dynamic_extension(system, &config)?;
    let report = &result.report;
    assert_eq!(report.outcome, ExtensionOutcome::Decoupled, "{report}");
    let steps = expected["steps"].as_array().expect("steps");
    assert_eq!(report.steps.len(), steps.len(), "{report}");
    let outputs = system.signature().outputs();
    for (got, want) in report.steps.iter().zip(steps) {
        let degrees: Vec<usize> = numbers(&want["relative_degrees"])
            .iter()
            .map(|&r| r as usize)
            .collect();
        assert_eq!(got.relative_degree, degrees, "step {}", got.step);
        assert_eq!(
            got.decoupling_rank,
            want["rank"].as_u64().expect("rank") as usize
        );
        let pivots: Vec<String> = numbers(&want["pivot_rows"])
            .iter()
            .map(|&i| outputs[i as usize].clone())
            .collect();
        assert_eq!(got.pivot_outputs, pivots, "step {}", got.step);
        assert_eq!(
            got.integrators.len(),
            want["integrated_slots"].as_array().expect("slots").len()
        );
    }
    let degrees: Vec<usize> = numbers(&expected["final_relative_degrees"])
        .iter()
        .map(|&r| r as usize)
        .collect();
    assert_eq!(report.relative_degree, degrees);
    assert_eq!(
        report.integrators,
        expected["num_integrators"].as_u64().expect("count") as usize
    );
    assert!(report.fully_linearizable, "{report}");
    let extended = &result.extended;
    let names: Vec<String> = expected["states"]
        .as_array()
        .expect("states")
        .iter()
        .map(|s| s.as_str().expect("a name").to_string())
        .collect();
    assert_eq!(extended.signature().states(), names.as_slice());
    for (pt, point) in expected["points"]
        .as_array()
        .expect("points")
        .iter()
        .enumerate()
    {
        let z = numbers(point);
        let (f, g, _) = extended.fields_at(&z)?;
        for (got, want) in f.iter().zip(numbers(&expected["F"][pt])) {
            assert!(close(*got, want), "F at point {pt}: {got} vs {want}");
        }
        for j in 0..g.ncols() {
            for (got, want) in g.column(j).iter().zip(numbers(&expected["G"][pt][j])) {
                assert!(close(*got, want), "G{j} at point {pt}: {got} vs {want}");
            }
        }
        let at = decoupling_matrix(extended, &report.relative_degree, &z)?;
        for i in 0..at.a.nrows() {
            for (j, want) in numbers(&expected["A"][pt][i]).into_iter().enumerate() {
                assert!(
                    close(at.a[(i, j)], want),
                    "A[{i}][{j}] at {pt}: {} vs {want}",
                    at.a[(i, j)]
                );
            }
        }
        for (i, want) in numbers(&expected["b"][pt]).into_iter().enumerate() {
            assert!(
                close(at.b[i], want),
                "b[{i}] at point {pt}: {} vs {want}",
                at.b[i]
            );
        }
        let det = at.a.determinant();
        let want = expected["det"][pt].as_f64().expect("det");
        assert!(close(det, want), "det at point {pt}: {det} vs {want}");
    }
    Ok(())
}

#[test]
fn chained_forms_of_4_to_10_states_take_n_minus_2_steps() -> Result<()> {
    let reference = reference();
    for n in 4..=10 {
        let form = ChainedForm::new(n)?;
        check(&form, &reference["systems"][format!("chained_{n}")])?;
    }
    Ok(())
}

#[test]
fn a_recorded_system_and_its_model_give_the_same_extension() -> Result<()> {
    let reference = reference();
    let recorded = System::record(ChainedForm::new(6)?)?;
    check(&recorded, &reference["systems"]["chained_6"])
}

#[test]
fn a_system_with_three_inputs_needs_one_integrator() -> Result<()> {
    let signature = Signature::new(
        "three_inputs",
        &["x1", "x2", "x3", "x4", "x5"],
        &["u1", "u2", "u3"],
        &["x1", "x4", "x5"],
        Domain::cube(5, 1.0)?,
    )?;
    check(
        &ThreeInputs(signature),
        &reference()["systems"]["three_input"],
    )
}
