//! The paper's simulations: the Yun–Yamamoto robot under look-ahead control (full dynamics
//! (28), computed torque (29), decoupling (47)) moving forward or backward, and its centre
//! point under the dynamic compensator (36)–(43) on a circle or a figure eight.

use lieflow_analysis::{AnalysisConfig, ComputedTorque, dynamic_extension};
use lieflow_core::ControlAffine;
use lieflow_models::{ReducedRobot, RobotDynamics, RobotOutput, RobotParams};
use serde::Serialize;

use crate::error::{finite, positive};
use crate::{
    Circle, FigureEight, Guard, Reference, Result, Settings, Simulation, StraightLine, Tracking,
    reference_derivatives, simulate,
};

/// Which way the look-ahead point P_r is driven along the x₁ axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Direction {
    /// ẏ_d = (+ε, 0): the robot is pulled; the heading error decays.
    Forward,
    /// ẏ_d = (−ε, 0): the robot is pushed; the heading error grows until it turns around.
    Backward,
}

impl Direction {
    /// +1 forward, −1 backward.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Backward => -1.0,
        }
    }
}

/// The look-ahead scenario of section 4.4: P_r tracks y_d(t) = y_d(0) + (sε t, 0) (s = ±1)
/// through (28) + (29) + (47) and the outer loop with the given poles (both outputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookAheadScenario {
    /// The robot.
    pub params: RobotParams,
    /// Forward or backward.
    pub direction: Direction,
    /// ε > 0, the speed of the reference point (m/s).
    pub speed: f64,
    /// φ₀ ∈ (−π, π), the initial heading (the heading error: the reference moves along x₁).
    pub initial_heading: f64,
    /// y(0) − y_d(0) (m); zero for the paper's internal motion (perfect tracking).
    pub initial_offset: [f64; 2],
    /// The simulated time (s).
    pub duration: f64,
    /// The poles of the error dynamics ë + k₁ ė + k₀ e = 0 (both outputs).
    pub poles: [f64; 2],
    /// The integrator.
    pub settings: Settings,
}

impl LookAheadScenario {
    /// The paper's setting in `direction`: ε = 0.1 m/s, φ₀ = 0.5 rad, perfect initial
    /// tracking, 30 s, poles (−2, −3), Dormand–Prince with rtol 1e-8, recorded every 0.1 s.
    pub fn new(direction: Direction) -> Result<Self> {
        Ok(Self {
            params: RobotParams::default(),
            direction,
            speed: 0.1,
            initial_heading: 0.5,
            initial_offset: [0.0, 0.0],
            duration: 30.0,
            poles: [-2.0, -3.0],
            settings: Settings::dopri5(1e-8, 1e-10)?.with_output_every(0.1)?,
        })
    }
}

/// The internal motion of the look-ahead control under perfect tracking, derived in
/// `docs/simulation.md` from ẏ = (sε, 0) (s = ±1): with u = tan(φ/2),
///
/// ```text
/// φ̇ = −(sε/L) sin φ   ⇒   tan(φ(t)/2) = tan(φ₀/2) e^{−sεt/L},
/// cb (θ̇₁ + θ̇₂) = sε cos φ   ⇒   θ₁ + θ₂ = σ₀ + sεt/cb + (2L/cb) ln(cos(φ₀/2)/cos(φ/2)),
/// θ₁ − θ₂ = φ/c.
/// ```
///
/// Returns (φ, θ₁, θ₂) at t for φ₀ ∈ (−π, π) and σ₀ = θ₁(0) + θ₂(0).
pub fn look_ahead_internal_motion(
    params: &RobotParams,
    velocity: f64,
    initial_heading: f64,
    initial_wheel_sum: f64,
    t: f64,
) -> (f64, f64, f64) {
    let l = params.look_ahead;
    let phi = 2.0 * ((initial_heading / 2.0).tan() * (-velocity * t / l).exp()).atan();
    let sum = initial_wheel_sum
        + velocity * t / params.cb()
        + 2.0 * l / params.cb() * ((initial_heading / 2.0).cos() / (phi / 2.0).cos()).ln();
    let difference = phi / params.c();
    (phi, 0.5 * (sum + difference), 0.5 * (sum - difference))
}

/// The robot's initial state (x₁, x₂, θ₁, θ₂, η₁, η₂) with P_r at `point`, heading φ₀ (θ₁ =
/// −θ₂ = φ₀/2c) and P_r moving with `velocity`: η solves Φ(x) η = ẏ, i.e. cb (η₁ + η₂) =
/// ẏ · (cos φ₀, sin φ₀) and L c (η₁ − η₂) = ẏ · (−sin φ₀, cos φ₀).
fn look_ahead_state(
    params: &RobotParams,
    point: [f64; 2],
    heading: f64,
    velocity: [f64; 2],
) -> Vec<f64> {
    let (s, c) = heading.sin_cos();
    let forward = velocity[0] * c + velocity[1] * s;
    let turn = (-velocity[0] * s + velocity[1] * c) / params.look_ahead;
    let (sum, diff) = (forward / params.cb(), turn / params.c());
    let l = params.look_ahead;
    vec![
        point[0] - l * c,
        point[1] - l * s,
        heading / (2.0 * params.c()),
        -heading / (2.0 * params.c()),
        0.5 * (sum + diff),
        0.5 * (sum - diff),
    ]
}

