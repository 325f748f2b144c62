//! The same system in other units: a change of the units of the states and of time.

use crate::{ControlAffine, Domain, LieError, Result, Scalar, Signature};

/// A system in new units: states x′ = D x (D = diag(`state_scales`), e.g. 1000 to go from
/// metres to millimetres) and time t′ = t / τ (τ = `time_unit` in old units per new unit,
/// e.g. 1e-3 to go from seconds to milliseconds):
///
/// ```text
/// f′(x′) = τ D f(D⁻¹ x′),   g′(x′) = τ D g(D⁻¹ x′),   h′(x′) = h(D⁻¹ x′),
/// ```
///
/// with the sampling box mapped by D. Inputs and outputs keep their units. Every structural
/// answer (relative degrees, ranks, involutivity, accessibility) must be the same for the
/// rescaled system: the tests use this to check the numerics policy.
#[derive(Debug, Clone)]
pub struct Rescaled<'a, Sys> {
    system: &'a Sys,
    state_scales: Vec<f64>,
    time_unit: f64,
    signature: Signature,
}

impl<'a, Sys: ControlAffine> Rescaled<'a, Sys> {
    /// `system` in the new units; every scale finite and positive.
    pub fn new(system: &'a Sys, state_scales: &[f64], time_unit: f64) -> Result<Self> {
        let s = system.signature();
        if state_scales.len() != s.n() {
            return Err(LieError::DimensionMismatch {
                what: "state scales",
                expected: s.n(),
                found: state_scales.len(),
            });
        }
        for &v in state_scales.iter().chain([&time_unit]) {
            if !(v.is_finite() && v > 0.0) {
                return Err(LieError::InvalidScale {
                    what: "unit scale",
                    value: v,
                });
            }
        }
        let map = |corner: &[f64]| -> Vec<f64> {
            corner
                .iter()
                .zip(state_scales)
                .map(|(c, d)| c * d)
                .collect()
        };
        let domain = Domain::new(map(s.domain().lo()), map(s.domain().hi()))?;
        let signature = s
            .clone()
            .with_domain(format!("{}_rescaled", s.name()), domain)?;
        Ok(Self {
            system,
            state_scales: state_scales.to_vec(),
            time_unit,
            signature,
        })
    }

    /// The point in the original units, x = D⁻¹ x′.
    fn original<S: Scalar>(&self, x: &[S]) -> Vec<S> {
        x.iter()
            .zip(&self.state_scales)
            .map(|(&v, d)| v / *d)
            .collect()
    }
}

impl<Sys: ControlAffine> ControlAffine for Rescaled<'_, Sys> {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.system.drift(&self.original(x), f);
        for (fi, d) in f.iter_mut().zip(&self.state_scales) {
            *fi *= d * self.time_unit;
        }
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.system.input_fields(&self.original(x), g);
        let n = self.state_scales.len();
        for (k, gi) in g.iter_mut().enumerate() {
            *gi *= self.state_scales[k % n] * self.time_unit;
        }
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.system.output(&self.original(x), y);
    }
}
