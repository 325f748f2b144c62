//! Analyses on the runtime form have no cap on orders or state dimension: the relative degree
//! of a 48-state system is 48, against its closed form.

use lieflow_analysis::{AnalysisConfig, decoupling_matrix, relative_degree};
use lieflow_core::{ControlAffine, Domain, Scalar, Signature, System};

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// A strict-feedback chain: ẋᵢ = xᵢ₊₁ (1 + xᵢ²/4) for i < n, ẋₙ = u, y = x₁. Each L_f^k h
/// depends on x₁…x_{k+1} only, so L_g L_f^k h ≡ 0 for k < n − 1 and
/// L_g L_f^(n−1) h = Πᵢ₌₁ⁿ⁻¹ (1 + xᵢ²/4): the relative degree is n.
struct StrictFeedback(Signature);

impl StrictFeedback {
    fn new(n: usize) -> Result<Self> {
        let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        Ok(Self(Signature::from_names(
            format!("strict_feedback_{n}"),
            states.clone(),
            vec!["u".into()],
            vec![states[0].clone()],
            Domain::cube(n, 1.0)?,
        )?))
    }
}

impl ControlAffine for StrictFeedback {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let n = x.len();
        for i in 0..n - 1 {
            f[i] = x[i + 1] * (x[i] * x[i] * 0.25 + 1.0);
        }
        f[n - 1] = S::zero();
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        g.fill(S::zero());
        g[x.len() - 1] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
    }
}

#[test]
fn a_48_state_system_has_relative_degree_48() -> Result<()> {
    let n = 48;
    let system = System::record(StrictFeedback::new(n)?)?;
    let config = AnalysisConfig::default().with_samples(8)?;
    let report = relative_degree(&system, &config)?;
    assert_eq!(report.vector, Some(vec![n]), "{report}");
    assert!(report.outputs[0].not_well_defined.is_empty());
    let x: Vec<f64> = (0..n).map(|i| 0.9 * ((i as f64) * 0.7).sin()).collect();
    let at = decoupling_matrix(&system, &[n], &x)?;
    let closed_form: f64 = x[..n - 1].iter().map(|xi| 1.0 + xi * xi / 4.0).product();
    let error = (at.a[(0, 0)] - closed_form).abs() / closed_form;
    assert!(
        error < 1e-12,
        "L_g L_f^47 h = {} vs {closed_form}",
        at.a[(0, 0)]
    );
    Ok(())
}