/// Runs the look-ahead scenario: P_r starts at the origin (plus the offset) with the
/// reference's velocity; the trajectory has the states, the tracking observables and the
/// added columns `phi` (= c(θ₁ − θ₂)), `tau1`, `tau2` (the wheel torques of (29)).
pub fn look_ahead_run(scenario: &LookAheadScenario) -> Result<Simulation> {
    let params = scenario.params;
    positive("reference speed", scenario.speed)?;
    positive("duration", scenario.duration)?;
    finite("initial heading", scenario.initial_heading)?;
    let velocity = [scenario.direction.sign() * scenario.speed, 0.0];
    let dynamics = RobotDynamics::new(params, RobotOutput::LookAhead)?;
    // (29): the wheel speeds η = (x₅, x₆) become integrators of μ.
    let reduced = ComputedTorque::new(&dynamics, &[4, 5])?;
    let reference = StraightLine {
        start: [0.0, 0.0],
        velocity,
    };
    let poles = vec![scenario.poles.to_vec(), scenario.poles.to_vec()];
    let tracking = Tracking::new(&reduced, &[2, 2], reference, &poles)?;
    let offset = scenario.initial_offset;
    let x0 = look_ahead_state(&params, offset, scenario.initial_heading, velocity);
    let mut sim = simulate(
        &tracking,
        &x0,
        0.0,
        scenario.duration,
        &scenario.settings,
        &[],
    )?;
    let c = params.c();
    sim.trajectory
        .add_column("phi", |_, row| c * (row[2] - row[3]));
    let mu = [
        sim.trajectory.index("u:mu1")?,
        sim.trajectory.index("u:mu2")?,
    ];
    for j in 0..2 {
        sim.trajectory
            .add_column(format!("tau{}", j + 1), |_, row| {
                torque(&dynamics, row, [row[mu[0]], row[mu[1]]])[j]
            });
    }
    Ok(sim)
}

/// τ = G_η(x)⁻¹ (μ − f_η(x)): the torques of (29) that give the wheel accelerations μ.
fn torque(dynamics: &RobotDynamics, x: &[f64], mu: [f64; 2]) -> [f64; 2] {
    let mut f = [0.0; 6];
    let mut g = [0.0; 12];
    dynamics.drift(&x[..6], &mut f);
    dynamics.input_fields(&x[..6], &mut g);
    let (a, b, c, d) = (g[4], g[6 + 4], g[5], g[6 + 5]);
    let det = a * d - b * c;
    let (r0, r1) = (mu[0] - f[4], mu[1] - f[5]);
    [(d * r0 - b * r1) / det, (-c * r0 + a * r1) / det]
}

/// The reference of the centre-point scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum CenterPath {
    /// A circle of the given radius (m) and angular speed (rad/s), counter-clockwise, that
    /// starts at the angle `phase`.
    Circle {
        /// R.
        radius: f64,
        /// ω.
        angular_speed: f64,
        /// ψ.
        phase: f64,
    },
    /// A figure eight (lemniscate of Gerono) of half-width `size`.
    FigureEight {
        /// a.
        size: f64,
        /// ω.
        angular_speed: f64,
        /// ψ.
        phase: f64,
    },
}

/// How the centre-point run starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CenterStart {
    /// On the reference's velocity, heading, turning rate and acceleration (so that
    /// ė(0) = ë(0) = 0), displaced by the offset.
    OnReference,
    /// At rest (η = 0) with the reference's heading: a singular configuration of the
    /// compensator (zero forward speed).
    AtRest,
}

/// The centre point P₀ under the dynamic compensator of section 4.2 (found by lieflow's
/// dynamic-extension algorithm on (30); (30) is (28) under (29)) tracking a circle or a
/// figure eight with y^(3) = v and the outer loop with the given poles. Guards stop the run
/// before the compensator's singular set: |cos φ| ≤ `min_cos` (the pivot cb cos φ of (36))
/// and |cb (η₁ + η₂)| ≤ `min_speed` (det of the extended decoupling matrix ∝ η₁ + η₂).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CenterScenario {
    /// The robot.
    pub params: RobotParams,
    /// The reference.
    pub path: CenterPath,
    /// How it starts.
    pub start: CenterStart,
    /// y(0) − y_d(0) (m).
    pub initial_offset: [f64; 2],
    /// The simulated time (s).
    pub duration: f64,
    /// The poles of e⁽³⁾ + k₂ ë + k₁ ė + k₀ e = 0 (both outputs).
    pub poles: [f64; 3],
    /// The guard on |cos φ|.
    pub min_cos: f64,
    /// The guard on the forward speed (m/s).
    pub min_speed: f64,
    /// The guard on the extended decoupling matrix, |det A| / Π ‖rows‖ (see
    /// [`decoupling_guard`](crate::decoupling_guard)).
    pub min_decoupling: f64,
    /// The integrator.
    pub settings: Settings,
}

