//! Layer 2 of the geometry: what the queries read, laid out once from the hierarchies of
//! layer 1 (`build`). Nothing here runs a query.
//!
//! In order (a file uses only `build` and those before it): `leaf_block.rs` (leaves depth
//! first, each node's run of them), `link_capsule.rs` (a capsule around a link's leaves),
//! `leaf_lattice.rs` (the grid of a primitive's leaves, and leaves on a line),
//! `solid.rs` (an obstacle's primitives, measured exactly), `tree_layout.rs` (a hierarchy's
//! blocks, grids and solids), `environment.rs` (obstacles, people,
//! exclusions), `self_pairs.rs` (the link pairs self distance checks), `robot_geometry.rs`.

pub mod environment;
pub(crate) mod leaf_block;
pub(crate) mod leaf_lattice;
pub(crate) mod link_capsule;
pub mod robot_geometry;
pub(crate) mod self_pairs;
pub(crate) mod solid;
pub(crate) mod tree_layout;
