//! Layer 3 of the geometry: the distance queries, on the layouts of layer 2 (`layout`) and
//! the hierarchies of layer 1 (`build`).
//!
//! In order (a file uses only the lower layers and those before it): `search.rs` (the state of
//! a branch and bound), `descend.rs` (the descent over two hierarchies), `descend_blocks.rs`
//! (small pairs compared leaf to leaf), `compare_lattice.rs` (leaves against a grid in O(1)), `compare_solid.rs` (balls against an
//! obstacle's primitive, exactly),
//! `root_stage.rs` (the first level), `distance.rs` (the result), `scratch.rs` (reused
//! buffers), `distance_robot_environment.rs`, `distance_self.rs`, `distance_plane.rs` (the exact
//! support plane), `brute_force.rs` (the
//! references), `distance_batch.rs`.

pub mod brute_force;
pub(crate) mod compare_lattice;
pub(crate) mod compare_solid;
pub(crate) mod descend;
pub(crate) mod descend_blocks;
pub mod distance;
pub mod distance_batch;
pub mod distance_plane;
pub mod distance_robot_environment;
pub mod distance_self;
pub(crate) mod root_stage;
pub mod scratch;
pub(crate) mod search;
