//! The catalogue: the built-in models by name, with their parameters and defaults, each
//! returned as the engine's runtime form ([`System`]).
//!
//! This is the one list of built-ins: the command line's `lieflow models`, `--param` and
//! MODEL arguments read it. Each model's equations are documented on its type.
//!
//! ```
//! use lieflow_models::catalogue;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let pvtol = catalogue::builtin("pvtol", &[("epsilon".to_string(), 0.1)])?;
//! assert_eq!(pvtol.signature().n(), 6);
//! let error = catalogue::builtin("pvtol", &[("eps".to_string(), 0.1)]).unwrap_err();
//! assert_eq!(
//!     error.to_string(),
//!     "unknown parameter `eps` for pvtol: its parameters are epsilon"
//! );
//! # Ok(())
//! # }
//! ```

use lieflow_core::{LieError, System};

use crate::{
    BallBeam, BrockettIntegrator, ChainedForm, FlexibleJoint, KinematicCar, LinearSystem,
    NonMinimumPhase, Pvtol, ReducedRobot, RobotDynamics, RobotOutput, RobotParams, Unicycle,
};

/// A parameter of a built-in model and its default value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// Its name (for `--param NAME=VALUE`).
    pub name: &'static str,
    /// Its default value.
    pub default: f64,
}

/// A built-in model: its name, what it is, its parameters, and how to build it.
#[derive(Debug, Clone, Copy)]
pub struct Builtin {
    /// The name (the command line's MODEL).
    pub name: &'static str,
    /// One line about it.
    pub summary: &'static str,
    /// Its parameters with their defaults, in order.
    pub params: &'static [Param],
    /// Builds the model from the values of all its parameters (in the order of `params`).
    build: fn(&Builtin, &[f64]) -> Result<System, CatalogueError>,
}

/// What can go wrong when a built-in is looked up or built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CatalogueError {
    /// No built-in has this name.
    #[error("no built-in model `{name}`: the built-ins are {}", known.join(", "))]
    UnknownModel {
        /// The name asked for.
        name: String,
        /// The names of the built-ins.
        known: Vec<&'static str>,
    },
    /// The model has no parameter of this name.
    #[error(
        "unknown parameter `{name}` for {model}: its parameters are {}",
        if known.is_empty() { "none".to_string() } else { known.join(", ") }
    )]
    UnknownParameter {
        /// The model.
        model: &'static str,
        /// The parameter asked for.
        name: String,
        /// The model's parameters.
        known: Vec<&'static str>,
    },
    /// A parameter's value is outside what the model accepts.
    #[error("invalid value {value} of parameter `{name}` for {model}: expected {expected}")]
    InvalidParameter {
        /// The model.
        model: &'static str,
        /// The parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the parameter must be.
        expected: &'static str,
    },
    /// The model's constructor, or its recording, failed.
    #[error("{model}: {source}")]
    Model {
        /// The model.
        model: &'static str,
        /// The engine's error.
        source: LieError,
    },
}

/// The robot's parameters, named as in [`RobotParams`] (`L` is the look-ahead distance).
const ROBOT_PARAMS: &[Param] = &[
    Param {
        name: "b",
        default: 0.75,
    },
    Param {
        name: "d",
        default: 0.3,
    },
    Param {
        name: "r",
        default: 0.15,
    },
    Param {
        name: "m_c",
        default: 30.0,
    },
    Param {
        name: "m_w",
        default: 1.0,
    },
    Param {
        name: "i_c",
        default: 15.625,
    },
    Param {
        name: "i_w",
        default: 0.005,
    },
    Param {
        name: "i_m",
        default: 0.0025,
    },
    Param {
        name: "L",
        default: 0.5,
    },
];

/// The largest chained form the catalogue builds (a bound on the memory a `--param` asks for).
pub const MAX_CHAINED_STATES: usize = 1000;

