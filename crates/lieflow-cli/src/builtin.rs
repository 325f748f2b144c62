//! The built-in models: the catalogue of lieflow-models under command-line names, with their
//! parameters and, for those with a closed form, their model file.

use lieflow_core::{ControlAffine, Scalar, Signature};
use lieflow_expr::ModelFile;
use lieflow_models::{
    BallBeam, BrockettIntegrator, FlexibleJoint, KinematicCar, LinearSystem, NonMinimumPhase,
    Pvtol, ReducedRobot, RobotDynamics, RobotOutput, RobotParams, Unicycle,
};

use crate::exit::CliError;

/// A built-in model: its name, what it is, its parameters with their defaults.
pub struct Builtin {
    /// The command-line name.
    pub name: &'static str,
    /// One line about it.
    pub summary: &'static str,
    /// Parameters and defaults, overridable with `--param`.
    pub params: &'static [(&'static str, f64)],
}

/// The robot's parameters, named as in `RobotParams` (`L` is the look-ahead distance).
const ROBOT_PARAMS: &[(&str, f64)] = &[
    ("b", 0.75),
    ("d", 0.3),
    ("r", 0.15),
    ("m_c", 30.0),
    ("m_w", 1.0),
    ("i_c", 15.625),
    ("i_w", 0.005),
    ("i_m", 0.0025),
    ("L", 0.5),
];

/// Every built-in model, in the order `lieflow models` lists them.
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "robot_reduced_center",
        summary: "Yun-Yamamoto robot after computed torque, system (30); output P0 (31)",
        params: ROBOT_PARAMS,
    },
    Builtin {
        name: "robot_reduced_look_ahead",
        summary: "Yun-Yamamoto robot after computed torque, system (30); output Pr (46)",
        params: ROBOT_PARAMS,
    },
    Builtin {
        name: "robot_dynamics_center",
        summary: "Yun-Yamamoto robot driven by wheel torques, system (28); output P0",
        params: ROBOT_PARAMS,
    },
    Builtin {
        name: "robot_dynamics_look_ahead",
        summary: "Yun-Yamamoto robot driven by wheel torques, system (28); output Pr",
        params: ROBOT_PARAMS,
    },
    Builtin {
        name: "unicycle",
        summary: "kinematic unicycle; drift-free, singular decoupling, one integrator fixes it",
        params: &[],
    },
    Builtin {
        name: "kinematic_car",
        summary: "kinematic car; needs two integrators on the speed",
        params: &[("wheelbase", 0.5)],
    },
    Builtin {
        name: "brockett",
        summary: "Brockett's nonholonomic integrator; accessible, not involutive",
        params: &[],
    },
    Builtin {
        name: "pvtol",
        summary: "PVTOL aircraft; epsilon = 0 needs two integrators, epsilon != 0 is non-minimum phase",
        params: &[("epsilon", 0.0)],
    },
    Builtin {
        name: "flexible_joint",
        summary: "flexible-joint robot; input-state linearizable, relative degree 4",
        params: &[("mgl", 1.2), ("I", 0.8), ("J", 0.4), ("k", 2.5)],
    },
    Builtin {
        name: "ball_beam",
        summary: "ball and beam; not input-state linearizable, ill-defined relative degree",
        params: &[("B", 0.7143), ("G", 9.81)],
    },
    Builtin {
        name: "non_minimum_phase",
        summary: "companion form of (s - 1)/(s^2 + s + 1); unstable zero dynamics",
        params: &[],
    },
    Builtin {
        name: "linear_controllable_chain",
        summary: "linear chain of integrators; controllability indices (2, 1)",
        params: &[],
    },
    Builtin {
        name: "linear_uncontrollable",
        summary: "linear system with an unreachable mode",
        params: &[],
    },
];

/// The built-in called `name`.
pub fn find(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}

/// A built-in model constructed, one variant per Rust type.
#[derive(Debug, Clone)]
pub enum BuiltinSystem {
    /// `robot_reduced_*`.
    Robot(ReducedRobot),
    /// `robot_dynamics_*`.
    RobotDynamics(RobotDynamics),
    /// `unicycle`.
    Unicycle(Unicycle),
    /// `kinematic_car`.
    Car(KinematicCar),
    /// `brockett`.
    Brockett(BrockettIntegrator),
    /// `pvtol`.
    Pvtol(Pvtol),
    /// `flexible_joint`.
    FlexibleJoint(FlexibleJoint),
    /// `ball_beam`.
    BallBeam(BallBeam),
    /// `non_minimum_phase`.
    NonMinimumPhase(NonMinimumPhase),
    /// `linear_*`.
    Linear(LinearSystem),
}