impl CenterScenario {
    /// The default run on `path`: on the reference displaced by (0.1, −0.05) m, 10 s, poles
    /// (−2, −3, −4), guards |cos φ| ≤ 0.05, speed ≤ 1 mm/s and decoupling ratio ≤ 10⁻⁶,
    /// Dormand–Prince with rtol
    /// 1e-7, recorded every 0.1 s.
    pub fn new(path: CenterPath) -> Result<Self> {
        Ok(Self {
            params: RobotParams::default(),
            path,
            start: CenterStart::OnReference,
            initial_offset: [0.1, -0.05],
            duration: 10.0,
            poles: [-2.0, -3.0, -4.0],
            min_cos: 0.05,
            min_speed: 1e-3,
            min_decoupling: 1e-6,
            settings: Settings::dopri5(1e-7, 1e-9)?.with_output_every(0.1)?,
        })
    }
}

/// A reference of either path.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Path {
    Circle(Circle),
    Eight(FigureEight),
}

impl Reference for Path {
    fn dim(&self) -> usize {
        2
    }
    fn eval<S: lieflow_core::Scalar>(&self, t: S, y: &mut [S]) {
        match self {
            Path::Circle(c) => c.eval(t, y),
            Path::Eight(e) => e.eval(t, y),
        }
    }
}

/// Runs the centre-point scenario. The state is (x₁, x₂, θ₁, θ₂, η₁, η₂, ξ) with ξ = ÿ₁ the
/// compensator's integrator; added columns `phi` and `speed` (= cb (η₁ + η₂)).
pub fn center_point_run(scenario: &CenterScenario) -> Result<Simulation> {
    let params = scenario.params;
    positive("duration", scenario.duration)?;
    let path = match scenario.path {
        CenterPath::Circle {
            radius,
            angular_speed,
            phase,
        } => Path::Circle(Circle {
            center: [0.0, 0.0],
            radius: positive("radius", radius)?,
            angular_speed: finite("angular speed", angular_speed)?,
            phase: finite("phase", phase)?,
        }),
        CenterPath::FigureEight {
            size,
            angular_speed,
            phase,
        } => Path::Eight(FigureEight {
            center: [0.0, 0.0],
            size: positive("size", size)?,
            angular_speed: finite("angular speed", angular_speed)?,
            phase: finite("phase", phase)?,
        }),
    };
    let robot = ReducedRobot::new(params, RobotOutput::Center)?;
    let config = AnalysisConfig::default().with_samples(16)?;
    let extension = dynamic_extension(&robot, &config)?;
    let poles = vec![scenario.poles.to_vec(), scenario.poles.to_vec()];
    let tracking = Tracking::with_compensator(&extension, path, &poles)?;
    let d = reference_derivatives(&path, 0.0f64, 2)?;
    let (yd, v, a) = ([d[0], d[1]], [d[2], d[3]], [d[4], d[5]]);
    let heading = v[1].atan2(v[0]);
    let speed = v[0].hypot(v[1]);
    let turn = if speed > 0.0 {
        (v[0] * a[1] - v[1] * a[0]) / (speed * speed)
    } else {
        0.0
    };
    let (sum, diff) = match scenario.start {
        CenterStart::OnReference => (speed / params.cb(), turn / params.c()),
        CenterStart::AtRest => (0.0, 0.0),
    };
    let c = params.c();
    let x0 = [
        yd[0] + scenario.initial_offset[0],
        yd[1] + scenario.initial_offset[1],
        heading / (2.0 * c),
        -heading / (2.0 * c),
        0.5 * (sum + diff),
        0.5 * (sum - diff),
        match scenario.start {
            CenterStart::OnReference => a[0],
            CenterStart::AtRest => 0.0,
        },
    ];
    let cb = params.cb();
    let guards = [
        Guard::new(
            "|cos phi| (pivot cb cos phi of (36))",
            scenario.min_cos,
            move |_, x| (c * (x[2] - x[3])).cos().abs(),
        )?,
        Guard::new(
            "forward speed |cb (eta1 + eta2)|",
            scenario.min_speed,
            move |_, x| (cb * (x[4] + x[5])).abs(),
        )?,
        crate::decoupling_guard(
            &extension.extended,
            &extension.report.relative_degree,
            scenario.min_decoupling,
        )?,
    ];
    let mut sim = simulate(
        &tracking,
        &x0,
        0.0,
        scenario.duration,
        &scenario.settings,
        &guards,
    )?;
    sim.trajectory
        .add_column("phi", |_, row| c * (row[2] - row[3]));
    sim.trajectory
        .add_column("speed", |_, row| cb * (row[4] + row[5]));
    Ok(sim)
}
