//! The benchmark's models, exactly as `shared/bench/WORKLOADS.md` §2–§6 states them.
//!
//! The constants are the float64 literals of the table in §2 (c = 0.1, not `r / (2b)`
//! recomputed in float64), so these models differ from `lieflow_models::ReducedRobot` and
//! `lieflow_models::RobotDynamics` in the last bits of their parameters; the workloads are
//! defined on these.

use lieflow_core::{ControlAffine, Domain, Result, Scalar, Signature};

/// c = r/(2b) = 1/10.
const C: f64 = 0.1;
/// cb = r/2 = 3/40.
const CB: f64 = 0.075;
/// m = m_c + 2 m_w = 32.
const MASS: f64 = 32.0;
/// I c² = 3351/20000.
const IC2: f64 = 0.16755;
/// I_w = 1/200.
const I_W: f64 = 0.005;
/// m_c d c = 9/10 (the coupling of M, with the c factor).
const MCD_C: f64 = 0.9;
/// m_c d = 9 (the coefficient of V).
const MCD: f64 = 9.0;
/// L = 1/2, the look-ahead distance.
const LOOK_AHEAD: f64 = 0.5;

/// Which robot model (§3, §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotModel {
    /// Model A, "kin": system (30) after the computed-torque feedback (29).
    Kin,
    /// Model B, "dyn": the full dynamics (28), built from S, M, Ṡ, V at every point (the
    /// matrix products skip structurally zero entries, as §4 allows).
    Dyn,
}

impl RobotModel {
    /// Both models, in the order of the records.
    pub const ALL: [RobotModel; 2] = [RobotModel::Kin, RobotModel::Dyn];

    /// The selector used in the output files (`kin`, `dyn`).
    pub fn key(self) -> &'static str {
        match self {
            RobotModel::Kin => "kin",
            RobotModel::Dyn => "dyn",
        }
    }
}

/// Which output (§5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotOutput {
    /// h_center(x) = (x1, x2), equation (31).
    Center,
    /// h_look(x) = (x1 + L cos φ, x2 + L sin φ), equation (46).
    Look,
}

impl RobotOutput {
    /// Both outputs, in the order of the records.
    pub const ALL: [RobotOutput; 2] = [RobotOutput::Center, RobotOutput::Look];

    /// The selector used in the output files (`center`, `look`).
    pub fn key(self) -> &'static str {
        match self {
            RobotOutput::Center => "center",
            RobotOutput::Look => "look",
        }
    }
}

/// The robot of §3 or §4 with the output of §5, as a lieflow [`ControlAffine`] system.
#[derive(Debug, Clone)]
pub struct Robot {
    model: RobotModel,
    output: RobotOutput,
    signature: Signature,
}

/// φ = c (θ1 − θ2), evaluated as `c*(x[2]-x[3])`.
fn heading<S: Scalar>(x: &[S]) -> S {
    (x[2] - x[3]) * C
}

/// The entries of S(q) and M(q) of §4 that are not structurally constant:
/// S = [[a, a], [b, b], [1, 0], [0, 1]] with a = cb cos φ, b = cb sin φ, and the coupling
/// terms m_c d c sin φ, m_c d c cos φ of M.
struct Geometry<S> {
    a: S,
    b: S,
    asp: S,
    acp: S,
}

impl<S: Scalar> Geometry<S> {
    fn new(cp: S, sp: S) -> Self {
        Self {
            a: cp * CB,
            b: sp * CB,
            asp: sp * MCD_C,
            acp: cp * MCD_C,
        }
    }