/// The parameter values: the defaults with the overrides applied.
pub fn values(
    builtin: &Builtin,
    overrides: &[(String, f64)],
) -> Result<Vec<(String, f64)>, CliError> {
    let mut values: Vec<(String, f64)> = builtin
        .params
        .iter()
        .map(|(k, v)| ((*k).to_string(), *v))
        .collect();
    for (name, value) in overrides {
        match values.iter_mut().find(|(k, _)| k == name) {
            Some(slot) => slot.1 = *value,
            None => {
                let known: Vec<&str> = builtin.params.iter().map(|(k, _)| *k).collect();
                return Err(CliError::Usage(format!(
                    "unknown parameter `{name}` for {}: its parameters are {}",
                    builtin.name,
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                )));
            }
        }
    }
    Ok(values)
}

fn get(values: &[(String, f64)], name: &str) -> f64 {
    values
        .iter()
        .find(|(k, _)| k == name)
        .map_or(f64::NAN, |(_, v)| *v)
}

fn robot_params(values: &[(String, f64)]) -> RobotParams {
    RobotParams {
        b: get(values, "b"),
        d: get(values, "d"),
        r: get(values, "r"),
        m_c: get(values, "m_c"),
        m_w: get(values, "m_w"),
        i_c: get(values, "i_c"),
        i_w: get(values, "i_w"),
        i_m: get(values, "i_m"),
        look_ahead: get(values, "L"),
    }
}

/// Builds the built-in `builtin` with parameter values `values` (from [`values`]).
pub fn build(builtin: &Builtin, values: &[(String, f64)]) -> Result<BuiltinSystem, CliError> {
    let v = |name| get(values, name);
    let system = match builtin.name {
        "robot_reduced_center" => {
            ReducedRobot::new(robot_params(values), RobotOutput::Center).map(BuiltinSystem::Robot)
        }
        "robot_reduced_look_ahead" => {
            ReducedRobot::new(robot_params(values), RobotOutput::LookAhead)
                .map(BuiltinSystem::Robot)
        }
        "robot_dynamics_center" => RobotDynamics::new(robot_params(values), RobotOutput::Center)
            .map(BuiltinSystem::RobotDynamics),
        "robot_dynamics_look_ahead" => {
            RobotDynamics::new(robot_params(values), RobotOutput::LookAhead)
                .map(BuiltinSystem::RobotDynamics)
        }
        "unicycle" => Unicycle::new().map(BuiltinSystem::Unicycle),
        "kinematic_car" => KinematicCar::new(v("wheelbase")).map(BuiltinSystem::Car),
        "brockett" => BrockettIntegrator::new().map(BuiltinSystem::Brockett),
        "pvtol" => Pvtol::new(v("epsilon")).map(BuiltinSystem::Pvtol),
        "flexible_joint" => {
            FlexibleJoint::new(v("mgl"), v("I"), v("J"), v("k")).map(BuiltinSystem::FlexibleJoint)
        }
        "ball_beam" => BallBeam::new(v("B"), v("G")).map(BuiltinSystem::BallBeam),
        "non_minimum_phase" => NonMinimumPhase::new().map(BuiltinSystem::NonMinimumPhase),
        "linear_controllable_chain" => {
            LinearSystem::controllable_chain().map(BuiltinSystem::Linear)
        }
        "linear_uncontrollable" => LinearSystem::uncontrollable().map(BuiltinSystem::Linear),
        other => return Err(CliError::Usage(format!("no built-in model `{other}`"))),
    };
    system.map_err(|e| CliError::Model(format!("{}: {e}", builtin.name)))
}

