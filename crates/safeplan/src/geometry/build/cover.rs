//! Coverings of primitives by balls, one level finer per split: the generator of the sphere
//! hierarchies (after Martinez-Salvador et al. 2000, as the paper uses them, Sec. 2.1.3).
//!
//! A piece of a primitive has a bounding ball and splits into smaller pieces whose union is
//! the piece: a capsule into its two halves along the axis, a box into up to eight sub-boxes
//! (every side longer than half the longest is halved, so pieces stay roughly cubic). A
//! cylinder is split as its bounding box is, each cell kept when it meets the cylinder: the
//! cells' union holds the cylinder, and each cell's ball bounds the cell's part of it, so the
//! balls cover the cylinder with an excess that shrinks with the cells (conservative, as for
//! the box; its flat ends are not rounded into a capsule). A ball does not split.

use super::ball::Ball;
use super::shape::Shape;
use crate::math::{add, mat_vec, norm, scale, sub, Pose, Vec3};

/// Longest over shortest side of a box piece that counts as compact (ours: a 2:1 box is
/// enveloped by a ball at most 1.5 times its longest half side).
pub const COMPACT_ASPECT: f64 = 2.0;

/// Part of a primitive, in the frame of the primitive's owner.
#[derive(Debug, Clone, PartialEq)]
pub enum Piece {
    /// A whole ball: never split.
    Ball(Ball),
    /// The points within `radius` [m] of the segment `a`-`b` [m].
    Capsule {
        /// First end [m].
        a: Vec3,
        /// Second end [m].
        b: Vec3,
        /// Radius [m].
        radius: f64,
    },
    /// A box with `half_extents` [m] along the axes of `pose` (owner_from_box).
    Cuboid {
        /// Owner-from-box pose.
        pose: Pose,
        /// Half side lengths [m].
        half_extents: Vec3,
    },
    /// The part of a cylinder (radius [m] around the z axis of `pose`, owner_from_cylinder)
    /// inside the cell of `half` [m] around `center` [m], both in the cylinder's frame.
    CylinderCell {
        /// Owner-from-cylinder pose.
        pose: Pose,
        /// Radius of the whole cylinder [m].
        radius: f64,
        /// Centre of the cell, cylinder frame [m].
        center: Vec3,
        /// Half side lengths of the cell [m].
        half: Vec3,
    },
}

impl Piece {
    /// The piece that is the whole of `shape`.
    pub fn from_shape(shape: &Shape) -> Piece {
        match shape {
            Shape::Sphere { center, radius } => Piece::Ball(Ball::new(*center, *radius)),
            Shape::Capsule { a, b, radius } => Piece::Capsule { a: *a, b: *b, radius: *radius },
            Shape::Cuboid { pose, half_extents } => {
                Piece::Cuboid { pose: *pose, half_extents: *half_extents }
            }
            Shape::Cylinder { pose, radius, half_height } => Piece::CylinderCell {
                pose: *pose,
                radius: *radius,
                center: [0.0; 3],
                half: [*radius, *radius, *half_height],
            },
        }
    }

    /// The smallest ball around the piece.
    pub fn bounding_ball(&self) -> Ball {
        match self {
            Piece::Ball(b) => *b,
            Piece::Capsule { a, b, radius } => {
                Ball::new(scale(0.5, add(*a, *b)), 0.5 * norm(sub(*b, *a)) + radius)
            }
            Piece::Cuboid { pose, half_extents } => Ball::new(pose.translation, norm(*half_extents)),
            Piece::CylinderCell { pose, radius, center, half } => {
                // A point of the cell's part lies within the cell's half diagonal of its centre
                // across the axis, and within |centre| + radius (it is in the disc).
                let across = (half[0].hypot(half[1])).min(center[0].hypot(center[1]) + radius);
                Ball::new(pose.transform_point(*center), across.hypot(half[2]))
            }
        }
    }

    /// True when the piece is about as thick as it is long, so that its bounding ball fits it
    /// well: a ball; a capsule piece no longer than its diameter; a box piece whose longest
    /// side is at most `COMPACT_ASPECT` times its shortest.
    pub fn is_compact(&self) -> bool {
        match self {
            Piece::Ball(_) => true,
            Piece::Capsule { a, b, radius } => norm(sub(*b, *a)) <= 2.0 * radius,
            Piece::Cuboid { half_extents: h, .. } | Piece::CylinderCell { half: h, .. } => {
                h[0].max(h[1]).max(h[2]) <= COMPACT_ASPECT * h[0].min(h[1]).min(h[2])
            }
        }
    }

    /// The pieces one level finer, whose union is this piece; empty when it does not split.
    pub fn split(&self) -> Vec<Piece> {
        match self {
            Piece::Ball(_) => Vec::new(),
            Piece::Capsule { a, b, radius } => split_capsule(*a, *b, *radius),
            Piece::Cuboid { pose, half_extents } => split_cuboid(pose, *half_extents),
            Piece::CylinderCell { .. } => {
                self.split_all().into_iter().filter(Piece::meets_its_cylinder).collect()
            }
        }
    }

