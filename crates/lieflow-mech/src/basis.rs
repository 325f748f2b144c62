//! A basis S(q) of the null space of A(q): the admissible velocities q̇ = S(q) η.

use lieflow_core::{FieldFamily, Scalar};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual;
use num_dual::linalg::LU;

use crate::linalg::{
    check_finite, check_point, constraint_matrix, largest_singular_value, rank,
    smallest_singular_value,
};
use crate::{MechError, MechanicalSystem, Result};

/// A basis S(q) (n × (n − k)) of the null space of the constraint matrix, A(q) S(q) = 0: every
/// admissible velocity is q̇ = S(q) η for a unique η ∈ ℝⁿ⁻ᵏ.
///
/// Either the user states it (implement this trait for a type of your own; the pipeline checks
/// A S = 0 and the rank at every checked point) or the pipeline computes it from A
/// ([`ConstraintNullSpace`]).
pub trait NullSpaceBasis<Sys: MechanicalSystem + ?Sized> {
    /// n − k, the number of columns (speeds η).
    fn columns(&self, system: &Sys) -> usize;

    /// Writes S(q), column-major: `s[j * n + i]` is component i of column sⱼ.
    fn eval<S: Scalar>(&self, system: &Sys, q: &[S], s: &mut [S]);

    /// The coordinates whose velocities are solved for, when the basis comes from eliminating
    /// them (so the checks can report the singular block); `None` for a given basis.
    fn dependent_coordinates(&self) -> Option<&[usize]> {
        None
    }
}

/// S(q) = P [−A_D(q)⁻¹ A_I(q); I]: the basis that makes the velocities of the chosen
/// *independent* coordinates I the speeds, η = q̇_I, and solves the constraints for the
/// velocities of the k *dependent* coordinates D, q̇_D = −A_D⁻¹ A_I q̇_I.
///
/// S is smooth (as smooth as A) wherever the k × k block A_D is regular, which is an open
/// set: a neighbourhood of every point where it is checked. Where A_D is singular the basis
/// evaluates to NaN; [`checked_basis`] reports the point with σ_min/σ_max of A_D, and
/// [`basis_report`] lists the samples of the configuration box where it fails.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConstraintNullSpace {
    independent: Vec<usize>,
    dependent: Vec<usize>,
}

impl ConstraintNullSpace {
    /// The basis with η = q̇_I for the given n − k distinct coordinates I.
    pub fn with_independent<Sys: MechanicalSystem + ?Sized>(
        system: &Sys,
        independent: &[usize],
    ) -> Result<Self> {
        let sig = system.signature();
        let (n, k) = (sig.n(), sig.k());
        if independent.len() != n - k {
            return Err(MechError::DimensionMismatch {
                what: "independent coordinates (n − k)",
                expected: n - k,
                found: independent.len(),
            });
        }
        for (a, &i) in independent.iter().enumerate() {
            if i >= n || independent[..a].contains(&i) {
                return Err(MechError::InvalidIndex {
                    what: "independent coordinate",
                    index: i,
                    count: n,
                });
            }
        }
        let dependent = (0..n).filter(|i| !independent.contains(i)).collect();
        Ok(Self {
            independent: independent.to_vec(),
            dependent,
        })
    }

    /// The basis whose dependent coordinates are chosen at the centre q₀ of the configuration
    /// box by column pivoting: columns of A(q₀), each scaled by the width of its coordinate's
    /// side (so the choice does not depend on units), are taken greedily with the largest
    /// residual after projecting out those already taken (QR with column pivoting). This
    /// makes A_D as well conditioned as a greedy choice can at q₀.
    pub fn automatic<Sys: MechanicalSystem + ?Sized>(system: &Sys) -> Result<Self> {
        let sig = system.signature();
        let (n, k) = (sig.n(), sig.k());
        if k > 0 && !system.states_constraints() {
            return Err(MechError::NoConstraints);
        }
        let domain = sig.configurations();
        let centre: Vec<f64> = domain
            .lo()
            .iter()
            .zip(domain.hi())
            .map(|(l, h)| 0.5 * (l + h))
            .collect();
        let a = constraint_matrix(system, &centre);
        check_finite(a.as_slice(), "constraint matrix", &centre)?;
        let scales = domain.scales();
        let mut columns: Vec<DVector<f64>> = (0..n).map(|j| a.column(j) * scales[j]).collect();
        let total = columns.iter().map(|c| c.norm()).fold(0.0, f64::max);
        let mut dependent = Vec::with_capacity(k);
        for _ in 0..k {
            let (best, norm) = (0..n)
                .filter(|j| !dependent.contains(j))
                .map(|j| (j, columns[j].norm()))
                .fold((n, -1.0), |acc, c| if c.1 > acc.1 { c } else { acc });
            if best == n || norm <= 1e-12 * total {
                return Err(MechError::DependentConstraints {
                    rank: dependent.len(),
                    rows: k,
                    point: centre,
                });
            }
            let unit = columns[best].clone() / norm;
            for (j, c) in columns.iter_mut().enumerate() {
                if j != best {
                    let along = unit.dot(c);
                    *c -= &unit * along;
                }
            }
            dependent.push(best);
        }
        let independent: Vec<usize> = (0..n).filter(|i| !dependent.contains(i)).collect();
        Self::with_independent(system, &independent)
    }

