//! Eliminating linear holonomic constraints: the system on one leaf of Δ*.

use lieflow_core::{Domain, Scalar};
use nalgebra::{DMatrix, DVector};

use crate::linalg::{check_tolerance, constraint_matrix};
use crate::{ConstraintClassification, MechError, MechSignature, MechanicalSystem, Result};

/// The system restricted to a leaf of its linear holonomic constraints,
///
/// ```text
/// Wᵀ q = c   (W: n × k_h, the annihilator of Δ* found by the classification),
/// q = ι(q_F) = q₀ + D q_F,   q_P = (W_Pᵀ)⁻¹ (c − W_Fᵀ q_F),
/// K_F(q_F, q̇_F) = K(ι(q_F), D q̇_F),   P_F = P∘ι,   Q_F = Dᵀ Q,   E_F = Dᵀ E,
/// A_F = A_R(ι(q_F)) D,
/// ```
///
/// where the k_h *pivot* coordinates P are solved for (chosen by column pivoting on Wᵀ:
/// for the robot, φ), the others F stay, D = ∂ι/∂q_F is constant, and R drops the k_h
/// constraint rows that become dependent on the leaf (those with the largest coefficients in
/// the holonomic combinations). This is exactly the paper's step from (5) to (14), done by
/// the pipeline: the leaf is invariant under the motion, and a trajectory of the leaf system
/// is a trajectory of the original one.
#[derive(Debug, Clone)]
pub struct HolonomicLeaf<Sys> {
    system: Sys,
    signature: MechSignature,
    free: Vec<usize>,
    pivots: Vec<usize>,
    kept_rows: Vec<usize>,
    offset: DVector<f64>,
    embedding: DMatrix<f64>,
}

impl<Sys: MechanicalSystem> HolonomicLeaf<Sys> {
    /// The leaf Wᵀ q = `level` (one value per holonomic constraint) of the holonomic
    /// constraints of `classification`, which must be linear to `tol` (their annihilator the
    /// same at every sample).
    pub fn new(
        system: Sys,
        classification: &ConstraintClassification,
        level: &[f64],
        tol: f64,
    ) -> Result<Self> {
        check_tolerance(tol)?;
        let sig = system.signature();
        let (n, k) = (sig.n(), sig.k());
        let h = classification.holonomic;
        if h == 0 {
            return Err(MechError::NoHolonomicConstraint);
        }
        if classification.coordinates != n {
            return Err(MechError::DimensionMismatch {
                what: "coordinates of the classification",
                expected: n,
                found: classification.coordinates,
            });
        }
        if k < h {
            return Err(MechError::NoConstraints);
        }
        if level.len() != h {
            return Err(MechError::DimensionMismatch {
                what: "leaf level (one per holonomic constraint)",
                expected: h,
                found: level.len(),
            });
        }
        if !classification.holonomic_are_linear(tol) {
            return Err(MechError::NonlinearHolonomic {
                variation: classification.annihilator_variation,
                tol,
            });
        }
        let w = DMatrix::from_fn(n, h, |i, j| classification.annihilator[j][i]);
        let pivots = pivot_columns(&w.transpose(), h);
        let free: Vec<usize> = (0..n).filter(|i| !pivots.contains(i)).collect();
        let w_p = DMatrix::from_fn(h, h, |r, c| w[(pivots[c], r)]);
        let w_f = DMatrix::from_fn(h, free.len(), |r, c| w[(free[c], r)]);
        let Some(g) = w_p.try_inverse() else {
            return Err(MechError::NonlinearHolonomic {
                variation: f64::INFINITY,
                tol,
            });
        };
        let solved = -(&g * &w_f);
        let fixed = &g * DVector::from_column_slice(level);
        let mut embedding = DMatrix::zeros(n, free.len());
        let mut offset = DVector::zeros(n);
        for (c, &i) in free.iter().enumerate() {
            embedding[(i, c)] = 1.0;
        }
        for (r, &i) in pivots.iter().enumerate() {
            offset[i] = fixed[r];
            for c in 0..free.len() {
                embedding[(i, c)] = solved[(r, c)];
            }
        }
        let combos = DMatrix::from_fn(k, h, |r, j| {
            classification
                .row_combinations
                .get(j)
                .and_then(|c| c.get(r))
                .copied()
                .unwrap_or(0.0)
        });
        let dropped = pivot_columns(&combos.transpose(), h);
        let kept_rows: Vec<usize> = (0..k).filter(|r| !dropped.contains(r)).collect();
        let coordinates = free.iter().map(|&i| sig.coordinates()[i].clone()).collect();
        let domain = sig.configurations();
        let configurations = Domain::new(
            free.iter().map(|&i| domain.lo()[i]).collect(),
            free.iter().map(|&i| domain.hi()[i]).collect(),
        )?;
        let signature = MechSignature::from_names(
            format!("{}_leaf", sig.name()),
            coordinates,
            sig.inputs().to_vec(),
            k - h,
            configurations,
        )?;
        Ok(Self {
            system,
            signature,
            free,
            pivots,
            kept_rows,
            offset,
            embedding,
        })
    }

