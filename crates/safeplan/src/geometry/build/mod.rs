//! Layer 1 of the geometry: collision primitives and their coverings by balls, one level finer
//! per split, and the sphere hierarchy built from them (the data structure only). Nothing here
//! knows of the layouts or queries above it.
//!
//! In order (a file uses only those before it): `shape.rs`, `ball.rs`,
//! `distance_ball_ball.rs` (the one measure between two balls), `distance_ball_shape.rs` (a ball
//! against a primitive, exactly), `tree_settings.rs`,
//! `cover.rs` (splitting primitives), `tree_budget.rs` (sizes counted before building),
//! `sphere_tree.rs`.

pub mod ball;
pub mod cover;
pub mod distance_ball_ball;
pub mod distance_ball_shape;
pub mod shape;
pub mod sphere_tree;
pub mod tree_budget;
pub mod tree_settings;
