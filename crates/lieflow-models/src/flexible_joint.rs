//! Spong's single-link robot with a flexible joint (Spong 1987; Khalil, *Nonlinear Systems*,
//! 3rd ed., Example 13.10).

use lieflow_core::{ControlAffine, Domain, Result, Scalar, Signature};

/// The flexible-joint robot: a link (angle q₁, inertia I, gravity term mgl) driven through a
/// torsional spring of stiffness k by a motor (angle q₂, inertia J) with torque u:
///
/// ```text
/// x = (q₁, q̇₁, q₂, q̇₂),
/// f(x) = (x₂, −(mgl/I) sin x₁ − (k/I)(x₁ − x₃), x₄, (k/J)(x₁ − x₃)),   g = (0, 0, 0, 1/J),
/// y = x₁.
/// ```
///
/// Known answers: input-state linearizable; the link angle has relative degree 4 = n.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexibleJoint {
    /// m g l of the link [N m].
    pub mgl: f64,
    /// Link inertia I [kg m²].
    pub link_inertia: f64,
    /// Motor inertia J [kg m²].
    pub motor_inertia: f64,
    /// Joint stiffness k [N m / rad].
    pub stiffness: f64,
    signature: Signature,
}

impl FlexibleJoint {
    /// The robot with the given parameters.
    pub fn new(mgl: f64, link_inertia: f64, motor_inertia: f64, stiffness: f64) -> Result<Self> {
        let signature = Signature::new(
            "flexible_joint",
            &["q1", "q1dot", "q2", "q2dot"],
            &["u"],
            &["q1"],
            Domain::new(vec![-3.0, -2.0, -3.0, -2.0], vec![3.0, 2.0, 3.0, 2.0])?,
        )?;
        Ok(Self {
            mgl,
            link_inertia,
            motor_inertia,
            stiffness,
            signature,
        })
    }
}

impl ControlAffine for FlexibleJoint {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let spring = x[0] - x[2];
        f[0] = x[1];
        f[1] = -x[0].sin() * (self.mgl / self.link_inertia)
            - spring * (self.stiffness / self.link_inertia);
        f[2] = x[3];
        f[3] = spring * (self.stiffness / self.motor_inertia);
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.fill(S::zero());
        g[3] = S::from(1.0 / self.motor_inertia);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
    }
}