/// Every built-in model, in the order `lieflow models` lists them.
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "robot_reduced_center",
        summary: "Yun-Yamamoto robot after computed torque, system (30); output P0 (31)",
        params: ROBOT_PARAMS,
        build: |b, v| record(b, ReducedRobot::new(robot_params(v), RobotOutput::Center)),
    },
    Builtin {
        name: "robot_reduced_look_ahead",
        summary: "Yun-Yamamoto robot after computed torque, system (30); output Pr (46)",
        params: ROBOT_PARAMS,
        build: |b, v| {
            record(
                b,
                ReducedRobot::new(robot_params(v), RobotOutput::LookAhead),
            )
        },
    },
    Builtin {
        name: "robot_dynamics_center",
        summary: "Yun-Yamamoto robot driven by wheel torques, system (28); output P0",
        params: ROBOT_PARAMS,
        build: |b, v| record(b, RobotDynamics::new(robot_params(v), RobotOutput::Center)),
    },
    Builtin {
        name: "robot_dynamics_look_ahead",
        summary: "Yun-Yamamoto robot driven by wheel torques, system (28); output Pr",
        params: ROBOT_PARAMS,
        build: |b, v| {
            record(
                b,
                RobotDynamics::new(robot_params(v), RobotOutput::LookAhead),
            )
        },
    },
    Builtin {
        name: "unicycle",
        summary: "kinematic unicycle; drift-free, singular decoupling, one integrator fixes it",
        params: &[],
        build: |b, _| record(b, Unicycle::new()),
    },
    Builtin {
        name: "kinematic_car",
        summary: "kinematic car; needs two integrators on the speed",
        params: &[Param {
            name: "wheelbase",
            default: 0.5,
        }],
        build: |b, v| record(b, KinematicCar::new(v[0])),
    },
    Builtin {
        name: "brockett",
        summary: "Brockett's nonholonomic integrator; accessible, not involutive",
        params: &[],
        build: |b, _| record(b, BrockettIntegrator::new()),
    },
    Builtin {
        name: "chained_form",
        summary: "chained form of n states (n - 4 trailers); n - 2 steps of one integrator",
        params: &[Param {
            name: "n",
            default: 5.0,
        }],
        build: |b, v| record(b, ChainedForm::new(chained_states(b, v[0])?)),
    },
    Builtin {
        name: "pvtol",
        summary: "PVTOL aircraft; epsilon = 0 needs two integrators, epsilon != 0 is non-minimum phase",
        params: &[Param {
            name: "epsilon",
            default: 0.0,
        }],
        build: |b, v| record(b, Pvtol::new(v[0])),
    },
    Builtin {
        name: "flexible_joint",
        summary: "flexible-joint robot; input-state linearizable, relative degree 4",
        params: &[
            Param {
                name: "mgl",
                default: 1.2,
            },
            Param {
                name: "I",
                default: 0.8,
            },
            Param {
                name: "J",
                default: 0.4,
            },
            Param {
                name: "k",
                default: 2.5,
            },
        ],
        build: |b, v| record(b, FlexibleJoint::new(v[0], v[1], v[2], v[3])),
    },
    Builtin {
        name: "ball_beam",
        summary: "ball and beam; not input-state linearizable, ill-defined relative degree",
        params: &[
            Param {
                name: "B",
                default: 0.7143,
            },
            Param {
                name: "G",
                default: 9.81,
            },
        ],
        build: |b, v| record(b, BallBeam::new(v[0], v[1])),
    },
    Builtin {
        name: "non_minimum_phase",
        summary: "companion form of (s - 1)/(s^2 + s + 1); unstable zero dynamics",
        params: &[],
        build: |b, _| record(b, NonMinimumPhase::new()),
    },
    Builtin {
        name: "linear_controllable_chain",
        summary: "linear chain of integrators; controllability indices (2, 1)",
        params: &[],
        build: |b, _| record(b, LinearSystem::controllable_chain()),
    },
    Builtin {
        name: "linear_uncontrollable",
        summary: "linear system with an unreachable mode",
        params: &[],
        build: |b, _| record(b, LinearSystem::uncontrollable()),
    },
];

/// The built-in called `name`.
pub fn find(name: &str) -> Result<&'static Builtin, CatalogueError> {
    BUILTINS
        .iter()
        .find(|b| b.name == name)
        .ok_or_else(|| CatalogueError::UnknownModel {
            name: name.to_string(),
            known: BUILTINS.iter().map(|b| b.name).collect(),
        })
}

/// The built-in `name` as a runtime [`System`], with the parameters `overrides` (name,
/// value) applied to the defaults.
pub fn builtin(name: &str, overrides: &[(String, f64)]) -> Result<System, CatalogueError> {
    find(name)?.system(overrides)
}

impl Builtin {
    /// The values of all its parameters, in the order of [`Builtin::params`]: the defaults
    /// with `overrides` applied (a later override of the same name wins). A name the model
    /// does not have, or a value that is not finite, is an error.
    pub fn values(&self, overrides: &[(String, f64)]) -> Result<Vec<f64>, CatalogueError> {
        let mut values: Vec<f64> = self.params.iter().map(|p| p.default).collect();
        for (name, value) in overrides {
            let Some(k) = self.params.iter().position(|p| p.name == name) else {
                return Err(CatalogueError::UnknownParameter {
                    model: self.name,
                    name: name.clone(),
                    known: self.params.iter().map(|p| p.name).collect(),
                });
            };
            if !value.is_finite() {
                return Err(CatalogueError::InvalidParameter {
                    model: self.name,
                    name: self.params[k].name,
                    value: *value,
                    expected: "a finite number",
                });
            }
            values[k] = *value;
        }
        Ok(values)
    }

    /// The model as a runtime [`System`], recorded once ([`System::record`]) with the
    /// parameters `overrides` applied to the defaults (see [`Builtin::values`]).
    pub fn system(&self, overrides: &[(String, f64)]) -> Result<System, CatalogueError> {
        (self.build)(self, &self.values(overrides)?)
    }
}

/// Records a model into its runtime form, or reports the constructor's error.
fn record<Sys>(
    builtin: &Builtin,
    model: lieflow_core::Result<Sys>,
) -> Result<System, CatalogueError>
where
    Sys: lieflow_core::ControlAffine + Send + Sync + 'static,
{
    model
        .and_then(System::record)
        .map_err(|source| CatalogueError::Model {
            model: builtin.name,
            source,
        })
}

/// The robot's parameters from the values of [`ROBOT_PARAMS`], in its order.
fn robot_params(v: &[f64]) -> RobotParams {
    RobotParams {
        b: v[0],
        d: v[1],
        r: v[2],
        m_c: v[3],
        m_w: v[4],
        i_c: v[5],
        i_w: v[6],
        i_m: v[7],
        look_ahead: v[8],
    }
}

/// The number of states of the chained form: an integer from 3 to [`MAX_CHAINED_STATES`].
fn chained_states(builtin: &Builtin, n: f64) -> Result<usize, CatalogueError> {
    if n.fract() == 0.0 && (3.0..=MAX_CHAINED_STATES as f64).contains(&n) {
        // An integer in 3..=MAX_CHAINED_STATES: exact as usize.
        Ok(n as usize)
    } else {
        Err(CatalogueError::InvalidParameter {
            model: builtin.name,
            name: "n",
            value: n,
            expected: "an integer from 3 to 1000 (the number of states)",
        })
    }
}
