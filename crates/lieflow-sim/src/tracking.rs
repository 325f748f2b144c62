//! The closed loop of a plant, its decoupling feedback (static, or the static feedback of a
//! dynamically extended plant) and the linear outer loop that tracks a reference.

use lieflow_analysis::{DynamicExtension, StaticDecoupling};
use lieflow_core::taylor::lie_series;
use lieflow_core::{ControlAffine, Drift, Output, Scalar, System};

use crate::reference::{MAX_REFERENCE_ORDER, reference_derivatives};
use crate::{Dynamics, Reference, Result, SimError, Singularity, gains_from_poles};

/// Output tracking by input-output linearization: the plant ẋ = f(x) + g(x) u, y = h(x) with
/// relative degrees r and decoupling matrix A(x), under
///
/// ```text
/// u = α(x) + β(x) v,   α = −A⁻¹ b,   β = A⁻¹          (so that yᵢ^(rᵢ) = vᵢ),
/// vᵢ = y_d,i^(rᵢ) + Σ_{k<rᵢ} k_{i,k} (y_d,i^(k) − L_f^k hᵢ(x)),
/// ```
///
/// where L_f^k hᵢ = yᵢ^(k) for k < rᵢ and the gains k_{i,k} are the coefficients of
/// Πⱼ (s − p_{i,j}) (see [`gains_from_poles`]): the error eᵢ = y_d,i − yᵢ obeys
/// eᵢ^(rᵢ) + Σ_k k_{i,k} eᵢ^(k) = 0. The feedback is lieflow-analysis's
/// [`StaticDecoupling`]; for a dynamically extended plant (state (x, ξ), see
/// [`Tracking::with_compensator`]) it is the paper's compensator (34)–(35) followed by the
/// same outer loop. Where A(x) has no inverse the closed loop reports a [`Singularity`].
///
/// Recorded observables, per output `name`: `y:name`, `yd:name`, `e:name` (= y_d − y), then
/// `v1…vp`, then the plant's inputs `u:name`.
#[derive(Debug, Clone)]
pub struct Tracking<'a, P, R> {
    plant: &'a P,
    law: StaticDecoupling<'a, P>,
    reference: R,
    gains: Vec<Vec<f64>>,
    degrees: Vec<usize>,
}

impl<'a, P: ControlAffine, R: Reference> Tracking<'a, P, R> {
    /// The tracking loop of `plant` with relative degrees `degrees`, the reference
    /// (p components) and rᵢ poles per output.
    pub fn new(plant: &'a P, degrees: &[usize], reference: R, poles: &[Vec<f64>]) -> Result<Self> {
        let law = StaticDecoupling::new(plant, degrees)?;
        let p = plant.signature().p();
        if reference.dim() != p {
            return Err(SimError::DimensionMismatch {
                what: "reference components (one per output)",
                expected: p,
                found: reference.dim(),
            });
        }
        if poles.len() != p {
            return Err(SimError::DimensionMismatch {
                what: "pole lists (one per output)",
                expected: p,
                found: poles.len(),
            });
        }
        let mut gains = Vec::with_capacity(p);
        for (list, &r) in poles.iter().zip(degrees) {
            if list.len() != r {
                return Err(SimError::DimensionMismatch {
                    what: "poles of an output (one per order of its relative degree)",
                    expected: r,
                    found: list.len(),
                });
            }
            if r > MAX_REFERENCE_ORDER {
                return Err(SimError::ReferenceOrder {
                    order: r,
                    max: MAX_REFERENCE_ORDER,
                });
            }
            gains.push(gains_from_poles(list)?);
        }
        Ok(Self {
            plant,
            law,
            reference,
            gains,
            degrees: degrees.to_vec(),
        })
    }

    /// The relative degrees.
    pub fn relative_degree(&self) -> &[usize] {
        &self.degrees
    }

    /// The gains k_{i,0} … k_{i,rᵢ−1} of each output.
    pub fn gains(&self) -> &[Vec<f64>] {
        &self.gains
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        self.plant
    }

