//! Section 4.4: the internal motion when the look-ahead point moves straight backward or
//! forward, its straight-line solution (55)–(56) and the Lyapunov argument.

use lieflow_analysis::{AnalysisConfig, InternalDynamics, NormalCoordinates};
use lieflow_models::{ReducedRobot, RobotOutput, RobotParams};

use crate::deviation::{AGREES, relative_deviation};
use crate::{Claim, Figure, Result, Verdict};

/// The speed ε of the reference point (m/s). Not 1, so that the printed (55)–(56), which hold
/// only for ε ≡ 1, can be told apart from the correct −(ε/r) t.
pub const REFERENCE_SPEED: f64 = 0.5;

/// Headings φ (rad) at which the internal dynamics are evaluated, away from 0 and ±π.
const HEADINGS: [f64; 8] = [-2.8, -2.0, -1.2, -0.4, 0.3, 1.1, 1.9, 2.7];

/// Step of the central difference giving dφ̇/dφ at φ = 0.
const DIFFERENCE_STEP: f64 = 1e-4;

/// The internal dynamics with the reference point moving along X₁ at velocity (σε, 0)
/// (σ = −1 backward, +1 forward) and ÿ = 0: z = (y₁, σε, y₂, 0, θ₁, θ₂). With φ = c(θ₁ − θ₂),
/// (52) gives φ̇ = −σ (ε/L) sin φ, so V = 1 − cos φ has V̇ = −σ (ε/L) sin²φ, and the heading
/// solves tan(φ(t)/2) = tan(φ₀/2) e^(−σεt/L): it decays forward and grows backward (the robot
/// turns around). At φ = 0 both wheels turn at θ̇ = σ ε / r (55)–(56).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Motion {
    /// dφ̇/dφ at φ = 0, computed.
    rate: f64,
    /// φ̇ against −σ (ε/L) sin φ: relative deviation.
    heading_gap: f64,
    /// V̇ = sin φ · φ̇ against the printed ∓(ε/L) sin²φ: relative deviation.
    lyapunov_gap: f64,
    /// θ̇₁, θ̇₂ at φ = 0.
    wheel_rates: [f64; 2],
    /// Backward only: the printed ζ̇ of §4.4 against the computed one (relative deviation),
    /// and the corrected form's deviation.
    zeta_printed_gap: f64,
    zeta_corrected_gap: f64,
}

/// The wheel rates (θ̇₁, θ̇₂) at heading φ with the reference velocity (σε, 0).
fn wheel_rates(
    internal: &InternalDynamics,
    params: &RobotParams,
    sigma: f64,
    phi: f64,
) -> Result<Vec<f64>> {
    let (c, cb, l) = (params.c(), params.cb(), params.look_ahead);
    let (theta1, theta2) = (phi / (2.0 * c), -phi / (2.0 * c));
    let z = [0.0, sigma * REFERENCE_SPEED, 0.0, 0.0, theta1, theta2];
    // Newton's starting point: the axle centre L behind P_r, wheels at the speeds a straight
    // motion along the heading would have.
    let (sin, cos) = phi.sin_cos();
    let wheel = sigma * REFERENCE_SPEED * cos / (2.0 * cb);
    let guess = [-l * cos, -l * sin, theta1, theta2, wheel, wheel];
    let x = internal.state_of(&z, &guess)?;
    Ok(internal.at_state(&x, &[0.0, 0.0])?)
}

fn motion(internal: &InternalDynamics, params: &RobotParams, sigma: f64) -> Result<Motion> {
    let (c, cb, b, l, r) = (
        params.c(),
        params.cb(),
        params.b,
        params.look_ahead,
        params.r,
    );
    let eps = REFERENCE_SPEED;
    let (mut heading, mut lyapunov, mut printed, mut corrected) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for phi in HEADINGS {
        let rates = wheel_rates(internal, params, sigma, phi)?;
        let phi_dot = c * (rates[0] - rates[1]);
        heading.push((phi_dot, -sigma * eps / l * phi.sin()));
        lyapunov.push((phi.sin() * phi_dot, -sigma * eps / l * phi.sin().powi(2)));
        if sigma < 0.0 {
            // ζ = z² − z²* with ż²* = −(ε/r)(1, 1): ζ̇ = θ̇ + ε/r.
            let k = eps / (2.0 * c * c * b * l);
            let (sin, cos) = phi.sin_cos();
            let base = [cb * sin - c * l * cos, -cb * sin - c * l * cos];
            for (rate, base) in rates.iter().zip(base) {
                let zeta_dot = rate + eps / r;
                printed.push((zeta_dot, k * (base + 1.0 / r)));
                corrected.push((zeta_dot, k * (base + c * l)));
            }
        }
    }
    let plus = wheel_rates(internal, params, sigma, DIFFERENCE_STEP)?;
    let minus = wheel_rates(internal, params, sigma, -DIFFERENCE_STEP)?;
    let rate = c * ((plus[0] - plus[1]) - (minus[0] - minus[1])) / (2.0 * DIFFERENCE_STEP);
    let straight = wheel_rates(internal, params, sigma, 0.0)?;
    Ok(Motion {
        rate,
        heading_gap: relative_deviation(heading),
        lyapunov_gap: relative_deviation(lyapunov),
        wheel_rates: [straight[0], straight[1]],
        zeta_printed_gap: relative_deviation(printed),
        zeta_corrected_gap: relative_deviation(corrected),
    })
}

