//! Closed-form inverse kinematics, in two named steps:
//!
//! 1. `Arm::place_point`: three revolute joints that place a point fixed in link 3 (a spherical
//!    wrist's centre, or the tool when the later joints hold still). Joint 1 keeps the point's
//!    distance from its origin and its height along axis 1; both are linear in (cos, sin) of
//!    joint 2. When axes 1 and 2 meet or are parallel (coplanar: the PUMA560's meet at the
//!    shoulder, the CRS A465's 330 mm up axis 1), one linear combination of the two drops
//!    joint 2 and leaves `A cos q3 + B sin q3 + C = 0`: up to two elbows, each with up to two
//!    shoulders. When they are skew (a shoulder offset, as on many industrial arms), joint 2's
//!    (cos, sin) solve both by Cramer's rule and the unit circle leaves a trigonometric
//!    polynomial of degree 4 in q3 (`trig::quartic_roots`), Pieper's quartic. Joint 1 then
//!    follows from the remaining bearing.
//! 2. `Wrist::turn`: a spherical wrist (joints 4-6) to the goal orientation: up to two wrist
//!    flips from the height of joint 6's axis along joint 4's, then joints 4 and 6 by bearing.
//!
//! Degenerate cases (a point on an axis, a wrist singularity) take the reference value for
//! the free joint. Geometry the closed form does not cover answers None, and the caller uses
//! the numeric solver.

use super::chain::{rz, ZJoint};
use super::trig::{quartic_roots, Trig, ZERO};
use super::wrist::{spherical_wrist, WRIST_ARM_JOINTS};
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::{add, dot, mat_mul, mat_t_vec, mat_vec, scale, sub, transpose, Mat3, Pose, Vec3};
use crate::robot::Robot;

use super::goal::IkGoal;

/// Joints that place the point.
const ARM_JOINTS: usize = 3;
/// Whether `solve_closed_form` answers this kind of goal for `robot` moving its first
/// `joints` joints: a position with three revolute joints, or a pose with six and a
/// spherical wrist, the first three not degenerate (as a planar arm's are for a point in
/// space), tried on the home configuration's own tool pose.
pub fn closed_form_applies(robot: &Robot, with_orientation: bool, joints: usize) -> bool {
    let mut frames = Frames::new(robot);
    forward_kinematics_into(robot, &robot.home, &mut frames);
    let goal = IkGoal {
        position: frames.tool.translation,
        orientation: with_orientation.then_some(frames.tool.rotation),
    };
    solve_closed_form(robot, &goal, &robot.home, joints).is_some()
}

/// Every closed-form solution (possibly outside the limits, unchecked: `solve_all` checks
/// both), or None when the closed form does not apply. Joints past `joints` keep their
/// `reference` values.
pub fn solve_closed_form(
    robot: &Robot,
    goal: &IkGoal,
    reference: &[f64],
    joints: usize,
) -> Option<Vec<Vec<f64>>> {
    let fits = match goal.orientation {
        None => joints == ARM_JOINTS,
        Some(_) => joints == WRIST_ARM_JOINTS,
    };
    if !fits {
        return None;
    }
    let arm = Arm::of(robot)?;
    let mut frames = Frames::new(robot);
    forward_kinematics_into(robot, reference, &mut frames);
    match goal.orientation {
        None => {
            // The tool, with the later joints at the reference, is a point of link 3.
            let point = frames.links[ARM_JOINTS].inverse().transform_point(frames.tool.translation);
            let arms = arm.place_point(point, goal.position, [reference[0], reference[1], reference[2]])?;
            Some(arms.into_iter().map(|a| with_arm(reference, &a)).collect())
        }
        Some(rotation) => pose_solutions(robot, &arm, &frames, goal.position, &rotation, reference),
    }
}

