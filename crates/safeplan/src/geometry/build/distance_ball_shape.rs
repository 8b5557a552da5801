//! Exact surface distance between a ball and a primitive: how an obstacle's primitives are
//! measured (its hierarchy only bounds them, `query::compare_solid`), and the reference that
//! brute force measures with.

use super::distance_ball_ball::ball_distance;
use super::shape::Shape;
use crate::math::{mat_t_vec, point_segment_distance, sub, Vec3};

/// Signed surface distance [m] between the ball (`center` [m], `radius` [m]) and `shape`
/// (same frame): the distance from the centre to the shape's surface, negative inside it, less
/// the radius; negative when they overlap, zero when they touch. A box and a cylinder are
/// measured in their own frame (the centre moved by the inverse of their pose).
///
/// ```
/// use safeplan::geometry::{distance_ball_shape::ball_shape_distance, Shape};
/// use safeplan::math::Pose;
/// let cube = Shape::Cuboid { pose: Pose::IDENTITY, half_extents: [0.5; 3] };
/// assert_eq!(ball_shape_distance([2.0, 0.0, 0.0], 0.5, &cube), 1.0);
/// assert_eq!(ball_shape_distance([0.0, 0.0, 0.0], 0.1, &cube), -0.6);
/// ```
#[inline]
pub fn ball_shape_distance(center: Vec3, radius: f64, shape: &Shape) -> f64 {
    match shape {
        Shape::Sphere { center: c, radius: r } => ball_distance(center, radius, *c, *r),
        Shape::Capsule { a, b, radius: r } => point_segment_distance(center, *a, *b) - r - radius,
        Shape::Cuboid { pose, half_extents } => {
            let p = mat_t_vec(&pose.rotation, sub(center, pose.translation));
            let q = [0, 1, 2].map(|k| p[k].abs() - half_extents[k]);
            signed(&q) - radius
        }
        Shape::Cylinder { pose, radius: r, half_height } => {
            let p = mat_t_vec(&pose.rotation, sub(center, pose.translation));
            let q = [p[0].hypot(p[1]) - r, p[2].abs() - half_height];
            signed(&q) - radius
        }
    }
}

/// The signed distance [m] from a point to a convex solid given by how far the point is past
/// each of its bounding slabs, `q` (past the face when positive): the length of the positive
/// parts outside, the largest (least negative) one inside.
#[inline]
fn signed(q: &[f64]) -> f64 {
    let outside = q.iter().map(|v| v.max(0.0) * v.max(0.0)).sum::<f64>().sqrt();
    let inside = q.iter().copied().fold(f64::NEG_INFINITY, f64::max).min(0.0);
    outside + inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rpy, Pose};

    #[test]
    fn a_ball_off_a_box_edge_is_measured_to_the_edge() {
        let cube = Shape::Cuboid { pose: Pose::IDENTITY, half_extents: [0.5; 3] };
        let d = ball_shape_distance([1.5, 1.5, 0.0], 0.1, &cube);
        assert!((d - (2f64.sqrt() - 0.1)).abs() < 1e-15, "{d}");
    }

    #[test]
    fn a_ball_off_a_cylinder_is_measured_to_its_rim_side_and_ends() {
        let pose = Pose::new(rpy(0.3, -0.7, 1.2), [0.1, 0.2, 0.3]);
        let can = Shape::Cylinder { pose, radius: 0.2, half_height: 0.5 };
        let at = |local: Vec3| pose.transform_point(local);
        assert!((ball_shape_distance(at([0.5, 0.0, 0.1]), 0.1, &can) - 0.2).abs() < 1e-12);
        assert!((ball_shape_distance(at([0.0, 0.1, 0.9]), 0.1, &can) - 0.3).abs() < 1e-12);
        let rim = ball_shape_distance(at([0.5, 0.0, 0.9]), 0.0, &can);
        assert!((rim - 0.5).abs() < 1e-12, "{rim}");
        assert!((ball_shape_distance(at([0.0, 0.0, 0.4]), 0.05, &can) + 0.15).abs() < 1e-12);
    }

    #[test]
    fn a_ball_off_a_capsule_is_measured_to_its_axis() {
        let capsule = Shape::Capsule { a: [0.0; 3], b: [1.0, 0.0, 0.0], radius: 0.1 };
        assert!((ball_shape_distance([0.5, 1.0, 0.0], 0.2, &capsule) - 0.7).abs() < 1e-15);
        assert!((ball_shape_distance([2.0, 0.0, 0.0], 0.2, &capsule) - 0.7).abs() < 1e-15);
    }
}
