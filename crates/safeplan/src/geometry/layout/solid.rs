//! An obstacle's primitives as the queries measure them: exactly (`build::distance_ball_shape`),
//! each with the axis-aligned box around it for pruning. The obstacle's hierarchy of balls
//! stands out of a box's faces and a cylinder's rim; measuring the primitive itself at the
//! leaves makes the distance to an obstacle the true distance of the robot's finest balls to
//! its primitives (ours): no start or goal beside a shelf touches the covering instead, and
//! the distance is still the lower bound that certified edges need.

use crate::geometry::build::shape::Shape;
use crate::geometry::build::sphere_tree::SphereTree;
use crate::math::Vec3;

/// Slack [m] by which a solid's box is grown past its rounding (ours: far above the rounding
/// of the box's corners, ~1e-16 m, far below any clearance that matters).
const BOX_SLACK: f64 = 1e-12;

/// One primitive of an obstacle, measured exactly.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Solid {
    /// The primitive (world frame).
    pub shape: Shape,
    /// Lower and upper corners of an axis-aligned box around it [m] (world frame).
    pub lo: Vec3,
    pub hi: Vec3,
    /// The level its distances are reported at: the finest level of its hierarchy.
    pub level: u32,
}

impl Solid {
    /// The primitives of `tree`, one solid each; empty for a hierarchy over explicit balls
    /// (whose balls are the primitives, measured exactly already).
    pub fn of(tree: &SphereTree) -> Vec<Solid> {
        let level = tree.depth().saturating_sub(1) as u32;
        tree.primitives()
            .iter()
            .map(|(shape, _)| {
                let (lo, hi) = bounding_box(shape);
                Solid { shape: shape.clone(), lo, hi, level }
            })
            .collect()
    }
}

/// An axis-aligned box around `shape` [m], grown by `BOX_SLACK`.
fn bounding_box(shape: &Shape) -> (Vec3, Vec3) {
    let (center, half): (Vec3, Vec3) = match shape {
        Shape::Sphere { center, radius } => (*center, [*radius; 3]),
        Shape::Capsule { a, b, radius } => {
            ([0, 1, 2].map(|k| 0.5 * (a[k] + b[k])), [0, 1, 2].map(|k| 0.5 * (a[k] - b[k]).abs() + radius))
        }
        Shape::Cuboid { pose, half_extents: h } => {
            let r = &pose.rotation;
            (pose.translation, [0, 1, 2].map(|k| (0..3).map(|j| r[k][j].abs() * h[j]).sum()))
        }
        Shape::Cylinder { pose, radius, half_height } => {
            // Along world axis k: the axis (column 2) contributes |u_k| h, the end discs
            // r sqrt(1 - u_k^2).
            let r = &pose.rotation;
            let across = |u: f64| radius * (1.0 - u * u).max(0.0).sqrt();
            (pose.translation, [0, 1, 2].map(|k| r[k][2].abs() * half_height + across(r[k][2])))
        }
    };
    ([0, 1, 2].map(|k| center[k] - half[k] - BOX_SLACK), [0, 1, 2].map(|k| center[k] + half[k] + BOX_SLACK))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::build::distance_ball_shape::ball_shape_distance;
    use crate::geometry::build::tree_settings::TreeSettings;
    use crate::math::{rpy, Pose};

    #[test]
    fn every_primitive_lies_in_its_box() {
        let pose = Pose::new(rpy(0.4, -1.1, 0.3), [0.2, -0.1, 0.5]);
        let shapes = [
            Shape::Cylinder { pose, radius: 0.1, half_height: 0.3 },
            Shape::Cuboid { pose, half_extents: [0.3, 0.1, 0.05] },
            Shape::Capsule { a: [0.0; 3], b: [0.3, -0.2, 0.1], radius: 0.05 },
        ];
        let tree = SphereTree::from_shapes(&shapes, &TreeSettings::default()).unwrap();
        let solids = Solid::of(&tree);
        assert_eq!(solids.len(), 3);
        for s in &solids {
            // Points on a grid over the box's outside are off the primitive.
            for i in 0..=20 {
                for j in 0..=20 {
                    let t = [i as f64 / 20.0, j as f64 / 20.0];
                    for (k, side) in [(0, s.lo), (0, s.hi), (1, s.lo), (1, s.hi), (2, s.lo), (2, s.hi)] {
                        let mut p = [0.0; 3];
                        let (u, v) = ((k + 1) % 3, (k + 2) % 3);
                        p[k] = side[k];
                        p[u] = s.lo[u] + t[0] * (s.hi[u] - s.lo[u]);
                        p[v] = s.lo[v] + t[1] * (s.hi[v] - s.lo[v]);
                        assert!(ball_shape_distance(p, 0.0, &s.shape) >= 0.0, "{p:?} {:?}", s.shape);
                    }
                }
            }
        }
    }
}
