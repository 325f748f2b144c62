//! The analysis crate's error type.

use lieflow_core::LieError;

/// What can go wrong in an analysis, with the numbers that explain it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// An error of the engine (dimensions, orders, non-finite model values, …).
    #[error(transparent)]
    Engine(#[from] LieError),
    /// An analysis that needs as many outputs as inputs was given a non-square system.
    #[error("the system is not square: {outputs} outputs, {inputs} inputs")]
    NotSquare {
        /// p.
        outputs: usize,
        /// m.
        inputs: usize,
    },
    /// An output that no input reaches: it has no relative degree.
    #[error("output {output} ({name}) has no relative degree: no input reaches it")]
    NoRelativeDegree {
        /// Its index.
        output: usize,
        /// Its name.
        name: String,
    },
    /// The decoupling matrix is singular at generic points: no static decoupling.
    #[error(
        "the decoupling matrix has generic rank {rank} < {size}: no static decoupling feedback"
    )]
    SingularDecoupling {
        /// Its generic rank.
        rank: usize,
        /// Its size (m = p).
        size: usize,
    },
    /// Complementary coordinates of a normal form with the wrong count or out of range.
    #[error("the normal form needs {expected} complementary coordinates, {found} given")]
    ComplementCount {
        /// n − Σ rᵢ.
        expected: usize,
        /// Given.
        found: usize,
    },
    /// Newton's method did not converge.
    #[error(
        "Newton's method did not converge in {iterations} iterations (residual {residual:.3e})"
    )]
    NoConvergence {
        /// Iterations made.
        iterations: usize,
        /// The remaining residual.
        residual: f64,
    },
    /// The normal-form map is not a local diffeomorphism at generic points.
    #[error("the normal-form coordinates have Jacobian rank {rank} < {n} at generic points")]
    NotADiffeomorphism {
        /// Generic rank of ∂T/∂x.
        rank: usize,
        /// n.
        n: usize,
    },
    /// A step of the dynamic extension found no pivot: no row of the decoupling matrix is
    /// generically nonzero by the zero test of its entries (its generic rank is `rank`),
    /// although the relative degrees say that every row is — the two decisions disagree, with
    /// entries at the zero test's threshold.
    #[error(
        "step {step} of the dynamic extension found no pivot: the decoupling matrix has generic rank {rank} by the zero test of its entries, although every output has a relative degree"
    )]
    NoPivot {
        /// The step (1 for the first).
        step: usize,
        /// The generic rank the decoupling report decided.
        rank: usize,
    },
    /// More samples than the memory budget allows for this system.
    #[error(
        "{samples} samples are more than the memory budget allows: at most {max} for this system ({per_sample} bytes each of {budget} bytes)"
    )]
    TooManySamples {
        /// The samples asked for.
        samples: usize,
        /// The most the budget allows.
        max: usize,
        /// The estimate per sample ([`crate::sample_bytes`]).
        per_sample: usize,
        /// [`crate::SAMPLE_MEMORY_BUDGET`].
        budget: usize,
    },
    /// A part of a [`crate::StructuralReport`] that was not computed, because what it needs
    /// is not there (e.g. the dynamic extension of a system that static feedback decouples).
    #[error("the {part} was not computed: {reason}")]
    NotApplicable {
        /// The part, e.g. `"dynamic extension"`.
        part: &'static str,
        /// Why not.
        reason: String,
    },
}

/// Shorthand for results of the analyses.
pub type Result<T> = std::result::Result<T, AnalysisError>;
