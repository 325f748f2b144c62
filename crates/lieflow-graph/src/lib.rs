//! # lieflow-graph: the runtime form of a system
//!
//! A model — a Rust function generic over the scalar, or a model file — is recorded once into
//! a [`Graph`]: a list of `f64` operations in topological order, with the system's states as
//! inputs and its parameters as named values that can change without recording again. The
//! graph is plain data (`Send + Sync`, shared with `Arc`), and everything lieflow derives from
//! a system is a function of it:
//!
//! - [`eval()`]: the values at a point, on `f64` or on any num-dual number;
//! - [`taylor`]: univariate Taylor propagation at an order chosen at run time — the
//!   coefficients of h(x(t)) along the flow of f, from which L_f^k h(x₀) = k!·[h(x(t))]_k, and
//!   with a tangent the mixed derivatives L_g L_f^k h;
//! - [`jvp`]: forward mode as a graph → graph transform — Lie derivatives L_X h = (∂h/∂x)·X,
//!   Lie brackets [X, Y] = (∂Y/∂x)·X − (∂X/∂x)·Y and Jacobians are graphs again, so they nest to
//!   any depth with no type growing;
//! - [`magnitude`]: the size of the terms behind every value, as a graph again, so that a
//!   quantity that vanishes identically is told from round-off by the terms that produced it;
//! - [`Op::Solve`]: the linear solve X = A⁻¹B as one node (one factorization per point, with
//!   its own Taylor and tangent rules), so feedback laws u = A(x)⁻¹(v − b(x)) compose into new
//!   graphs.
//!
//! A [`Builder`] merges repeated nodes and folds constants as the graph grows. Branches the
//! recording took are kept as [`Guard`]s: the graph is exact where they hold.

mod error;
pub mod eval;
mod graph;
mod guard;
pub mod jvp;
mod lu;
pub mod magnitude;
mod op;
mod program;
pub mod record;
pub mod taylor;

pub use error::{GraphError, Result};
pub use eval::eval;
pub use graph::{Builder, Graph};
pub use guard::{Guard, Side};
pub use op::{Fun, Id, Op, Operands};
pub use program::Program;
