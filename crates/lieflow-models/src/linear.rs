//! Linear time-invariant systems ẋ = A x + B u, y = C x, with two instances whose structure is
//! known by hand (Kalman's rank test; P. Brunovský, *A classification of linear controllable
//! systems*, Kybernetika 6(3), 1970).

use lieflow_core::{ControlAffine, Domain, LieError, Result, Scalar, Signature};

/// A linear system with n states, m inputs and p outputs,
///
/// ```text
/// ẋ = A x + B u,   y = C x:   f(x) = A x,   gⱼ = column j of B (constant),   h(x) = C x,
/// ```
///
/// with A (n × n), B (n × m) and C (p × n) stored row-major, and states, inputs and outputs
/// named `x1…xn`, `u1…um`, `y1…yp`. With the bracket [X, Y] = ∂Y/∂x · X − ∂X/∂x · Y,
/// ad_f^k gⱼ = (−A)ᵏ bⱼ, so D_j = span{ad_f^k g : k < j} = span{B, AB, …, A^{j−1}B} and the
/// geometric tests reduce to Kalman's: the system is input-state linearizable iff it is
/// controllable, and L_gⱼ L_f^k hᵢ = cᵢ Aᵏ bⱼ are its Markov parameters.
///
/// Known answers of the two instances:
/// - [`LinearSystem::controllable_chain`]: n = 3, m = 2, A = [[0, 1, 0], [0, 0, 0], [0, 0, 0]],
///   B = [[0, 0], [1, 0], [0, 1]], C = [[1, 0, 0], [0, 0, 1]] — controllable, controllability
///   (Brunovský) indices (2, 1), input-state linearizable, relative degrees (2, 1) with the
///   identity as decoupling matrix (2 + 1 = n: no zero dynamics);
/// - [`LinearSystem::uncontrollable`]: n = 2, m = 1, A = [[−1, 0], [0, 1]], B = (0, 1)ᵀ,
///   C = [[1, 1]] — the mode x₁ is not reachable: dim D₂ = 1 < 2, not input-state
///   linearizable, strong accessibility rank 1 (while Lie{f, g} has rank 2 where x₁ ≠ 0,
///   through the drift f(x) = A x itself: accessible, not strongly accessible); relative
///   degree 1 (CB = 1) with zero dynamics ẋ₁ = −x₁ (the unreachable mode, stable).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSystem {
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    signature: Signature,
}

/// Checks one row-major `rows × cols` matrix: its length and that every entry is finite.
fn check_matrix(what: &'static str, rows: usize, cols: usize, entries: &[f64]) -> Result<()> {
    if entries.len() != rows * cols {
        return Err(LieError::DimensionMismatch {
            what,
            expected: rows * cols,
            found: entries.len(),
        });
    }
    match entries.iter().position(|v| !v.is_finite()) {
        // The error reports the column-major index, as everywhere in the engine.
        Some(k) => Err(LieError::NonFiniteEntry {
            what,
            index: (k % cols) * rows + k / cols,
            value: entries[k],
        }),
        None => Ok(()),
    }
}

/// `y += M x` for a row-major `rows × cols` matrix M, skipping its structural zeros.
fn mat_vec<S: Scalar>(matrix: &[f64], cols: usize, x: &[S], y: &mut [S]) {
    for (yi, row) in y.iter_mut().zip(matrix.chunks_exact(cols)) {
        let mut acc = S::zero();
        for (&mij, &xj) in row.iter().zip(x) {
            if mij != 0.0 {
                acc += xj * mij;
            }
        }
        *yi = acc;
    }
}

impl LinearSystem {
    /// The system ẋ = A x + B u, y = C x with n ≥ 1 states, m inputs and p outputs; `a`
    /// (n·n entries), `b` (n·m) and `c` (p·n) are row-major and finite. The sampling box is
    /// the cube [−half_width, half_width]ⁿ.
    #[expect(
        clippy::too_many_arguments,
        reason = "the dimensions and the three matrices are the system"
    )]
    pub fn new(
        name: impl Into<String>,
        n: usize,
        m: usize,
        p: usize,
        a: Vec<f64>,
        b: Vec<f64>,
        c: Vec<f64>,
        half_width: f64,
    ) -> Result<Self> {
        if n == 0 {
            return Err(LieError::EmptyCount {
                what: "state count",
            });
        }
        check_matrix("A (n x n, row-major)", n, n, &a)?;
        check_matrix("B (n x m, row-major)", n, m, &b)?;
        check_matrix("C (p x n, row-major)", p, n, &c)?;
        let names = |prefix: &str, count: usize| -> Vec<String> {
            (1..=count).map(|i| format!("{prefix}{i}")).collect()
        };
        let (states, inputs, outputs) = (names("x", n), names("u", m), names("y", p));
        fn borrow(v: &[String]) -> Vec<&str> {
            v.iter().map(String::as_str).collect()
        }
        let signature = Signature::new(
            name,
            &borrow(&states),
            &borrow(&inputs),
            &borrow(&outputs),
            Domain::cube(n, half_width)?,
        )?;
        Ok(Self { a, b, c, signature })
    }

    /// The chain of integrators ẋ₁ = x₂, ẋ₂ = u₁, ẋ₃ = u₂ with outputs (x₁, x₃): controllable
    /// with Brunovský indices (2, 1), relative degrees (2, 1), decoupling matrix I.
    pub fn controllable_chain() -> Result<Self> {
        Self::new(
            "linear_controllable_chain",
            3,
            2,
            2,
            vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
            vec![1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            1.0,
        )
    }

    /// ẋ₁ = −x₁, ẋ₂ = x₂ + u, y = x₁ + x₂: the mode x₁ is not reachable (dim D₂ = 1).
    pub fn uncontrollable() -> Result<Self> {
        Self::new(
            "linear_uncontrollable",
            2,
            1,
            1,
            vec![-1.0, 0.0, 0.0, 1.0],
            vec![0.0, 1.0],
            vec![1.0, 1.0],
            1.0,
        )
    }

    /// A (n × n), row-major.
    pub fn a(&self) -> &[f64] {
        &self.a
    }

    /// B (n × m), row-major.
    pub fn b(&self) -> &[f64] {
        &self.b
    }

    /// C (p × n), row-major.
    pub fn c(&self) -> &[f64] {
        &self.c
    }
}

impl ControlAffine for LinearSystem {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        mat_vec(&self.a, self.signature.n(), x, f);
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        let (n, m) = (self.signature.n(), self.signature.m());
        for j in 0..m {
            for i in 0..n {
                g[j * n + i] = S::from(self.b[i * m + j]);
            }
        }
    }
    fn input_field<S: Scalar>(&self, j: usize, _x: &[S], gj: &mut [S]) {
        let m = self.signature.m();
        for (i, gi) in gj.iter_mut().enumerate() {
            *gi = S::from(self.b[i * m + j]);
        }
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        mat_vec(&self.c, self.signature.n(), x, y);
    }
}
