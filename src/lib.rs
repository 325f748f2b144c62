#![doc = include_str!("../README.md")]
//!
//! ## Crates
//!
//! - [`core`] (`lieflow-core`): scalars, jets, maps and systems; Lie derivatives, brackets and
//!   distributions.
//! - [`analysis`] (`lieflow-analysis`): relative degrees, decoupling, input-state
//!   linearizability, normal form and zero dynamics.
//! - [`models`] (`lieflow-models`): the Yun–Yamamoto mobile robot and textbook systems.
//! - [`guide`]: the tutorial, from a first system to a dynamic compensator.

#[doc = include_str!("../docs/guide.md")]
pub mod guide {}

pub use lieflow_analysis as analysis;
pub use lieflow_core as core;
pub use lieflow_models as models;
