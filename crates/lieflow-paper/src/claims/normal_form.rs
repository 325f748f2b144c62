//! Section 4.4: the normal form (50)–(53) and the zero dynamics (54).

use lieflow_analysis::{AnalysisConfig, InternalDynamics, NormalCoordinates, normal_form_report};
use lieflow_core::{ControlAffine, eval_at, jacobian};
use lieflow_models::{ReducedRobot, RobotOutput, RobotParams};

use crate::deviation::{AGREES, relative_deviation};
use crate::{Claim, Figure, Result, Verdict};

/// z = T(x) = (h₁, L_f h₁, h₂, L_f h₂, θ₁, θ₂) (50) for the look-ahead output: checks that
/// ∂T/∂x has rank 6 with det ∂T/∂x = 2c²bL (`tests/reference/derive_analysis.py`), that the
/// internal dynamics ż² = (θ̇₁, θ̇₂) under (47) equal the printed
/// w(z) = −1/(2c²bL) [[cb sin φ − cL cos φ, −cb cos φ − cL sin φ],
///                     [−cb sin φ − cL cos φ, cb cos φ − cL sin φ]] (z₂, z₄) (52),
/// and that the zero dynamics w(0, z²) vanish (54).
pub(crate) fn normal_form(params: &RobotParams, config: &AnalysisConfig) -> Result<Claim> {
    let robot = ReducedRobot::new(*params, RobotOutput::LookAhead)?;
    let coordinates = NormalCoordinates::new(&robot, &[2, 2], &[2, 3])?;
    let report = normal_form_report(&coordinates, config)?;
    let (c, cb, b, l) = (params.c(), params.cb(), params.b, params.look_ahead);
    let points = config.sampling().points(robot.signature().domain())?;
    let mut det_pairs = Vec::new();
    for x in &points {
        det_pairs.push((
            jacobian(&coordinates, x)?.determinant(),
            2.0 * c * c * b * l,
        ));
    }
    let internal = InternalDynamics::new(coordinates)?;
    let (mut w_pairs, mut zero_pairs) = (Vec::new(), Vec::new());
    for x in &points {
        let z = eval_at(internal.coordinates(), x)?;
        let rate = internal.at_state(x, &[0.0, 0.0])?;
        let (sin, cos) = (c * (z[4] - z[5])).sin_cos();
        let k = -1.0 / (2.0 * c * c * b * l);
        let w = [
            k * ((cb * sin - c * l * cos) * z[1] + (-cb * cos - c * l * sin) * z[3]),
            k * ((-cb * sin - c * l * cos) * z[1] + (cb * cos - c * l * sin) * z[3]),
        ];
        w_pairs.extend(rate.iter().copied().zip(w));
        let guess = [0.0, 0.0, x[2], x[3], 0.0, 0.0];
        let zero = internal.zero_dynamics(&[x[2], x[3]], &guess)?;
        // ż² = η at T⁻¹(0, z²), against the wheel speeds of the sampling box.
        zero_pairs.extend(zero.iter().map(|&r| (r / 2.0, 0.0)));
    }
    let det_gap = relative_deviation(det_pairs.iter().copied());
    let w_gap = relative_deviation(w_pairs);
    let zero_gap = relative_deviation(zero_pairs);
    let reproduced = report.jacobian_rank == 6
        && report.zero_dynamics_dim == 2
        && det_gap < AGREES
        && w_gap < AGREES
        && zero_gap < AGREES;
    Ok(Claim {
        id: "normal-form",
        section: "4.4",
        equations: "(50)–(54)",
        paper: "T(x) = (h₁, L_f h₁, h₂, L_f h₂, θ₁, θ₂) is a diffeomorphism; under (47) \
                ż¹ = Az¹ + Bu, ż² = w(z¹, z²) = Φ⁻¹(z₂, z₄); the zero dynamics ż² = 0 are \
                stable, not asymptotically",
        finding: format!(
            "rank ∂T/∂x = {} with det = 2c²bL at every sample; ż² equals the printed w(z); \
             the zero dynamics (dimension {}) vanish: the wheels stand still when P_r does",
            report.jacobian_rank, report.zero_dynamics_dim
        ),
        computed: vec![
            Figure::new("samples", points.len()),
            Figure::new("rank ∂T/∂x", report.jacobian_rank),
            Figure::new("det ∂T/∂x vs 2c²bL: relative deviation", det_gap),
            Figure::new("ż² vs printed w(z): relative deviation", w_gap),
            Figure::new("zero dynamics dimension", report.zero_dynamics_dim),
            Figure::new("max |w(0, z²)| / 2 rad/s", zero_gap),
        ],
        verdict: if reproduced {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        errata: vec![6],
    })
}
