//! `lieflow paper`: the report, its output folder, `--param`, and its exit codes.

mod common;

use common::{close, json, lieflow};

fn out_dir(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("lieflow-cli-paper-{name}-{}", std::process::id()))
}

#[test]
fn the_report_and_its_files() -> Result<(), Box<dyn std::error::Error>> {
    let dir = out_dir("default");
    let run = lieflow(&[
        "paper",
        "--samples",
        "8",
        "--out",
        dir.to_str().ok_or("path")?,
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(
        run.stdout.contains("The five results of the abstract"),
        "{}",
        run.stdout
    );
    assert!(!run.stdout.contains("NOT REPRODUCED"), "{}", run.stdout);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("paper.json"))?)?;
    close(&json["parameters"]["L"], &0.5.into(), 0.0)?;
    assert!(dir.join("look-ahead-forward_internal.svg").exists());
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}

#[test]
fn look_ahead_zero_is_reported_degenerate_not_a_crash() -> Result<(), Box<dyn std::error::Error>> {
    let dir = out_dir("l0");
    let path = dir.to_str().ok_or("path")?;
    let report = json(&[
        "paper",
        "--samples",
        "8",
        "--param",
        "L=0",
        "--json",
        "--out",
        path,
    ]);
    close(&report["parameters"]["L"], &0.0.into(), 0.0)?;
    assert_eq!(report["abstract_results"][3]["verdict"], "degenerate");
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}

#[test]
fn a_bad_parameter_is_a_usage_error() {
    for setting in ["L=abc", "wheelbase=1", "b=-1", "L"] {
        let run = lieflow(&["paper", "--param", setting, "--out", "/nonexistent/never"]);
        assert_eq!(run.code, 2, "--param {setting}");
    }
}
