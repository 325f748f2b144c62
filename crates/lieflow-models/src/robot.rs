//! The wheeled mobile robot of Yun & Yamamoto (1992): parameters and the reduced system (30).

use lieflow_core::{ControlAffine, Domain, Result, Scalar, Signature};

/// The physical parameters of the robot (Figure 1 of the paper), in SI units.
///
/// The defaults are those of the lieflow benchmark workloads (`shared/bench/WORKLOADS.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotParams {
    /// Distance from each driving wheel to the axis of symmetry (m).
    pub b: f64,
    /// Distance from P₀ (the wheel-axis centre) to the mass centre (m).
    pub d: f64,
    /// Radius of the driving wheels (m).
    pub r: f64,
    /// Mass of the platform without wheels and rotors (kg).
    pub m_c: f64,
    /// Mass of each driving wheel with its rotor (kg).
    pub m_w: f64,
    /// Inertia of the platform about the vertical axis through P₀ (kg m²).
    pub i_c: f64,
    /// Inertia of each wheel with rotor about the wheel axis (kg m²).
    pub i_w: f64,
    /// Inertia of each wheel with rotor about a wheel diameter (kg m²).
    pub i_m: f64,
    /// Look-ahead distance of the reference point P_r (m).
    pub look_ahead: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        Self {
            b: 0.75,
            d: 0.3,
            r: 0.15,
            m_c: 30.0,
            m_w: 1.0,
            i_c: 15.625,
            i_w: 0.005,
            i_m: 0.0025,
            look_ahead: 0.5,
        }
    }
}

impl RobotParams {
    /// c = r / (2b): the heading is φ = c (θ₁ − θ₂), equation (9).
    pub fn c(&self) -> f64 {
        self.r / (2.0 * self.b)
    }

    /// cb = r / 2.
    pub fn cb(&self) -> f64 {
        self.r / 2.0
    }
}

/// Which point of the robot is the output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotOutput {
    /// The wheel-axis centre P₀: y = (x₁, x₂), equation (31).
    Center,
    /// The look-ahead point P_r: y = (x₁ + L cos φ, x₂ + L sin φ), equation (46).
    LookAhead,
}

impl RobotOutput {
    /// The output names: `(x1, x2)` or `(xr1, xr2)`.
    pub(crate) fn names(self) -> &'static [&'static str] {
        match self {
            RobotOutput::Center => &["x1", "x2"],
            RobotOutput::LookAhead => &["xr1", "xr2"],
        }
    }

    /// y = h(x) on the state (x₁, x₂, θ₁, θ₂, η₁, η₂), with φ = c (θ₁ − θ₂).
    pub(crate) fn eval<S: Scalar>(self, params: &RobotParams, x: &[S], y: &mut [S]) {
        match self {
            RobotOutput::Center => y.copy_from_slice(&x[..2]),
            RobotOutput::LookAhead => {
                let (s, c) = ((x[2] - x[3]) * params.c()).sin_cos();
                let l = params.look_ahead;
                y[0] = x[0] + c * l;
                y[1] = x[1] + s * l;
            }
        }
    }
}

/// The robot after the computed-torque feedback (29): system (30) of the paper,
///
/// ```text
/// x = (x₁, x₂, θ₁, θ₂, η₁, η₂),   φ = c (θ₁ − θ₂),
/// f¹(x) = (cb cos φ (η₁ + η₂), cb sin φ (η₁ + η₂), η₁, η₂, 0, 0),   g¹ = (e₅, e₆),
/// ```
///
/// with the output chosen by [`RobotOutput`]. The inputs μ are the wheel accelerations.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedRobot {
    params: RobotParams,
    output: RobotOutput,
    signature: Signature,
}

/// The signature shared by the robot's models: the state (x₁, x₂, θ₁, θ₂, η₁, η₂), the
/// output's names, and the sampling box of `shared/bench/WORKLOADS.md` §7 (positions in
/// [−1, 1] m, wheel angles in [−10, 10] rad, wheel speeds in [−2, 2] rad/s).
pub(crate) fn robot_signature(
    name: &str,
    inputs: &[&str],
    output: RobotOutput,
) -> Result<Signature> {
    let domain = Domain::new(
        vec![-1.0, -1.0, -10.0, -10.0, -2.0, -2.0],
        vec![1.0, 1.0, 10.0, 10.0, 2.0, 2.0],
    )?;
    Signature::new(
        name,
        &["x1", "x2", "theta1", "theta2", "eta1", "eta2"],
        inputs,
        output.names(),
        domain,
    )
}

impl ReducedRobot {
    /// The reduced robot with the given parameters and output.
    pub fn new(params: RobotParams, output: RobotOutput) -> Result<Self> {
        let signature = robot_signature("robot_reduced", &["mu1", "mu2"], output)?;
        Ok(Self {
            params,
            output,
            signature,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &RobotParams {
        &self.params
    }

    /// The output chosen.
    pub fn output_point(&self) -> RobotOutput {
        self.output
    }

    fn heading<S: Scalar>(&self, x: &[S]) -> S {
        (x[2] - x[3]) * self.params.c()
    }
}

impl ControlAffine for ReducedRobot {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let (s, c) = self.heading(x).sin_cos();
        let speed = (x[4] + x[5]) * self.params.cb();
        f[0] = c * speed;
        f[1] = s * speed;
        f[2] = x[4];
        f[3] = x[5];
        f[4] = S::zero();
        f[5] = S::zero();
    }

    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.fill(S::zero());
        g[4] = S::one();
        g[6 + 5] = S::one();
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.output.eval(&self.params, x, y);
    }
}
