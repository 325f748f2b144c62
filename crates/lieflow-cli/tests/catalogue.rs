//! The catalogue as model files: what `--export` prints (each built-in's recorded graph
//! written out) reads back and evaluates like the built-in, the hand-written files of
//! `models/` evaluate like the built-ins, and `lieflow analyze` of each file gives the
//! answers of the Rust API on the Rust models.

mod common;

use common::{close, json, lieflow};
use lieflow_analysis::{
    AnalysisConfig, decoupling, dynamic_extension, input_state_linearizability, relative_degree,
};
use lieflow_core::{Algebra, ControlAffine, accessibility};
use lieflow_models::{
    BallBeam, BrockettIntegrator, ChainedForm, FlexibleJoint, LinearSystem, NonMinimumPhase, Pvtol,
    ReducedRobot, RobotDynamics, RobotOutput, RobotParams, Unicycle,
};

fn builtin_names() -> Vec<String> {
    let list = json(&["models", "--json"]);
    list.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|e| e["name"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// `lieflow eval MODEL --at-index INDEX --order 3 --samples 16 --json`.
fn eval_json(model: &str, index: &str) -> serde_json::Value {
    json(&[
        "eval",
        model,
        "--at-index",
        index,
        "--order",
        "3",
        "--samples",
        "16",
        "--json",
    ])
}

#[test]
fn exports_read_back_evaluate_like_the_built_ins() {
    let dir = std::env::temp_dir().join(format!("lieflow-cli-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    for name in builtin_names() {
        let export = lieflow(&["models", "--export", &name]);
        assert_eq!(export.code, 0, "{name}: {}", export.stderr);
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, &export.stdout).unwrap_or_else(|e| panic!("{e}"));
        let file = path.display().to_string();
        // Two random points and the centre of the box (the first probe).
        for index in ["0", "5", "16"] {
            let a = eval_json(&name, index);
            let b = eval_json(&file, index);
            if let Err(e) = close(&b, &a, 1e-12) {
                panic!("the export of {name} differs from the built-in at sample {index}: {e}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exported_files_evaluate_like_the_built_ins() {
    for name in builtin_names() {
        let file = format!("models/{name}.toml");
        // Two random points and the centre of the box (the first probe).
        for index in ["0", "5", "16"] {
            let a = eval_json(&name, index);
            let b = eval_json(&file, index);
            if let Err(e) = close(&b, &a, 1e-12) {
                panic!("{file} differs from the built-in {name} at sample {index}: {e}");
            }
        }
    }
}

/// The fields of `lieflow analyze --json` the Rust API computes, for `system`.
fn rust_answers(system: &impl ControlAffine, config: &AnalysisConfig) -> serde_json::Value {
    let access = accessibility(
        system,
        Algebra::WithDrift,
        config.sampling(),
        config.rank_policy(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let input_state = input_state_linearizability(system, config).unwrap_or_else(|e| panic!("{e}"));
    let degrees = relative_degree(system, config).unwrap_or_else(|e| panic!("{e}"));
    let degree_list: Vec<Option<usize>> =
        degrees.outputs.iter().map(|o| o.relative_degree).collect();
    let (rank, decouplable, integrators) = match degrees.vector {
        Some(_) => {
            let (_, d) = decoupling(system, config).unwrap_or_else(|e| panic!("{e}"));
            let s = system.signature();
            let integrators = if !d.static_decouplable && s.p() == s.m() {
                let e = dynamic_extension(system, config).unwrap_or_else(|e| panic!("{e}"));
                serde_json::json!(e.report.integrators)
            } else {
                serde_json::Value::Null
            };
            (
                serde_json::json!(d.generic_rank),
                d.static_decouplable,
                integrators,
            )
        }
        None => (serde_json::Value::Null, false, serde_json::Value::Null),
    };
    serde_json::json!({
        "accessibility_rank": access.rank,
        "input_state_linearizable": input_state.linearizable,
        "distributions": input_state.distributions.iter().map(|d| d.dim).collect::<Vec<_>>(),
        "relative_degree": degree_list,
        "decoupling_rank": rank,
        "static_decouplable": decouplable,
        "integrators": integrators,
    })
}

/// The same fields from the command line's report.
fn cli_answers(report: &serde_json::Value) -> serde_json::Value {
    let dims: Vec<serde_json::Value> = report["distributions"]
        .as_array()
        .map(|a| a.iter().map(|d| d["dim"].clone()).collect())
        .unwrap_or_default();
    serde_json::json!({
        "accessibility_rank": report["accessibility_rank"],
        "input_state_linearizable": report["input_state_linearizable"],
        "distributions": dims,
        "relative_degree": report["relative_degree"],
        "decoupling_rank": report["decoupling_rank"],
        "static_decouplable": report["static_decouplable"],
        "integrators": report["dynamic_extension"]["integrators"],
    })
}

fn same_answers(file: &str, params: &[&str], system: &impl ControlAffine) {
    let config = AnalysisConfig::default()
        .with_samples(16)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut args = vec!["analyze", file, "--samples", "16", "--json"];
    for p in params {
        args.extend(["--param", p]);
    }
    let cli = cli_answers(&json(&args));
    let rust = rust_answers(system, &config);
    assert_eq!(cli, rust, "{file}");
}

#[test]
fn the_command_line_analyses_the_files_as_the_rust_api_the_models() {
    let r = |e: lieflow_core::LieError| -> ! { panic!("{e}") };
    same_answers(
        "models/unicycle.toml",
        &[],
        &Unicycle::new().unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/brockett.toml",
        &[],
        &BrockettIntegrator::new().unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/flexible_joint.toml",
        &[],
        &FlexibleJoint::new(1.2, 0.8, 0.4, 2.5).unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/ball_beam.toml",
        &[],
        &BallBeam::new(0.7143, 9.81).unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/non_minimum_phase.toml",
        &[],
        &NonMinimumPhase::new().unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/linear_controllable_chain.toml",
        &[],
        &LinearSystem::controllable_chain().unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/linear_uncontrollable.toml",
        &[],
        &LinearSystem::uncontrollable().unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/chained_form.toml",
        &[],
        &ChainedForm::new(5).unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/pvtol.toml",
        &["epsilon=0.1"],
        &Pvtol::new(0.1).unwrap_or_else(|e| r(e)),
    );
}

#[test]
fn the_command_line_analyses_the_robot_files_as_the_rust_api() {
    let robot = RobotParams::default();
    let r = |e: lieflow_core::LieError| -> ! { panic!("{e}") };
    same_answers(
        "models/robot_reduced_center.toml",
        &[],
        &ReducedRobot::new(robot, RobotOutput::Center).unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/robot_reduced_look_ahead.toml",
        &[],
        &ReducedRobot::new(robot, RobotOutput::LookAhead).unwrap_or_else(|e| r(e)),
    );
    same_answers(
        "models/robot_dynamics_look_ahead.toml",
        &[],
        &RobotDynamics::new(robot, RobotOutput::LookAhead).unwrap_or_else(|e| r(e)),
    );
}
