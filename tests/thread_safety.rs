//! The types users share across threads are `Send + Sync`, checked at compile time, and a
//! batch evaluated on several threads gives bit-identical results to the serial loop.

use lieflow::analysis::{
    AnalysisConfig, AnalysisError, DecouplingReport, DynamicExtensionReport, InputStateReport,
    NormalFormReport, RelativeDegreeReport, StaticDecoupling,
};
use lieflow::core::{
    AccessibilityReport, ClosureReport, ControlAffine, Domain, Jet, LieError, LieWord,
    OrthogonalChange, RankPolicy, RankReport, Rescaled, Sampling, Signature, lie_derivatives,
};
use lieflow::models::{
    BallBeam, FlexibleJoint, KinematicCar, LinearSystem, Pvtol, ReducedRobot, RobotDynamics,
    RobotOutput, RobotParams, Unicycle,
};

const fn shareable<T: Send + Sync>() {}

#[test]
fn public_types_are_send_and_sync() {
    // The engine.
    shareable::<Signature>();
    shareable::<Domain>();
    shareable::<Sampling>();
    shareable::<RankPolicy>();
    shareable::<RankReport>();
    shareable::<LieWord>();
    shareable::<Jet<f64, 8>>();
    shareable::<ClosureReport>();
    shareable::<AccessibilityReport>();
    shareable::<LieError>();
    shareable::<Rescaled<'static, Unicycle>>();
    shareable::<OrthogonalChange<'static, Unicycle>>();
    // The analyses.
    shareable::<AnalysisConfig>();
    shareable::<AnalysisError>();
    shareable::<RelativeDegreeReport>();
    shareable::<DecouplingReport>();
    shareable::<InputStateReport>();
    shareable::<NormalFormReport>();
    shareable::<DynamicExtensionReport>();
    shareable::<StaticDecoupling>();
    // The models.
    shareable::<RobotParams>();
    shareable::<ReducedRobot>();
    shareable::<RobotDynamics>();
    shareable::<Unicycle>();
    shareable::<KinematicCar>();
    shareable::<Pvtol>();
    shareable::<FlexibleJoint>();
    shareable::<BallBeam>();
    shareable::<LinearSystem>();
    // The paper.
    shareable::<lieflow_paper::Paper>();
    shareable::<lieflow_paper::PaperError>();
}

/// L_f^0..8 h at every point, in order.
fn batch(system: &impl ControlAffine, points: &[Vec<f64>]) -> Vec<Vec<f64>> {
    points
        .iter()
        .map(|x| {
            lie_derivatives(system, x, 8)
                .map(|m| m.as_slice().to_vec())
                .unwrap_or_default()
        })
        .collect()
}

#[test]
fn a_parallel_batch_is_bit_identical_to_the_serial_one() -> lieflow::core::Result<()> {
    let robot = RobotDynamics::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let points = Sampling::new(400, 7)?.points(robot.signature().domain())?;
    let serial = batch(&robot, &points);
    let half = points.len() / 2;
    let parallel = std::thread::scope(|scope| {
        let first = scope.spawn(|| batch(&robot, &points[..half]));
        let second = batch(&robot, &points[half..]);
        let mut all = first.join().unwrap_or_default();
        all.extend(second);
        all
    });
    assert_eq!(serial.len(), parallel.len());
    for (a, b) in serial.iter().zip(&parallel) {
        assert!(!a.is_empty(), "a point failed");
        let (a, b): (Vec<u64>, Vec<u64>) = (
            a.iter().map(|v| v.to_bits()).collect(),
            b.iter().map(|v| v.to_bits()).collect(),
        );
        assert_eq!(a, b);
    }
    Ok(())
}
