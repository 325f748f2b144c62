//! The chained form through the command line: `lieflow analyze chained_form --param n=8`
//! against the independent SymPy derivation of its dynamic extension
//! (`tests/reference/chained_extension.json`, `systems.chained_8`): six steps of one
//! integrator on u₁, the relative degrees of each step, final relative degrees (7, 7), fully
//! linearizable. And the parameter `n` must be an integer of at least 3.

mod common;

use common::{close, json, lieflow};
use serde_json::Value;

fn reference() -> Value {
    serde_json::from_str(include_str!(
        "../../../tests/reference/chained_extension.json"
    ))
    .unwrap_or_else(|e| panic!("chained_extension.json: {e}"))
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|s| s.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn the_chained_form_of_8_states_takes_the_six_steps_of_the_reference() {
    let expected = &reference()["systems"]["chained_8"];
    let report = json(&["analyze", "chained_form", "--param", "n=8", "--json"]);
    assert_eq!(report["n"], expected["n"], "{report}");
    assert_eq!(report["m"], expected["m"]);
    assert_eq!(report["static_decouplable"], false);
    let extension = &report["dynamic_extension"];
    let steps = extension["steps"].as_array().cloned().unwrap_or_default();
    let want_steps = expected["steps"].as_array().cloned().unwrap_or_default();
    assert_eq!(steps.len(), 6, "{extension}");
    assert_eq!(
        Some(steps.len() as u64),
        expected["num_steps"].as_u64(),
        "{extension}"
    );
    // The outputs are y = (x1, x8): the reference's pivot rows index them.
    let outputs = strings(&expected["h_symbolic"]);
    assert_eq!(outputs, ["x1", "x8"]);
    for (got, want) in steps.iter().zip(&want_steps) {
        let step = &got["step"];
        assert_eq!(got["step"], want["step"]);
        assert_eq!(
            got["relative_degree"], want["relative_degrees"],
            "step {step}"
        );
        assert_eq!(got["decoupling_rank"], want["rank"], "step {step}");
        let pivots: Vec<String> = want["pivot_rows"]
            .as_array()
            .map(|rows| {
                rows.iter()
                    .filter_map(|i| i.as_u64().map(|i| outputs[i as usize].clone()))
                    .collect()
            })
            .unwrap_or_default();
        assert_eq!(strings(&got["pivot_outputs"]), pivots, "step {step}");
        assert_eq!(
            got["pivot_inputs"].as_array().map(Vec::len),
            want["pivot_columns"].as_array().map(Vec::len),
            "step {step}"
        );
        assert_eq!(
            got["integrators"].as_array().map(Vec::len),
            want["integrated_slots"].as_array().map(Vec::len),
            "step {step}"
        );
    }
    assert_eq!(
        close(
            &extension["relative_degree"],
            &expected["final_relative_degrees"],
            0.0
        ),
        Ok(()),
        "{extension}"
    );
    assert_eq!(extension["relative_degree"], serde_json::json!([7, 7]));
    assert_eq!(extension["integrators"], expected["num_integrators"]);
    assert_eq!(extension["integrators"], 6);
    assert_eq!(
        extension["fully_linearizable"],
        expected["fully_linearized"]
    );
    assert_eq!(extension["fully_linearizable"], true);
    assert_eq!(extension["outcome"], "Decoupled");
    assert_eq!(report["zero_dynamics_dim"], 0);
}

#[test]
fn the_number_of_states_must_be_an_integer_of_at_least_three() {
    for n in ["2", "4.5", "-1", "1e9"] {
        let param = format!("n={n}");
        let run = lieflow(&["analyze", "chained_form", "--param", &param]);
        assert_eq!(run.code, 2, "n = {n}: {}", run.stderr);
        assert!(
            run.stderr.contains("invalid value")
                && run.stderr.contains("expected an integer from 3"),
            "{}",
            run.stderr
        );
    }
    let run = lieflow(&["analyze", "chained_form", "--param", "m=3"]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert!(
        run.stderr.contains("its parameters are n"),
        "{}",
        run.stderr
    );
}