/// The wrist centre placed by the arm, then the wrist turned, for each arm solution.
fn pose_solutions(
    robot: &Robot,
    arm: &Arm,
    frames: &Frames,
    position: Vec3,
    rotation: &Mat3,
    reference: &[f64],
) -> Option<Vec<Vec<f64>>> {
    let w = spherical_wrist(robot)?;
    let wrist = Wrist::of(robot)?;
    // Link 6 where the goal puts it; the joints past 6 hold their reference values.
    let link6_from_tool = frames.links[WRIST_ARM_JOINTS].inverse().compose(&frames.tool);
    let r06 = mat_mul(rotation, &transpose(&link6_from_tool.rotation));
    let base_from_link6 = Pose::new(r06, sub(position, mat_vec(&r06, link6_from_tool.translation)));
    let center = base_from_link6.transform_point(w.center_in_link6);
    let mut out = Vec::new();
    for a in arm.place_point(w.center_in_link3, center, [reference[0], reference[1], reference[2]])? {
        let link3_from_link6 = mat_mul(&transpose(&arm.pose(&a).rotation), &r06);
        for t in wrist.turn(&link3_from_link6, [reference[3], reference[4], reference[5]])? {
            let mut q = with_arm(reference, &a);
            q[ARM_JOINTS..WRIST_ARM_JOINTS].copy_from_slice(&t);
            out.push(q);
        }
    }
    Some(out)
}

fn with_arm(reference: &[f64], arm: &[f64; 3]) -> Vec<f64> {
    let mut q = reference.to_vec();
    q[..ARM_JOINTS].copy_from_slice(arm);
    q
}

/// The first three joints as rotations about z with the fixed transforms between them.
struct Arm {
    j: [ZJoint; 3],
    /// joint 1's post, joint 2's pre: `(R1, t1)`.
    b1: Pose,
    /// joint 2's post, joint 3's pre: `(R2, t2)`.
    b2: Pose,
}

impl Arm {
    fn of(robot: &Robot) -> Option<Arm> {
        if robot.dof() < ARM_JOINTS {
            return None;
        }
        let j = [ZJoint::of(&robot.joints[0])?, ZJoint::of(&robot.joints[1])?, ZJoint::of(&robot.joints[2])?];
        Some(Arm { b1: j[0].post.compose(&j[1].pre), b2: j[1].post.compose(&j[2].pre), j })
    }

    /// `base_from_link3` at joint values `q`.
    fn pose(&self, q: &[f64; 3]) -> Pose {
        let mut p = Pose::IDENTITY;
        for (j, v) in self.j.iter().zip(q) {
            p = p.compose(&j.at(v + j.offset));
        }
        p
    }

    /// With s = R1^T t1 and m = R1^T e_z, both equations below are linear in (cos, sin) of
    /// joint 2 with coefficient vectors from s_xy and m_xy; when these are parallel a
    /// combination (mu, nu) cancels joint 2. In joint 2's frame axis 1 passes through -s
    /// along m, so s_x m_y - s_y m_x = 0 says axes 1 and 2 are coplanar. None when they are
    /// skew.
    fn elimination(&self) -> Option<(f64, f64)> {
        let (s, m) = self.s_m();
        let (sn, mn) = (s[0].hypot(s[1]), m[0].hypot(m[1]));
        if (s[0] * m[1] - s[1] * m[0]).abs() > 1e-9 * sn.max(ZERO) {
            return None;
        }
        Some(if sn < ZERO {
            (1.0, 0.0)
        } else if mn < ZERO {
            (0.0, 1.0)
        } else {
            (-(s[0] * m[0] + s[1] * m[1]) / (sn * sn), 1.0)
        })
    }

    fn s_m(&self) -> (Vec3, Vec3) {
        let r1 = &self.b1.rotation;
        (mat_t_vec(r1, self.b1.translation), [r1[2][0], r1[2][1], r1[2][2]])
    }

