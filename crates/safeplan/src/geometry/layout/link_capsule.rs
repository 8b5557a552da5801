//! A capsule around every leaf of a link's hierarchy: a tighter level-0 bound than the root
//! ball for the elongated links of an arm (ours: the PUMA560 upper arm's root ball has radius
//! 0.32 m, the capsule around its leaves 0.13 m), used before a link pair is descended.

use crate::geometry::build::sphere_tree::{SphereTree, CONTAINMENT_SLACK};
use crate::math::{add, distance, dot, scale, sub, Vec3};

/// The points within `radius` [m] of the segment from `a` to `a + axis` [m] (owner frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LinkCapsule {
    /// First end of the axis [m].
    pub a: Vec3,
    /// From the first end to the second [m].
    pub axis: Vec3,
    /// 1 / |axis|^2 [1/m^2]; 0 for a capsule of zero length (a ball).
    pub inverse_length2: f64,
    /// Radius [m]: every leaf ball of the hierarchy lies within it.
    pub radius: f64,
}

impl LinkCapsule {
    /// The capsule around the leaves of `tree`: its axis joins the two leaf centres farthest
    /// apart (approximately: the farthest from the root centre, then the farthest from that),
    /// clipped to the leaf centres' extent along it; its radius reaches every leaf ball. The
    /// root ball itself (a capsule of zero length) where that is not thinner.
    pub fn enclosing(tree: &SphereTree) -> LinkCapsule {
        let capsule = LinkCapsule::around_leaves(tree);
        let root = tree.root();
        if capsule.radius < root.radius {
            capsule
        } else {
            LinkCapsule::from_ends(root.center, root.center, root.radius)
        }
    }

    pub(crate) fn from_ends(a: Vec3, b: Vec3, radius: f64) -> LinkCapsule {
        let axis = sub(b, a);
        let length2 = dot(axis, axis);
        let inverse_length2 = if length2 > 0.0 { 1.0 / length2 } else { 0.0 };
        LinkCapsule { a, axis, inverse_length2, radius }
    }

    fn around_leaves(tree: &SphereTree) -> LinkCapsule {
        let farthest = |from: Vec3| {
            tree.leaves().map(|n| n.center).fold(from, |best, c| {
                if distance(from, c) > distance(from, best) {
                    c
                } else {
                    best
                }
            })
        };
        let a = farthest(tree.root().center);
        let b = farthest(a);
        let length = distance(a, b);
        let axis = if length > 0.0 { scale(1.0 / length, sub(b, a)) } else { [0.0; 3] };
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for n in tree.leaves() {
            let t = dot(sub(n.center, a), axis);
            lo = lo.min(t);
            hi = hi.max(t);
        }
        let (a, b) = (add(a, scale(lo, axis)), add(a, scale(hi, axis)));
        // Measured as the queries measure it (`axis_distance2`, with their rounding), not by
        // `math::point_segment_distance`, so that every leaf lies within the radius they see.
        let axis_only = LinkCapsule::from_ends(a, b, 0.0);
        let reach =
            tree.leaves().map(|n| axis_only.axis_distance2(n.center).sqrt() + n.radius).fold(0.0, f64::max);
        LinkCapsule::from_ends(a, b, reach + CONTAINMENT_SLACK)
    }

    /// Squared distance [m^2] from `p` [m] to the axis.
    #[inline]
    pub fn axis_distance2(&self, p: Vec3) -> f64 {
        let ap = sub(p, self.a);
        // The nearest axis point's parameter in [0, 1]: max then min rather than f64::clamp,
        // which also checks its bounds at run time (5% of the query's instructions here).
        let above_start = (dot(ap, self.axis) * self.inverse_length2).max(0.0);
        let t = above_start.min(1.0);
        let d = [ap[0] - t * self.axis[0], ap[1] - t * self.axis[1], ap[2] - t * self.axis[2]];
        dot(d, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::build::shape::Shape;
    use crate::geometry::build::tree_settings::TreeSettings;

    #[test]
    fn the_capsule_contains_every_leaf_ball() {
        let shapes = [
            Shape::Capsule { a: [-0.4318, 0.0, 0.17], b: [0.0, 0.0, 0.17], radius: 0.10 },
            Shape::Cuboid {
                pose: crate::math::Pose::new(crate::math::rpy(0.3, 0.2, 0.1), [0.1, 0.2, 0.0]),
                half_extents: [0.3, 0.1, 0.05],
            },
            Shape::Sphere { center: [0.2, 0.0, 0.0], radius: 0.05 },
        ];
        for s in &shapes {
            let tree = SphereTree::from_shape(s, &TreeSettings::default()).unwrap();
            let capsule = LinkCapsule::enclosing(&tree);
            for n in tree.leaves() {
                let d = capsule.axis_distance2(n.center).sqrt();
                assert!(d + n.radius <= capsule.radius, "{s:?}");
            }
        }
    }

    #[test]
    fn a_long_link_gets_a_capsule_thinner_than_its_root_ball() {
        let arm = Shape::Capsule { a: [-0.4318, 0.0, 0.17], b: [0.0, 0.0, 0.17], radius: 0.10 };
        let tree = SphereTree::from_shape(&arm, &TreeSettings::default()).unwrap();
        let capsule = LinkCapsule::enclosing(&tree);
        assert!(capsule.radius < 0.5 * tree.root().radius, "{capsule:?} vs {:?}", tree.root());
    }
}
