//! Entries whose terms cancel identically are zero, however the cancellation happens, in any
//! units: random polynomial systems built so that L_g L_f h ≡ 0 only by the cancellation of
//! two terms of L_f h (the pattern of issue 29's `cancel` model), whose relative degree is 3
//! by construction.
//!
//! The systems (states x₁, x₂, x₃, one input on x₁):
//!
//! ```text
//! ẋ₁ = −x₁ + d·x₂ + u
//! ẋ₂ = κ − x₂ + c·β·x₃·w(x)
//! ẋ₃ = γ·x₂·x₃ − c·α·x₂·w(x)          w = x₁^e₁ x₂^e₂ x₃^e₃, e₁ ≥ 1
//! y  = α·x₂² + β·x₃²
//! ```
//!
//! L_g h = 0 (h does not read x₁). In L_f h = 2αx₂ẋ₂ + 2βx₃ẋ₃ the terms ±2cαβ·x₂x₃w cancel,
//! so L_f h = 2αx₂(κ − x₂) + 2βγ·x₂x₃² reads no x₁ and L_g L_f h ≡ 0, although both ẋ₂ and ẋ₃
//! read x₁. Then L_g L_f² h = c·∂₁w·[βx₃(2ακ − 4αx₂ + 2βγx₃²) − 4αβγ·x₂²x₃], not identically
//! zero: the relative degree is 3, and the decoupling matrix (one entry) has generic rank 1.

use lieflow_analysis::{AnalysisConfig, Result, decoupling};
use lieflow_core::{ControlAffine, Domain, Rescaled, Scalar, Signature, SplitMix64};

/// One system of the family, with its coefficients.
#[derive(Debug)]
struct Cancelling {
    signature: Signature,
    alpha: f64,
    beta: f64,
    c: f64,
    kappa: f64,
    gamma: f64,
    d: f64,
    w: [i32; 3],
}

impl Cancelling {
    fn random(rng: &mut SplitMix64) -> lieflow_core::Result<Self> {
        let mut coefficient = |lo: f64, hi: f64| lo + (hi - lo) * rng.next_unit();
        let (alpha, beta) = (coefficient(0.2, 3.0), coefficient(0.2, 3.0));
        let c = coefficient(0.5, 2.0)
            * if coefficient(0.0, 1.0) < 0.5 {
                -1.0
            } else {
                1.0
            };
        let (kappa, gamma, d) = (
            coefficient(-2.0, 2.0),
            coefficient(-1.0, 1.0),
            coefficient(-1.0, 1.0),
        );
        let w = [
            1 + (coefficient(0.0, 2.0) as i32).min(1),
            (coefficient(0.0, 2.0) as i32).min(1),
            (coefficient(0.0, 2.0) as i32).min(1),
        ];
        let signature = Signature::from_names(
            "cancelling".to_string(),
            vec!["x1".into(), "x2".into(), "x3".into()],
            vec!["u".into()],
            vec!["y".into()],
            Domain::new(vec![-1.0, 0.1, 0.2], vec![1.0, 3.0, 3.0])?,
        )?;
        Ok(Self {
            signature,
            alpha,
            beta,
            c,
            kappa,
            gamma,
            d,
            w,
        })
    }

    fn w<S: Scalar>(&self, x: &[S]) -> S {
        x[0].powi(self.w[0]) * x[1].powi(self.w[1]) * x[2].powi(self.w[2])
    }
}

impl ControlAffine for Cancelling {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let w = self.w(x);
        f[0] = -x[0] + x[1] * self.d;
        f[1] = -x[1] + self.kappa + x[2] * w * (self.c * self.beta);
        f[2] = x[1] * x[2] * self.gamma - x[1] * w * (self.c * self.alpha);
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g[0] = S::from(1.0);
        g[1] = S::from(0.0);
        g[2] = S::from(0.0);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[1] * x[1] * self.alpha + x[2] * x[2] * self.beta;
    }
}

/// The relative degree and the decoupling rank of `system`.
fn verdict(system: &impl ControlAffine, config: &AnalysisConfig) -> Result<(Vec<usize>, usize)> {
    let (degrees, report) = decoupling(system, config)?;
    let vector = degrees.vector.unwrap_or_default();
    Ok((vector, report.generic_rank))
}

#[test]
fn cancelling_terms_do_not_lower_the_relative_degree_in_any_units() -> Result<()> {
    let config = AnalysisConfig::default().with_samples(32)?;
    let mut rng = SplitMix64::new(0xca9c_e11e);
    for case in 0..24 {
        let system = Cancelling::random(&mut rng)?;
        assert_eq!(
            verdict(&system, &config)?,
            (vec![3], 1),
            "case {case}: {system:?}"
        );
        for (scales, time_unit) in [(vec![1e-3; 3], 1.0), (vec![1e3, 1e-3, 1e3], 1e-3)] {
            let rescaled = Rescaled::new(&system, &scales, time_unit)?;
            assert_eq!(
                verdict(&rescaled, &config)?,
                (vec![3], 1),
                "case {case} in units {scales:?}, time {time_unit}: {system:?}"
            );
        }
    }
    Ok(())
}

/// The `cancel` model of issue 29 (p = 1.3, q = 0.7: α = p, β = q, c = −1, κ = 1, γ = d = 0,
/// w = x₁) at its 64 samples of seed 7: relative degree 3 (L_g L_f² h = −4pq·x₂x₃, nonzero on
/// the box), defined at every sample, and a decoupling matrix of rank 1 — where the zero test
/// against the last product's terms answered 2, "not well defined at 48 samples" and rank 0.
#[test]
fn the_cancel_model_of_the_issue() -> Result<()> {
    let mut system = Cancelling::random(&mut SplitMix64::new(1))?;
    (system.alpha, system.beta, system.c) = (1.3, 0.7, -1.0);
    (system.kappa, system.gamma, system.d, system.w) = (1.0, 0.0, 0.0, [1, 0, 0]);
    let config = AnalysisConfig::default().with_samples(64)?.with_seed(7)?;
    let (degrees, report) = decoupling(&system, &config)?;
    assert_eq!(degrees.vector, Some(vec![3]));
    assert!(degrees.outputs[0].not_well_defined.is_empty());
    assert_eq!(report.generic_rank, 1);
    Ok(())
}