    /// Every (q1, q2, q3) that puts `point` (link 3's frame) at `target` (base frame).
    fn place_point(&self, point: Vec3, target: Vec3, reference: [f64; 3]) -> Option<Vec<[f64; 3]>> {
        let (s, m) = self.s_m();
        let t1 = self.b1.translation;
        // g: the target in joint 1's frame; v(theta3) the point in joint 2's moved frame.
        let g = self.j[0].pre.inverse().transform_point(target);
        let c = self.j[2].post.transform_point(point);
        let (r2, t2) = (&self.b2.rotation, self.b2.translation);
        let kc = mat_vec(r2, [c[0], c[1], 0.0]);
        let ks = mat_vec(r2, [-c[1], c[0], 0.0]);
        let k0 = add(mat_vec(r2, [0.0, 0.0, c[2]]), t2);
        let along = |n: Vec3| Trig { cos: dot(n, kc), sin: dot(n, ks), one: dot(n, k0) };
        let ez = [0.0, 0.0, 1.0];
        // |v|^2 = |c|^2 + |t2|^2 + 2 t2 . R2 Rz c.
        let vv = along(t2).scaled(2.0).plus(Trig::constant(dot(c, c) - dot(t2, t2)));
        // E1: s . Rz(q2) v = (|g|^2 - |v|^2 - |t1|^2) / 2 (the distance from joint 1's origin);
        // E2: m . Rz(q2) v = g_z - t1_z (the height along joint 1's axis). Right sides, less
        // their s_z v_z and m_z v_z parts, as Trig in theta3.
        let vz = along(ez);
        let rhs1 =
            vv.scaled(-0.5).plus(vz.scaled(-s[2])).plus(Trig::constant(0.5 * (dot(g, g) - dot(t1, t1))));
        let rhs2 = vz.scaled(-m[2]).plus(Trig::constant(g[2] - t1[2]));
        let v_at = |x: f64| add(add(scale(x.cos(), kc), scale(x.sin(), ks)), k0);
        let eqs = Equations { s, m, rhs1, rhs2 };
        let coplanar = self.elimination();
        let th3s = match coplanar {
            Some((mu, nu)) => rhs1.scaled(mu).plus(rhs2.scaled(nu)).roots()?,
            None => quartic_roots(|x| eqs.residual(v_at(x), x))?,
        };
        let mut out = Vec::new();
        for th3 in th3s {
            let v = v_at(th3);
            let th2s = match coplanar {
                Some(_) => eqs.shoulders(v, th3),
                None => eqs.shoulders_skew(v, th3),
            };
            let th2s = th2s.unwrap_or_else(|| vec![reference[1] + self.j[1].offset]);
            for th2 in th2s {
                let th1 = self.bearing(g, v, th2).unwrap_or(reference[0] + self.j[0].offset);
                out.push([th1 - self.j[0].offset, th2 - self.j[1].offset, th3 - self.j[2].offset]);
            }
        }
        Some(out)
    }

    /// Joint 1's angle that turns w = B1 Rz(theta2) v onto g about axis 1; None on the axis.
    fn bearing(&self, g: Vec3, v: Vec3, th2: f64) -> Option<f64> {
        let w = self.b1.transform_point(mat_vec(&rz(th2), v));
        if w[0].hypot(w[1]) < ZERO || g[0].hypot(g[1]) < ZERO {
            return None;
        }
        Some(g[1].atan2(g[0]) - w[1].atan2(w[0]))
    }
}

/// E1: `s . Rz(theta2) v = rhs1(theta3)` and E2: `m . Rz(theta2) v = rhs2(theta3)`, each
/// `a cos theta2 + b sin theta2` on the left with (a, b) from s_xy (or m_xy) and v_xy.
struct Equations {
    s: Vec3,
    m: Vec3,
    rhs1: Trig,
    rhs2: Trig,
}

impl Equations {
    fn ab(n: Vec3, v: Vec3) -> (f64, f64) {
        (n[0] * v[0] + n[1] * v[1], n[1] * v[0] - n[0] * v[1])
    }

    /// Coplanar axes: joint 2 from the better conditioned of E1 and E2 (the other follows);
    /// None when v lies on axis 2 (joint 2 free).
    fn shoulders(&self, v: Vec3, th3: f64) -> Option<Vec<f64>> {
        let (n, rhs) = if self.s[0].hypot(self.s[1]) >= self.m[0].hypot(self.m[1]) {
            (self.s, self.rhs1)
        } else {
            (self.m, self.rhs2)
        };
        let (a, b) = Self::ab(n, v);
        Trig { cos: a, sin: b, one: -rhs.at(th3) }.roots()
    }

