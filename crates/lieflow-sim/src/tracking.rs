//! The closed loop of a plant, its decoupling feedback (static, or the static feedback of a
//! dynamically extended plant) and the linear outer loop that tracks a reference.

use lieflow_analysis::{DynamicExtension, StaticDecoupling};
use lieflow_core::graph::{Id, Program, jvp::lie_derivative};
use lieflow_core::{ControlAffine, LieError, Scalar, System};

use crate::reference::RecordedReference;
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
pub struct Tracking<R> {
    plant: System,
    program: Program,
    params: Vec<f64>,
    reference: R,
    /// The reference as a graph of t, for its derivatives.
    recorded: RecordedReference,
    gains: Vec<Vec<f64>>,
    degrees: Vec<usize>,
}

impl<R: Reference> Tracking<R> {
    /// The tracking loop of `plant` with relative degrees `degrees`, the reference
    /// (p components) and rᵢ poles per output.
    pub fn new(
        plant: &impl ControlAffine,
        degrees: &[usize],
        reference: R,
        poles: &[Vec<f64>],
    ) -> Result<Self> {
        let plant = System::of(plant)?.into_owned();
        let s = plant.signature();
        if !plant.holds_everywhere() {
            return Err(SimError::Branching {
                system: s.name().to_string(),
            });
        }
        let law = StaticDecoupling::new(&plant, degrees)?;
        let p = s.p();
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
            gains.push(gains_from_poles(list)?);
        }
        let program = closed_loop_program(&plant, &law, degrees, &gains)?;
        let recorded = RecordedReference::record(&reference)?;
        Ok(Self {
            recorded,
            params: law.system().params().to_vec(),
            plant,
            program,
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

    /// The plant's runtime form.
    pub fn plant(&self) -> &System {
        &self.plant
    }

    /// The reference.
    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// The closed loop's values at (t, x): ẋ (n), y (p), v (p), u (m), and the reference's
    /// derivatives y_d^(k) for k ≤ r_max as `[k·p + i]`.
    fn signals<S: Scalar>(
        &self,
        t: S,
        x: &[S],
    ) -> std::result::Result<(Vec<S>, Vec<S>), Singularity> {
        let s = self.plant.signature();
        let (n, m, p) = (s.n(), s.m(), s.p());
        let r_max = self.degrees.iter().copied().max().unwrap_or(1);
        let yd = self.recorded.derivatives(t, r_max);
        let inputs: Vec<S> = x.iter().chain(&yd).copied().collect();
        let values = self
            .program
            .eval_outputs(&inputs, &self.params)
            .map_err(|e| Singularity::new(format!("the closed loop cannot be evaluated: {e}")))?;
        let u = &values[n + 2 * p..n + 2 * p + m];
        if u.iter().any(|uj| !uj.re().is_finite()) {
            return Err(Singularity::new(
                "the control u is not finite: the decoupling matrix A(x) has no inverse (or \
                 the model is not finite there)",
            ));
        }
        Ok((values, yd))
    }

    /// The tracking loop of a dynamic compensator found by
    /// [`dynamic_extension`](lieflow_analysis::dynamic_extension): the extended plant (x, ξ)
    /// under its decoupling feedback, yᵢ^(rᵢ) = vᵢ with the extended relative degrees. An
    /// error when the algorithm did not decouple the system.
    pub fn with_compensator(
        extension: &DynamicExtension,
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

/// The closed loop as one program of the graph of `law` (the plant's graph with α and β),
/// with inputs (x, y_d^(k) as `[k·p + i]` for k ≤ r_max) and outputs (ẋ, y, v, u):
///
/// ```text
/// vᵢ = y_d,i^(rᵢ) + Σ_{k<rᵢ} k_{i,k} (y_d,i^(k) − L_f^k hᵢ(x)),   u = α(x) + β(x) v,
/// ẋ = f(x) + g(x) u.
/// ```
fn closed_loop_program(
    plant: &System,
    law: &StaticDecoupling,
    degrees: &[usize],
    gains: &[Vec<f64>],
) -> Result<Program> {
    let s = plant.signature();
    let (n, m, p) = (s.n(), s.m(), s.p());
    let r_max = degrees.iter().copied().max().unwrap_or(1);
    let references = (r_max + 1) * p;
    let mut b = law.system().graph().extend_with_inputs(n + references);
    let (f, g, h) = (
        plant.drift_nodes(),
        plant.input_nodes(),
        plant.output_nodes(),
    );
    // f as a field on (x, y_d): the reference inputs do not move.
    let zero = b.constant(0.0);
    let flow: Vec<Id> = f
        .iter()
        .copied()
        .chain(std::iter::repeat_n(zero, references))
        .collect();
    let (alpha, beta) = law.feedback_nodes();
    let mut v = Vec::with_capacity(p);
    for (i, (&r, gain)) in degrees.iter().zip(gains).enumerate() {
        let mut level = h[i];
        let mut acc = b.input(n + r * p + i);
        // `level` is L_f^k hᵢ.
        for (k, &k_gain) in gain.iter().enumerate().take(r) {
            let target = b.input(n + k * p + i);
            let error = b.sub(target, level);
            let weight = b.constant(k_gain);
            let term = b.mul(weight, error);
            acc = b.add(acc, term);
            if k + 1 < r {
                level = lie_derivative(&mut b, &[level], &flow).map_err(LieError::from)?[0];
            }
        }
        v.push(acc);
    }
    let u: Vec<Id> = (0..m)
        .map(|j| {
            let terms: Vec<Id> = (0..m).map(|k| b.mul(beta[k * m + j], v[k])).collect();
            let bv = b.sum(&terms);
            b.add(alpha[j], bv)
        })
        .collect();
    let rate: Vec<Id> = (0..n)
        .map(|l| {
            let terms: Vec<Id> = (0..m).map(|j| b.mul(g[j * n + l], u[j])).collect();
            let gu = b.sum(&terms);
            b.add(f[l], gu)
        })
        .collect();
    let outputs: Vec<Id> = rate.iter().chain(h).chain(&v).chain(&u).copied().collect();
    let graph = b.finish();
    Ok(Program::new(&graph, &outputs).map_err(LieError::from)?)
}

impl<R: Reference> Dynamics for Tracking<R> {
    fn dim(&self) -> usize {
        self.plant.signature().n()
    }

    fn state_names(&self) -> Vec<String> {
        self.plant.signature().states().to_vec()
    }

    fn rate<S: Scalar>(&self, t: S, x: &[S], dx: &mut [S]) -> std::result::Result<(), Singularity> {
        let n = dx.len();
        let (values, _) = self.signals(t, x)?;
        dx.copy_from_slice(&values[..n]);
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
        let s = self.plant.signature();
        let (n, m, p) = (s.n(), s.m(), s.p());
        let (values, yd) = self.signals(t, x)?;
        let y = &values[n..n + p];
        let values = y
            .iter()
            .chain(&yd[..p])
            .copied()
            .chain((0..p).map(|i| yd[i] - y[i]))
            .chain(values[n + p..n + 2 * p + m].iter().copied());
        for (o, value) in out.iter_mut().zip(values) {
            *o = value;
        }
        Ok(())
    }
}
