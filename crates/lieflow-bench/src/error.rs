//! The benchmark's errors: bad command lines, unreadable files, engine errors, and results
//! that do not match the reference values.

use std::path::PathBuf;

use lieflow_core::LieError;

/// Everything that stops the benchmark.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A flag that the program does not know.
    #[error(
        "unknown argument `{arg}` (usage: lieflow-bench --out DIR [--workloads W1,W3] [--threads N] [--paths graph,generated] [--models kin,dyn] [--expected FILE])"
    )]
    UnknownArgument {
        /// The argument as given.
        arg: String,
    },
    /// A flag without its value.
    #[error("`{flag}` needs a value")]
    MissingValue {
        /// The flag.
        flag: &'static str,
    },
    /// `--out` was not given.
    #[error("`--out DIR` is required")]
    MissingOut,
    /// A workload name that is not W1, W1_k, W2, W3, W4 or W5.
    #[error("unknown workload `{name}` (known: W1, W1_k, W2, W3, W4, W5)")]
    UnknownWorkload {
        /// The name as given.
        name: String,
    },
    /// A robot model that is not `kin` or `dyn`.
    #[error("unknown model `{name}` (known: kin, dyn)")]
    UnknownModel {
        /// The name as given.
        name: String,
    },
    /// A path that is not `graph` or `generated`.
    #[error("unknown path `{name}` (known: graph, generated)")]
    UnknownPath {
        /// The name as given.
        name: String,
    },
    /// A thread count that is not a positive integer.
    #[error("`--threads` takes a positive integer, not `{value}`")]
    BadThreads {
        /// The value as given.
        value: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The reference file is not valid JSON.
    #[error("{path}: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: serde_json::Error,
    },
    /// The reference file lacks a value the check needs.
    #[error("the reference values have no usable `{key}`")]
    MissingReference {
        /// The JSON path of the value.
        key: String,
    },
    /// A generated point differs from the reference bit pattern.
    #[error(
        "point set {set}: point {point}, component {component} is {found:e}, the reference is {expected:e}"
    )]
    PointMismatch {
        /// The point set.
        set: String,
        /// The point index.
        point: usize,
        /// The component index.
        component: usize,
        /// The generated value.
        found: f64,
        /// The reference value.
        expected: f64,
    },
    /// A result differs from the reference (or from the single-point functions) beyond the
    /// tolerance.
    #[error(
        "{key}: point {point}, quantity {quantity}: normwise relative error {err:.3e} exceeds {tol:e} (against {against})"
    )]
    Mismatch {
        /// The array key (`W1/kin`, …) and path.
        key: String,
        /// What the result was compared with.
        against: &'static str,
        /// The point index.
        point: usize,
        /// The quantity index within the point.
        quantity: usize,
        /// The error.
        err: f64,
        /// The tolerance.
        tol: f64,
    },
    /// A rank differs from the expected one.
    #[error("{key}: point {point} has rank {found}, expected {expected}")]
    RankMismatch {
        /// The array key and path.
        key: String,
        /// The point index.
        point: usize,
        /// The rank found.
        found: usize,
        /// The rank expected.
        expected: usize,
    },
    /// A generated function compiled into the bench is not the source of its table now: the
    /// build's generated code is stale, or the table has none.
    #[error("{name}: the generated function compiled into the bench is {problem}")]
    Generated {
        /// The function's name.
        name: String,
        /// What is wrong.
        problem: &'static str,
    },
    /// A generated function's batch differs from the graph path's in a bit.
    #[error("{key}: point {point}, value {quantity} is {found:e}, the graph path's {expected:e}")]
    NotBitIdentical {
        /// The record's label.
        key: String,
        /// The point index.
        point: usize,
        /// The value's index within the point.
        quantity: usize,
        /// The generated function's value.
        found: f64,
        /// The graph path's value.
        expected: f64,
    },
    /// rustc could not be run on a generated source, or failed on it.
    #[error("rustc on the generated {name}: {detail}")]
    Rustc {
        /// The function's name.
        name: String,
        /// What went wrong.
        detail: String,
    },
    /// The model file of the model-file measurement does not compile.
    #[error(transparent)]
    ModelFile(#[from] lieflow_expr::ModelError),
    /// The engine refused a computation.
    #[error(transparent)]
    Lie(#[from] LieError),
    /// The rayon pool could not be built.
    #[error("thread pool: {0}")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
}

/// The benchmark's result type.
pub type Result<T> = std::result::Result<T, BenchError>;
