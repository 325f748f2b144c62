#![doc = include_str!("../README.md")]
//!
//! ## Crates
//!
//! - [`core`] (`lieflow-core`): scalars, jets, maps and systems; Lie derivatives, brackets and
//!   distributions.
//! - [`models`] (`lieflow-models`): the Yun–Yamamoto mobile robot and textbook systems.

pub use lieflow_core as core;
pub use lieflow_models as models;
