//! The driver: integrates ẋ = F(t, x) from t₀ to t_end with the chosen method, records the
//! trajectory, watches the guards and ends every run with a [`SimReport`].

use serde::Serialize;

use crate::dense::Dense;
use crate::error::finite;
use crate::stepper::{Counters, Step, StepFailure, Tolerances, rate};
use crate::{
    Dynamics, Guard, Method, OutputGrid, Result, Settings, SimError, SimReport, Singularity,
    Stepping, Termination, Trajectory, dopri5, rk4, rosenbrock,
};

/// The result of a run: the recorded trajectory and the report of how it ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Simulation {
    /// The samples.
    pub trajectory: Trajectory,
    /// How it ended and what it cost.
    pub report: SimReport,
}

/// Bisection steps that locate a guard's crossing on the dense output (2⁻⁶⁰ of a step).
const BISECTIONS: usize = 60;

/// Integrates ẋ = F(t, x), x(t₀) = x₀ on [t₀, t_end] with `settings`, stopping early —
/// cleanly, with the time, the state and the reason in the report — when a guard trips, the
/// controller is singular, the state becomes non-finite, the step size falls below the floor
/// or the step limit is reached. The trajectory never holds a NaN.
///
/// Errors are for invalid input only: a state of the wrong length or not finite, a span that
/// is not finite or not increasing, names that do not match the dimension.
pub fn simulate<D: Dynamics>(
    dynamics: &D,
    x0: &[f64],
    t0: f64,
    t_end: f64,
    settings: &Settings,
    guards: &[Guard],
) -> Result<Simulation> {
    let n = dynamics.dim();
    if x0.len() != n {
        return Err(SimError::DimensionMismatch {
            what: "initial state",
            expected: n,
            found: x0.len(),
        });
    }
    if let Some(index) = x0.iter().position(|v| !v.is_finite()) {
        return Err(SimError::NonFiniteInitialState {
            index,
            value: x0[index],
        });
    }
    finite("start time", t0)?;
    finite("end time", t_end)?;
    if t_end <= t0 {
        return Err(SimError::InvalidSetting {
            what: "end time",
            value: t_end,
            rule: "must be later than the start time",
        });
    }
    let mut names = dynamics.state_names();
    if names.len() != n {
        return Err(SimError::DimensionMismatch {
            what: "state names",
            expected: n,
            found: names.len(),
        });
    }
    let observables = dynamics.observable_names();
    names.extend(observables.iter().cloned());
    let mut run = Run {
        dynamics,
        settings,
        trajectory: Trajectory::new(names, n),
        observables: observables.len(),
        counters: Counters::default(),
        accepted: 0,
        rejected: 0,
        t0,
        t_end,
    };
    let termination = run.integrate(x0, guards);
    let t_reached = run.trajectory.last().map_or(t0, |(t, _)| t);
    Ok(Simulation {
        report: SimReport {
            method: settings.method().name().to_string(),
            t_start: t0,
            t_end,
            t_reached,
            termination,
            accepted_steps: run.accepted,
            rejected_steps: run.rejected,
            rate_evaluations: run.counters.rates,
            jacobian_evaluations: run.counters.jacobians,
        },
        trajectory: run.trajectory,
    })
}

/// The state of one run.
struct Run<'a, D> {
    dynamics: &'a D,
    settings: &'a Settings,
    trajectory: Trajectory,
    observables: usize,
    counters: Counters,
    accepted: usize,
    rejected: usize,
    t0: f64,
    t_end: f64,
}

