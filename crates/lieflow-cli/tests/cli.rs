//! Each subcommand and each exit code of the `lieflow` binary.

mod common;

use common::{close, json, lieflow};

#[test]
fn models_lists_the_catalogue_with_the_robot() {
    let run = lieflow(&["models"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    for name in [
        "robot_reduced_center",
        "robot_reduced_look_ahead",
        "robot_dynamics_center",
        "robot_dynamics_look_ahead",
        "unicycle",
        "chained_form",
        "pvtol",
    ] {
        assert!(run.stdout.contains(name), "{name} missing:\n{}", run.stdout);
    }
    let list = json(&["models", "--json"]);
    let entries = list.as_array().map(Vec::len).unwrap_or(0);
    assert_eq!(entries, 14);
    let robot = &list[0];
    assert_eq!(robot["name"], "robot_reduced_center");
    assert_eq!(
        (robot["n"].as_u64(), robot["m"].as_u64()),
        (Some(6), Some(2))
    );
    assert_eq!(robot["params"][0]["name"], "b");
    assert_eq!(robot["params"][0]["value"], 0.75);
}

#[test]
fn export_prints_a_model_file_with_the_parameter_values() {
    let run = lieflow(&["models", "--export", "pvtol", "--param", "epsilon=0.25"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    // The values are numbers of the graph; the description names them.
    assert!(
        run.stdout.contains("with epsilon = 0.25."),
        "{}",
        run.stdout
    );
    assert!(!run.stdout.contains("[params]"), "{}", run.stdout);
    // ε cos θ, with cos θ (read twice) a def.
    assert!(run.stdout.contains("*0.25"), "{}", run.stdout);
    assert!(run.stdout.contains(" = \"cos(theta)\""), "{}", run.stdout);
    let run = lieflow(&["models", "--export", "pvtol", "--param", "eps=0.25"]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert!(
        run.stderr.contains("its parameters are epsilon"),
        "{}",
        run.stderr
    );
}

#[test]
fn eval_at_a_named_and_a_positional_point() {
    let named = json(&[
        "eval",
        "unicycle",
        "--at",
        "theta=0.5,x=0.1,y=0.2",
        "--json",
    ]);
    let positional = json(&["eval", "unicycle", "--at", "0.1,0.2,0.5", "--json"]);
    assert_eq!(close(&named, &positional, 0.0), Ok(()));
    assert_eq!(named["point"], serde_json::json!([0.1, 0.2, 0.5]));
    // Order 2 by default: three Lie derivatives per output, two mixed ones.
    assert_eq!(named["lie"][0].as_array().map(Vec::len), Some(3));
    assert_eq!(named["mixed"][1][0].as_array().map(Vec::len), Some(2));
    assert_eq!(named["ad"][0].as_array().map(Vec::len), Some(3));
    // L_g_v y = sin θ.
    assert_eq!(named["mixed"][1][0][0], 0.5f64.sin());
    let text = lieflow(&["eval", "unicycle", "--at", "0.1,0.2,0.5"]);
    assert_eq!(text.code, 0);
    assert!(
        text.stdout.contains("decoupling matrix A(x):"),
        "{}",
        text.stdout
    );
}

/// Orders have no limit but memory: order 60 of the unicycle (f = 0) is 61 rows of L_f^k h,
/// all zero beyond k = 0.
#[test]
fn eval_takes_any_order() {
    let high = json(&[
        "eval",
        "unicycle",
        "--at",
        "0.1,0.2,0.5",
        "--order",
        "60",
        "--json",
    ]);
    let lie = high["lie"][0].as_array().cloned().unwrap_or_default();
    assert_eq!(lie.len(), 61);
    assert_eq!(lie[0], 0.1);
    assert!(lie[1..].iter().all(|v| v.as_f64() == Some(0.0)), "{lie:?}");
}

#[test]
fn eval_the_robot_look_ahead_decoupling_matrix() {
    // det Φ = −2c²bL at every point (Yun & Yamamoto, section 4.3).
    let r = json(&[
        "eval",
        "robot_reduced_look_ahead",
        "--at-index",
        "3",
        "--json",
    ]);
    let a = &r["decoupling_matrix"];
    let entry = |i: usize, j: usize| a[i][j].as_f64().unwrap_or(f64::NAN);
    let det = entry(0, 0) * entry(1, 1) - entry(0, 1) * entry(1, 0);
    let (b, radius, look) = (0.75, 0.15, 0.5);
    let c = radius / (2.0 * b);
    assert!((det + 2.0 * c * c * b * look).abs() < 1e-15, "det = {det}");
    assert_eq!(r["relative_degree"], serde_json::json!([2, 2]));
}

#[test]
fn analyze_text_and_json() {
    let run = lieflow(&["analyze", "flexible_joint", "--samples", "8"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(
        run.stdout.contains("input-state linearizable: yes"),
        "{}",
        run.stdout
    );
    let r = json(&[
        "analyze",
        "robot_reduced_look_ahead",
        "--samples",
        "8",
        "--json",
    ]);
    assert_eq!(r["static_decouplable"], true);
    assert_eq!(r["input_state_linearizable"], false);
    assert_eq!(r["zero_dynamics_dim"], 2);
    assert_eq!(r["dynamic_extension"], serde_json::Value::Null);
    // The seed and the sample count are those asked for, and change nothing here.
    let other = json(&[
        "analyze",
        "robot_reduced_look_ahead",
        "--samples",
        "9",
        "--seed",
        "5",
        "--json",
    ]);
    assert_eq!(
        (other["samples"].as_u64(), other["seed"].as_u64()),
        (Some(9), Some(5))
    );
    assert_eq!(other["relative_degree"], r["relative_degree"]);
}

#[test]
fn parameters_change_the_answer() {
    // PVTOL: ε ≠ 0 makes the decoupling matrix regular.
    let r = json(&[
        "analyze",
        "pvtol",
        "--param",
        "epsilon=0.1",
        "--samples",
        "8",
        "--json",
    ]);
    assert_eq!(r["decoupling_rank"], 2);
    assert_eq!(r["static_decouplable"], true);
    let file = json(&[
        "analyze",
        "models/pvtol.toml",
        "--param",
        "epsilon=0.1",
        "--samples",
        "8",
        "--json",
    ]);
    assert_eq!(file["decoupling_rank"], 2);
}

#[test]
fn exit_code_2_for_usage_errors() {
    for args in [
        vec!["frobnicate"],
        vec!["eval", "unicycle"],
        vec!["eval", "unicycle", "--at", "x=1,y=2"],
        vec!["eval", "unicycle", "--at", "x=1,y=2,z=3"],
        vec!["eval", "unicycle", "--at", "1,2,nan"],
        vec!["eval", "unicycle", "--at-index", "100000"],
        vec![
            "eval",
            "unicycle",
            "--at",
            "1,2,3",
            "--order",
            "18446744073709551615",
        ],
        vec!["analyze", "unicycle", "--samples", "0"],
        // Beyond the memory budget (it grew to 19 GB within a minute before).
        vec!["analyze", "unicycle", "--samples", "100000000"],
        vec!["analyze", "unicycle", "--samples", "18446744073709551615"],
        vec![
            "paper",
            "--samples",
            "100000000",
            "--out",
            "target/too-many-samples",
        ],
        vec!["analyze", "unicycle", "--param", "L"],
        vec!["analyze", "unicycle", "--param", "L=0.5"],
        vec!["analyze", "models/unicycle.toml", "--param", "L=0.5"],
        vec!["models", "--export", "no_such_model"],
    ] {
        let run = lieflow(&args);
        assert_eq!(
            run.code, 2,
            "lieflow {args:?}: {}{}",
            run.stdout, run.stderr
        );
        assert!(!run.stderr.is_empty(), "{args:?}");
    }
    let help = lieflow(&["--help"]);
    assert_eq!(help.code, 0);
    let refused = lieflow(&["analyze", "unicycle", "--samples", "100000000"]);
    assert!(
        refused
            .stderr
            .contains("memory budget allows: at most 1560671"),
        "{}",
        refused.stderr
    );
    let help = lieflow(&["analyze", "--help"]);
    assert!(help.stdout.contains("8 GiB"), "{}", help.stdout);
}

#[test]
fn exit_code_3_for_model_errors_with_line_and_column() {
    let dir = std::env::temp_dir().join(format!("lieflow-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"bad\"\nstates = [\"x\"]\ninputs = [\"u\"]\nf = [\"x + \"]\ng = [[\"1\"]]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let path = bad.display().to_string();
    let run = lieflow(&["analyze", &path]);
    assert_eq!(run.code, 3, "{}", run.stderr);
    assert!(
        run.stderr
            .contains(&format!("{path}:4:11: syntax error: expected a number")),
        "{}",
        run.stderr
    );
    let run = lieflow(&["eval", "no_such_model_or_file", "--at", "1"]);
    assert_eq!(run.code, 3, "{}", run.stderr);
    assert!(
        run.stderr.contains("no such file, and no built-in model"),
        "{}",
        run.stderr
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exit_code_4_for_numerical_failures_naming_the_expression() {
    let dir = std::env::temp_dir().join(format!("lieflow-cli-num-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let file = dir.join("edge.toml");
    std::fs::write(
        &file,
        "name = \"edge\"\nstates = [\"x\", \"y\"]\ninputs = [\"u\"]\nf = [\"sqrt(x)\", \"y\"]\ng = [[\"0\", \"1\"]]\nh = [\"x\"]\ndomain = { x = [-1.0, -0.5] }\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let path = file.display().to_string();
    // L_f² h = (d/dx √x) √x: infinite derivative at x = 0.
    let run = lieflow(&["eval", &path, "--at", "x=0,y=1"]);
    assert_eq!(run.code, 4, "{}", run.stderr);
    assert!(
        run.stderr
            .contains("f.x = \"sqrt(x)\" has a non-finite derivative along `x`"),
        "{}",
        run.stderr
    );
    // √x is NaN on the whole domain x < 0: no usable sample.
    let run = lieflow(&["analyze", &path]);
    assert_eq!(run.code, 4, "{}", run.stderr);
    assert!(run.stderr.contains("numerical failure"), "{}", run.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn analyze_skips_and_counts_samples_where_the_model_is_not_finite() {
    let dir = std::env::temp_dir().join(format!("lieflow-cli-skip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let file = dir.join("pole.toml");
    // 1/x is infinite on the line x = 0, where the sampling's probes lie; elsewhere the model
    // is the double integrator ẋ = y, ẏ = 1/x + u from x: accessible, relative degree 2.
    std::fs::write(
        &file,
        "name = \"pole\"\nstates = [\"x\", \"y\"]\ninputs = [\"u\"]\nf = [\"y\", \"1/x\"]\ng = [[\"0\", \"1\"]]\nh = [\"x\"]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let path = file.display().to_string();
    let report = json(&["analyze", &path, "--samples", "16", "--json"]);
    let skipped = report["skipped_samples"].as_u64().unwrap_or(0);
    assert!((1..=8).contains(&skipped), "{report}");
    assert_eq!(report["accessibility_rank"], 2, "{report}");
    assert_eq!(
        report["relative_degree"],
        serde_json::json!([2]),
        "{report}"
    );
    let run = lieflow(&["analyze", &path, "--samples", "16"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(
        run.stdout.contains(&format!(
            "skipped {skipped} samples where the model is not finite"
        )),
        "{}",
        run.stdout
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn analyze_keeps_what_it_decided_when_a_part_fails() {
    let dir = std::env::temp_dir().join(format!("lieflow-cli-part-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let file = dir.join("root.toml");
    // The double integrator with the output √(x − 1/2): not finite at most samples, so the
    // relative degrees fail; f and g are finite everywhere.
    std::fs::write(
        &file,
        "name = \"root\"\nstates = [\"x\", \"y\"]\ninputs = [\"u\"]\nf = [\"y\", \"0\"]\ng = [[\"0\", \"1\"]]\nh = [\"sqrt(x - 0.5)\"]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let path = file.display().to_string();
    let run = lieflow(&["analyze", &path, "--samples", "8", "--json"]);
    assert_eq!(run.code, 4, "{}", run.stderr);
    assert!(
        run.stderr
            .contains("numerical failure: relative degrees: only"),
        "{}",
        run.stderr
    );
    let report: serde_json::Value =
        serde_json::from_str(&run.stdout).unwrap_or_else(|e| panic!("{e}: {}", run.stdout));
    assert_eq!(report["accessibility_rank"], 2, "{report}");
    assert_eq!(report["input_state_linearizable"], true, "{report}");
    for field in [
        "relative_degree",
        "decoupling_rank",
        "static_decouplable",
        "dynamic_extension",
        "normal_form",
        "zero_dynamics_dim",
        "singular_samples",
    ] {
        let error = report[field]["error"].as_str().unwrap_or("");
        assert!(
            error.contains("sample points are usable"),
            "{field}: {report}"
        );
    }
    let text = lieflow(&["analyze", &path, "--samples", "8"]);
    assert_eq!(text.code, 4);
    assert!(
        text.stdout.contains("accessibility rank: 2 of 2")
            && text.stdout.contains("relative degrees: FAILED: only"),
        "{}",
        text.stdout
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_tracks_and_writes_csv_and_svg() {
    let dir = std::env::temp_dir().join(format!("lieflow-cli-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let csv = dir.join("look_ahead.csv").display().to_string();
    let svg = dir.display().to_string();
    // The look-ahead point, statically decoupled, follows a line started at rest: the error
    // obeys e'' + 4e' + 4e = 0 (two poles at −2) and is gone by t = 10.
    let r = json(&[
        "simulate",
        "robot_reduced_look_ahead",
        "--x0",
        "0,0,0,0,0,0",
        "--reference",
        "line:0.1,0",
        "--t-end",
        "10",
        "--csv",
        &csv,
        "--svg",
        &svg,
        "--json",
    ]);
    assert_eq!(r["closed_loop"], "static");
    assert_eq!(r["report"]["termination"], "Completed");
    let text = std::fs::read_to_string(&csv).unwrap_or_else(|e| panic!("{e}"));
    let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').collect();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap_or("")
        .split(',')
        .map(|v| v.parse().unwrap_or(f64::NAN))
        .collect();
    assert_eq!(last[0], 10.0);
    for name in ["e:xr1", "e:xr2"] {
        let k = header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}"));
        assert!(last[k].abs() < 1e-6, "{name} = {} at t = 10", last[k]);
    }
    assert!(r["max_tracking_error"][0].as_f64().unwrap_or(0.0) > 1e-3);
    let svgs = std::fs::read_dir(&dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.path().extension().is_some_and(|x| x == "svg"))
                .count()
        })
        .unwrap_or(0);
    assert!(svgs >= 1);
    // The unicycle needs the dynamic compensator: the extended state has the integrator.
    let r = json(&[
        "simulate",
        "unicycle",
        "--x0",
        "0,0,0,1",
        "--reference",
        "circle:1,0.3",
        "--t-end",
        "2",
        "--json",
    ]);
    assert_eq!(
        (r["closed_loop"].as_str(), r["integrators"].as_u64()),
        (Some("dynamic"), Some(1))
    );
    let bad = lieflow(&["simulate", "unicycle", "--x0", "0,0,0"]);
    assert_eq!(bad.code, 2, "{}", bad.stderr);
    assert!(bad.stderr.contains("xi1_1"), "{}", bad.stderr);
    let bad = lieflow(&[
        "simulate",
        "unicycle",
        "--x0",
        "0,0,0,1",
        "--reference",
        "spiral",
    ]);
    assert_eq!(bad.code, 2, "{}", bad.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn negative_coordinates_need_no_equals_sign_and_svg_folders_are_created() {
    // `--at -1,2,3` and `--x0 -0.5,…` are values, not options.
    let r = json(&["eval", "unicycle", "--at", "-1,2,-3", "--json"]);
    assert_eq!(r["point"][0].as_f64(), Some(-1.0), "{r}");
    assert_eq!(r["point"][2].as_f64(), Some(-3.0), "{r}");
    // `--svg` into a folder that does not exist yet.
    let dir = std::env::temp_dir()
        .join(format!("lieflow-cli-svg-{}", std::process::id()))
        .join("new")
        .join("plots");
    let _ = std::fs::remove_dir_all(&dir);
    let svg = dir.display().to_string();
    let r = json(&[
        "simulate",
        "robot_reduced_look_ahead",
        "--x0",
        "-0.5,0,0,0,0,0",
        "--reference",
        "line:0.1,0",
        "--t-end",
        "1",
        "--svg",
        &svg,
        "--json",
    ]);
    assert_eq!(r["report"]["termination"], "Completed", "{r}");
    let written = std::fs::read_dir(&dir).map(|d| d.count()).unwrap_or(0);
    assert!(written > 0, "no plots in {svg}");
}