    /// Skew axes: (cos, sin) of joint 2 from E1 and E2 together (Cramer's rule), or from one
    /// of them where the two are parallel at this theta3.
    fn shoulders_skew(&self, v: Vec3, th3: f64) -> Option<Vec<f64>> {
        let ((a1, b1), (a2, b2)) = (Self::ab(self.s, v), Self::ab(self.m, v));
        let (r1, r2) = (self.rhs1.at(th3), self.rhs2.at(th3));
        let det = a1 * b2 - a2 * b1;
        if det.abs() <= 1e-9 * a1.hypot(b1) * a2.hypot(b2) {
            return self.shoulders(v, th3);
        }
        let sign = det.signum();
        Some(vec![(sign * (a1 * r2 - a2 * r1)).atan2(sign * (r1 * b2 - r2 * b1))])
    }

    /// Zero exactly where E1 and E2 share a joint-2 solution: |Cramer numerators|^2 - det^2,
    /// a trigonometric polynomial of degree 4 in theta3.
    fn residual(&self, v: Vec3, th3: f64) -> f64 {
        let ((a1, b1), (a2, b2)) = (Self::ab(self.s, v), Self::ab(self.m, v));
        let (r1, r2) = (self.rhs1.at(th3), self.rhs2.at(th3));
        let det = a1 * b2 - a2 * b1;
        (r1 * b2 - r2 * b1).powi(2) + (a1 * r2 - a2 * r1).powi(2) - det * det
    }
}

/// Joints 4-6 as `P4 Rz(q4) Q4 Rz(q5) Q5 Rz(q6) S6`.
struct Wrist {
    j: [ZJoint; 3],
    q4: Mat3,
    q5: Mat3,
}

impl Wrist {
    fn of(robot: &Robot) -> Option<Wrist> {
        let j = [ZJoint::of(&robot.joints[3])?, ZJoint::of(&robot.joints[4])?, ZJoint::of(&robot.joints[5])?];
        Some(Wrist {
            q4: mat_mul(&j[0].post.rotation, &j[1].pre.rotation),
            q5: mat_mul(&j[1].post.rotation, &j[2].pre.rotation),
            j,
        })
    }

    /// Every (q4, q5, q6) whose rotation from link 3 to link 6 is `link3_from_link6`.
    fn turn(&self, link3_from_link6: &Mat3, reference: [f64; 3]) -> Option<Vec<[f64; 3]>> {
        // N = Rz(t4) Q4 Rz(t5) Q5 Rz(t6).
        let n = mat_mul(
            &mat_mul(&transpose(&self.j[0].pre.rotation), link3_from_link6),
            &transpose(&self.j[2].post.rotation),
        );
        let axis6 = [n[0][2], n[1][2], n[2][2]];
        let u = [self.q5[0][2], self.q5[1][2], self.q5[2][2]];
        let k = [self.q4[2][0], self.q4[2][1], self.q4[2][2]];
        // The height of joint 6's axis along joint 4's fixes t5: k . Rz(t5) u = N_z.
        let flip = Trig {
            cos: k[0] * u[0] + k[1] * u[1],
            sin: k[1] * u[0] - k[0] * u[1],
            one: k[2] * u[2] - axis6[2],
        };
        let mut out = Vec::new();
        for t5 in flip.roots()? {
            let w = mat_vec(&mat_mul(&self.q4, &rz(t5)), u);
            let t4 = if w[0].hypot(w[1]) < 1e-9 || axis6[0].hypot(axis6[1]) < 1e-9 {
                reference[0] + self.j[0].offset
            } else {
                axis6[1].atan2(axis6[0]) - w[1].atan2(w[0])
            };
            let before6 = mat_mul(&mat_mul(&mat_mul(&rz(t4), &self.q4), &rz(t5)), &self.q5);
            let r6 = mat_mul(&transpose(&before6), &n);
            let t6 = r6[1][0].atan2(r6[0][0]);
            out.push([t4 - self.j[0].offset, t5 - self.j[1].offset, t6 - self.j[2].offset]);
        }
        Some(out)
    }
}