    /// The pieces one level finer before cells outside their cylinder are dropped: all of one
    /// size, so `tree_budget` counts from the first (an upper bound for cylinders).
    pub fn split_all(&self) -> Vec<Piece> {
        match self {
            Piece::CylinderCell { pose, radius, center, half } => split_cuboid(&Pose::IDENTITY, *half)
                .into_iter()
                .map(|p| match p {
                    Piece::Cuboid { pose: cell, half_extents } => Piece::CylinderCell {
                        pose: *pose,
                        radius: *radius,
                        center: add(*center, cell.translation),
                        half: half_extents,
                    },
                    other => other,
                })
                .collect(),
            other => other.split(),
        }
    }

    /// False for a cylinder cell whose square across the axis misses the disc (a cell is
    /// always within the cylinder's length); true for every other piece.
    fn meets_its_cylinder(&self) -> bool {
        match self {
            Piece::CylinderCell { radius, center, half, .. } => {
                let gap = |k: usize| (center[k].abs() - half[k]).max(0.0);
                gap(0).hypot(gap(1)) <= *radius
            }
            _ => true,
        }
    }
}

fn split_capsule(a: Vec3, b: Vec3, radius: f64) -> Vec<Piece> {
    let mid = scale(0.5, add(a, b));
    vec![Piece::Capsule { a, b: mid, radius }, Piece::Capsule { a: mid, b, radius }]
}

/// Halves every side longer than half the longest one: up to 8 sub-boxes.
fn split_cuboid(pose: &Pose, h: Vec3) -> Vec<Piece> {
    let longest = h[0].max(h[1]).max(h[2]);
    let split: [bool; 3] = [h[0] > 0.5 * longest, h[1] > 0.5 * longest, h[2] > 0.5 * longest];
    let half: Vec3 = [0, 1, 2].map(|i| if split[i] { 0.5 * h[i] } else { h[i] });
    let signs = |i: usize| if split[i] { vec![-1.0, 1.0] } else { vec![0.0] };
    let mut out = Vec::with_capacity(8);
    for sx in signs(0) {
        for sy in signs(1) {
            for sz in signs(2) {
                let local = [sx * half[0], sy * half[1], sz * half[2]];
                let center = add(pose.translation, mat_vec(&pose.rotation, local));
                out.push(Piece::Cuboid { pose: Pose::new(pose.rotation, center), half_extents: half });
            }
        }
    }
    out
}

/// True when `piece`, at `level` of a hierarchy of `levels`, has children: above the last
/// level, or still elongated and above `crate::limits::MAX_LEVELS`.
pub(crate) fn splits_further(piece: &Piece, level: usize, levels: usize) -> bool {
    level + 1 < levels || (!piece.is_compact() && level + 1 < crate::limits::MAX_LEVELS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::IDENTITY;

    #[test]
    fn a_capsule_splits_into_halves_inside_its_ball() {
        let p = Piece::Capsule { a: [0.0; 3], b: [1.0, 0.0, 0.0], radius: 0.1 };
        let parent = p.bounding_ball();
        for child in p.split() {
            assert!(parent.contains(&child.bounding_ball(), 1e-12));
        }
    }

    #[test]
    fn a_cylinders_finest_cells_cover_it() {
        let pose = Pose::new(crate::math::rpy(0.4, -0.3, 1.1), [0.2, -0.1, 0.5]);
        let root = Piece::from_shape(&Shape::Cylinder { pose, radius: 0.1, half_height: 0.3 });
        let mut level = vec![root];
        for _ in 0..4 {
            level = level.iter().flat_map(Piece::split).collect();
        }
        // Points of the cylinder (on its rim, ends and axis) lie in some finest ball.
        for i in 0..200 {
            let t = i as f64 * 0.7;
            let local = [
                0.1 * t.cos() * (i % 3) as f64 / 2.0,
                0.1 * t.sin() * (i % 3) as f64 / 2.0,
                0.3 * (t * 1.3).sin(),
            ];
            let p = pose.transform_point(local);
            assert!(
                level.iter().any(|c| {
                    let b = c.bounding_ball();
                    crate::math::distance(p, b.center) <= b.radius + 1e-12
                }),
                "{local:?}"
            );
        }
        assert!(level.len() < 8usize.pow(4), "cells outside the disc are dropped");
    }

    #[test]
    fn a_flat_box_splits_only_along_its_long_sides() {
        let p = Piece::Cuboid { pose: Pose::new(IDENTITY, [0.0; 3]), half_extents: [0.6, 0.4, 0.02] };
        assert_eq!(p.split().len(), 4);
    }
}
