//! Collision primitives, in the frame of the object that carries them.

use crate::error::{Error, Result};
use crate::math::{Pose, Vec3};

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
}

impl Shape {
    /// Checks that every size is finite and positive; `field` names the shape in errors.
    pub fn validate(&self, field: &str) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::scene(format!("{field}.{name}"), v, "must be finite and > 0"))
            }
        };
        let finite = |name: &str, p: &Vec3| {
            if p.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(Error::scene(format!("{field}.{name}"), format!("{p:?}"), "must be finite"))
            }
        };
        match self {
            Shape::Sphere { center, radius } => {
                finite("center", center)?;
                positive("radius", *radius)
            }
            Shape::Capsule { a, b, radius } => {
                finite("a", a)?;
                finite("b", b)?;
                positive("radius", *radius)
            }
            Shape::Cuboid { pose, half_extents } => {
                if !pose.is_finite() {
                    return Err(Error::scene(format!("{field}.pose"), "non-finite", "must be finite"));
                }
                for (axis, h) in ["x", "y", "z"].iter().zip(half_extents) {
                    positive(&format!("half_extents.{axis}"), *h)?;
                }
                Ok(())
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
        }
    }
}
