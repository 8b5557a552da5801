//! Geometry: collision primitives, sphere hierarchies and distance queries (Sec. 2.1.3).
//!
//! Every object — a robot link, an obstacle, a body region of a person — is a tree of
//! enveloping balls ([`SphereTree`]): level 0 is one ball around the object, each deeper level
//! a finer covering whose union still contains it. [`robot_distance`] finds the smallest
//! surface distance between the posed robot's finest balls and the environment's by branch and
//! bound, refining a pair of balls only where it could still beat the best distance found.
//!
//! Three layers, each built only on the ones below it (`tests/layers.rs` checks it):
//! - [`build`]: shapes and their coverings by balls, and the sphere hierarchy itself;
//! - [`layout`]: what queries read, laid out once from the hierarchies: leaves depth first
//!   (blocks), grids and lines of leaves, link capsules, the robot's and the environment's
//!   hierarchies;
//! - [`query`]: the distance queries: the root stage, the descent, blocks and grids compared,
//!   robot–environment, self distance, the support plane, batches, and the brute-force references.
//!
//! This file only declares and re-exports; the public names live here.

pub mod build;
pub mod layout;
pub mod query;

pub use build::{
    ball, cover, distance_ball_ball, distance_ball_shape, shape, sphere_tree, tree_budget, tree_settings,
};
pub use layout::{environment, robot_geometry};
pub use query::{distance_batch, distance_robot_environment, distance_self};

pub use build::ball::Ball;
pub use build::shape::Shape;
pub use build::sphere_tree::{Node, SphereTree};
pub use build::tree_budget::TreeBudget;
pub use build::tree_settings::TreeSettings;
pub use layout::environment::{
    AllowedPart, Environment, Excluded, Human, HumanRegion, LinkMask, ObjectRef, Obstacle,
};
pub use layout::robot_geometry::RobotGeometry;
pub use query::brute_force::{robot_distance_brute_force, self_distance_brute_force};
pub use query::distance::Distance;
pub use query::distance_batch::{distance_batch, distance_batch_each, DistanceQuery};
pub use query::distance_plane::{plane_distance, SupportPlane};
pub(crate) use query::distance_robot_environment::robot_distance_among_below;
pub use query::distance_robot_environment::{robot_distance, robot_distance_below};
pub use query::distance_self::{
    self_clearance_scaled, self_collides, self_distance, self_motion_ends, self_motion_ends_from,
};
pub(crate) use query::root_stage::ObjectRoots;
pub use query::scratch::DistanceScratch;