/// The evidence of erratum 4 (the printed ζ̇) and 5 (the printed (55)–(56)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct InternalMotionErrata {
    /// Printed ζ̇ against the computed one.
    pub zeta_printed_gap: f64,
    /// Corrected ζ̇ against the computed one.
    pub zeta_corrected_gap: f64,
    /// The computed θ̇ on the straight backward motion.
    pub wheel_rate: f64,
    /// The printed −1/r.
    pub printed_wheel_rate: f64,
}

/// The claim, and the figures of errata 4 and 5.
pub(crate) fn internal_motion(
    params: &RobotParams,
    _config: &AnalysisConfig,
) -> Result<(Claim, InternalMotionErrata)> {
    let robot = ReducedRobot::new(*params, RobotOutput::LookAhead)?;
    let internal = InternalDynamics::new(NormalCoordinates::new(&robot, &[2, 2], &[2, 3])?)?;
    let backward = motion(&internal, params, -1.0)?;
    let forward = motion(&internal, params, 1.0)?;
    let (eps, l, r) = (REFERENCE_SPEED, params.look_ahead, params.r);
    let straight_gap = relative_deviation(
        backward
            .wheel_rates
            .iter()
            .map(|&w| (w, -eps / r))
            .chain(forward.wheel_rates.iter().map(|&w| (w, eps / r))),
    );
    let rate_gap = relative_deviation([(backward.rate, eps / l), (forward.rate, -eps / l)]);
    // The wheel rates are Φ⁻¹ (z₂, z₄): their accuracy is the engine's times the condition
    // number of the printed Φ, whose singular values are √2 cb and √2 c|L|. The central
    // difference is exact to O(δ²) ≈ 1e-8 relative.
    let tolerance = AGREES * (params.b / l.abs()).max(l.abs() / params.b).max(1.0);
    let reproduced = backward.rate > 0.0
        && forward.rate < 0.0
        && rate_gap < 1e-6
        && backward.heading_gap < tolerance
        && forward.heading_gap < tolerance
        && backward.lyapunov_gap < tolerance
        && forward.lyapunov_gap < tolerance
        && straight_gap < tolerance
        && backward.zeta_corrected_gap < tolerance;
    let claim = Claim {
        id: "internal-motion",
        section: "4.4",
        equations: "(52), (55)–(56), Lyapunov V = 1 − cos φ",
        paper: "with P_r moving straight forward the internal motion is asymptotically stable, \
                moving backward it is unstable: V = 1 − cos φ has V̇ = −(ε/L) sin²φ forward and \
                +(ε/L) sin²φ backward; on the straight motion both wheels turn at −1/r (55)–(56)",
        finding: format!(
            "at ε = {eps} m/s the heading obeys φ̇ = ∓(ε/L) sin φ: dφ̇/dφ at φ = 0 is \
             {:+.6} 1/s forward (decays, time constant L/ε = {:.3} s) and {:+.6} 1/s backward \
             (grows: the robot turns around); tan(φ/2) = tan(φ₀/2) e^(∓εt/L); on the straight \
             motion the wheels turn at ∓ε/r = {:+.6} rad/s",
            forward.rate,
            l / eps,
            backward.rate,
            -eps / r
        ),
        computed: vec![
            Figure::new("ε (m/s)", eps),
            Figure::new("forward dφ̇/dφ at φ = 0 (1/s)", forward.rate),
            Figure::new("backward dφ̇/dφ at φ = 0 (1/s)", backward.rate),
            Figure::new("∓ε/L vs computed rates: relative deviation", rate_gap),
            Figure::new(
                "φ̇ vs ∓(ε/L) sin φ: relative deviation (forward, backward)",
                vec![forward.heading_gap, backward.heading_gap],
            ),
            Figure::new(
                "V̇ vs printed ∓(ε/L) sin²φ: relative deviation (forward, backward)",
                vec![forward.lyapunov_gap, backward.lyapunov_gap],
            ),
            Figure::new(
                "wheel rates on the straight backward motion (rad/s)",
                backward.wheel_rates.to_vec(),
            ),
            Figure::new("straight motion vs ∓ε/r: relative deviation", straight_gap),
        ],
        verdict: if reproduced {
            Verdict::ReproducedWithErrata
        } else {
            Verdict::NotReproduced
        },
        errata: vec![4, 5, 6],
    };
    let errata = InternalMotionErrata {
        zeta_printed_gap: backward.zeta_printed_gap,
        zeta_corrected_gap: backward.zeta_corrected_gap,
        wheel_rate: backward.wheel_rates[0],
        printed_wheel_rate: -1.0 / r,
    };
    Ok((claim, errata))
}
