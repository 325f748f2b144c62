//! Control-affine systems ẋ = f(x) + Σⱼ gⱼ(x) uⱼ, y = h(x), and their fields as maps.

use crate::{Domain, LieError, Result, Scalar, SmoothMap};

/// The names and the sampling box of a system: n states, m inputs, p outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Signature {
    name: String,
    states: Vec<String>,
    inputs: Vec<String>,
    outputs: Vec<String>,
    domain: Domain,
}

impl Signature {
    /// A signature with distinct names in each list and a domain with one side per state.
    pub fn new(
        name: impl Into<String>,
        states: &[&str],
        inputs: &[&str],
        outputs: &[&str],
        domain: Domain,
    ) -> Result<Self> {
        let owned = |v: &[&str]| v.iter().map(|s| (*s).to_string()).collect();
        Self::from_names(name, owned(states), owned(inputs), owned(outputs), domain)
    }

    /// As [`Signature::new`], from owned names (for signatures built by code).
    pub fn from_names(
        name: impl Into<String>,
        states: Vec<String>,
        inputs: Vec<String>,
        outputs: Vec<String>,
        domain: Domain,
    ) -> Result<Self> {
        for (what, names) in [("state", &states), ("input", &inputs), ("output", &outputs)] {
            for (i, a) in names.iter().enumerate() {
                if names[..i].contains(a) {
                    return Err(LieError::DuplicateName {
                        what,
                        name: a.clone(),
                    });
                }
            }
        }
        if domain.dim() != states.len() {
            return Err(LieError::DimensionMismatch {
                what: "domain",
                expected: states.len(),
                found: domain.dim(),
            });
        }
        Ok(Self {
            name: name.into(),
            states,
            inputs,
            outputs,
            domain,
        })
    }

    /// The signature of a system derived from this one by a feedback: the same states,
    /// outputs and domain, a new name and new inputs (e.g. `v1`, `v2`).
    pub fn with_inputs(&self, name: impl Into<String>, inputs: Vec<String>) -> Result<Self> {
        Self::from_names(
            name,
            self.states.clone(),
            inputs,
            self.outputs.clone(),
            self.domain.clone(),
        )
    }

    /// The same signature with another sampling box (one side per state).
    pub fn with_domain(self, name: impl Into<String>, domain: Domain) -> Result<Self> {
        if domain.dim() != self.n() {
            return Err(LieError::DimensionMismatch {
                what: "domain",
                expected: self.n(),
                found: domain.dim(),
            });
        }
        Ok(Self {
            name: name.into(),
            domain,
            ..self
        })
    }

    /// The system's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// n, the number of states.
    pub fn n(&self) -> usize {
        self.states.len()
    }
    /// m, the number of inputs.
    pub fn m(&self) -> usize {
        self.inputs.len()
    }
    /// p, the number of outputs.
    pub fn p(&self) -> usize {
        self.outputs.len()
    }
    /// State names.
    pub fn states(&self) -> &[String] {
        &self.states
    }
    /// Input names.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// Output names.
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }
    /// The sampling box of the generic checks.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }
}

/// A control-affine system
///
/// ```text
/// ẋ = f(x) + Σⱼ gⱼ(x) uⱼ,    y = h(x),    x ∈ ℝⁿ, u ∈ ℝᵐ, y ∈ ℝᵖ,
/// ```
///
/// written once, generically over the [`Scalar`] type, so that every Lie derivative and bracket
/// the engine takes of it is exact. The evaluation methods may assume slices of the right
/// length (n for `x` and `f`, n·m for `g`, p for `y`); the engine checks them first.
pub trait ControlAffine {
    /// Names, dimensions and sampling box.
    fn signature(&self) -> &Signature;

    /// The drift f(x).
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]);

    /// The input fields, column-major: `g[j * n + i]` is the i-th component of gⱼ(x).
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]);

    /// The output y = h(x).
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]);

    /// The single input field gⱼ(x). The default evaluates all of them and copies column j;
    /// override it where one column is much cheaper. `j < m` is checked by the engine.
    fn input_field<S: Scalar>(&self, j: usize, x: &[S], gj: &mut [S]) {
        let n = self.signature().n();
        let mut g = vec![S::zero(); n * self.signature().m()];
        self.input_fields(x, &mut g);
        gj.copy_from_slice(&g[j * n..(j + 1) * n]);
    }

    /// The system's runtime form, if it is one: the analyses then compute on its graph (any
    /// order, no cap) instead of on jets of the generic evaluation.
    fn as_system(&self) -> Option<&crate::System> {
        None
    }
}

impl<T: ControlAffine + ?Sized> ControlAffine for &T {
    fn signature(&self) -> &Signature {
        (**self).signature()
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        (**self).drift(x, f);
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        (**self).input_fields(x, g);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        (**self).output(x, y);
    }
    fn input_field<S: Scalar>(&self, j: usize, x: &[S], gj: &mut [S]) {
        (**self).input_field(j, x, gj);
    }
    fn as_system(&self) -> Option<&crate::System> {
        (**self).as_system()
    }
}

/// The drift f of a system, as a vector field.
#[derive(Debug, Clone, Copy)]
pub struct Drift<'a, Sys>(pub &'a Sys);

impl<Sys: ControlAffine> SmoothMap for Drift<'_, Sys> {
    fn dim_in(&self) -> usize {
        self.0.signature().n()
    }
    fn dim_out(&self) -> usize {
        self.0.signature().n()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        self.0.drift(x, out);
    }
}

/// One input field gⱼ of a system, as a vector field.
#[derive(Debug, Clone, Copy)]
pub struct InputField<'a, Sys> {
    system: &'a Sys,
    j: usize,
}

impl<'a, Sys: ControlAffine> InputField<'a, Sys> {
    /// The field gⱼ; `j < m`.
    pub fn new(system: &'a Sys, j: usize) -> Result<Self> {
        let m = system.signature().m();
        if j < m {
            Ok(Self { system, j })
        } else {
            Err(LieError::IndexOutOfRange {
                what: "input",
                index: j,
                count: m,
            })
        }
    }
}

impl<Sys: ControlAffine> SmoothMap for InputField<'_, Sys> {
    fn dim_in(&self) -> usize {
        self.system.signature().n()
    }
    fn dim_out(&self) -> usize {
        self.system.signature().n()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        self.system.input_field(self.j, x, out);
    }
}

/// The output map h of a system.
#[derive(Debug, Clone, Copy)]
pub struct Output<'a, Sys>(pub &'a Sys);

impl<Sys: ControlAffine> SmoothMap for Output<'_, Sys> {
    fn dim_in(&self) -> usize {
        self.0.signature().n()
    }
    fn dim_out(&self) -> usize {
        self.0.signature().p()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        self.0.output(x, out);
    }
}
