//! Every built-in model analysed with 10 000 samples: no part of the structural report may
//! fail (one sample that an SVD or the model cannot handle is skipped and counted, not the end
//! of the verdict), and the generic verdicts are those decided with the default 64 samples.
//! Run in release by CI: `cargo test --release -p lieflow-cli --test many_samples -- --ignored`.

use lieflow_analysis::{AnalysisConfig, Part, StructuralReport, structural_report};
use lieflow_models::catalogue::{BUILTINS, builtin};

/// The generic verdicts of a report, part by part (`None` where a part does not apply).
fn verdicts(report: &StructuralReport) -> String {
    fn part<T>(p: &Part<T>, verdict: impl Fn(&T) -> String) -> String {
        match p {
            Part::Decided(value) => verdict(value),
            Part::NotApplicable { .. } => "-".to_string(),
            Part::Failed(e) => format!("failed: {e}"),
        }
    }
    [
        part(&report.accessibility, |a| format!("rank {}", a.rank)),
        part(&report.input_state, |i| {
            format!("linearizable {}", i.linearizable)
        }),
        part(&report.relative_degree, |r| format!("{:?}", r.vector)),
        part(&report.decoupling, |d| format!("rank {}", d.generic_rank)),
        part(&report.dynamic_extension, |e| {
            format!(
                "{:?} with {} integrators",
                e.report.outcome, e.report.integrators
            )
        }),
        part(&report.normal_form, |n| {
            format!("zero dynamics {}", n.zero_dynamics_dim)
        }),
    ]
    .join("; ")
}

#[test]
#[ignore = "10 000 samples of every built-in: run in release (CI does)"]
fn every_builtin_decides_with_10_000_samples() {
    let few = AnalysisConfig::default();
    let many = AnalysisConfig::default()
        .with_samples(10_000)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut failures = Vec::new();
    for entry in BUILTINS {
        let system = builtin(entry.name, &[]).unwrap_or_else(|e| panic!("{}: {e}", entry.name));
        let report = |config| {
            structural_report(&system, config).unwrap_or_else(|e| panic!("{}: {e}", entry.name))
        };
        let (reference, decided) = (report(&few), report(&many));
        for (name, error) in decided.failures() {
            failures.push(format!(
                "{}: {name} failed with 10 000 samples: {error}",
                entry.name
            ));
        }
        if verdicts(&decided) != verdicts(&reference) {
            failures.push(format!(
                "{}: with 10 000 samples {} against {} with 64",
                entry.name,
                verdicts(&decided),
                verdicts(&reference)
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