    /// The reference.
    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// (yᵢ^(k) for k < rᵢ as `[k][i]`, y_d^(k) for k ≤ r_max as `[k][i]`, v, u) at (t, x).
    #[expect(clippy::type_complexity, reason = "four named vectors, private")]
    fn signals<S: Scalar>(
        &self,
        t: S,
        x: &[S],
    ) -> std::result::Result<(Vec<S>, Vec<S>, Vec<S>, Vec<S>), Singularity> {
        let s = self.plant.signature();
        let (m, p) = (s.m(), s.p());
        let r_max = self.degrees.iter().copied().max().unwrap_or(1);
        let (alpha, beta) = self
            .law
            .feedback(x)
            .ok_or_else(|| Singularity::new("the decoupling matrix A(x) has no inverse"))?;
        let series = lie_series(&Drift(self.plant), &Output(self.plant), x, r_max - 1);
        let yd = reference_derivatives(&self.reference, t, r_max);
        let v: Vec<S> = (0..p)
            .map(|i| {
                let r = self.degrees[i];
                (0..r).fold(yd[r * p + i], |acc, k| {
                    acc + (yd[k * p + i] - series[k * p + i]) * self.gains[i][k]
                })
            })
            .collect();
        let u: Vec<S> = (0..m)
            .map(|j| (0..m).fold(alpha[j], |acc, k| acc + beta[k * m + j] * v[k]))
            .collect();
        Ok((series, yd, v, u))
    }
}

impl<'a, R: Reference> Tracking<'a, System, R> {
    /// The tracking loop of a dynamic compensator found by
    /// [`dynamic_extension`](lieflow_analysis::dynamic_extension): the extended plant (x, ξ)
    /// under its decoupling feedback, yᵢ^(rᵢ) = vᵢ with the extended relative degrees. An
    /// error when the algorithm did not decouple the system.
    pub fn with_compensator(
        extension: &'a DynamicExtension,
        reference: R,
        poles: &[Vec<f64>],
    ) -> Result<Self> {
        extension.closed_loop()?;
        Self::new(
            &extension.extended,
            &extension.report.relative_degree,
            reference,
            poles,
        )
    }
}

impl<P: ControlAffine, R: Reference> Dynamics for Tracking<'_, P, R> {
    fn dim(&self) -> usize {
        self.plant.signature().n()
    }

    fn state_names(&self) -> Vec<String> {
        self.plant.signature().states().to_vec()
    }

    fn rate<S: Scalar>(&self, t: S, x: &[S], dx: &mut [S]) -> std::result::Result<(), Singularity> {
        let s = self.plant.signature();
        let (n, m) = (s.n(), s.m());
        let (_, _, _, u) = self.signals(t, x)?;
        let mut g = vec![S::zero(); n * m];
        self.plant.drift(x, dx);
        self.plant.input_fields(x, &mut g);
        for (j, &uj) in u.iter().enumerate() {
            for (dxi, &gij) in dx.iter_mut().zip(&g[j * n..(j + 1) * n]) {
                *dxi += gij * uj;
            }
        }
        Ok(())
    }

    fn observable_names(&self) -> Vec<String> {
        let s = self.plant.signature();
        let mut names = Vec::new();
        for prefix in ["y", "yd", "e"] {
            names.extend(s.outputs().iter().map(|o| format!("{prefix}:{o}")));
        }
        names.extend((1..=s.p()).map(|i| format!("v{i}")));
        names.extend(s.inputs().iter().map(|u| format!("u:{u}")));
        names
    }

    fn observe(&self, t: f64, x: &[f64], out: &mut [f64]) -> std::result::Result<(), Singularity> {
        let p = self.plant.signature().p();
        let (series, yd, v, u) = self.signals(t, x)?;
        let values = series[..p]
            .iter()
            .chain(&yd[..p])
            .copied()
            .chain((0..p).map(|i| yd[i] - series[i]))
            .chain(v)
            .chain(u);
        for (o, value) in out.iter_mut().zip(values) {
            *o = value;
        }
        Ok(())
    }
}
