//! The robot model: a serial chain of revolute and prismatic joints with mass properties,
//! collision geometry and joint limits. Immutable once built; every builder validates.
//!
//! In order (a file uses only those before it): `joint.rs`, `joint_shape.rs` (what FK may
//! skip), `link.rs`, `options.rs`, `validate.rs`, `model.rs` (the `Robot`), `dh.rs`,
//! `urdf_tree.rs`, `srdf.rs`, `urdf.rs`, `builtin.rs`. This file only declares and re-exports.

pub mod builtin;
pub mod dh;
pub(crate) mod joint;
pub(crate) mod joint_shape;
pub(crate) mod link;
pub(crate) mod model;
pub(crate) mod options;
pub mod srdf;
pub mod urdf;
mod urdf_tree;
mod validate;

pub use joint::{Joint, JointKind, JointLimits};
pub use joint_shape::JointShape;
pub use link::Link;
pub use model::{LinkPart, MergedInto, Robot, LIMIT_TOLERANCE};
pub use options::{InertiaMeasure, RobotOptions};
