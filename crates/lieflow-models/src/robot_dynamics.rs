//! The full dynamics (28) of the Yun & Yamamoto (1992) mobile robot, before the
//! computed-torque feedback (29).

use lieflow_core::{ControlAffine, Result, Scalar, Signature};

use crate::robot::robot_signature;
use crate::{RobotOutput, RobotParams};

/// The robot driven by its wheel torques τ: system (28) of the paper, built literally from
/// the matrices of its sections 2.2 and 2.3,
///
/// ```text
/// x = (x₁, x₂, θ₁, θ₂, η₁, η₂),   φ = c (θ₁ − θ₂),   φ̇ = c (η₁ − η₂),   a = m_c d c,
/// m = m_c + 2 m_w,   I = I_c + 2 m_w b² + 2 I_m,
/// S = [[cb cos φ, cb cos φ], [cb sin φ, cb sin φ], [1, 0], [0, 1]],
/// M = [[ m,          0,         −a sin φ,    a sin φ  ],
///      [ 0,          m,          a cos φ,   −a cos φ  ],
///      [−a sin φ,    a cos φ,    I c² + I_w, −I c²     ],
///      [ a sin φ,   −a cos φ,   −I c²,       I c² + I_w]],
/// V = (−m_c d φ̇² cos φ, −m_c d φ̇² sin φ, 0, 0),   Ṡ = dS/dt along q̇ = S η,
/// f(x) = (S η, −(SᵀMS)⁻¹ (SᵀM Ṡ η + SᵀV)),   g(x) = (0, (SᵀMS)⁻¹),
/// ```
///
/// with the output chosen by [`RobotOutput`]. The model evaluates these matrix formulas at
/// every point (the 2 × 2 inverse by its adjugate), exactly as "Model B — dyn" of the lieflow
/// benchmark workloads (`shared/bench/WORKLOADS.md` §4).
///
/// Errata of the printed paper, corrected here:
/// - the printed M omits the factor c in its coupling entries (it prints m_c d sin φ, …;
///   so does the cross term of (15)). That cross term is m_c d φ̇ (ẋ₂ cos φ − ẋ₁ sin φ) with
///   φ̇ = c (θ̇₁ − θ̇₂) — equations (17)–(18), written in φ, carry it — so the coupling
///   entries of M = ∂²K/∂q̇² are ±a sin φ, ±a cos φ with a = m_c d c. V, written with φ̇, is
///   as printed (`tests/reference/derive_analysis.py` checks M and V against the kinetic
///   energy built from the positions of the mass centre and of the wheels);
/// - the printed f has (SᵀMS)⁻¹(SᵀMSṠη + SᵀV); the term is SᵀMṠη, as in (26) and (29).
///
/// Known answers (default [`RobotParams`]):
/// - SᵀMS is constant: [[m cb² + I c² + I_w, m cb² − I c²], [m cb² − I c², m cb² + I c² + I_w]]
///   = [[0.35255, 0.01245], [0.01245, 0.35255]], so g is constant,
///   (SᵀMS)⁻¹ = [[705100, −24900], [−24900, 705100]] / 248273;
/// - SᵀMṠη + SᵀV = 2 m_c d cb c² (η₁ − η₂) (η₂, −η₁), so
///   η̇₁ = −6723/4965460 η₁² − 27/730 η₁η₂ + 190377/4965460 η₂² and
///   η̇₂ = 190377/4965460 η₁² − 27/730 η₁η₂ − 6723/4965460 η₂²;
/// - not input-state linearizable (Corollary 1 of the paper);
/// - relative degrees (2, 2) for both outputs; the decoupling matrix is the one of the reduced
///   system (30) times (SᵀMS)⁻¹: singular for the centre point, of determinant
///   −2c²bL / det(SᵀMS) = −0.0075 / 0.1241365 ≈ −0.060417 for the look-ahead point.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDynamics {
    params: RobotParams,
    output: RobotOutput,
    signature: Signature,
}

/// Sᵀ M S for S (4 × 2) and M (4 × 4).
fn congruence<S: Scalar>(s: &[[S; 2]; 4], m: &[[S; 4]; 4]) -> [[S; 2]; 2] {
    let mut out = [[S::zero(); 2]; 2];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, entry) in row.iter_mut().enumerate() {
            for k in 0..4 {
                for l in 0..4 {
                    *entry += s[k][i] * m[k][l] * s[l][j];
                }
            }
        }
    }
    out
}

/// Sᵀ v for S (4 × 2).
fn transpose_times<S: Scalar>(s: &[[S; 2]; 4], v: &[S; 4]) -> [S; 2] {
    let mut out = [S::zero(); 2];
    for (i, entry) in out.iter_mut().enumerate() {
        for k in 0..4 {
            *entry += s[k][i] * v[k];
        }
    }
    out
}