    /// The independent coordinates I (η = q̇_I), in order.
    pub fn independent(&self) -> &[usize] {
        &self.independent
    }
}

impl<Sys: MechanicalSystem + ?Sized> NullSpaceBasis<Sys> for ConstraintNullSpace {
    fn columns(&self, _system: &Sys) -> usize {
        self.independent.len()
    }

    fn eval<S: Scalar>(&self, system: &Sys, q: &[S], s: &mut [S]) {
        let n = q.len();
        let r = self.independent.len();
        s.fill(S::zero());
        for (j, &i) in self.independent.iter().enumerate() {
            s[j * n + i] = S::one();
        }
        if self.dependent.is_empty() {
            return;
        }
        let a = constraint_matrix(system, q);
        let k = self.dependent.len();
        let a_d = DMatrix::from_fn(k, k, |row, c| a[(row, self.dependent[c])]);
        let Ok(lu) = LU::new(a_d) else {
            return s.fill(S::from(f64::NAN));
        };
        for j in 0..r {
            let a_i = DVector::from_fn(k, |row, _| a[(row, self.independent[j])]);
            let x = lu.solve(&a_i);
            for (c, &i) in self.dependent.iter().enumerate() {
                s[j * n + i] = -x[c];
            }
        }
    }

    fn dependent_coordinates(&self) -> Option<&[usize]> {
        Some(&self.dependent)
    }
}

/// S(q) as an n × (n − k) matrix.
pub fn basis_matrix<Sys, B, S>(system: &Sys, basis: &B, q: &[S]) -> DMatrix<S>
where
    Sys: MechanicalSystem + ?Sized,
    B: NullSpaceBasis<Sys>,
    S: Scalar,
{
    let n = q.len();
    let r = basis.columns(system);
    let mut s = vec![S::zero(); n * r];
    basis.eval(system, q, &mut s);
    DMatrix::from_vec(n, r, s)
}

/// Ṡ(q) η = Σₗ ∂S/∂qₗ (S η)ₗ η = d/dε S(q + ε S(q) η) η |₀, the rate of the basis along the
/// admissible motion q̇ = S η, by one dual level.
pub fn basis_rate<Sys, B, S>(system: &Sys, basis: &B, q: &[S], eta: &[S]) -> DVector<S>
where
    Sys: MechanicalSystem + ?Sized,
    B: NullSpaceBasis<Sys>,
    S: Scalar,
{
    let s = basis_matrix(system, basis, q);
    let eta_v = DVector::from_column_slice(eta);
    let q_dot = &s * &eta_v;
    let q_dual: Vec<Dual<S>> = q
        .iter()
        .zip(q_dot.iter())
        .map(|(&x, &dx)| Dual::new(x, dx))
        .collect();
    let s_dual = basis_matrix(system, basis, &q_dual);
    DVector::from_fn(q.len(), |i, _| {
        (0..eta.len()).fold(S::zero(), |acc, j| acc + s_dual[(i, j)].eps * eta[j])
    })
}

/// The default relative tolerance of the singular-matrix decisions (σ_min < tol · σ_max).
pub const DEFAULT_SINGULAR_RTOL: f64 = 1e-10;