/// Forwards every method of `ControlAffine` to the variant's system.
macro_rules! each_variant {
    ($self:ident, $sys:ident => $body:expr) => {
        match $self {
            BuiltinSystem::Robot($sys) => $body,
            BuiltinSystem::RobotDynamics($sys) => $body,
            BuiltinSystem::Unicycle($sys) => $body,
            BuiltinSystem::Car($sys) => $body,
            BuiltinSystem::Brockett($sys) => $body,
            BuiltinSystem::Pvtol($sys) => $body,
            BuiltinSystem::FlexibleJoint($sys) => $body,
            BuiltinSystem::BallBeam($sys) => $body,
            BuiltinSystem::NonMinimumPhase($sys) => $body,
            BuiltinSystem::Linear($sys) => $body,
        }
    };
}

/// One enum, one monomorphization of the engine and the analyses for every built-in.
impl ControlAffine for BuiltinSystem {
    fn signature(&self) -> &Signature {
        each_variant!(self, s => s.signature())
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        each_variant!(self, s => s.drift(x, f))
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        each_variant!(self, s => s.input_fields(x, g))
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        each_variant!(self, s => s.output(x, y))
    }
    fn input_field<S: Scalar>(&self, j: usize, x: &[S], gj: &mut [S]) {
        each_variant!(self, s => s.input_field(j, x, gj))
    }
}

/// Strings of a list of names.
fn owned(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| (*s).to_string()).collect()
}

fn exprs(items: &[&str]) -> Vec<String> {
    owned(items)
}

/// The model file of a built-in, with the parameter values `values`, written from its
/// documented equations (every built-in has a closed form). The states, inputs, outputs and
/// domain are taken from the built system so that the file describes the same system.
pub fn export(builtin: &Builtin, values: &[(String, f64)]) -> Result<ModelFile, CliError> {
    let system = build(builtin, values)?;
    let s = system.signature();
    let domain = s
        .domain()
        .lo()
        .iter()
        .zip(s.domain().hi())
        .map(|(l, h)| (*l, *h))
        .collect();
    let mut file = ModelFile {
        name: s.name().to_string(),
        description: String::new(),
        states: s.states().to_vec(),
        inputs: s.inputs().to_vec(),
        outputs: s.outputs().to_vec(),
        params: values.to_vec(),
        domain,
        ..ModelFile::default()
    };
    let zeros = |n: usize| vec!["0".to_string(); n];
    let unit = |n: usize, i: usize| {
        let mut v = zeros(n);
        v[i] = "1".to_string();
        v
    };
    match builtin.name {
        "robot_reduced_center" | "robot_reduced_look_ahead" => {
            file.description = format!(
                "{}: the Yun-Yamamoto robot after the computed-torque feedback (29), system (30).",
                builtin.name
            );
            file.params
                .retain(|(k, _)| ["b", "r", "L"].contains(&k.as_str()));
            file.defs = robot_kinematic_defs();
            file.f = exprs(&[
                "cb*cos(phi)*(eta1 + eta2)",
                "cb*sin(phi)*(eta1 + eta2)",
                "eta1",
                "eta2",
                "0",
                "0",
            ]);
            file.g = vec![unit(6, 4), unit(6, 5)];
            file.h = robot_output(builtin.name.ends_with("look_ahead"));
            if !builtin.name.ends_with("look_ahead") {
                file.params.retain(|(k, _)| k != "L");
            }
        }
        "robot_dynamics_center" | "robot_dynamics_look_ahead" => {
            file.description = format!(
                "{}: the Yun-Yamamoto robot driven by its wheel torques, system (28), from the \
                 matrices S, M, V of sections 2.2-2.3 (M with the factor c of the erratum).",
                builtin.name
            );
            if !builtin.name.ends_with("look_ahead") {
                file.params.retain(|(k, _)| k != "L");
            }
            file.defs = robot_dynamics_defs();
            file.f = exprs(&[
                "s11*eta1 + s12*eta2",
                "s21*eta1 + s22*eta2",
                "eta1",
                "eta2",
                "-(k_inv11*rhs1 + k_inv12*rhs2)",
                "-(k_inv21*rhs1 + k_inv22*rhs2)",
            ]);
            file.g = vec![
                exprs(&["0", "0", "0", "0", "k_inv11", "k_inv21"]),
                exprs(&["0", "0", "0", "0", "k_inv12", "k_inv22"]),
            ];
            file.h = robot_output(builtin.name.ends_with("look_ahead"));
        }
        "unicycle" => {
            file.description =
                "unicycle: x' = v cos(theta), y' = v sin(theta), theta' = omega.".into();
            file.f = zeros(3);
            file.g = vec![exprs(&["cos(theta)", "sin(theta)", "0"]), unit(3, 2)];
            file.h = exprs(&["x", "y"]);
        }
        "kinematic_car" => {
            file.description =
                "kinematic_car: rear-axle midpoint (x, y), heading theta, steering angle phi."
                    .into();
            file.f = zeros(4);
            file.g = vec![
                exprs(&["cos(theta)", "sin(theta)", "tan(phi)/wheelbase", "0"]),
                unit(4, 3),
            ];
            file.h = exprs(&["x", "y"]);
        }
        "brockett" => {
            file.description =
                "brockett: the nonholonomic integrator x' = u1, y' = u2, z' = x u2 - y u1.".into();
            file.f = zeros(3);
            file.g = vec![exprs(&["1", "0", "-y"]), exprs(&["0", "1", "x"])];
            file.h = exprs(&["x", "y"]);
        }
        "pvtol" => {
            file.description =
                "pvtol: the planar vertical take-off and landing aircraft, gravity 1.".into();
            file.f = exprs(&["xdot", "0", "ydot", "-1", "thetadot", "0"]);
            file.g = vec![
                exprs(&["0", "-sin(theta)", "0", "cos(theta)", "0", "0"]),
                exprs(&[
                    "0",
                    "epsilon*cos(theta)",
                    "0",
                    "epsilon*sin(theta)",
                    "0",
                    "1",
                ]),
            ];
            file.h = exprs(&["x", "y"]);
        }
        "flexible_joint" => {
            file.description =
                "flexible_joint: a link driven through a torsional spring by a motor.".into();
            file.f = exprs(&[
                "q1dot",
                "-(mgl/I)*sin(q1) - (k/I)*(q1 - q2)",
                "q2dot",
                "(k/J)*(q1 - q2)",
            ]);
            file.g = vec![exprs(&["0", "0", "0", "1/J"])];
            file.h = exprs(&["q1"]);
        }
        "ball_beam" => {
            file.description =
                "ball_beam: a ball on a beam whose angular acceleration is the input.".into();
            file.f = exprs(&["rdot", "B*(r*thetadot^2 - G*sin(theta))", "thetadot", "0"]);
            file.g = vec![unit(4, 3)];
            file.h = exprs(&["r"]);
        }
        "non_minimum_phase" => {
            file.description = "non_minimum_phase: companion form of (s - 1)/(s^2 + s + 1).".into();
            file.f = exprs(&["x2", "-x1 - x2"]);
            file.g = vec![exprs(&["0", "1"])];
            file.h = exprs(&["x2 - x1"]);
        }
        "linear_controllable_chain" | "linear_uncontrollable" => {
            let BuiltinSystem::Linear(linear) = &system else {
                return Err(CliError::Usage(format!("{} is not linear", builtin.name)));
            };
            file.description = format!("{}: x' = A x + B u, y = C x.", builtin.name);
            linear_file(&mut file, linear);
        }
        other => return Err(CliError::Usage(format!("no built-in model `{other}`"))),
    }
    Ok(file)
}

