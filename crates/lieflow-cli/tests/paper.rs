//! `lieflow paper`: the report, its output folder, `--param`, and its exit codes.

use std::process::{Command, Output};

fn lieflow(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lieflow"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run lieflow: {e}"))
}

fn out_dir(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("lieflow-cli-paper-{name}-{}", std::process::id()))
}

#[test]
fn the_report_and_its_files() -> Result<(), Box<dyn std::error::Error>> {
    let dir = out_dir("default");
    let out = lieflow(&[
        "paper",
        "--samples",
        "8",
        "--out",
        dir.to_str().ok_or("path")?,
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout)?;
    assert!(text.contains("The five results of the abstract"), "{text}");
    assert!(!text.contains("NOT REPRODUCED"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("paper.json"))?)?;
    assert_eq!(json["parameters"]["L"], 0.5);
    assert!(dir.join("look-ahead-forward_internal.svg").exists());
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}

#[test]
fn look_ahead_zero_is_reported_degenerate_not_a_crash() -> Result<(), Box<dyn std::error::Error>> {
    let dir = out_dir("l0");
    let out = lieflow(&[
        "paper",
        "--samples",
        "8",
        "--param",
        "L=0",
        "--json",
        "--out",
        dir.to_str().ok_or("path")?,
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    assert_eq!(json["parameters"]["L"], 0.0);
    assert_eq!(json["abstract_results"][3]["verdict"], "degenerate");
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}

#[test]
fn a_bad_parameter_is_a_usage_error() {
    for setting in ["L=abc", "wheelbase=1", "b=-1", "L"] {
        let out = lieflow(&["paper", "--param", setting, "--out", "/nonexistent/never"]);
        assert_eq!(out.status.code(), Some(2), "--param {setting}");
    }
}
