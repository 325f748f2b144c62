//! The paper's claims, one file each, in the order of the paper.

mod center_point;
mod constraints;
mod dynamic_feedback;
mod dynamics;
mod internal_motion;
mod look_ahead;
mod normal_form;
mod theorem_1;

pub(crate) use center_point::center_point;
pub(crate) use constraints::constraints;
pub(crate) use dynamic_feedback::dynamic_feedback;
pub(crate) use dynamics::dynamics;
pub use internal_motion::REFERENCE_SPEED;
pub(crate) use internal_motion::{InternalMotionErrata, internal_motion};
pub(crate) use look_ahead::look_ahead;
pub(crate) use normal_form::normal_form;
pub(crate) use theorem_1::{corollary_1, theorem_1};