    /// The original system.
    pub fn system(&self) -> &Sys {
        &self.system
    }

    /// The coordinates F kept (indices into the original q).
    pub fn free(&self) -> &[usize] {
        &self.free
    }

    /// The coordinates P solved for.
    pub fn pivots(&self) -> &[usize] {
        &self.pivots
    }

    /// The constraint rows R kept.
    pub fn kept_rows(&self) -> &[usize] {
        &self.kept_rows
    }

    /// D = ∂ι/∂q_F (n × (n − k_h)), constant.
    pub fn embedding(&self) -> &DMatrix<f64> {
        &self.embedding
    }

    /// q = ι(q_F) = q₀ + D q_F.
    pub fn embed<S: Scalar>(&self, q_free: &[S]) -> Vec<S> {
        self.lift(q_free, true)
    }

    /// D v (with the offset q₀ when `affine`).
    fn lift<S: Scalar>(&self, v: &[S], affine: bool) -> Vec<S> {
        (0..self.embedding.nrows())
            .map(|i| {
                let base = if affine {
                    S::from(self.offset[i])
                } else {
                    S::zero()
                };
                v.iter()
                    .enumerate()
                    .fold(base, |acc, (c, &x)| acc + x * self.embedding[(i, c)])
            })
            .collect()
    }

    /// Dᵀ w.
    fn project<S: Scalar>(&self, w: &[S], out: &mut [S]) {
        for (c, o) in out.iter_mut().enumerate() {
            *o = w
                .iter()
                .enumerate()
                .fold(S::zero(), |acc, (i, &x)| acc + x * self.embedding[(i, c)]);
        }
    }
}

/// `count` columns of `m` chosen greedily by the largest residual norm (QR with column
/// pivoting).
fn pivot_columns(m: &DMatrix<f64>, count: usize) -> Vec<usize> {
    let mut columns: Vec<DVector<f64>> = m.column_iter().map(|c| c.into_owned()).collect();
    let mut chosen = Vec::with_capacity(count);
    for _ in 0..count {
        let (best, norm) = (0..columns.len())
            .filter(|j| !chosen.contains(j))
            .map(|j| (j, columns[j].norm()))
            .fold((0, -1.0), |acc, c| if c.1 > acc.1 { c } else { acc });
        chosen.push(best);
        if norm > 0.0 {
            let unit = columns[best].clone() / norm;
            for c in columns.iter_mut() {
                let along = unit.dot(c);
                *c -= &unit * along;
            }
        }
    }
    chosen
}

impl<Sys: MechanicalSystem> MechanicalSystem for HolonomicLeaf<Sys> {
    fn signature(&self) -> &MechSignature {
        &self.signature
    }

    fn kinetic_energy<S: Scalar>(&self, q: &[S], q_dot: &[S]) -> S {
        self.system
            .kinetic_energy(&self.lift(q, true), &self.lift(q_dot, false))
    }

    fn potential_energy<S: Scalar>(&self, q: &[S]) -> S {
        self.system.potential_energy(&self.lift(q, true))
    }

    fn generalized_forces<S: Scalar>(&self, q: &[S], q_dot: &[S], forces: &mut [S]) {
        let n = self.embedding.nrows();
        let mut full = vec![S::zero(); n];
        self.system
            .generalized_forces(&self.lift(q, true), &self.lift(q_dot, false), &mut full);
        self.project(&full, forces);
    }

    fn input_matrix<S: Scalar>(&self, q: &[S], e: &mut [S]) {
        let (n, r) = (self.embedding.nrows(), self.embedding.ncols());
        let m = self.signature.m();
        let mut full = vec![S::zero(); n * m];
        self.system.input_matrix(&self.lift(q, true), &mut full);
        for j in 0..m {
            self.project(&full[j * n..(j + 1) * n], &mut e[j * r..(j + 1) * r]);
        }
    }

    fn states_constraints(&self) -> bool {
        self.system.states_constraints()
    }

    fn constraint_matrix<S: Scalar>(&self, q: &[S], a: &mut [S]) {
        let r = self.embedding.ncols();
        let full = constraint_matrix(&self.system, &self.lift(q, true));
        for (row, &kept) in self.kept_rows.iter().enumerate() {
            let full_row: Vec<S> = full.row(kept).iter().copied().collect();
            self.project(&full_row, &mut a[row * r..(row + 1) * r]);
        }
    }
}
