//! The constructors of derived maps (`LieBracket`, `LieDerivative`) and `eval_at` refuse maps
//! and points of the wrong dimensions.

use lieflow::core::{Drift, LieBracket, LieDerivative, LieError, Output, Result, eval_at};
use lieflow::models::{FlexibleJoint, ReducedRobot, RobotOutput, RobotParams};

#[test]
fn constructors_reject_mismatched_maps() -> Result<()> {
    let joint = FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?;
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    assert!(matches!(
        LieBracket::new(Drift(&joint), Drift(&robot)),
        Err(LieError::DimensionMismatch {
            expected: 4,
            found: 6,
            ..
        })
    ));
    assert!(matches!(
        LieBracket::new(Output(&robot), Drift(&robot)),
        Err(LieError::NotAVectorField {
            dim_in: 6,
            dim_out: 2,
            ..
        })
    ));
    assert!(matches!(
        LieDerivative::new(Drift(&joint), Output(&robot)),
        Err(LieError::DimensionMismatch {
            expected: 4,
            found: 6,
            ..
        })
    ));
    assert!(matches!(
        eval_at(&Drift(&robot), &[0.0; 5]),
        Err(LieError::DimensionMismatch {
            expected: 6,
            found: 5,
            ..
        })
    ));
    Ok(())
}
