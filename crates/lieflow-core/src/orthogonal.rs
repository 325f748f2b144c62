//! The same system in rotated coordinates: an orthogonal change of the state coordinates.

use nalgebra::DMatrix;

use crate::{ControlAffine, Domain, LieError, Result, Scalar, Signature};

/// How far QᵀQ may be from I for Q to count as orthogonal.
const ORTHOGONALITY_TOLERANCE: f64 = 1e-12;

/// A system in the coordinates x̃ = Q x for an orthogonal Q (QᵀQ = I):
///
/// ```text
/// f̃(x̃) = Q f(Qᵀ x̃),   g̃(x̃) = Q g(Qᵀ x̃),   h̃(x̃) = h(Qᵀ x̃),
/// ```
///
/// sampled in the bounding box of the image Q·B of the original box B (centre Q c,
/// half-widths Σⱼ |Qᵢⱼ| wⱼ). Every structural answer (relative degrees, ranks, involutivity,
/// accessibility) is invariant under a change of coordinates; the tests use random
/// rotations to check that lieflow's numerical decisions are too.
#[derive(Debug, Clone)]
pub struct OrthogonalChange<'a, Sys> {
    system: &'a Sys,
    q: DMatrix<f64>,
    signature: Signature,
}

impl<'a, Sys: ControlAffine> OrthogonalChange<'a, Sys> {
    /// `system` in the coordinates x̃ = Q x; Q must be n × n, finite and orthogonal.
    pub fn new(system: &'a Sys, q: &DMatrix<f64>) -> Result<Self> {
        let s = system.signature();
        let n = s.n();
        if q.nrows() != n || q.ncols() != n {
            return Err(LieError::DimensionMismatch {
                what: "orthogonal matrix (rows times columns)",
                expected: n * n,
                found: q.nrows() * q.ncols(),
            });
        }
        if let Some((index, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(LieError::NonFiniteEntry {
                what: "orthogonal matrix",
                index,
                value,
            });
        }
        let deviation = (q.transpose() * q - DMatrix::identity(n, n)).amax();
        if deviation > ORTHOGONALITY_TOLERANCE {
            return Err(LieError::NotOrthogonal { deviation });
        }
        let (lo, hi) = (s.domain().lo(), s.domain().hi());
        let (mut new_lo, mut new_hi) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let (mut centre, mut half) = (0.0, 0.0);
            for j in 0..n {
                centre += q[(i, j)] * 0.5 * (lo[j] + hi[j]);
                half += q[(i, j)].abs() * 0.5 * (hi[j] - lo[j]);
            }
            new_lo[i] = centre - half;
            new_hi[i] = centre + half;
        }
        let signature = s.clone().with_domain(
            format!("{}_rotated", s.name()),
            Domain::new(new_lo, new_hi)?,
        )?;
        Ok(Self {
            system,
            q: q.clone(),
            signature,
        })
    }

    /// x = Qᵀ x̃.
    fn original<S: Scalar>(&self, x: &[S]) -> Vec<S> {
        let n = x.len();
        (0..n)
            .map(|j| (0..n).fold(S::zero(), |acc, i| acc + x[i] * self.q[(i, j)]))
            .collect()
    }

    /// v ← Q v for each of the consecutive n-vectors of `v`.
    fn rotate<S: Scalar>(&self, v: &mut [S]) {
        let n = self.q.nrows();
        for column in v.chunks_mut(n) {
            let old = column.to_vec();
            for (i, out) in column.iter_mut().enumerate() {
                *out = (0..n).fold(S::zero(), |acc, j| acc + old[j] * self.q[(i, j)]);
            }
        }
    }
}

impl<Sys: ControlAffine> ControlAffine for OrthogonalChange<'_, Sys> {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.system.drift(&self.original(x), f);
        self.rotate(f);
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.system.input_fields(&self.original(x), g);
        self.rotate(g);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.system.output(&self.original(x), y);
    }
}
