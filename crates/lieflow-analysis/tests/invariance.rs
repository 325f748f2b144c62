//! The numerics policy: structural answers do not change with the units of states and time
//! (millimetres instead of metres, milliseconds or kiloseconds instead of seconds), nor with
//! the seed of the samples, nor with a random rotation of the state coordinates.

mod common;

use common::random_rotation;
use lieflow_analysis::{AnalysisConfig, Result, decoupling, input_state_linearizability};
use lieflow_core::{Algebra, ControlAffine, LieError, OrthogonalChange, Rescaled, accessibility};
use lieflow_models::{
    BallBeam, FlexibleJoint, LinearSystem, Pvtol, ReducedRobot, RobotOutput, RobotParams, Unicycle,
};
use nalgebra::DMatrix;

/// Everything the analyses decide about a system, as one comparable value.
#[derive(Debug, PartialEq)]
struct Verdicts {
    relative_degree: Option<Vec<usize>>,
    decoupling_rank: Option<usize>,
    distribution_dims: Vec<usize>,
    involutive: Vec<bool>,
    linearizable: bool,
    accessibility_rank: usize,
}

fn verdicts<Sys: ControlAffine>(system: &Sys, config: &AnalysisConfig) -> Result<Verdicts> {
    let (degrees, rank) = match decoupling(system, config) {
        Ok((degrees, report)) => (degrees.vector, Some(report.generic_rank)),
        Err(lieflow_analysis::AnalysisError::NoRelativeDegree { .. }) => (None, None),
        Err(e) => return Err(e),
    };
    let input_state = input_state_linearizability(system, config)?;
    let access = accessibility(
        system,
        Algebra::WithDrift,
        config.sampling(),
        config.rank_policy(),
    )?;
    Ok(Verdicts {
        relative_degree: degrees,
        decoupling_rank: rank,
        distribution_dims: input_state.distributions.iter().map(|d| d.dim).collect(),
        involutive: input_state
            .distributions
            .iter()
            .map(|d| d.involutive)
            .collect(),
        linearizable: input_state.linearizable,
        accessibility_rank: access.rank,
    })
}

/// The verdicts of `system` in its own units, in mixed new units, and with another seed.
fn check_invariance<Sys: ControlAffine>(system: &Sys) -> Result<()> {
    let config = AnalysisConfig::default().with_samples(24)?;
    let reference = verdicts(system, &config)?;
    let n = system.signature().n();
    let mixed: Vec<f64> = (0..n)
        .map(|i| if i % 2 == 0 { 1e3 } else { 1e-3 })
        .collect();
    for (scales, time_unit) in [
        (vec![1e3; n], 1e-3),
        (mixed.clone(), 1e3),
        (vec![1e-3; n], 1.0),
    ] {
        let rescaled = Rescaled::new(system, &scales, time_unit)?;
        assert_eq!(
            verdicts(&rescaled, &config)?,
            reference,
            "{} in units {scales:?}, time unit {time_unit}",
            system.signature().name()
        );
    }
    assert_eq!(
        verdicts(system, &config.with_seed(99)?)?,
        reference,
        "another seed"
    );
    for seed in [1, 2] {
        let q = random_rotation(n, seed);
        let rotated = OrthogonalChange::new(system, &q)?;
        assert_eq!(
            verdicts(&rotated, &config)?,
            reference,
            "{} in coordinates rotated by\n{q}",
            system.signature().name()
        );
    }
    Ok(())
}

#[test]
fn a_matrix_that_is_not_a_rotation_is_refused() -> Result<()> {
    let system = Unicycle::new()?;
    let mut shear = DMatrix::identity(3, 3);
    shear[(0, 1)] = 0.1;
    assert!(matches!(
        OrthogonalChange::new(&system, &shear),
        Err(LieError::NotOrthogonal { .. })
    ));
    assert!(matches!(
        OrthogonalChange::new(&system, &DMatrix::identity(2, 2)),
        Err(LieError::DimensionMismatch { .. })
    ));
    let mut nan = DMatrix::identity(3, 3);
    nan[(2, 2)] = f64::NAN;
    assert!(matches!(
        OrthogonalChange::new(&system, &nan),
        Err(LieError::NonFiniteEntry { .. })
    ));
    Ok(())
}

#[test]
fn robot_verdicts_do_not_depend_on_units() -> Result<()> {
    check_invariance(&ReducedRobot::new(
        RobotParams::default(),
        RobotOutput::Center,
    )?)?;
    check_invariance(&ReducedRobot::new(
        RobotParams::default(),
        RobotOutput::LookAhead,
    )?)
}

#[test]
fn catalogue_verdicts_do_not_depend_on_units() -> Result<()> {
    check_invariance(&FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?)?;
    check_invariance(&BallBeam::new(0.7143, 9.81)?)?;
    check_invariance(&Pvtol::new(0.0)?)?;
    check_invariance(&Pvtol::new(0.1)?)?;
    check_invariance(&Unicycle::new()?)?;
    check_invariance(&LinearSystem::controllable_chain()?)?;
    check_invariance(&LinearSystem::uncontrollable()?)
}
