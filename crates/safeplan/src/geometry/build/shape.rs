//! Collision primitives, in the frame of the object that carries them.

use crate::error::{Error, Result};
use crate::limits::{self, MAX_OBJECT_SIZE};
use crate::math::{distance, Pose, Vec3};

/// A solid collision primitive. Coordinates are in the frame of its owner (a link or the world).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A ball of `radius` [m] around `center` [m].
    Sphere {
        /// Centre [m].
        center: Vec3,
        /// Radius [m].
        radius: f64,
    },
    /// All points within `radius` [m] of the segment from `a` to `b` [m].
    Capsule {
        /// First end of the axis [m].
        a: Vec3,
        /// Second end of the axis [m].
        b: Vec3,
        /// Radius [m].
        radius: f64,
    },
    /// A box with `half_extents` [m] along the axes of `pose` (owner_from_box).
    Cuboid {
        /// Owner-from-box pose; the box is centred on its origin.
        pose: Pose,
        /// Half side lengths [m], all positive.
        half_extents: Vec3,
    },
    /// A solid cylinder of `radius` [m] around the z axis of `pose` (owner_from_cylinder),
    /// from `-half_height` to `half_height` [m] along it: an exact primitive (flat ends), not a
    /// capsule.
    Cylinder {
        /// Owner-from-cylinder pose; the cylinder is centred on its origin, its axis local z.
        pose: Pose,
        /// Radius [m].
        radius: f64,
        /// Half the length along the axis [m].
        half_height: f64,
    },
}

impl Shape {
    /// Checks that every size is finite, positive and at most `MAX_OBJECT_SIZE`, every
    /// coordinate finite and at most `MAX_COORDINATE` in magnitude, and a box's rotation a
    /// rotation (`crate::limits`); `field` names the shape in errors.
    pub fn validate(&self, field: &str) -> Result<()> {
        let at = |name: &str| format!("{field}.{name}");
        match self {
            Shape::Sphere { center, radius } => {
                limits::coordinates(&at("center"), center)?;
                limits::size(&at("radius"), *radius, MAX_OBJECT_SIZE)
            }
            Shape::Capsule { a, b, radius } => {
                limits::coordinates(&at("a"), a)?;
                limits::coordinates(&at("b"), b)?;
                limits::size(&at("radius"), *radius, MAX_OBJECT_SIZE)?;
                let length = distance(*a, *b);
                if length > MAX_OBJECT_SIZE {
                    return Err(Error::scene(
                        at("length"),
                        length,
                        format!(
                            "the axis must be at most {MAX_OBJECT_SIZE:e} m long (MAX_OBJECT_SIZE, ours)"
                        ),
                    ));
                }
                Ok(())
            }
            Shape::Cuboid { pose, half_extents } => {
                limits::coordinates(&at("pose.translation"), &pose.translation)?;
                limits::rotation(&at("pose.rotation"), &pose.rotation)?;
                for (axis, h) in ["x", "y", "z"].iter().zip(half_extents) {
                    limits::size(&at(&format!("half_extents.{axis}")), *h, 0.5 * MAX_OBJECT_SIZE)?;
                }
                Ok(())
            }
            Shape::Cylinder { pose, radius, half_height } => {
                limits::coordinates(&at("pose.translation"), &pose.translation)?;
                limits::rotation(&at("pose.rotation"), &pose.rotation)?;
                limits::size(&at("radius"), *radius, MAX_OBJECT_SIZE)?;
                limits::size(&at("half_height"), *half_height, 0.5 * MAX_OBJECT_SIZE)
            }
        }
    }

    /// The same shape expressed in the parent frame of `parent_from_owner`.
    pub fn transformed(&self, parent_from_owner: &Pose) -> Shape {
        match self {
            Shape::Sphere { center, radius } => {
                Shape::Sphere { center: parent_from_owner.transform_point(*center), radius: *radius }
            }
            Shape::Capsule { a, b, radius } => Shape::Capsule {
                a: parent_from_owner.transform_point(*a),
                b: parent_from_owner.transform_point(*b),
                radius: *radius,
            },
            Shape::Cuboid { pose, half_extents } => {
                Shape::Cuboid { pose: parent_from_owner.compose(pose), half_extents: *half_extents }
            }
            Shape::Cylinder { pose, radius, half_height } => Shape::Cylinder {
                pose: parent_from_owner.compose(pose),
                radius: *radius,
                half_height: *half_height,
            },
        }
    }
}
