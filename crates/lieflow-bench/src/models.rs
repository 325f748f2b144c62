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
    /// Model B, "dyn": the full dynamics (28), built literally from S, M, Ṡ, V.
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

/// S(q) of §4 (4 × 2).
fn s_matrix<S: Scalar>(cp: S, sp: S) -> [[S; 2]; 4] {
    let (o, z) = (S::one(), S::zero());
    let (a, b) = (cp * CB, sp * CB);
    [[a, a], [b, b], [o, z], [z, o]]
}

/// M(q) of §4 (4 × 4), with the c factor in the coupling terms.
fn m_matrix<S: Scalar>(cp: S, sp: S) -> [[S; 4]; 4] {
    let (asp, acp) = (sp * MCD_C, cp * MCD_C);
    let (m, z) = (S::from(MASS), S::zero());
    let (diag, off) = (S::from(IC2 + I_W), S::from(-IC2));
    [
        [m, z, -asp, asp],
        [z, m, acp, -acp],
        [-asp, acp, diag, off],
        [asp, -acp, off, diag],
    ]
}

/// Sᵀ v.
fn s_transpose_times<S: Scalar>(s: &[[S; 2]; 4], v: &[S; 4]) -> [S; 2] {
    std::array::from_fn(|i| {
        let mut acc = S::zero();
        for k in 0..4 {
            acc += s[k][i] * v[k];
        }
        acc
    })
}

/// M v.
fn m_times<S: Scalar>(m: &[[S; 4]; 4], v: &[S; 4]) -> [S; 4] {
    std::array::from_fn(|k| {
        let mut acc = S::zero();
        for l in 0..4 {
            acc += m[k][l] * v[l];
        }
        acc
    })
}

/// (SᵀMS)⁻¹ = [[SMS22, −SMS12], [−SMS21, SMS11]] / det, from S and M as evaluated.
fn minv<S: Scalar>(s: &[[S; 2]; 4], m: &[[S; 4]; 4]) -> [[S; 2]; 2] {
    let columns: [[S; 4]; 2] =
        std::array::from_fn(|j| m_times(m, &std::array::from_fn(|l| s[l][j])));
    let sms: [[S; 2]; 2] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let mut acc = S::zero();
            for k in 0..4 {
                acc += s[k][i] * columns[j][k];
            }
            acc
        })
    });
    let det = sms[0][0] * sms[1][1] - sms[0][1] * sms[1][0];
    [
        [sms[1][1] / det, -sms[0][1] / det],
        [-sms[1][0] / det, sms[0][0] / det],
    ]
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
                let eta = [x[4], x[5]];
                let s = s_matrix(cp, sp);
                let m = m_matrix(cp, sp);
                for (fi, row) in f[..4].iter_mut().zip(&s) {
                    *fi = row[0] * eta[0] + row[1] * eta[1];
                }
                let phi_dot = (eta[0] - eta[1]) * C;
                let (a, b) = (-sp * CB * phi_dot, cp * CB * phi_dot);
                let z = S::zero();
                let s_dot = [[a, a], [b, b], [z, z], [z, z]];
                let s_dot_eta: [S; 4] =
                    std::array::from_fn(|k| s_dot[k][0] * eta[0] + s_dot[k][1] * eta[1]);
                let mcd_phi_dot2 = phi_dot * phi_dot * MCD;
                let v = [-mcd_phi_dot2 * cp, -mcd_phi_dot2 * sp, z, z];
                let coriolis = s_transpose_times(&s, &m_times(&m, &s_dot_eta));
                let centripetal = s_transpose_times(&s, &v);
                let rhs = [coriolis[0] + centripetal[0], coriolis[1] + centripetal[1]];
                let minv = minv(&s, &m);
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
                let minv = minv(&s_matrix(cp, sp), &m_matrix(cp, sp));
                for j in 0..2 {
                    g[j * 6 + 4] = minv[0][j];
                    g[j * 6 + 5] = minv[1][j];
                }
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
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = x[(i + 1) % n].sin() * x[(i + n - 1) % n] + x[i].cos();
        }
    }

    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.fill(S::zero());
        if let Some(last) = g.last_mut() {
            *last = S::one();
        }
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        // 0 + x1 = x1 exactly, so this is x1 + x2 + … + xn, left to right.
        y[0] = x.iter().fold(S::zero(), |sum, &xi| sum + xi);
    }
}