    /// (SᵀMS)⁻¹ = [[SMS22, −SMS12], [−SMS21, SMS11]] / det, with SᵀMS formed from S and M as
    /// they stand — M = [[m, 0, −a sφ, a sφ], [0, m, a cφ, −a cφ], [−a sφ, a cφ, Ic2 + I_w,
    /// −Ic2], [a sφ, −a cφ, −Ic2, Ic2 + I_w]] — skipping only structural zeros and ones.
    fn minv(&self) -> [[S; 2]; 2] {
        let Self { a, b, asp, acp } = *self;
        let (diag, off) = (IC2 + I_W, -IC2);
        // Rows 2 and 3 of M S share −a sφ·a + a cφ·b (with opposite signs).
        let t = -asp * a + acp * b;
        // Column j of M S: M[:,0]·a + M[:,1]·b + M[:,2+j].
        let ms0 = [a * MASS - asp, b * MASS + acp, t + diag, -t + off];
        let ms1 = [a * MASS + asp, b * MASS - acp, t + off, -t + diag];
        // SMS[i][j] = a·(MS)[0][j] + b·(MS)[1][j] + (MS)[2+i][j].
        let top0 = a * ms0[0] + b * ms0[1];
        let top1 = a * ms1[0] + b * ms1[1];
        let sms = [
            [top0 + ms0[2], top1 + ms1[2]],
            [top0 + ms0[3], top1 + ms1[3]],
        ];
        let det = sms[0][0] * sms[1][1] - sms[0][1] * sms[1][0];
        [
            [sms[1][1] / det, -sms[0][1] / det],
            [-sms[1][0] / det, sms[0][0] / det],
        ]
    }
}

impl Robot {
    /// The model with the given output, on the sampling box of §7.
    pub fn new(model: RobotModel, output: RobotOutput) -> Result<Self> {
        let domain = Domain::new(
            vec![-1.0, -1.0, -10.0, -10.0, -2.0, -2.0],
            vec![1.0, 1.0, 10.0, 10.0, 2.0, 2.0],
        )?;
        let signature = Signature::new(
            format!("{}_{}", model.key(), output.key()),
            &["x1", "x2", "theta1", "theta2", "eta1", "eta2"],
            &["u1", "u2"],
            &["y1", "y2"],
            domain,
        )?;
        Ok(Self {
            model,
            output,
            signature,
        })
    }
}

impl ControlAffine for Robot {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let (sp, cp) = heading(x).sin_cos();
        match self.model {
            RobotModel::Kin => {
                let speed = x[4] + x[5];
                f[0] = (cp * CB) * speed;
                f[1] = (sp * CB) * speed;
                f[2] = x[4];
                f[3] = x[5];
                f[4] = S::zero();
                f[5] = S::zero();
            }
            RobotModel::Dyn => {
                let geo = Geometry::new(cp, sp);
                let (a, b) = (geo.a, geo.b);
                let (e1, e2) = (x[4], x[5]);
                let speed = e1 + e2;
                // q̇ = S η.
                f[0] = a * speed;
                f[1] = b * speed;
                f[2] = e1;
                f[3] = e2;
                // φ̇ = c (η1 − η2); Ṡ = [[−cb sφ φ̇, ·], [cb cφ φ̇, ·], 0, 0], so
                // Ṡ η = (−b φ̇ (η1 + η2), a φ̇ (η1 + η2), 0, 0).
                let phi_dot = (e1 - e2) * C;
                let w = phi_dot * speed;
                let sd = [-b * w, a * w];
                // M Ṡη = M[:,0]·sd0 + M[:,1]·sd1 = (m sd0, m sd1, u, −u).
                let u = -geo.asp * sd[0] + geo.acp * sd[1];
                // Sᵀ (M Ṡη) = (a m sd0 + b m sd1) + (u, −u).
                let top = a * (sd[0] * MASS) + b * (sd[1] * MASS);
                // V = (−m_c d φ̇² cφ, −m_c d φ̇² sφ, 0, 0); Sᵀ V = (a v0 + b v1)(1, 1).
                let mcd_phi_dot2 = phi_dot * phi_dot * MCD;
                let stv = a * (-mcd_phi_dot2 * cp) + b * (-mcd_phi_dot2 * sp);
                let rhs = [top + u + stv, top - u + stv];
                let minv = geo.minv();
                f[4] = -(minv[0][0] * rhs[0] + minv[0][1] * rhs[1]);
                f[5] = -(minv[1][0] * rhs[0] + minv[1][1] * rhs[1]);
            }
        }
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        g.fill(S::zero());
        match self.model {
            RobotModel::Kin => {
                g[4] = S::one();
                g[6 + 5] = S::one();
            }
            RobotModel::Dyn => {
                let (sp, cp) = heading(x).sin_cos();
                let minv = Geometry::new(cp, sp).minv();
                for j in 0..2 {
                    g[j * 6 + 4] = minv[0][j];
                    g[j * 6 + 5] = minv[1][j];
                }
            }
        }
    }

    fn input_field<S: Scalar>(&self, j: usize, x: &[S], gj: &mut [S]) {
        gj.fill(S::zero());
        match self.model {
            RobotModel::Kin => gj[4 + j] = S::one(),
            RobotModel::Dyn => {
                let (sp, cp) = heading(x).sin_cos();
                let minv = Geometry::new(cp, sp).minv();
                gj[4] = minv[0][j];
                gj[5] = minv[1][j];
            }
        }
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        match self.output {
            RobotOutput::Center => y.copy_from_slice(&x[..2]),
            RobotOutput::Look => {
                let (sp, cp) = heading(x).sin_cos();
                y[0] = x[0] + cp * LOOK_AHEAD;
                y[1] = x[1] + sp * LOOK_AHEAD;
            }
        }
    }
}