/// S(q) at a plain configuration, checked: q finite with n components; where the system
/// states A, A(q) finite with rank k, for a computed basis A_D regular, and A S = 0; S finite
/// with rank S = n − k. Each is decided relative to `tol` (σ_min/σ_max, σ_min(A_D)/σ_max(A)
/// or ‖AS‖/(‖A‖‖S‖)).
pub fn checked_basis<Sys, B>(system: &Sys, basis: &B, q: &[f64], tol: f64) -> Result<DMatrix<f64>>
where
    Sys: MechanicalSystem + ?Sized,
    B: NullSpaceBasis<Sys>,
{
    crate::linalg::check_tolerance(tol)?;
    let sig = system.signature();
    let (n, k) = (sig.n(), sig.k());
    check_point(q, n, "configuration q")?;
    let r = basis.columns(system);
    if r + k != n {
        return Err(MechError::DimensionMismatch {
            what: "basis columns (n − k)",
            expected: n - k,
            found: r,
        });
    }
    let stated = k > 0 && system.states_constraints();
    let a = constraint_matrix(system, q);
    check_finite(a.as_slice(), "constraint matrix", q)?;
    if stated {
        let rank_a = rank(&a, tol);
        if rank_a < k {
            return Err(MechError::DependentConstraints {
                rank: rank_a,
                rows: k,
                point: q.to_vec(),
            });
        }
        if let Some(dependent) = basis.dependent_coordinates() {
            let a_d = DMatrix::from_fn(k, k, |row, c| a[(row, dependent[c])]);
            let ratio = smallest_singular_value(&a_d) / largest_singular_value(&a);
            if ratio < tol {
                return Err(MechError::SingularEliminationBlock {
                    dependent: dependent.to_vec(),
                    ratio,
                    tol,
                    point: q.to_vec(),
                });
            }
        }
    }
    let s = basis_matrix(system, basis, q);
    check_finite(s.as_slice(), "null-space basis", q)?;
    if stated {
        let scale = a.norm() * s.norm();
        let residual = if scale > 0.0 {
            (&a * &s).norm() / scale
        } else {
            0.0
        };
        if residual > tol {
            return Err(MechError::NotANullSpaceBasis {
                residual,
                tol,
                point: q.to_vec(),
            });
        }
    }
    let rank_s = rank(&s, tol);
    if rank_s < r {
        return Err(MechError::BasisRankDeficient {
            rank: rank_s,
            expected: r,
            point: q.to_vec(),
        });
    }
    Ok(s)
}

/// Where a basis holds over the configuration box: the samples where [`checked_basis`] fails,
/// with the error each gave.
#[derive(Debug, Clone, PartialEq)]
pub struct BasisReport {
    /// The sample configurations checked.
    pub points: Vec<Vec<f64>>,
    /// (sample index, the error) for each sample where S is not a valid basis.
    pub failures: Vec<(usize, MechError)>,
}

impl BasisReport {
    /// Whether S is a smooth basis at every sample.
    pub fn holds_everywhere(&self) -> bool {
        self.failures.is_empty()
    }
}

/// [`checked_basis`] at each of `points`, collecting the failures instead of stopping.
pub fn basis_report<Sys, B>(
    system: &Sys,
    basis: &B,
    points: &[Vec<f64>],
    tol: f64,
) -> Result<BasisReport>
where
    Sys: MechanicalSystem + ?Sized,
    B: NullSpaceBasis<Sys>,
{
    crate::linalg::check_tolerance(tol)?;
    let failures = points
        .iter()
        .enumerate()
        .filter_map(|(i, q)| checked_basis(system, basis, q, tol).err().map(|e| (i, e)))
        .collect();
    Ok(BasisReport {
        points: points.to_vec(),
        failures,
    })
}

/// The columns s₁, …, s_{n−k} of S(q) as a [`FieldFamily`] on the configuration space, named
/// `s1`, `s2`, …: the generators of the distribution Δ = span S of admissible velocities.
#[derive(Debug, Clone, Copy)]
pub struct BasisFields<'a, Sys: ?Sized, B> {
    system: &'a Sys,
    basis: &'a B,
}

impl<'a, Sys: MechanicalSystem + ?Sized, B: NullSpaceBasis<Sys>> BasisFields<'a, Sys, B> {
    /// The columns of `basis` for `system`.
    pub fn new(system: &'a Sys, basis: &'a B) -> Self {
        Self { system, basis }
    }
}

impl<Sys: MechanicalSystem + ?Sized, B: NullSpaceBasis<Sys>> FieldFamily
    for BasisFields<'_, Sys, B>
{
    fn dim(&self) -> usize {
        self.system.signature().n()
    }
    fn len(&self) -> usize {
        self.basis.columns(self.system)
    }
    fn name(&self, i: usize) -> String {
        format!("s{}", i + 1)
    }
    fn eval<S: Scalar>(&self, i: usize, q: &[S], out: &mut [S]) {
        let n = q.len();
        let mut s = vec![S::zero(); n * self.len()];
        self.basis.eval(self.system, q, &mut s);
        out.copy_from_slice(&s[i * n..(i + 1) * n]);
    }
}
