//! Fuzz targets of the safeplan engine, as plain functions of the fuzzer's bytes.
//!
//! `fuzz_targets/*.rs` hand each function to libFuzzer (`make fuzz`, cargo-fuzz); the engine's
//! test `crates/safeplan/tests/fuzz_corpus.rs` replays `fuzz/corpus/<target>/*` through the
//! same functions on stable Rust, so the seeded corpus runs in `make test`.
//!
//! A target returns normally for every input: an `Err` from the engine is a clean refusal. It
//! panics (a crash to the fuzzer) when the engine panics, or when an invariant that a user
//! relies on fails (hierarchical distance differs from brute force, a planned waypoint
//! collides, a validated model gives non-finite kinematics).

#![allow(clippy::needless_range_loop)]

#[path = "input.rs"]
pub mod input;
#[path = "known_issues.rs"]
pub mod known_issues;
#[path = "scene.rs"]
pub mod scene;
#[path = "target_distance.rs"]
mod target_distance;
#[path = "target_model.rs"]
mod target_model;
#[path = "target_planner.rs"]
mod target_planner;
#[path = "target_sphere_tree.rs"]
mod target_sphere_tree;
#[path = "target_urdf.rs"]
mod target_urdf;

pub use target_distance::distance_query;
pub use target_model::model_builder;
pub use target_planner::planner_entry;
pub use target_sphere_tree::sphere_tree;
pub use target_urdf::urdf_parser;

/// A fuzz target: a function of the fuzzer's bytes.
pub type Target = fn(&[u8]);

/// Every target by the name of its corpus folder and its `fuzz_targets/` file.
pub const TARGETS: [(&str, Target); 5] = [
    ("urdf_parser", urdf_parser),
    ("model_builder", model_builder),
    ("sphere_tree", sphere_tree),
    ("distance_query", distance_query),
    ("planner_entry", planner_entry),
];
