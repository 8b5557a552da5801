//! A spherical wrist found from the kinematic model, not from the robot's name: the last
//! three joint axes of a six-joint chain meet in one point, checked numerically at several
//! configurations, and no two neighbouring wrist axes are parallel.

use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::{add, cross, dot, mat_vec, norm, scale, sub, Lcg, Vec3};
use crate::robot::{JointKind, Robot};

/// Largest distance between the wrist axes and their common point [m] (ours: far above the
/// rounding of FK, far below any link length).
pub const WRIST_TOLERANCE: f64 = 1e-9;
/// Smallest sine of the angle between neighbouring wrist axes (ours).
const MIN_AXIS_SINE: f64 = 1e-6;
/// Joints of an arm with a spherical wrist: three that place the wrist, three that turn it.
pub const WRIST_ARM_JOINTS: usize = 6;

/// Where the wrist axes (joints 4, 5 and 6) meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphericalWrist {
    /// The wrist centre in link 3's frame (joint 3 moves it; joints 4-6 do not) [m].
    pub center_in_link3: Vec3,
    /// The wrist centre in link 6's frame (fixed there too: it lies on joint 6's axis) [m].
    pub center_in_link6: Vec3,
}

/// The spherical wrist of `robot`'s joints 4-6, when it has one: all six joints revolute, the
/// axes of joints 4 and 5 and of 5 and 6 not parallel, and the three axes within
/// `WRIST_TOLERANCE` of one point that stays put in link 3's frame at the home configuration
/// and at seeded others (the check is numeric, so a URDF or DH arm qualifies by geometry).
pub fn spherical_wrist(robot: &Robot) -> Option<SphericalWrist> {
    if robot.dof() < WRIST_ARM_JOINTS
        || robot.joints[..WRIST_ARM_JOINTS].iter().any(|j| j.kind != JointKind::Revolute)
    {
        return None;
    }
    let mut frames = Frames::new(robot);
    let mut found: Option<SphericalWrist> = None;
    for q in probe_configurations(robot) {
        forward_kinematics_into(robot, &q, &mut frames);
        let here = meeting_point(robot, &frames)?;
        if let Some(w) = found {
            let moved = norm(sub(w.center_in_link3, here.center_in_link3))
                .max(norm(sub(w.center_in_link6, here.center_in_link6)));
            if moved > WRIST_TOLERANCE {
                return None;
            }
        }
        found = Some(here);
    }
    found
}

/// The home configuration and three seeded ones within the limits.
fn probe_configurations(robot: &Robot) -> Vec<Vec<f64>> {
    let mut rng = Lcg(0x2545_F491_4F6C_DD1D);
    let mut out = vec![robot.home.clone()];
    for _ in 0..3 {
        out.push(robot.joints.iter().map(|j| j.limits.within_one_turn(rng.unit())).collect());
    }
    out
}

/// The point where the axes of joints 4-6 meet at the posed `frames`, in link 3's and link
/// 6's frames, or None when they do not.
fn meeting_point(robot: &Robot, frames: &Frames) -> Option<SphericalWrist> {
    let line = |i: usize| {
        let f = &frames.joints[i];
        (f.translation, mat_vec(&f.rotation, robot.joints[i].axis))
    };
    let (l4, l5, l6) = (line(3), line(4), line(5));
    let p = closest_point(l4, l5)?;
    closest_point(l5, l6)?;
    if [l4, l5, l6].iter().any(|&l| off_line(p, l) > WRIST_TOLERANCE) {
        return None;
    }
    Some(SphericalWrist {
        center_in_link3: frames.links[3].inverse().transform_point(p),
        center_in_link6: frames.links[6].inverse().transform_point(p),
    })
}

/// The midpoint of the shortest segment between two lines (point, unit direction), or None
/// when they are parallel.
fn closest_point((p, u): (Vec3, Vec3), (q, v): (Vec3, Vec3)) -> Option<Vec3> {
    let n = cross(u, v);
    let nn = dot(n, n);
    if nn.sqrt() < MIN_AXIS_SINE {
        return None;
    }
    // p + s u and q + t v with the joining segment along n.
    let w = sub(q, p);
    let s = dot(cross(w, v), n) / nn;
    let t = dot(cross(w, u), n) / nn;
    Some(scale(0.5, add(add(p, scale(s, u)), add(q, scale(t, v)))))
}

/// Distance of point x from a line (point, unit direction) [m].
fn off_line(x: Vec3, (p, u): (Vec3, Vec3)) -> f64 {
    let d = sub(x, p);
    norm(sub(d, scale(dot(d, u), u)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin::{crs_a465, planar3, puma560};

    #[test]
    fn puma560_and_crs_a465_have_a_spherical_wrist_and_planar3_has_none() {
        let puma = spherical_wrist(&puma560().unwrap()).expect("PUMA560 wrist");
        // Corke's frames 4-6 share their origin: the wrist centre is link 6's origin.
        assert!(norm(puma.center_in_link6) < 1e-12, "{puma:?}");
        let crs = spherical_wrist(&crs_a465().unwrap()).expect("CRS A465 wrist");
        // 76 mm from wrist to flange (d6).
        assert!((norm(crs.center_in_link6) - 0.076).abs() < 1e-12, "{crs:?}");
        assert!(spherical_wrist(&planar3().unwrap()).is_none());
    }

    #[test]
    fn a_wrist_whose_axes_miss_each_other_is_not_spherical() {
        let robot = puma560().unwrap();
        let mut joints = robot.joints.clone();
        // A 2 cm link length between joints 5 and 6: axes 5 and 6 no longer meet.
        joints[4].post.translation[0] += 0.02;
        let bent = Robot { joints, ..robot };
        assert!(spherical_wrist(&bent).is_none());
    }
}