/// c = r/(2b), cb = r/2 and the heading φ = c (θ₁ − θ₂).
fn robot_kinematic_defs() -> Vec<(String, String)> {
    [
        ("c", "r/(2*b)"),
        ("cb", "r/2"),
        ("phi", "c*(theta1 - theta2)"),
    ]
    .iter()
    .map(|(k, v)| ((*k).to_string(), (*v).to_string()))
    .collect()
}

/// y = P0 = (x1, x2) or y = Pr = (x1 + L cos φ, x2 + L sin φ).
fn robot_output(look_ahead: bool) -> Vec<String> {
    if look_ahead {
        exprs(&["x1 + L*cos(phi)", "x2 + L*sin(phi)"])
    } else {
        exprs(&["x1", "x2"])
    }
}

/// The matrices of system (28), entry by entry: S, M, SᵀMS and its inverse, Ṡη, V and
/// SᵀMṠη + SᵀV.
fn robot_dynamics_defs() -> Vec<(String, String)> {
    let mut defs: Vec<(String, String)> = robot_kinematic_defs();
    let mut push = |k: &str, v: String| defs.push((k.to_string(), v));
    push("mass", "m_c + 2*m_w".into());
    push("inertia", "i_c + 2*m_w*b^2 + 2*i_m".into());
    push("a", "m_c*d*c".into());
    push("cphi", "cos(phi)".into());
    push("sphi", "sin(phi)".into());
    push("phidot", "c*(eta1 - eta2)".into());
    // S (4 x 2).
    let s = [
        ["cb*cphi", "cb*cphi"],
        ["cb*sphi", "cb*sphi"],
        ["1", "0"],
        ["0", "1"],
    ];
    for (k, row) in s.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            push(&format!("s{}{}", k + 1, j + 1), (*e).to_string());
        }
    }
    // M (4 x 4), symmetric.
    let m = [
        ["mass", "0", "-a*sphi", "a*sphi"],
        ["0", "mass", "a*cphi", "-a*cphi"],
        ["-a*sphi", "a*cphi", "inertia*c^2 + i_w", "-inertia*c^2"],
        ["a*sphi", "-a*cphi", "-inertia*c^2", "inertia*c^2 + i_w"],
    ];
    for (k, row) in m.iter().enumerate() {
        for (l, e) in row.iter().enumerate() {
            push(&format!("m{}{}", k + 1, l + 1), (*e).to_string());
        }
    }
    // MS (4 x 2), then K = SᵀMS (2 x 2).
    for k in 1..=4 {
        for j in 1..=2 {
            let terms: Vec<String> = (1..=4).map(|l| format!("m{k}{l}*s{l}{j}")).collect();
            push(&format!("ms{k}{j}"), terms.join(" + "));
        }
    }
    for i in 1..=2 {
        for j in 1..=2 {
            let terms: Vec<String> = (1..=4).map(|k| format!("s{k}{i}*ms{k}{j}")).collect();
            push(&format!("k{i}{j}"), terms.join(" + "));
        }
    }
    push("det_k", "k11*k22 - k12*k21".into());
    push("k_inv11", "k22/det_k".into());
    push("k_inv12", "-k12/det_k".into());
    push("k_inv21", "-k21/det_k".into());
    push("k_inv22", "k11/det_k".into());
    // Ṡη: only the first two rows of Ṡ are non-zero.
    push("sdot_eta1", "-sphi*phidot*cb*(eta1 + eta2)".into());
    push("sdot_eta2", "cphi*phidot*cb*(eta1 + eta2)".into());
    // M Ṡη + V, with V = (−m_c d φ̇² cos φ, −m_c d φ̇² sin φ, 0, 0).
    let v = ["-m_c*d*phidot^2*cphi", "-m_c*d*phidot^2*sphi", "0", "0"];
    for (k, vk) in v.iter().enumerate() {
        let k = k + 1;
        push(
            &format!("w{k}"),
            format!("m{k}1*sdot_eta1 + m{k}2*sdot_eta2 + {vk}"),
        );
    }
    // rhs = Sᵀ (M Ṡη + V).
    for i in 1..=2 {
        let terms: Vec<String> = (1..=4).map(|k| format!("s{k}{i}*w{k}")).collect();
        push(&format!("rhs{i}"), terms.join(" + "));
    }
    defs
}

/// The number as an expression (negative numbers in parentheses, never `- -`).
fn literal(x: f64) -> String {
    if x < 0.0 {
        format!("({x:?})")
    } else {
        format!("{x:?}")
    }
}

/// f = A x, g = columns of B, h = C x, written out entry by entry (zeros skipped).
fn linear_file(file: &mut ModelFile, linear: &LinearSystem) {
    let (n, m) = (file.states.len(), file.inputs.len());
    let p = file.outputs.len();
    let row = |matrix: &[f64], cols: usize, i: usize, names: &[String]| -> String {
        let terms: Vec<String> = (0..cols)
            .filter(|&l| matrix[i * cols + l] != 0.0)
            .map(|l| format!("{}*{}", literal(matrix[i * cols + l]), names[l]))
            .collect();
        if terms.is_empty() {
            "0".to_string()
        } else {
            terms.join(" + ")
        }
    };
    file.f = (0..n)
        .map(|i| row(linear.a(), n, i, &file.states))
        .collect();
    file.g = (0..m)
        .map(|j| (0..n).map(|i| literal(linear.b()[i * m + j])).collect())
        .collect();
    file.h = (0..p)
        .map(|i| row(linear.c(), n, i, &file.states))
        .collect();
}
