//! Maps of runtime order (`IteratedLieDerivative`, `IteratedBracket`) are `SmoothMap`s that
//! can be differentiated again, and agree with the static constructions.

use lieflow::core::taylor::{IteratedBracket, IteratedLieDerivative};
use lieflow::core::{
    Drift, InputField, LieBracket, LieDerivative, LieError, Output, Result, eval_at,
};
use lieflow::models::{FlexibleJoint, ReducedRobot, RobotOutput, RobotParams};

fn close(a: &[f64], b: &[f64]) -> bool {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-13 * scale)
}

#[test]
fn decoupling_row_as_a_map_equals_the_nested_construction() -> Result<()> {
    // L_g L_f h of the look-ahead output, built two ways.
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let (f, h) = (Drift(&robot), Output(&robot));
    let g = InputField::new(&robot, 1)?;
    let x = [0.2, -0.1, 2.0, -1.0, 1.5, 0.5];
    let runtime = LieDerivative::new(&g, IteratedLieDerivative::new(&f, &h, 1)?)?;
    let fixed = LieDerivative::new(&g, LieDerivative::new(&f, &h)?)?;
    assert!(close(&eval_at(&runtime, &x)?, &eval_at(&fixed, &x)?));
    Ok(())
}

#[test]
fn iterated_bracket_as_a_map_equals_nested_brackets() -> Result<()> {
    let joint = FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?;
    let (f, g) = (Drift(&joint), InputField::new(&joint, 0)?);
    let x = [0.3, -0.2, 0.5, 0.1];
    let ad3 = IteratedBracket::new(&f, &g, 3)?;
    let nested = LieBracket::new(&f, LieBracket::new(&f, LieBracket::new(&f, &g)?)?)?;
    assert!(close(&eval_at(&ad3, &x)?, &eval_at(&nested, &x)?));
    // And it is a field that can be bracketed again: [g, ad_f^3 g].
    let outer = eval_at(&LieBracket::new(&g, &ad3)?, &x)?;
    let outer_nested = eval_at(&LieBracket::new(&g, &nested)?, &x)?;
    assert!(close(&outer, &outer_nested));
    Ok(())
}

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
        IteratedLieDerivative::new(Drift(&robot), Output(&robot), 40),
        Err(LieError::OrderTooHigh {
            order: 40,
            max: 31,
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
