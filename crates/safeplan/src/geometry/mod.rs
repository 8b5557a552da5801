//! Geometry: collision primitives, sphere hierarchies and distance queries (Sec. 2.1.3).
//!
//! Every object — a robot link, an obstacle, a body region of a person — is a tree of
//! enveloping balls ([`SphereTree`]): level 0 is one ball around the object, each deeper level
//! a finer covering whose union still contains it. [`robot_distance`] finds the smallest
//! surface distance between the posed robot's finest balls and the environment's by branch and
//! bound, refining a pair of balls only where it could still beat the best distance found.
//!
//! One file per idea: `ball.rs`, `cover.rs` (splitting primitives), `sphere_tree.rs`,
//! `tree_settings.rs`, `tree_budget.rs` (sizes counted before building), `robot_geometry.rs`, `link_capsule.rs`, `environment.rs` (obstacles, people, exclusions),
//! `root_stage.rs` (its first level), `descend.rs` (the branch and bound), `leaf_block.rs`
//! (small pairs compared leaf to leaf), `leaf_lattice.rs` (the nearest leaf of a grid in O(1)), `distance_ball_ball.rs`,
//! `distance_robot_environment.rs`, `distance_self.rs`, `distance_batch.rs`.

pub mod ball;
pub mod cover;
mod descend;
pub mod distance_ball_ball;
pub mod distance_batch;
pub mod distance_robot_environment;
pub mod distance_self;
pub mod environment;
mod leaf_block;
mod leaf_lattice;
mod link_capsule;
pub mod robot_geometry;
mod root_stage;
pub mod shape;
pub mod sphere_tree;
pub mod tree_budget;
pub mod tree_settings;

pub use ball::Ball;
pub use distance_batch::{distance_batch, distance_batch_each, DistanceQuery};
pub(crate) use distance_robot_environment::robot_distance_among;
pub use distance_robot_environment::{robot_distance, robot_distance_brute_force, Distance, DistanceScratch};
pub use distance_self::{self_distance, self_distance_brute_force};
pub use environment::{Environment, Excluded, Human, HumanRegion, ObjectRef, Obstacle};
pub use robot_geometry::RobotGeometry;
pub(crate) use root_stage::ObjectRoots;
pub use shape::Shape;
pub use sphere_tree::{Node, SphereTree};
pub use tree_budget::TreeBudget;
pub use tree_settings::TreeSettings;
