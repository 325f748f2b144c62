//! The errors of graph construction and evaluation.

/// What can go wrong when a graph is built or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// A vector does not have the length the graph requires.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was checked ("point", "parameters", …).
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A node index past the end of the graph.
    #[error("node {index} is not in a graph of {len} nodes")]
    NoSuchNode {
        /// The index given.
        index: usize,
        /// The number of nodes.
        len: usize,
    },
    /// A Taylor propagation whose coefficients would not fit in the memory bound of one
    /// propagation, [`crate::taylor::MAX_SWEEP_BYTES`].
    #[error(
        "order {order} exceeds {max}, the highest whose Taylor coefficients fit in the memory bound of one propagation"
    )]
    OrderTooHigh {
        /// The order asked for.
        order: usize,
        /// The highest order that fits.
        max: usize,
    },
    /// A recording ran into an operation that has no graph rule, or mixed values of two
    /// recordings.
    #[error("cannot record: {0}")]
    Unrecordable(&'static str),
}

/// `Result` with a [`GraphError`].
pub type Result<T> = std::result::Result<T, GraphError>;
