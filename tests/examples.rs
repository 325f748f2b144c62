//! The examples' output, snapshot-tested so that the docs quoting them never drift from the
//! code. `cargo test` builds the examples next to the test binaries; this test runs them.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly when the example cannot run"
)]

use std::path::PathBuf;
use std::process::Command;

/// The path of a built example, next to this test binary (`target/<profile>/examples/`).
fn example_binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary has a path");
    let profile_dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("test binaries live in target/<profile>/deps");
    profile_dir.join("examples").join(name)
}

fn run_example(name: &str) -> String {
    let path = example_binary(name);
    let output = Command::new(&path).output().unwrap_or_else(|e| {
        panic!(
            "cannot run {} ({e}); `cargo test` builds the examples first",
            path.display()
        )
    });
    assert!(
        output.status.success(),
        "{name} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("UTF-8 output")
}

#[test]
fn robot_lie_output() {
    insta::assert_snapshot!(run_example("robot_lie"));
}

#[test]
fn robot_analysis_output() {
    insta::assert_snapshot!(run_example("robot_analysis"));
}

#[test]
fn paper_output() {
    insta::assert_snapshot!(run_example("paper"));
}

#[test]
fn unicycle_extension_output() {
    insta::assert_snapshot!(run_example("unicycle_extension"));
}

#[test]
fn flexible_joint_output() {
    insta::assert_snapshot!(run_example("flexible_joint"));
}

#[test]
fn model_file_output() {
    insta::assert_snapshot!(run_example("model_file"));
}

#[test]
fn generated_code_output() {
    insta::assert_snapshot!(run_example("generated_code"));
}
