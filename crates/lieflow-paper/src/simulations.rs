//! The claims shown in time: the look-ahead internal motion forward and backward, and the
//! centre point under the dynamic compensator, each checked against a closed form.

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;

use lieflow_models::RobotParams;
use lieflow_sim::{
    CenterPath, CenterScenario, CenterStart, Direction, LookAheadScenario, Simulation, Termination,
    Trajectory, center_point_run, look_ahead_run,
};
use serde::Serialize;

use crate::{Figure, Result, Verdict};

/// One closed-loop simulation behind a claim, with the figures that judge it.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationRecord {
    /// A stable identifier, also the stem of its files (e.g. `look-ahead-forward`).
    pub id: &'static str,
    /// The claim it shows (see [`crate::Claim::id`]).
    pub claim: &'static str,
    /// What is simulated.
    pub description: &'static str,
    /// How the run ended (the simulator's report, as JSON).
    pub termination: serde_json::Value,
    /// The figures: the largest deviation from the closed form, start and end values.
    pub figures: Vec<Figure>,
    /// The verdict.
    pub verdict: Verdict,
    /// The samples (written as CSV and plotted by [`crate::Paper::write_to`]).
    #[serde(skip)]
    pub trajectory: Trajectory,
}

impl PartialEq for SimulationRecord {
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id
            && self.figures == other.figures
            && self.verdict == other.verdict
            && self.termination == other.termination
    }
}

impl fmt::Display for SimulationRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "── {} ({}): {}", self.id, self.claim, self.verdict)?;
        writeln!(f, "   {}", self.description)?;
        for figure in &self.figures {
            writeln!(f, "             · {figure}")?;
        }
        Ok(())
    }
}

/// How far the integrated trajectories may be from the closed forms: the integrator runs at
/// a relative tolerance of 1e-8 (look-ahead) and 1e-7 (centre point).
const INTEGRATION_ACCURACY: f64 = 1e-6;

/// The heading of the look-ahead internal motion under perfect tracking, derived from (52)
/// (see the `internal-motion` claim): tan(φ(t)/2) = tan(φ₀/2) e^(−σεt/L).
fn heading_closed_form(params: &RobotParams, sigma: f64, eps: f64, phi0: f64, t: f64) -> f64 {
    2.0 * ((phi0 / 2.0).tan() * (-sigma * eps * t / params.look_ahead).exp()).atan()
}

fn termination(sim: &Simulation) -> serde_json::Value {
    serde_json::to_value(&sim.report.termination).unwrap_or(serde_json::Value::Null)
}

