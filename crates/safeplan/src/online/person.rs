//! A person as capsules and boxes (the body regions of the Python `Human`), and the smallest
//! surface distance from a set of balls to them: exact for a ball against a capsule or a box.

use crate::math::{point_segment_distance, segment_point, sub, Mat3, Vec3};

/// A capsule: segment `a`-`b` swept by `radius` [m] (a sphere when `a == b`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyCapsule {
    /// One end of the axis [m].
    pub a: Vec3,
    /// The other end [m].
    pub b: Vec3,
    /// Radius [m].
    pub radius: f64,
}

/// An oriented box: `center` [m], `half` extents [m] along the columns of `rotation`
/// (world_from_box).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyBox {
    /// Centre [m].
    pub center: Vec3,
    /// Half extents [m].
    pub half: Vec3,
    /// world_from_box rotation; its columns are the box axes.
    pub rotation: Mat3,
}

/// The nearest ball and primitive: `distance` [m] (negative when they overlap), the ball's
/// index and the primitive's (capsules first, then boxes); `usize::MAX` when none counted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// Surface distance [m].
    pub distance: f64,
    /// Index of the ball.
    pub ball: usize,
    /// Index of the primitive: capsules first, then boxes.
    pub primitive: usize,
    /// The primitive's axis or box point nearest the ball's centre [m].
    pub closest: Vec3,
}

/// The point of the box nearest `p` (`p` itself inside).
pub fn box_point(p: Vec3, b: &BodyBox) -> Vec3 {
    let d = sub(p, b.center);
    let r = &b.rotation;
    let mut out = b.center;
    for k in 0..3 {
        let local = (r[0][k] * d[0] + r[1][k] * d[1] + r[2][k] * d[2]).clamp(-b.half[k], b.half[k]);
        for i in 0..3 {
            out[i] += r[i][k] * local;
        }
    }
    out
}

/// Signed distance from point `p` to the box surface [m] (negative inside).
pub fn point_box(p: Vec3, b: &BodyBox) -> f64 {
    let d = sub(p, b.center);
    let r = &b.rotation;
    let mut outside = 0.0;
    let mut inside = f64::NEG_INFINITY;
    for k in 0..3 {
        // local coordinate: the k-th box axis (column k) dotted with d
        let local = r[0][k] * d[0] + r[1][k] * d[1] + r[2][k] * d[2];
        let excess = local.abs() - b.half[k];
        outside += excess.max(0.0).powi(2);
        inside = inside.max(excess);
    }
    outside.sqrt() + inside.min(0.0)
}

/// The nearest pair between `balls` ([x, y, z, r]) and the primitives whose flag in
/// `capsule_on` / `box_on` is true.
pub fn person_distance(
    balls: &[[f64; 4]],
    capsules: &[BodyCapsule],
    capsule_on: &[bool],
    boxes: &[BodyBox],
    box_on: &[bool],
) -> Nearest {
    let mut best =
        Nearest { distance: f64::INFINITY, ball: usize::MAX, primitive: usize::MAX, closest: [0.0; 3] };
    for (i, ball) in balls.iter().enumerate() {
        let (p, r) = ([ball[0], ball[1], ball[2]], ball[3]);
        for (k, c) in capsules.iter().enumerate() {
            if !capsule_on.get(k).copied().unwrap_or(true) {
                continue;
            }
            let d = point_segment_distance(p, c.a, c.b) - r - c.radius;
            if d < best.distance {
                best = Nearest { distance: d, ball: i, primitive: k, closest: segment_point(p, c.a, c.b) };
            }
        }
        for (k, b) in boxes.iter().enumerate() {
            if !box_on.get(k).copied().unwrap_or(true) {
                continue;
            }
            let d = point_box(p, b) - r;
            if d < best.distance {
                best =
                    Nearest { distance: d, ball: i, primitive: capsules.len() + k, closest: box_point(p, b) };
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const EYE: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    #[test]
    fn ball_beside_a_capsule_is_its_gap() {
        let c = BodyCapsule { a: [0.0, 0.0, 0.0], b: [0.0, 0.0, 1.0], radius: 0.1 };
        let n = person_distance(&[[1.0, 0.0, 0.5, 0.2]], &[c], &[true], &[], &[]);
        assert!((n.distance - 0.7).abs() < 1e-12);
    }

    #[test]
    fn ball_inside_a_box_is_negative() {
        let b = BodyBox { center: [0.0; 3], half: [0.5, 0.5, 0.5], rotation: EYE };
        let n = person_distance(&[[0.0, 0.0, 0.4, 0.0]], &[], &[], &[b], &[true]);
        assert!((n.distance + 0.1).abs() < 1e-12);
        let far = person_distance(&[[0.0, 0.0, 1.5, 0.25]], &[], &[], &[b], &[true]);
        assert!((far.distance - 0.75).abs() < 1e-12);
        assert_eq!(far.closest, [0.0, 0.0, 0.5]);
    }

    #[test]
    fn excluded_primitives_do_not_count() {
        let c = BodyCapsule { a: [0.0; 3], b: [0.0; 3], radius: 0.1 };
        let n = person_distance(&[[0.3, 0.0, 0.0, 0.0]], &[c], &[false], &[], &[]);
        assert_eq!(n.primitive, usize::MAX);
        assert!(n.distance.is_infinite());
    }
}