impl<D: Dynamics> Run<'_, D> {
    /// Records (t, x) and its observables; a singular observation ends the run.
    fn record(&mut self, t: f64, x: &[f64]) -> std::result::Result<(), Termination> {
        let mut row = x.to_vec();
        let mut extra = vec![0.0; self.observables];
        if let Err(s) = self.dynamics.observe(t, x, &mut extra) {
            return Err(singular(s, t, x));
        }
        if extra.iter().any(|v| !v.is_finite()) {
            return Err(Termination::NonFinite {
                t,
                state: x.to_vec(),
            });
        }
        row.extend(extra);
        self.trajectory.push(t, row);
        Ok(())
    }

    /// Records (t, x) unless it is the last recorded time already.
    fn record_end(&mut self, t: f64, x: &[f64]) -> Termination {
        if self.trajectory.last().is_some_and(|(last, _)| last == t) {
            return Termination::Completed;
        }
        match self.record(t, x) {
            Ok(()) => Termination::Completed,
            Err(stop) => stop,
        }
    }

    fn integrate(&mut self, x0: &[f64], guards: &[Guard]) -> Termination {
        let (t0, t_end) = (self.t0, self.t_end);
        let span = t_end - t0;
        let mut t = t0;
        let mut x = x0.to_vec();
        // A start on a guard's stopping side is reported as such, even where F itself is
        // singular (the row is recorded when its observables can be evaluated).
        if let Some(g) = guards.iter().find(|g| g.tripped(t, &x)) {
            let _ = self.record(t, &x);
            return guard_stop(g, t, &x);
        }
        let mut f = match rate(self.dynamics, t, &x, &mut self.counters) {
            Ok(f) => f,
            Err(failure) => return self.failed(failure, t, &x),
        };
        if let Err(stop) = self.record(t, &x) {
            return stop;
        }
        let method = self.settings.method();
        let (fixed, tol) = match self.settings.stepping() {
            Stepping::Fixed { step } => (
                Some(step),
                Tolerances {
                    rtol: 0.0,
                    atol: 1.0,
                },
            ),
            Stepping::Adaptive { rtol, atol } => (None, Tolerances { rtol, atol }),
        };
        let q = match method {
            Method::Dopri5 => dopri5::ERROR_ORDER,
            Method::Rosenbrock23 => rosenbrock::ERROR_ORDER,
            Method::Rk4 => 4.0,
        };
        let h_min = self.settings.min_step(span);
        let h_max = self.settings.max_step(span);
        let mut h = match fixed {
            Some(step) => step,
            None => self
                .settings
                .initial_step()
                .unwrap_or_else(|| self.initial_step(t, &x, &f, &tol, q, h_max)),
        };
        let mut grid_index = 1usize;
        let mut after_rejection = false;
        loop {
            let remaining = t_end - t;
            if remaining <= span * 1e-14 {
                return self.record_end(t, &x);
            }
            if self.accepted >= self.settings.max_steps() {
                let _ = self.record_end(t, &x);
                return Termination::StepLimit {
                    steps: self.accepted,
                    t,
                };
            }
            let mut h_try = h.min(remaining);
            if fixed.is_none() {
                h_try = h_try.min(h_max);
                if h_try < h_min && h_try < remaining {
                    let _ = self.record_end(t, &x);
                    return Termination::StepSizeFloor {
                        t,
                        step: h_try,
                        min_step: h_min,
                        state: x,
                    };
                }
            }
            // Fixed steps end on the grid t₀ + k h (no accumulated round-off); a step within
            // round-off of the end is stretched to it.
            let t1 = match fixed {
                Some(step) => t0 + (self.accepted + 1) as f64 * step,
                None => t + h_try,
            };
            let t1 = if t1 >= t_end - span * 1e-12 {
                t_end
            } else {
                t1
            };
            let attempt = self.step(method, t, &x, &f, t1 - t, &tol);
            let step = match attempt {
                Ok(step) if step.error.is_none_or(f64::is_finite) => step,
                outcome => {
                    let failure = match outcome {
                        Err(failure) => failure,
                        Ok(_) => StepFailure::NonFinite,
                    };
                    self.rejected += 1;
                    h = h_try * 0.25;
                    if fixed.is_some() || h < h_min {
                        let _ = self.record_end(t, &x);
                        return self.failed(failure, t, &x);
                    }
                    after_rejection = true;
                    continue;
                }
            };
            if let (None, Some(err)) = (fixed, step.error)
                && err > 1.0
            {
                {
                    self.rejected += 1;
                    h = h_try * (0.9 * err.powf(-1.0 / q)).max(0.2);
                    after_rejection = true;
                    continue;
                }
            }
            // Accepted: guards first, located on the dense output.
            if let Some(g) = guards.iter().find(|g| g.tripped(t1, &step.x)) {
                let (tc, xc) = locate(g, &step.dense, t, t1, &step.x);
                if let Err(stop) = self.record_grid(&step.dense, &mut grid_index, tc, false) {
                    return stop;
                }
                self.accepted += 1;
                if let Err(stop) = self.record(tc, &xc) {
                    return stop;
                }
                return guard_stop(g, tc, &xc);
            }
            let grid = self.record_grid(&step.dense, &mut grid_index, t1, true);
            let steps = match self.settings.output() {
                OutputGrid::Steps => self.record(t1, &step.x),
                OutputGrid::Every(_) => Ok(()),
            };
            if let Err(stop) = grid.and(steps) {
                return stop;
            }
            self.accepted += 1;
            t = t1;
            x = step.x;
            f = step.f;
            h = match (fixed, step.error) {
                (Some(step), _) => step,
                (None, Some(err)) => {
                    let grow = if err > 0.0 {
                        (0.9 * err.powf(-1.0 / q)).clamp(0.2, 5.0)
                    } else {
                        5.0
                    };
                    h_try * if after_rejection { grow.min(1.0) } else { grow }
                }
                (None, None) => h_try,
            };
            after_rejection = false;
        }
    }

    /// Records the output grid's times in (t₀ of the step, up_to] (or [.., up_to) when not
    /// `inclusive`) from the dense output.
    fn record_grid(
        &mut self,
        dense: &Dense,
        index: &mut usize,
        up_to: f64,
        inclusive: bool,
    ) -> std::result::Result<(), Termination> {
        let OutputGrid::Every(delta) = self.settings.output() else {
            return Ok(());
        };
        loop {
            let tk = self.t0 + *index as f64 * delta;
            let inside = if inclusive { tk <= up_to } else { tk < up_to };
            if !inside || tk > self.t_end {
                return Ok(());
            }
            let xk = dense.at(tk);
            self.record(tk, &xk)?;
            *index += 1;
        }
    }

    fn step(
        &mut self,
        method: Method,
        t: f64,
        x: &[f64],
        f: &[f64],
        h: f64,
        tol: &Tolerances,
    ) -> std::result::Result<Step, StepFailure> {
        let c = &mut self.counters;
        match method {
            Method::Dopri5 => dopri5::step(self.dynamics, t, x, f, h, tol, c),
            Method::Rk4 => rk4::step(self.dynamics, t, x, f, h, c),
            Method::Rosenbrock23 => rosenbrock::step(self.dynamics, t, x, f, h, tol, c),
        }
    }

    /// The termination for a step that could not be taken at (t, x).
    fn failed(&self, failure: StepFailure, t: f64, x: &[f64]) -> Termination {
        match failure {
            StepFailure::Singular(s) => singular(s, t, x),
            StepFailure::NonFinite => Termination::NonFinite {
                t,
                state: x.to_vec(),
            },
            StepFailure::SingularIteration => singular(
                Singularity::new("the Rosenbrock matrix I − h d ∂F/∂x has no inverse"),
                t,
                x,
            ),
        }
    }

    /// Hairer's starting step (*Solving ODEs I*, §II.4): h = min(100 h₀, (0.01 / max(‖F‖,
    /// ‖F′‖))^(1/q)) with h₀ = 0.01 ‖x‖ / ‖F‖, norms scaled by atol + rtol |x|.
    fn initial_step(
        &mut self,
        t: f64,
        x: &[f64],
        f: &[f64],
        tol: &Tolerances,
        q: f64,
        h_max: f64,
    ) -> f64 {
        let zero = vec![0.0; x.len()];
        let d0 = tol.norm(x, x, &zero);
        let d1 = tol.norm(f, x, &zero);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(h_max);
        let x1: Vec<f64> = x.iter().zip(f).map(|(a, b)| a + h0 * b).collect();
        let Ok(f1) = rate(self.dynamics, t + h0, &x1, &mut self.counters) else {
            return h0;
        };
        let diff: Vec<f64> = f1.iter().zip(f).map(|(a, b)| a - b).collect();
        let d2 = tol.norm(&diff, x, &zero) / h0;
        let big = d1.max(d2);
        let h1 = if big <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / big).powf(1.0 / q)
        };
        (100.0 * h0).min(h1).min(h_max)
    }
}

fn singular(s: Singularity, t: f64, x: &[f64]) -> Termination {
    Termination::SingularController {
        what: s.what,
        t,
        state: x.to_vec(),
    }
}

fn guard_stop(g: &Guard, t: f64, x: &[f64]) -> Termination {
    Termination::Guard {
        name: g.name().to_string(),
        t,
        margin: g.margin(t, x),
        threshold: g.threshold(),
        state: x.to_vec(),
    }
}

/// The first time in (t₀, t₁] where the guard trips, by bisection on the dense output.
fn locate(g: &Guard, dense: &Dense, t0: f64, t1: f64, x1: &[f64]) -> (f64, Vec<f64>) {
    let (mut lo, mut hi) = (t0, t1);
    let mut x_hi = x1.to_vec();
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let xm = dense.at(mid);
        if g.tripped(mid, &xm) {
            hi = mid;
            x_hi = xm;
        } else {
            lo = mid;
        }
    }
    (hi, x_hi)
}
