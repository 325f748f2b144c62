//! The error type of the mechanics pipeline.

use lieflow_core::LieError;

/// Everything that can go wrong between a Lagrangian and its state-space form, with the
/// numbers that explain it.
///
/// Singular-matrix decisions compare the smallest singular value σ_min with `tol · σ_max`
/// (relative, so the verdict does not depend on units).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechError {
    /// A vector, matrix or name list has the wrong length.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was being checked.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A point handed to the pipeline, or a value the model returned, is NaN or infinite.
    #[error("non-finite value in {quantity} at {point:?}")]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
        /// The point (q, or (q, η), or (q, η, τ)).
        point: Vec<f64>,
    },
    /// An index (coordinate, constraint row) outside its range, or repeated.
    #[error("{what} index {index} out of range or repeated (there are {count})")]
    InvalidIndex {
        /// What is indexed.
        what: &'static str,
        /// The index given.
        index: usize,
        /// How many there are.
        count: usize,
    },
    /// The constraint rows A(q) are not independent at q: rank A < k.
    #[error("the constraint matrix has rank {rank} < {rows} rows at q = {point:?}")]
    DependentConstraints {
        /// The numerical rank found.
        rank: usize,
        /// k, the number of rows.
        rows: usize,
        /// The configuration.
        point: Vec<f64>,
    },
    /// The block A_D of the dependent velocities is singular at q, so the null-space basis
    /// S = [−A_D⁻¹ A_I; I] is not defined there.
    #[error(
        "the dependent-velocity block A_D (columns {dependent:?}) is singular at q = {point:?}: σ_min(A_D)/σ_max(A) = {ratio:e} < {tol:e}"
    )]
    SingularEliminationBlock {
        /// The dependent coordinates.
        dependent: Vec<usize>,
        /// σ_min(A_D) / σ_max(A).
        ratio: f64,
        /// The tolerance.
        tol: f64,
        /// The configuration.
        point: Vec<f64>,
    },
    /// A user-given basis S(q) does not lie in the null space of A(q): ‖A S‖ > tol ‖A‖ ‖S‖.
    #[error(
        "the given basis leaves the null space of A at q = {point:?}: ‖AS‖/(‖A‖‖S‖) = {residual:e} > {tol:e}"
    )]
    NotANullSpaceBasis {
        /// ‖A S‖ / (‖A‖ ‖S‖).
        residual: f64,
        /// The tolerance.
        tol: f64,
        /// The configuration.
        point: Vec<f64>,
    },
    /// The columns of S(q) are not independent, or do not span the whole null space of A.
    #[error("the basis has rank {rank}, {expected} are needed, at q = {point:?}")]
    BasisRankDeficient {
        /// The rank found.
        rank: usize,
        /// n − k.
        expected: usize,
        /// The configuration.
        point: Vec<f64>,
    },
    /// SᵀMS is singular at (q, η): the reduced dynamics do not determine η̇.
    #[error("SᵀMS is singular at {point:?}: σ_min/σ_max = {ratio:e} < {tol:e}")]
    SingularReducedInertia {
        /// σ_min / σ_max of SᵀMS.
        ratio: f64,
        /// The tolerance.
        tol: f64,
        /// The point.
        point: Vec<f64>,
    },
    /// SᵀE is not square: the computed-torque feedback (29) needs one input per speed η.
    #[error("SᵀE is {speeds} × {inputs}: the computed torque needs as many inputs as speeds")]
    InputMapNotSquare {
        /// n − k, the number of speeds η.
        speeds: usize,
        /// m, the number of inputs.
        inputs: usize,
    },
    /// SᵀE is singular at q: the inputs cannot set every η̇.
    #[error("SᵀE is singular at q = {point:?}: σ_min/σ_max = {ratio:e} < {tol:e}")]
    SingularInputMap {
        /// σ_min / σ_max of SᵀE (0 when SᵀE vanishes).
        ratio: f64,
        /// The tolerance.
        tol: f64,
        /// The configuration.
        point: Vec<f64>,
    },
    /// The system has no constraint rows, so there are no multipliers or holonomic constraints.
    #[error("the system has no constraint matrix A(q)")]
    NoConstraints,
    /// The holonomic constraints found are not linear in q (their annihilator is not constant
    /// over the samples), so they cannot be eliminated by solving for coordinates.
    #[error(
        "the holonomic constraints are not linear: their annihilator varies by {variation:e} > {tol:e} over the samples"
    )]
    NonlinearHolonomic {
        /// The largest change of the orthogonal projector onto the annihilator.
        variation: f64,
        /// The tolerance.
        tol: f64,
    },
    /// There is no holonomic constraint to eliminate.
    #[error("no constraint is holonomic (dim Δ* = n)")]
    NoHolonomicConstraint,
    /// A tolerance outside (0, 1).
    #[error("invalid tolerance {value}: it must lie in (0, 1)")]
    InvalidTolerance {
        /// The value given.
        value: f64,
    },
    /// An error of the engine (sampling, brackets, ranks).
    #[error(transparent)]
    Lie(#[from] LieError),
}

/// The result type of the pipeline.
pub type Result<T> = std::result::Result<T, MechError>;
