//! The kinematic constraints of the robot, section 2.1 of the paper.

use lieflow_core::{FieldFamily, Scalar};

use crate::RobotParams;

/// The constraint matrix A(q) of equation (5), q = (x₁, x₂, φ, θ₁, θ₂): A(q) q̇ = 0 says the
/// platform does not slide sideways (row 1) and both wheels roll without slipping (rows 2, 3).
pub fn constraint_matrix(params: &RobotParams, q: &[f64; 5]) -> [[f64; 5]; 3] {
    let (s, c) = q[2].sin_cos();
    let (b, r) = (params.b, params.r);
    [
        [-s, c, 0.0, 0.0, 0.0],
        [-c, -s, -b, r, 0.0],
        [-c, -s, b, 0.0, r],
    ]
}

/// The two fields s₁, s₂ of equation (6) spanning the null space of A(q):
///
/// ```text
/// s₁ = (cb cos φ, cb sin φ,  c, 1, 0),   s₂ = (cb cos φ, cb sin φ, −c, 0, 1),
/// ```
///
/// the admissible velocities when the right or the left wheel turns alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintFields {
    params: RobotParams,
}

impl ConstraintFields {
    /// s₁ and s₂ for the given robot.
    pub fn new(params: RobotParams) -> Self {
        Self { params }
    }
}

impl FieldFamily for ConstraintFields {
    fn dim(&self) -> usize {
        5
    }
    fn len(&self) -> usize {
        2
    }
    fn name(&self, i: usize) -> String {
        format!("s{}", i + 1)
    }
    fn eval<S: Scalar>(&self, i: usize, q: &[S], out: &mut [S]) {
        let (s, c) = q[2].sin_cos();
        let cb = self.params.cb();
        let turn = if i == 0 {
            self.params.c()
        } else {
            -self.params.c()
        };
        out[0] = c * cb;
        out[1] = s * cb;
        out[2] = S::from(turn);
        out[3] = S::from(if i == 0 { 1.0 } else { 0.0 });
        out[4] = S::from(if i == 0 { 0.0 } else { 1.0 });
    }
}
