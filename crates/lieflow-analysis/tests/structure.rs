//! The structural report: its verdicts are those of the analyses run one by one, each
//! analysis runs once, and a part that fails leaves the others decided.

use std::sync::atomic::{AtomicUsize, Ordering};

use lieflow_analysis::{
    AnalysisConfig, AnalysisError, Decoupler, ExtensionOutcome, Part, Result, StructuralReport,
    automatic_normal_coordinates, decoupling, dynamic_extension, dynamic_extension_from,
    input_state_linearizability, relative_degree, structural_report, structural_report_for_output,
};
use lieflow_core::{
    Algebra, ControlAffine, Domain, LieError, Scalar, Signature, System, accessibility,
};
use lieflow_models::{
    BallBeam, BrockettIntegrator, ChainedForm, FlexibleJoint, KinematicCar, LinearSystem,
    NonMinimumPhase, Pvtol, ReducedRobot, RobotDynamics, RobotOutput, RobotParams, Unicycle,
};

fn config() -> AnalysisConfig {
    AnalysisConfig::default()
        .with_samples(16)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Every part of `report` against the analysis run on its own (each recomputing what it
/// needs, as the front ends did before the report).
fn same_as_the_analyses(system: &impl ControlAffine, config: &AnalysisConfig) -> Result<()> {
    let report = structural_report(system, config)?;
    let name = system.signature().name().to_string();
    let s = system.signature();
    let access = accessibility(
        system,
        Algebra::WithDrift,
        config.sampling(),
        config.rank_policy(),
    )?;
    assert_eq!(report.accessibility.result()?, &access, "{name}");
    let input_state = input_state_linearizability(system, config)?;
    assert_eq!(report.input_state.result()?, &input_state, "{name}");
    let degrees = relative_degree(system, config)?;
    assert_eq!(report.relative_degree.result()?, &degrees, "{name}");
    let Some(vector) = &degrees.vector else {
        assert!(
            matches!(report.decoupling, Part::NotApplicable { .. }),
            "{name}"
        );
        return Ok(());
    };
    let (_, alone) = decoupling(system, config)?;
    let d = report.decoupling.result()?;
    assert_eq!(d, &alone, "{name}");
    assert_eq!(&d.relative_degree, vector, "{name}");
    // The dynamic extension exactly when the system is square and not statically decoupled.
    if !alone.static_decouplable && s.p() == s.m() {
        let direct = dynamic_extension(system, config)?.report;
        let e = &report.dynamic_extension.result()?.report;
        assert_eq!(
            (
                e.outcome,
                e.integrators,
                &e.relative_degree,
                e.fully_linearizable,
                e.differential_output_rank,
                e.steps.len()
            ),
            (
                direct.outcome,
                direct.integrators,
                &direct.relative_degree,
                direct.fully_linearizable,
                direct.differential_output_rank,
                direct.steps.len()
            ),
            "{name}"
        );
        // The steps start from the same degrees and ranks; the final decoupling matrix is
        // the extended system's, the same graph either way.
        assert_eq!(e.steps, direct.steps, "{name}");
        assert_eq!(e.final_decoupling, direct.final_decoupling, "{name}");
        let zero = &report.zero_dynamics;
        if direct.outcome == ExtensionOutcome::Decoupled {
            let z = zero.result()?;
            assert_eq!(
                z.decoupled_by,
                Decoupler::DynamicExtension {
                    integrators: direct.integrators
                },
                "{name}"
            );
            let total: usize = direct.relative_degree.iter().sum();
            assert_eq!(z.dimension, s.n() + direct.integrators - total, "{name}");
        } else {
            assert!(matches!(zero, Part::NotApplicable { .. }), "{name}");
        }
    } else {
        assert!(
            matches!(report.dynamic_extension, Part::NotApplicable { .. }),
            "{name}"
        );
    }
    if alone.static_decouplable {
        let z = report.zero_dynamics.result()?;
        assert_eq!(z.decoupled_by, Decoupler::Static, "{name}");
        assert_eq!(z.dimension, s.n() - vector.iter().sum::<usize>(), "{name}");
    }
    // The normal form for the same degrees, when the decoupling matrix has full row rank.
    if alone.generic_rank == s.p() {
        let (_, normal) = automatic_normal_coordinates(system, vector, config)?;
        assert_eq!(report.normal_form.result()?, &normal, "{name}");
        if alone.static_decouplable {
            assert_eq!(
                normal.zero_dynamics_dim,
                report.zero_dynamics.result()?.dimension,
                "{name}"
            );
        }
    } else {
        assert!(
            matches!(report.normal_form, Part::NotApplicable { .. }),
            "{name}"
        );
    }
    assert!(report.failures().is_empty(), "{name}: {report}");
    // The report prints and serializes whole.
    let text = report.to_string();
    assert!(text.contains("relative degrees of"), "{text}");
    let json = serde_json::to_value(&report).unwrap_or_default();
    assert_eq!(json["relative_degree"]["vector"], serde_json::json!(vector));
    Ok(())
}

#[test]
fn the_report_decides_as_the_analyses_on_the_catalogue() -> Result<()> {
    let config = config();
    same_as_the_analyses(&Unicycle::new()?, &config)?;
    same_as_the_analyses(&KinematicCar::new(2.5)?, &config)?;
    same_as_the_analyses(&BrockettIntegrator::new()?, &config)?;
    same_as_the_analyses(&Pvtol::new(0.0)?, &config)?;
    same_as_the_analyses(&Pvtol::new(0.1)?, &config)?;
    same_as_the_analyses(&FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?, &config)?;
    same_as_the_analyses(&BallBeam::new(0.7143, 9.81)?, &config)?;
    same_as_the_analyses(&NonMinimumPhase::new()?, &config)?;
    same_as_the_analyses(&LinearSystem::controllable_chain()?, &config)?;
    same_as_the_analyses(&LinearSystem::uncontrollable()?, &config)?;
    same_as_the_analyses(&ChainedForm::new(5)?, &config)?;
    Ok(())
}

#[test]
fn the_report_decides_as_the_analyses_on_the_robot() -> Result<()> {
    let config = config();
    let params = RobotParams::default();
    for output in [RobotOutput::Center, RobotOutput::LookAhead] {
        same_as_the_analyses(&ReducedRobot::new(params, output)?, &config)?;
    }
    same_as_the_analyses(
        &RobotDynamics::new(params, RobotOutput::LookAhead)?,
        &config,
    )?;
    Ok(())
}

/// A model that counts the evaluations of its output map h (on any scalar: values, jets,
/// duals, the recording of a snapshot).
struct Counting<Sys> {
    inner: Sys,
    outputs: AtomicUsize,
}

impl<Sys: ControlAffine> Counting<Sys> {
    fn new(inner: Sys) -> Self {
        Self {
            inner,
            outputs: AtomicUsize::new(0),
        }
    }

    /// The evaluations of h that `work` makes.
    fn count<T>(&self, work: impl FnOnce(&Self) -> Result<T>) -> Result<(usize, T)> {
        let before = self.outputs.load(Ordering::SeqCst);
        let value = work(self)?;
        Ok((self.outputs.load(Ordering::SeqCst) - before, value))
    }
}

impl<Sys: ControlAffine> ControlAffine for Counting<Sys> {
    fn signature(&self) -> &Signature {
        self.inner.signature()
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.inner.drift(x, f);
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.inner.input_fields(x, g);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.outputs.fetch_add(1, Ordering::SeqCst);
        self.inner.output(x, y);
    }
}

/// The report records the model once, as every analysis does (the model's fields are
/// evaluated only while it is recorded into the graph), and the analyses that take the
/// relative degrees (and the decoupling matrix) from the report's parts use them.
fn relative_degrees_once(system: impl ControlAffine) -> Result<()> {
    let config = config();
    let model = Counting::new(system);
    let (report_count, report) = model.count(|s| structural_report(s, &config))?;
    let (degrees_count, _) = model.count(|s| relative_degree(s, &config))?;
    let (again, _) = model.count(|s| relative_degree(s, &config))?;
    assert_eq!(again, degrees_count, "the count is deterministic");
    assert_eq!(degrees_count, 1, "one recording");
    assert_eq!(report_count, degrees_count, "{report}");
    // One relative-degree report, shared: the decoupling matrix and the extension's first
    // step use its degrees.
    let shared = report.relative_degree.result()?.vector.clone();
    assert_eq!(
        Some(&report.decoupling.result()?.relative_degree),
        shared.as_ref()
    );
    if let Some(e) = report.dynamic_extension.decided() {
        assert_eq!(
            e.report.steps.first().map(|s| &s.relative_degree),
            shared.as_ref()
        );
    }
    Ok(())
}

#[test]
fn relative_degrees_are_computed_once() -> Result<()> {
    // The extension runs (singular decoupling matrix).
    relative_degrees_once(Unicycle::new()?)?;
    // The normal form runs (static decoupling).
    relative_degrees_once(ReducedRobot::new(
        RobotParams::default(),
        RobotOutput::LookAhead,
    )?)?;
    Ok(())
}

/// The unicycle, its heading read as a value (a branch the recording cannot follow): the
/// analyses of the model recorded with [`System::record`] record it again where they need,
/// but a composed system cannot, so the dynamic extension (which composes recordings) fails.
struct BranchingUnicycle(Unicycle);

impl ControlAffine for BranchingUnicycle {
    fn signature(&self) -> &Signature {
        self.0.signature()
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.0.drift(x, f);
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.0.input_fields(x, g);
        if x[2].re() > 0.0 {
            g[0] = x[2].cos();
        }
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.0.output(x, y);
    }
}

#[test]
fn a_failed_extension_leaves_the_other_parts() -> Result<()> {
    let config = config();
    let branching = System::record(BranchingUnicycle(Unicycle::new()?))?;
    let report = structural_report(&branching, &config)?;
    let plain = structural_report(&Unicycle::new()?, &config)?;
    let Part::Failed(error) = &report.dynamic_extension else {
        panic!("the extension should fail: {report}");
    };
    assert_eq!(
        dynamic_extension(&branching, &config).err(),
        Some(error.clone())
    );
    // Given by reference, the model is recorded once at the centre of its domain and holds
    // only there: every analysis says so, naming the model and the point.
    let borrowed = relative_degree(&BranchingUnicycle(Unicycle::new()?), &config);
    assert!(
        matches!(
            borrowed,
            Err(AnalysisError::Engine(LieError::OutsideRecording { ref system, .. }))
                if system == "unicycle"
        ),
        "{borrowed:?}"
    );
    // Everything else is decided as for the unicycle; the zero dynamics, which need the
    // extension, fail with it.
    assert_eq!(report.relative_degree, plain.relative_degree);
    assert_eq!(report.decoupling, plain.decoupling);
    assert_eq!(report.input_state, plain.input_state);
    assert_eq!(report.accessibility, plain.accessibility);
    assert_eq!(report.zero_dynamics.failure(), Some(error));
    let failed: Vec<&str> = report.failures().iter().map(|(name, _)| *name).collect();
    assert_eq!(failed, ["dynamic extension", "zero dynamics"]);
    let json = serde_json::to_value(&report).unwrap_or_default();
    assert_eq!(
        json["dynamic_extension"],
        serde_json::json!({"error": error.to_string()})
    );
    assert_eq!(json["decoupling"]["generic_rank"], 1);
    assert!(report.decisive_decoupling().failure().is_some());
    assert!(report.to_string().contains("dynamic extension: FAILED"));
    Ok(())
}

/// ẋ₁ = x₂, ẋ₂ = u, y = √(x₁ − 1/2) on x₁ ∈ [−1, 1]: the output is not finite at most
/// samples, the fields are.
struct SquareRootOutput(Signature);

impl ControlAffine for SquareRootOutput {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = x[1];
        f[1] = S::zero();
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g[0] = S::zero();
        g[1] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = (x[0] - S::from(0.5)).sqrt();
    }
}

#[test]
fn failed_relative_degrees_leave_accessibility_and_the_input_state_test() -> Result<()> {
    let config = config();
    let system = SquareRootOutput(Signature::new(
        "square_root_output",
        &["x1", "x2"],
        &["u"],
        &["y"],
        Domain::cube(2, 1.0)?,
    )?);
    let report: StructuralReport = structural_report(&system, &config)?;
    let error = relative_degree(&system, &config).err();
    assert!(error.is_some());
    assert_eq!(report.relative_degree.failure(), error.as_ref());
    for failed in [
        report.decoupling.failure(),
        report.dynamic_extension.failure(),
        report.normal_form.failure(),
        report.zero_dynamics.failure(),
    ] {
        assert_eq!(failed, error.as_ref());
    }
    assert_eq!(report.accessibility.result()?.rank, 2);
    assert!(report.input_state.result()?.linearizable);
    assert_eq!(report.failures().len(), 5);
    Ok(())
}

#[test]
fn a_non_square_system_has_no_dynamic_extension() -> Result<()> {
    // ẋ = u₁ + u₂ on one state, y = x: decoupling matrix [1 1] of full row rank, not square.
    let system = LinearSystem::new(
        "two_inputs",
        1,
        2,
        1,
        vec![0.0],
        vec![1.0, 1.0],
        vec![1.0],
        1.0,
    )?;
    let config = config();
    let report = structural_report(&system, &config)?;
    let d = report.decoupling.result()?;
    assert_eq!((d.generic_rank, d.static_decouplable), (1, false));
    assert!(matches!(
        report.dynamic_extension.result(),
        Err(AnalysisError::NotApplicable {
            part: "dynamic extension",
            ..
        })
    ));
    assert_eq!(
        dynamic_extension_from(&system, d, &config).err(),
        Some(AnalysisError::NotSquare {
            outputs: 1,
            inputs: 2
        })
    );
    // The normal form needs only full row rank: ξ = x, no complement.
    assert_eq!(report.normal_form.result()?.zero_dynamics_dim, 0);
    assert!(report.zero_dynamics.result().is_err());
    assert!(report.failures().is_empty());
    Ok(())
}

#[test]
fn another_output_of_the_same_fields_shares_their_parts() -> Result<()> {
    let config = config();
    let params = RobotParams::default();
    let center = structural_report(&ReducedRobot::new(params, RobotOutput::Center)?, &config)?;
    let look_ahead = ReducedRobot::new(params, RobotOutput::LookAhead)?;
    let shared = structural_report_for_output(&look_ahead, &config, &center)?;
    let alone = structural_report(&look_ahead, &config)?;
    let json = |r: &StructuralReport| serde_json::to_value(r).unwrap_or_default();
    assert_eq!(json(&shared), json(&alone));
    assert_eq!(shared.input_state, center.input_state);
    // Another configuration shares nothing.
    let other = config.with_seed(7)?;
    let fresh = structural_report_for_output(&look_ahead, &other, &center)?;
    assert_eq!(fresh.config, other);
    assert_eq!(
        fresh.input_state,
        Part::from_result(input_state_linearizability(&look_ahead, &other))
    );
    Ok(())
}
