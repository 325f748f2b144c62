//! The derivatives of a reference at any order, against closed forms, and the refusal of a
//! reference that branches.

use std::f64::consts::FRAC_PI_2;

use lieflow_core::Scalar;
use lieflow_sim::{Circle, RecordedReference, Reference, Result, SimError};

#[test]
fn a_circles_derivatives_up_to_order_twelve_are_its_closed_form() -> Result<()> {
    let (radius, omega, phase) = (2.0, 1.3, 0.4);
    let circle = Circle {
        center: [0.5, -1.0],
        radius,
        angular_speed: omega,
        phase,
    };
    let recorded = RecordedReference::record(&circle)?;
    let (t, order) = (0.7, 12);
    let d = recorded.derivatives(t, order);
    assert_eq!(d.len(), (order + 1) * 2);
    for k in 0..=order {
        // dᵏ/dtᵏ R cos(ωt + ψ) = R ωᵏ cos(ωt + ψ + kπ/2), and likewise for sin.
        let angle = omega * t + phase + k as f64 * FRAC_PI_2;
        let scale = radius * omega.powi(k as i32);
        let centre = if k == 0 { circle.center } else { [0.0, 0.0] };
        let expected = [
            scale * angle.cos() + centre[0],
            scale * angle.sin() + centre[1],
        ];
        for i in 0..2 {
            let error = (d[k * 2 + i] - expected[i]).abs();
            assert!(
                error <= 1e-13 * scale.max(1.0),
                "order {k}, component {i}: {error:e}"
            );
        }
    }
    Ok(())
}

/// y_d = t for t > 1, else 0: a branch the recording at t = 0 cannot follow.
struct Ramp;

impl Reference for Ramp {
    fn dim(&self) -> usize {
        1
    }
    fn eval<S: Scalar>(&self, t: S, y: &mut [S]) {
        y[0] = if t.re() > 1.0 { t } else { S::zero() };
    }
}

#[test]
fn a_reference_that_branches_is_refused() {
    assert!(matches!(
        RecordedReference::record(&Ramp),
        Err(SimError::Branching { .. })
    ));
}
