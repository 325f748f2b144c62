//! # lieflow-expr: model files
//!
//! A control-affine system $\dot x = f(x) + \sum_j g_j(x) u_j$, $y = h(x)$ written as a TOML file
//! (the format is documented in `docs/model-format.md`), compiled once straight into the
//! engine's runtime form, a [`System`](lieflow_core::System) — so the Lie derivatives of a
//! model file are as exact as those of a model written in Rust, and computed on the same
//! graph.
//!
//! ```
//! use lieflow_core::{ControlAffine, lie_derivatives, mixed_lie_derivatives};
//! use lieflow_expr::ExprModel;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let text = r#"
//! name = "unicycle"
//! states = ["x", "y", "theta"]
//! inputs = ["v", "omega"]
//! params = { L = 0.5 }
//! defs = { px = "x + L*cos(theta)" }
//! f = ["0", "0", "0"]
//! g = [["cos(theta)", "sin(theta)", "0"], ["0", "0", "1"]]
//! h = ["px", "y + L*sin(theta)"]
//! domain = { theta = [-3.0, 3.0] }
//! "#;
//! let model = ExprModel::parse(text, "unicycle.toml")?;
//! assert_eq!(model.signature().n(), 3);
//!
//! // The decoupling matrix of the look-ahead point: [[cos θ, −L sin θ], [sin θ, L cos θ]].
//! let x = [0.1, 0.2, 0.7];
//! let a = &mixed_lie_derivatives(&model, &x, 0)?[0];
//! assert!((a[(0, 1)] + 0.5 * 0.7f64.sin()).abs() < 1e-15);
//! assert!((a[(1, 0)] - 0.7f64.sin()).abs() < 1e-15);
//!
//! // Errors name the file, the line and the column.
//! let bad = text.replace("L*sin(theta)", "L*sin(theta, x)");
//! let error = ExprModel::parse(&bad, "unicycle.toml").unwrap_err();
//! assert_eq!(
//!     error.to_string(),
//!     "unicycle.toml:9:19: function `sin` takes 1 argument(s), found 2"
//! );
//! # let _ = lie_derivatives(&model, &x, 2)?;
//! # Ok(())
//! # }
//! ```
//!
//! The pieces, in the order a file goes through them:
//!
//! - [`parse::parse_expression`]: the expression grammar (winnow), `^` right-associative and
//!   above unary minus, total on every input;
//! - [`emit`]: every expression compiled into one graph (defs computed once, parameters
//!   as graph parameters but where they fix an exponent);
//! - [`ExprModel`]: the file compiled, its graph a [`System`](lieflow_core::System)
//!   ([`ExprModel::system`]), with [`ExprModel::diagnose`] naming the expression behind a
//!   non-finite value;
//! - [`ExprMap`]: a list of expressions as a [`SmoothMap`](lieflow_core::SmoothMap);
//! - [`ModelFile`]: a model's parts as text, printed as a model file, and
//!   [`ModelFile::from_system`]: any runtime system's graph written as one (defs for the
//!   nodes read more than once);
//! - [`ModelError`]: every error with its file, line, column and what was expected.

pub mod ast;
mod compile;
mod diagnose;
mod document;
pub mod emit;
mod error;
mod from_system;
pub mod function;
mod map;
mod model;
pub mod parse;
mod source;
mod writer;

pub use diagnose::NonFiniteExpression;
pub use error::{ErrorKind, Location, ModelError, Result};
pub use from_system::PrintError;
pub use map::ExprMap;
pub use model::{DEFAULT_INTERVAL, ExprModel};
pub use writer::ModelFile;