/// The look-ahead point moving at ε along ±x₁ through (28) + (29) + (47), from heading φ₀.
fn look_ahead(params: &RobotParams, direction: Direction, phi0: f64) -> Result<SimulationRecord> {
    let mut scenario = LookAheadScenario::new(direction)?;
    scenario.params = *params;
    scenario.initial_heading = phi0;
    let sim = look_ahead_run(&scenario)?;
    let sigma = direction.sign();
    let phi = sim.trajectory.column("phi")?;
    let deviation = sim
        .trajectory
        .times
        .iter()
        .zip(&phi)
        .map(|(&t, &p)| (p - heading_closed_form(params, sigma, scenario.speed, phi0, t)).abs())
        .fold(0.0f64, f64::max);
    let end = phi.last().copied().unwrap_or(f64::NAN);
    let (id, description, shown) = match direction {
        Direction::Forward => (
            "look-ahead-forward",
            "P_r pulled forward along x₁ at ε = 0.1 m/s from a heading error of 0.5 rad, full \
             dynamics (28) under (29) and (47), 30 s: the heading error decays as \
             tan(φ/2) = tan(φ₀/2) e^(−εt/L)",
            end.abs() < 0.1 * phi0.abs(),
        ),
        Direction::Backward => (
            "look-ahead-backward",
            "P_r pushed backward along x₁ at ε = 0.1 m/s from a heading error of 0.1 rad, 30 s: \
             the heading error grows as tan(φ/2) = tan(φ₀/2) e^(εt/L) until the robot has \
             turned around (|φ| → π)",
            end.abs() > FRAC_PI_2,
        ),
    };
    let completed = sim.report.completed();
    Ok(SimulationRecord {
        id,
        claim: "internal-motion",
        description,
        termination: termination(&sim),
        figures: vec![
            Figure::new("φ(0) (rad)", phi0),
            Figure::new("φ(end) (rad)", end),
            Figure::new("max |φ − closed form| (rad)", deviation),
            Figure::new("accepted steps", sim.report.accepted_steps),
        ],
        verdict: if completed && shown && deviation < INTEGRATION_ACCURACY {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        trajectory: sim.trajectory,
    })
}

/// e(t) = −δ (6 e^(−2t) − 8 e^(−3t) + 3 e^(−4t)): the error of e⁽³⁾ + 9ë + 26ė + 24e = 0
/// (poles −2, −3, −4) from e(0) = −δ, ė(0) = ë(0) = 0 (the Vandermonde system of the poles).
fn error_closed_form(delta: f64, t: f64) -> f64 {
    -delta * (6.0 * (-2.0 * t).exp() - 8.0 * (-3.0 * t).exp() + 3.0 * (-4.0 * t).exp())
}

/// The centre point under the dynamic compensator of section 4.2 on `path`.
fn centre(
    params: &RobotParams,
    id: &'static str,
    description: &'static str,
    path: CenterPath,
    duration: f64,
) -> Result<SimulationRecord> {
    let mut scenario = CenterScenario::new(path)?;
    scenario.params = *params;
    scenario.duration = duration;
    let sim = center_point_run(&scenario)?;
    let tr = &sim.trajectory;
    let errors = [tr.column("e:x1")?, tr.column("e:x2")?];
    let mut deviation = 0.0f64;
    for (k, &t) in tr.times.iter().enumerate() {
        for (e, &delta) in errors.iter().zip(&scenario.initial_offset) {
            deviation = deviation.max((e[k] - error_closed_form(delta, t)).abs());
        }
    }
    let (t_end, end_error) = match tr.last() {
        Some((t, _)) => (
            t,
            errors[0]
                .last()
                .copied()
                .unwrap_or(f64::NAN)
                .hypot(errors[1].last().copied().unwrap_or(f64::NAN)),
        ),
        None => (f64::NAN, f64::NAN),
    };
    // A run may end early only at the compensator's singular set, announced by its guard.
    let clean_end = matches!(
        sim.report.termination,
        Termination::Completed | Termination::Guard { .. }
    );
    Ok(SimulationRecord {
        id,
        claim: "dynamic-feedback",
        description,
        termination: termination(&sim),
        figures: vec![
            Figure::new(
                "|e(0)| (m)",
                scenario.initial_offset[0].hypot(scenario.initial_offset[1]),
            ),
            Figure::new("t(end) (s)", t_end),
            Figure::new("|e(end)| (m)", end_error),
            Figure::new("max |e − closed form of the poles| (m)", deviation),
        ],
        verdict: if clean_end && deviation < INTEGRATION_ACCURACY {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        trajectory: sim.trajectory,
    })
}

/// A start at rest, on the compensator's singular set: the run must stop at once, with a
/// report, instead of dividing by the zero forward speed.
fn centre_at_rest(params: &RobotParams) -> Result<SimulationRecord> {
    let mut scenario = CenterScenario::new(CenterPath::Circle {
        radius: 1.0,
        angular_speed: 0.3,
        phase: -FRAC_PI_2,
    })?;
    scenario.params = *params;
    scenario.start = CenterStart::AtRest;
    let sim = center_point_run(&scenario)?;
    let stopped_at_once = matches!(
        &sim.report.termination,
        Termination::Guard { t, .. } if *t == 0.0
    );
    Ok(SimulationRecord {
        id: "centre-at-rest",
        claim: "dynamic-feedback",
        description: "the centre-point compensator started at rest (η = 0, the singular set \
                      η₁ + η₂ = 0): the run stops at t = 0 with a report, no NaN",
        termination: termination(&sim),
        figures: vec![Figure::new("stopped at t = 0", stopped_at_once)],
        verdict: if stopped_at_once {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        trajectory: sim.trajectory,
    })
}

/// Every simulation of the report. The look-ahead runs need the look-ahead decoupling
/// (`look_ahead_decouples`), the centre-point runs do not.
pub(crate) fn simulations(
    params: &RobotParams,
    look_ahead_decouples: bool,
) -> Result<Vec<SimulationRecord>> {
    let mut list = Vec::new();
    if look_ahead_decouples {
        list.push(look_ahead(params, Direction::Forward, 0.5)?);
        list.push(look_ahead(params, Direction::Backward, 0.1)?);
    }
    list.push(centre(
        params,
        "centre-circle",
        "the centre point under the dynamic compensator on a circle of radius 1 m at \
         0.3 rad/s, started 0.1 m off, poles (−2, −3, −4): the error follows the poles' closed \
         form until the heading nears π/2, where the compensator's pivot cb cos φ vanishes and \
         the run stops at its guard",
        CenterPath::Circle {
            radius: 1.0,
            angular_speed: 0.3,
            phase: -PI + 0.4,
        },
        10.0,
    )?);
    list.push(centre(
        params,
        "centre-figure-eight",
        "the centre point on a figure eight of half-width 1 m at 0.3 rad/s, through its \
         crossing, 8 s: the error follows the poles' closed form",
        CenterPath::FigureEight {
            size: 1.0,
            angular_speed: 0.3,
            phase: -FRAC_PI_2 + 0.4,
        },
        8.0,
    )?);
    list.push(centre_at_rest(params)?);
    Ok(list)
}
