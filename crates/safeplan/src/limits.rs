//! The engine's limits on its inputs, in one place. Every value here is ours: a bound far
//! beyond any real robot or room, set so that hostile or mistyped input gets a clear error
//! naming the field, instead of overflowing a number, the stack or the memory. The README's
//! "Limits" section lists them; the checks that share them are at the end of this file.

use crate::error::{Error, Result};
use crate::math::{Mat3, Vec3};

/// Largest size of one collision primitive [m]: a radius, a box side, a capsule's axis length
/// (ours: a building is 1e2 m; past 1e3 m squared distances lose the millimetres the queries
/// need, and at 1e20 m the collision flag stops agreeing with the distance).
pub const MAX_OBJECT_SIZE: f64 = 1e3;

/// Largest magnitude of a coordinate [m]: a centre, a capsule end, a pose's translation, a
/// joint origin, a prismatic joint limit (ours: a factory hall is 1e3 m; f64 keeps 1e-10 m of
/// resolution at 1e6 m).
pub const MAX_COORDINATE: f64 = 1e6;

/// Smallest mass of a link that has mass [kg] (ours: a microgram; below it the robot's centre
/// of mass, a sum of m c over a subnormal total, is NaN). A massless link has mass 0.
pub const MIN_LINK_MASS: f64 = 1e-9;

/// Largest mass of one link [kg] (ours: the heaviest industrial arms weigh a few tonnes; past
/// it the first moments m c overflow long before any coordinate limit).
pub const MAX_LINK_MASS: f64 = 1e6;

/// Largest departure of a primitive's rotation from orthonormal, entry by entry of R^T R - I
/// (ours: a rotation built from roll, pitch and yaw in f64 is within 1e-15).
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// Most levels a generated sphere hierarchy may have, level 0 included (ours: 8 levels split a
/// box into up to 8^7 leaves).
pub const MAX_LEVELS: usize = 8;

/// Most balls (nodes at every level) in one sphere hierarchy: one obstacle, one body region,
/// or all of a robot's links together (ours: 2^20, about 0.25 GB and a second to build;
/// a 1 m box at 7 levels has 299 593).
pub const MAX_TREE_BALLS: u64 = 1 << 20;

/// Most balls in all of a scene's obstacle and people hierarchies together, counted before any
/// is built (ours: 4 x `MAX_TREE_BALLS`, about 1 GB and a few seconds; a person and a table at
/// the default levels have a few thousand).
pub const MAX_SCENE_BALLS: u64 = 4 * MAX_TREE_BALLS;

/// Estimated memory of one ball while a hierarchy is built and kept [bytes] (ours: measured,
/// the draft, the flat node, its leaf run and its leaf coordinates).
pub const BYTES_PER_BALL: u64 = 240;

/// Most memory one sphere hierarchy may take, estimated before it is built [bytes] (ours: 256 MiB).
pub const MAX_TREE_BYTES: u64 = 256 << 20;

/// Most `<link>` elements in a URDF (ours: the largest published models, humanoids with hands,
/// have a few hundred).
pub const MAX_URDF_LINKS: usize = 10_000;

/// Most `<joint>` elements in a URDF (ours: as `MAX_URDF_LINKS`).
pub const MAX_URDF_JOINTS: usize = 10_000;

/// Deepest element nesting in a URDF document, the root `<robot>` at depth 1 (ours: URDF
/// itself nests 5 deep, robot > link > collision > geometry > box; extensions a few more).
pub const MAX_URDF_DEPTH: usize = 64;

/// Most XML nodes (elements, text, comments) the URDF parser reads (ours: a 10 000-link URDF
/// with full inertials and collisions has about 0.3 million).
pub const MAX_URDF_NODES: u32 = 2_000_000;

/// Checks that `p` is finite and within `MAX_COORDINATE` of the origin, axis by axis.
pub(crate) fn coordinates(field: &str, p: &Vec3) -> Result<()> {
    if p.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
        return Ok(());
    }
    Err(Error::scene(
        field,
        format!("{p:?}"),
        format!(
            "coordinates must be finite and at most {MAX_COORDINATE:e} m in magnitude (MAX_COORDINATE, ours)"
        ),
    ))
}

/// Checks that a size (radius, length) [m] is finite, > 0 and at most `largest` [m], which is
/// `MAX_OBJECT_SIZE` or a part of it (half a box side).
pub(crate) fn size(field: &str, v: f64, largest: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::scene(field, v, "must be finite and > 0"));
    }
    if v > largest {
        return Err(Error::scene(
            field,
            v,
            format!("must be at most {largest:e} m (objects are at most {MAX_OBJECT_SIZE:e} m, MAX_OBJECT_SIZE, ours)"),
        ));
    }
    Ok(())
}

/// Checks that `r` is a rotation: finite and R^T R = I within `ROTATION_TOLERANCE`.
pub(crate) fn rotation(field: &str, r: &Mat3) -> Result<()> {
    for a in 0..3 {
        for b in 0..3 {
            let dot: f64 = (0..3).map(|k| r[k][a] * r[k][b]).sum();
            let want = if a == b { 1.0 } else { 0.0 };
            let orthonormal = (dot - want).abs() <= ROTATION_TOLERANCE; // false for NaN
            if !orthonormal {
                return Err(Error::scene(
                    field,
                    format!("{r:?}"),
                    "must be a rotation (orthonormal, finite)",
                ));
            }
        }
    }
    Ok(())
}