impl RobotDynamics {
    /// The robot with the given parameters and output.
    pub fn new(params: RobotParams, output: RobotOutput) -> Result<Self> {
        let signature = robot_signature("robot_dynamics", &["tau1", "tau2"], output)?;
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

    /// S(q) of (22).
    fn s_matrix<S: Scalar>(&self, cos_phi: S, sin_phi: S) -> [[S; 2]; 4] {
        let cb = self.params.cb();
        let (o, z) = (S::one(), S::zero());
        [
            [cos_phi * cb, cos_phi * cb],
            [sin_phi * cb, sin_phi * cb],
            [o, z],
            [z, o],
        ]
    }

    /// M(q) of (21), with the factor c in the coupling terms.
    fn m_matrix<S: Scalar>(&self, cos_phi: S, sin_phi: S) -> [[S; 4]; 4] {
        let p = &self.params;
        let c = p.c();
        let mass = p.m_c + 2.0 * p.m_w;
        let inertia = p.i_c + 2.0 * p.m_w * p.b * p.b + 2.0 * p.i_m;
        let ic2 = inertia * c * c;
        let a = p.m_c * p.d * c;
        let (sa, ca) = (sin_phi * a, cos_phi * a);
        let (mass, z) = (S::from(mass), S::zero());
        let (diag, off) = (S::from(ic2 + p.i_w), S::from(-ic2));
        [
            [mass, z, -sa, sa],
            [z, mass, ca, -ca],
            [-sa, ca, diag, off],
            [sa, -ca, off, diag],
        ]
    }

    /// (SᵀMS)⁻¹ by the adjugate.
    fn reduced_inertia_inverse<S: Scalar>(&self, cos_phi: S, sin_phi: S) -> [[S; 2]; 2] {
        let s = self.s_matrix(cos_phi, sin_phi);
        let m = self.m_matrix(cos_phi, sin_phi);
        let k = congruence(&s, &m);
        let det = k[0][0] * k[1][1] - k[0][1] * k[1][0];
        [
            [k[1][1] / det, -k[0][1] / det],
            [-k[1][0] / det, k[0][0] / det],
        ]
    }
}

impl ControlAffine for RobotDynamics {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let p = &self.params;
        let c = p.c();
        let cb = p.cb();
        let (sin_phi, cos_phi) = ((x[2] - x[3]) * c).sin_cos();
        let eta = [x[4], x[5]];
        let phi_dot = (eta[0] - eta[1]) * c;
        let s = self.s_matrix(cos_phi, sin_phi);
        let m = self.m_matrix(cos_phi, sin_phi);
        // q̇ = S η.
        for (fi, row) in f[..4].iter_mut().zip(&s) {
            *fi = row[0] * eta[0] + row[1] * eta[1];
        }
        // Ṡ η, then M Ṡ η.
        let s_dot = [
            [-sin_phi * phi_dot * cb, -sin_phi * phi_dot * cb],
            [cos_phi * phi_dot * cb, cos_phi * phi_dot * cb],
            [S::zero(), S::zero()],
            [S::zero(), S::zero()],
        ];
        let s_dot_eta: [S; 4] =
            std::array::from_fn(|k| s_dot[k][0] * eta[0] + s_dot[k][1] * eta[1]);
        let m_s_dot_eta: [S; 4] = std::array::from_fn(|k| {
            let mut acc = S::zero();
            for l in 0..4 {
                acc += m[k][l] * s_dot_eta[l];
            }
            acc
        });
        let mcd_phi_dot2 = phi_dot * phi_dot * (p.m_c * p.d);
        let v = [
            -mcd_phi_dot2 * cos_phi,
            -mcd_phi_dot2 * sin_phi,
            S::zero(),
            S::zero(),
        ];
        let coriolis = transpose_times(&s, &m_s_dot_eta);
        let centripetal = transpose_times(&s, &v);
        let rhs = [coriolis[0] + centripetal[0], coriolis[1] + centripetal[1]];
        let minv = self.reduced_inertia_inverse(cos_phi, sin_phi);
        f[4] = -(minv[0][0] * rhs[0] + minv[0][1] * rhs[1]);
        f[5] = -(minv[1][0] * rhs[0] + minv[1][1] * rhs[1]);
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let (sin_phi, cos_phi) = ((x[2] - x[3]) * self.params.c()).sin_cos();
        let minv = self.reduced_inertia_inverse(cos_phi, sin_phi);
        g.fill(S::zero());
        for j in 0..2 {
            g[j * 6 + 4] = minv[0][j];
            g[j * 6 + 5] = minv[1][j];
        }
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.output.eval(&self.params, x, y);
    }
}
