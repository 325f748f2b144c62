//! The engine's error type.

/// Everything that can go wrong in the engine, with the numbers that explain it.
///
/// The engine never panics on user data: dimensions, orders, tolerances and non-finite values
/// are checked and reported through this type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LieError {
    /// A vector, point or name list does not have the length the system or field requires.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was being checked (e.g. "point", "state names").
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A map that should be a vector field (R^n -> R^n) is not square.
    #[error("{what} is not a vector field: it maps R^{dim_in} to R^{dim_out}")]
    NotAVectorField {
        /// Which argument.
        what: &'static str,
        /// Input dimension.
        dim_in: usize,
        /// Output dimension.
        dim_out: usize,
    },
    /// A derivative order whose table would not fit in the memory bound of one call,
    /// [`crate::MAX_TABLE_BYTES`] (orders have no other limit).
    #[error(
        "order {order} exceeds {max}, the highest whose table fits in the memory bound of one call"
    )]
    OrderTooHigh {
        /// The order asked for.
        order: usize,
        /// The highest order whose table fits.
        max: usize,
    },
    /// An index (input, output, generator) outside its range.
    #[error("{what} index {index} out of range: there are {count}")]
    IndexOutOfRange {
        /// What is indexed.
        what: &'static str,
        /// The index given.
        index: usize,
        /// How many there are.
        count: usize,
    },
    /// The model produced NaN or an infinity.
    #[error("non-finite value in {quantity} at x = {point:?}")]
    NonFinite {
        /// Which quantity was being computed.
        quantity: &'static str,
        /// The point at which it was evaluated.
        point: Vec<f64>,
    },
    /// A point handed to the engine contains NaN or an infinity.
    #[error("the point has a non-finite component {index}: {value}")]
    NonFinitePoint {
        /// The component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A matrix or list handed to the engine contains NaN or an infinity.
    #[error("{what} has a non-finite entry {index} (column-major): {value}")]
    NonFiniteEntry {
        /// What was checked.
        what: &'static str,
        /// Column-major index of the entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A tolerance that is not a finite number in (0, 1).
    #[error("invalid {what} {value}: must be finite and in (0, 1)")]
    InvalidTolerance {
        /// Which tolerance.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A scale (a unit, the width of a state) that is not a finite positive number.
    #[error("invalid {what} {value}: must be finite and positive")]
    InvalidScale {
        /// Which scale.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A sampling box that is empty, inverted or not finite.
    #[error("invalid domain for state {state}: [{lo}, {hi}]")]
    InvalidDomain {
        /// The state index.
        state: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Too many sample points had to be skipped, the model being non-finite there, for a
    /// verdict: fewer than [`MIN_GOOD_FRACTION`](crate::MIN_GOOD_FRACTION) of them are usable.
    #[error(
        "only {good} of {total} sample points are usable (at least {needed} needed): the model is not finite on most of its domain"
    )]
    TooFewSamples {
        /// Points where every quantity was finite.
        good: usize,
        /// Points drawn.
        total: usize,
        /// The minimum for a verdict.
        needed: usize,
    },
    /// A count that must be positive (samples, points) is zero.
    #[error("{what} must be at least 1")]
    EmptyCount {
        /// What is counted.
        what: &'static str,
    },
    /// A range of orders lo..=hi whose lowest order exceeds its highest: a table of no orders.
    #[error("the orders {lowest}..={highest} are empty: the lowest exceeds the highest")]
    EmptyOrders {
        /// The lowest order asked for, lo.
        lowest: usize,
        /// The highest order asked for, hi.
        highest: usize,
    },
    /// Two states, inputs or outputs share a name.
    #[error("duplicate {what} name {name:?}")]
    DuplicateName {
        /// States, inputs or outputs.
        what: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A computation asked for as a compiled program was not compiled (its graph has a guard,
    /// reads a value or holds a linear solve: see `GraphBatch::is_compiled`).
    #[error("{what} is not compiled: it has no program to write out")]
    NotCompiled {
        /// The computation.
        what: String,
    },
    /// A name that must be a Rust identifier is not one.
    #[error("{name:?} is not a Rust identifier (ASCII letters, digits and _, not a keyword)")]
    InvalidIdentifier {
        /// The name given.
        name: String,
    },
    /// A matrix given as an orthogonal change of coordinates is not orthogonal.
    #[error("the change of coordinates is not orthogonal: max |QᵀQ − I| = {deviation:e}")]
    NotOrthogonal {
        /// The largest entry of |QᵀQ − I|.
        deviation: f64,
    },
    /// faer's SVD did not converge (faer's `SvdError` is not an `std::error::Error`).
    #[error("the SVD of a {rows}x{cols} matrix did not converge")]
    SvdNoConvergence {
        /// Rows of the matrix.
        rows: usize,
        /// Columns of the matrix.
        cols: usize,
    },
    /// The recorded graph of a composed system does not hold at the point: the model took
    /// another branch there, and a composed system cannot record it again.
    #[error(
        "{system}: the recorded graph does not hold at x = {point:?} (another branch of the \
         model); a model that branches is followed across its branches when it is given as \
         System::record(model), which can record it again there"
    )]
    OutsideRecording {
        /// The system.
        system: String,
        /// The point.
        point: Vec<f64>,
    },
    /// A derivative table of a runtime system has no graph that holds at every point: the
    /// system's graph holds only where its guards do (or only at its recording point), or the
    /// table's Taylor sweep reads values (the sign of |u|, the pivots of a solve). The table is
    /// then computed point by point.
    #[error("{system}: {table} has no graph valid at every point ({reason})")]
    NoTableGraph {
        /// The system.
        system: String,
        /// The table: L_f^k h, L_g L_f^k h or ad_f^k g.
        table: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The runtime graph could not be built or evaluated.
    #[error(transparent)]
    Graph(lieflow_graph::GraphError),
}

/// A graph error as the engine's: an order beyond the graph's memory bound is the engine's
/// [`LieError::OrderTooHigh`], whichever bound it met first.
impl From<lieflow_graph::GraphError> for LieError {
    fn from(error: lieflow_graph::GraphError) -> Self {
        match error {
            lieflow_graph::GraphError::OrderTooHigh { order, max } => {
                LieError::OrderTooHigh { order, max }
            }
            other => LieError::Graph(other),
        }
    }
}

/// Shorthand for results of the engine.
pub type Result<T> = std::result::Result<T, LieError>;