/// Model C of §6: f_i = sin(x_{i+1}) x_{i−1} + cos(x_i) (cyclic), g = e_n, h = Σ x_i.
#[derive(Debug, Clone)]
pub struct Family {
    signature: Signature,
}

impl Family {
    /// The member of dimension `n >= 1`, on the cube [−1, 1]ⁿ of §7.
    pub fn new(n: usize) -> Result<Self> {
        let signature = Signature::from_names(
            format!("family_{n}"),
            (1..=n).map(|i| format!("x{i}")).collect(),
            vec!["u".to_string()],
            vec!["y".to_string()],
            Domain::cube(n, 1.0)?,
        )?;
        Ok(Self { signature })
    }
}

impl ControlAffine for Family {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let n = x.len();
        // sin and cos of each state once: sin x_{i+1} serves f_i, cos x_{i+1} serves f_{i+1}
        // (`sin_cos` gives exactly `sin` and `cos`, on f64, duals and jets alike).
        let trig: Vec<(S, S)> = x.iter().map(|xi| xi.sin_cos()).collect();
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = trig[(i + 1) % n].0 * x[(i + n - 1) % n] + trig[i].1;
        }
    }

    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.fill(S::zero());
        if let Some(last) = g.last_mut() {
            *last = S::one();
        }
    }

    fn input_field<S: Scalar>(&self, _j: usize, x: &[S], gj: &mut [S]) {
        // m = 1: the only column is all of g.
        self.input_fields(x, gj);
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        // 0 + x1 = x1 exactly, so this is x1 + x2 + … + xn, left to right.
        y[0] = x.iter().fold(S::zero(), |sum, &xi| sum + xi);
    }
}

/// Model A ("kin") with the look-ahead output as a lieflow model file (lieflow-expr), with
/// the literals of §2, for the model-file target of issue 9 (W1 kin through the file's graph).
pub const KIN_LOOK_MODEL_FILE: &str = r#"
name = "kin_look"
states = ["x1", "x2", "theta1", "theta2", "eta1", "eta2"]
inputs = ["u1", "u2"]
outputs = ["y1", "y2"]
f = ["(cb*cos(phi))*(eta1 + eta2)", "(cb*sin(phi))*(eta1 + eta2)", "eta1", "eta2", "0", "0"]
g = [["0", "0", "0", "0", "1", "0"], ["0", "0", "0", "0", "0", "1"]]
h = ["x1 + L*cos(phi)", "x2 + L*sin(phi)"]

[params]
c = 0.1
cb = 0.075
L = 0.5

[defs]
phi = "c*(theta1 - theta2)"
"#;
