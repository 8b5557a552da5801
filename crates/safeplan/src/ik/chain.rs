//! A revolute joint rewritten as `pre * Rz(q + offset) * post`: a joint turning about any axis
//! a is `pre * C Rz C^T * post` with C e_z = a, so C folds into its neighbours and the closed
//! forms only ever meet rotations about z.

use crate::math::{cross, norm, scale, sub, transpose, Mat3, Pose, Vec3};
use crate::robot::{Joint, JointKind, JointLimits};

/// A revolute joint about z: `parent_from_child = pre * Rz(q + offset) * post`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ZJoint {
    pub pre: Pose,
    pub post: Pose,
    pub offset: f64,
    pub limits: JointLimits,
}

impl ZJoint {
    /// The joint about z, or None for a prismatic joint.
    pub fn of(joint: &Joint) -> Option<ZJoint> {
        if joint.kind != JointKind::Revolute {
            return None;
        }
        let c = Pose::from_rotation(frame_with_z(joint.axis));
        let ct = Pose::from_rotation(transpose(&c.rotation));
        Some(ZJoint {
            pre: joint.pre.compose(&c),
            post: ct.compose(&joint.post),
            offset: joint.offset,
            limits: joint.limits,
        })
    }

    /// `parent_from_child` at joint angle `theta` = q + offset [rad].
    pub fn at(&self, theta: f64) -> Pose {
        self.pre.compose(&Pose::from_rotation(rz(theta))).compose(&self.post)
    }
}

/// Rotation about z by `theta` [rad].
pub(crate) fn rz(theta: f64) -> Mat3 {
    let (s, c) = theta.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// A rotation whose third column is the unit vector `a` (identity for a = e_z).
fn frame_with_z(a: Vec3) -> Mat3 {
    if a == [0.0, 0.0, 1.0] {
        return crate::math::IDENTITY;
    }
    let helper = if a[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let x = sub(helper, scale(crate::math::dot(helper, a), a));
    let x = scale(1.0 / norm(x), x);
    let y = cross(a, x);
    [[x[0], y[0], a[0]], [x[1], y[1], a[1]], [x[2], y[2], a[2]]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::axis_angle;

    #[test]
    fn a_joint_about_any_axis_equals_its_z_form() {
        let a = [0.36, -0.48, 0.8];
        let r = axis_angle(a, 0.7);
        let z = frame_with_z(a);
        let back = crate::math::mat_mul(&crate::math::mat_mul(&z, &rz(0.7)), &transpose(&z));
        for i in 0..3 {
            for j in 0..3 {
                assert!((r[i][j] - back[i][j]).abs() < 1e-14);
            }
        }
    }
}
