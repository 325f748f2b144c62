//! # lieflow-core: exact Lie derivatives and Lie brackets
//!
//! The engine of [lieflow](https://github.com/lieflow/lieflow). A control-affine system
//!
//! ```math
//! \dot x = f(x) + \sum_{j=1}^{m} g_j(x)\, u_j, \qquad y = h(x)
//! ```
//!
//! is written once, generically over a [`Scalar`] (any num-dual number or a Taylor [`Jet`]),
//! and the engine returns its Lie derivatives $L_f^k h$, mixed derivatives $L_g L_f^k h$, Lie
//! brackets $\operatorname{ad}_f^k g$ and the ranks of the distributions they span — exactly, by automatic
//! differentiation, at orders chosen at run time.
//!
//! ## A first system
//!
//! The kinematic unicycle $\dot x = v \cos\theta$, $\dot y = v \sin\theta$, $\dot\theta = \omega$ with
//! output $(x, y)$:
//!
//! ```
//! use lieflow_core::{ControlAffine, Domain, Scalar, Signature};
//!
//! struct Unicycle(Signature);
//!
//! impl ControlAffine for Unicycle {
//!     fn signature(&self) -> &Signature { &self.0 }
//!     fn drift<S: Scalar>(&self, _x: &[S], f: &mut [S]) { f.fill(S::zero()) }
//!     fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
//!         let (s, c) = x[2].sin_cos();
//!         g.copy_from_slice(&[c, s, S::zero(), S::zero(), S::zero(), S::one()]);
//!     }
//!     fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) { y.copy_from_slice(&x[..2]) }
//! }
//!
//! # fn main() -> lieflow_core::Result<()> {
//! let domain = Domain::cube(3, 3.0)?;
//! let unicycle = Unicycle(Signature::new("unicycle", &["x", "y", "theta"], &["v", "omega"],
//!                                        &["x", "y"], domain)?);
//! let x = [0.0, 0.0, 0.5];
//!
//! // The decoupling matrix [L_gj h_i] at x: rows (cos θ, 0) and (sin θ, 0) — singular.
//! let a = &lieflow_core::mixed_lie_derivatives(&unicycle, &x, 0)?[0];
//! assert_eq!(a[(0, 0)], 0.5f64.cos());
//! assert_eq!(a[(1, 1)], 0.0);
//!
//! // [g_v, g_omega] = (sin θ, −cos θ, 0): the unicycle is not involutive but accessible.
//! use lieflow_core::{InputFields, LieWord};
//! let bracket = LieWord::bracket(LieWord::Generator(0), LieWord::Generator(1));
//! let v = bracket.eval_at(&InputFields(&unicycle), &x)?;
//! assert!((v[0] - 0.5f64.sin()).abs() < 1e-15 && (v[1] + 0.5f64.cos()).abs() < 1e-15);
//! # Ok(())
//! # }
//! ```
//!
//! ## The concepts, in the order you meet them
//!
//! - [`Scalar`]: `DualNum<Primitive = f64> + Copy`. Models are generic over it.
//! - [`SmoothMap`]: a map $\mathbb{R}^n \to \mathbb{R}^p$ with a generic `eval`; vector fields are square ones.
//!   [`ControlAffine`] systems expose theirs as [`Drift`], [`InputField`] and [`Output`].
//! - [`LieDerivative`] ($L_X h = \frac{\partial h}{\partial x} X$) and [`LieBracket`]
//!   ($[X, Y] = \frac{\partial Y}{\partial x} X - \frac{\partial X}{\partial x} Y$, the convention of
//!   Isidori and of Yun & Yamamoto) are
//!   `SmoothMap`s again, so they nest.
//! - [`System`]: the runtime form of every system, one recorded graph of `f64` operations
//!   (f, the columns of g, h), shareable and composable at run time. Its derivatives have
//!   orders, depths and dimensions chosen at run time, with no other limit than memory:
//!   [`lie_derivatives`], [`mixed_lie_derivatives`] and [`ad_sequence`] record any model into
//!   it, the `_batch` functions and [`GraphBatch`] compile its tables for many points.
//! - [`FieldFamily`] and [`LieWord`]: iterated brackets of runtime shape, for distributions.
//! - [`numerical_rank`] with a [`RankPolicy`] (faer SVD, unit-free scaling, the margin reported),
//!   [`involutivity_at`], [`involutive_closure`] and [`accessibility`] (the Lie algebra rank
//!   condition), decided over seeded [`Sampling`] points of the system's [`Domain`].
//!
//! Every fallible function returns [`Result`] with a [`LieError`] that carries the numbers
//! behind it; nothing panics on user input.

mod accessibility;
mod batch;
mod bracket;
mod closure;
mod compiled;
mod compiled_words;
mod derivatives;
mod distribution;
mod domain;
mod error;
mod f64_fn;
mod family;
mod graph_batch;
mod graph_system;
mod jacobian;
mod jet;
mod lie_derivative;
mod lie_word;
mod map;
mod orthogonal;
mod recorded_family;
mod rescaled;
mod scalar;
mod system;
mod term_sizes;
mod word_hash;

pub use accessibility::{AccessibilityReport, Algebra, accessibility};
pub use bracket::{LieBracket, bracket_from_parts, bracket_with_terms, check_scales};
pub use closure::{
    ClosureReport, InvolutivityReport, MIN_GOOD_FRACTION, enough_samples, ideal_closure,
    involutive_closure, involutivity_at, majority, span_at, span_with_terms_at,
};
pub use compiled_words::CompiledWords;
pub use derivatives::{
    ad_sequence, ad_sequence_batch, lie_derivatives, lie_derivatives_batch, mixed_lie_derivatives,
    mixed_lie_derivatives_batch,
};
pub use distribution::{RankPolicy, RankReport, numerical_rank, numerical_rank_with_terms};
pub use domain::{Domain, Sampling, SplitMix64};
pub use error::{LieError, Result};
pub use family::{FieldFamily, InputFields, SystemFields};
pub use graph_batch::GraphBatch;
pub use graph_system::{System, TableGraph};
pub use jacobian::jacobian;
pub use jet::Jet;
pub use lie_derivative::LieDerivative;
pub use lie_word::LieWord;
/// The runtime graph a [`System`] is recorded into.
pub use lieflow_graph as graph;
pub use map::{MAX_TABLE_BYTES, SmoothMap, eval_at};
pub use orthogonal::OrthogonalChange;
pub use recorded_family::RecordedFamily;
pub use rescaled::Rescaled;
pub use scalar::Scalar;
pub use system::{ControlAffine, Drift, InputField, Output, Signature};
