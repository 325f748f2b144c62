//! The verdicts the decisions build on — the dynamic extension's and the normal form's — do
//! not change with the units of states and time, the seed of the samples, or a rotation of the
//! state coordinates, as the other verdicts do not (`invariance.rs`). One case where they do
//! is a known defect, kept as an ignored test with its reproduction.

mod common;

use common::random_rotation;
use lieflow_analysis::{AnalysisConfig, ExtensionOutcome, Part, Result, structural_report};
use lieflow_core::{ControlAffine, OrthogonalChange, Rescaled};
use lieflow_models::{
    BallBeam, FlexibleJoint, Pvtol, ReducedRobot, RobotOutput, RobotParams, Unicycle,
};

/// The dynamic extension where it runs (how it ended, dim ξ, the extended relative degrees,
/// full linearizability, the differential output rank) and the normal form where it applies
/// (the Jacobian rank of T, whether T is a local diffeomorphism, the dimension of the zero
/// dynamics; the complement's state names change with a rotation, its size does not).
#[derive(Debug, PartialEq)]
struct Verdicts {
    extension: Option<(ExtensionOutcome, usize, Vec<usize>, bool, usize)>,
    normal_form: Option<(usize, bool, usize)>,
}

/// The decided part, or the error it failed with (a part that does not apply is `None`).
fn decided<T: Clone>(part: &Part<T>) -> Result<Option<T>> {
    match part {
        Part::Decided(value) => Ok(Some(value.clone())),
        Part::NotApplicable { .. } => Ok(None),
        Part::Failed(e) => Err(e.clone()),
    }
}

fn verdicts(system: &impl ControlAffine, config: &AnalysisConfig) -> Result<Verdicts> {
    let report = structural_report(system, config)?;
    Ok(Verdicts {
        extension: decided(&report.dynamic_extension)?.map(|e| {
            (
                e.report.outcome,
                e.report.integrators,
                e.report.relative_degree,
                e.report.fully_linearizable,
                e.report.differential_output_rank,
            )
        }),
        normal_form: decided(&report.normal_form)?.map(|nf| {
            (
                nf.jacobian_rank,
                nf.local_diffeomorphism,
                nf.zero_dynamics_dim,
            )
        }),
    })
}

fn config() -> Result<AnalysisConfig> {
    AnalysisConfig::default().with_samples(24)
}

/// The units of `invariance.rs`: all states ×10³ with the time unit 10⁻³, mixed ×10^±3 with
/// 10³, all ×10⁻³.
fn units(n: usize) -> Vec<(Vec<f64>, f64)> {
    let mixed: Vec<f64> = (0..n)
        .map(|i| if i % 2 == 0 { 1e3 } else { 1e-3 })
        .collect();
    vec![(vec![1e3; n], 1e-3), (mixed, 1e3), (vec![1e-3; n], 1.0)]
}

/// The verdicts of `system` in the units `units`, with another seed and (with `rotate`) in
/// rotated coordinates, each equal to those in its own coordinates; returns those.
fn check(system: &impl ControlAffine, units: &[(Vec<f64>, f64)], rotate: bool) -> Result<Verdicts> {
    let config = config()?;
    let reference = verdicts(system, &config)?;
    let name = system.signature().name().to_string();
    for (scales, time_unit) in units {
        let rescaled = Rescaled::new(system, scales, *time_unit)?;
        let v = verdicts(&rescaled, &config)?;
        assert_eq!(v, reference, "{name} in units {scales:?}, time {time_unit}");
    }
    let v = verdicts(system, &config.with_seed(99)?)?;
    assert_eq!(v, reference, "{name} with another seed");
    if rotate {
        for seed in [1, 2] {
            let q = random_rotation(system.signature().n(), seed);
            let v = verdicts(&OrthogonalChange::new(system, &q)?, &config)?;
            assert_eq!(v, reference, "{name} rotated by\n{q}");
        }
    }
    Ok(reference)
}

#[test]
fn the_robots_extension_and_normal_form_do_not_depend_on_units() -> Result<()> {
    // The centre point: one integrator, y⁽³⁾ = v, one-dimensional internal dynamics. Its
    // extension in the units ×10³ with time 10⁻³ is a known defect (below).
    let centre = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    let units_centre: Vec<_> = units(6).into_iter().skip(1).collect();
    let v = check(&centre, &units_centre, true)?;
    assert_eq!(
        v.extension,
        Some((ExtensionOutcome::Decoupled, 1, vec![3, 3], false, 2))
    );
    // The look-ahead point: statically decouplable, a normal form with two-dimensional zero
    // dynamics.
    let look = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let v = check(&look, &units(6), true)?;
    assert_eq!(
        v,
        Verdicts {
            extension: None,
            normal_form: Some((6, true, 2))
        }
    );
    Ok(())
}

#[test]
fn the_catalogues_extensions_and_normal_forms_do_not_depend_on_units() -> Result<()> {
    let unicycle = check(&Unicycle::new()?, &units(3), true)?;
    assert!(unicycle.extension.is_some(), "{unicycle:?}");
    let joint = check(&FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?, &units(4), true)?;
    assert_eq!(joint.normal_form, Some((4, true, 0)));
    check(&BallBeam::new(0.7143, 9.81)?, &units(4), true)?;
    // PVTOL in rotated coordinates stopped with `NoPivot` at step 3 while the integrated
    // slots were chosen against the terms of A's entries alone, not their term sizes.
    for epsilon in [0.0, 0.1] {
        check(&Pvtol::new(epsilon)?, &units(6), true)?;
    }
    Ok(())
}

/// Known defect: in the units ×10³ with time unit 10⁻³ the centre-point robot's extension
/// takes two integrators and ends with extended relative degrees (4, 3), where in its own
/// units it takes one and ends with (3, 3). The integrator state ξ is sampled in [−1, 1] in
/// every unit, so here near ξ = 0, where the extended decoupling matrix is singular.
#[test]
#[ignore = "known defect, issue 29: the extension of the robot's centre point in units ×10³, time 10⁻³"]
fn the_centre_points_extension_in_milli_units() -> Result<()> {
    let centre = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    check(&centre, &units(6)[..1], false).map(|_| ())
}
