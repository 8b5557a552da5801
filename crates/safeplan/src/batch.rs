//! Batched kinematics and inertia over N configurations, written into flat row-major buffers
//! (the layout numpy uses) with one scratch workspace, so the loop never allocates.

use crate::error::{Error, Result};
use crate::inertia::{inertia_measure, mass_properties};
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::{Mat3, Pose, Vec3};
use crate::robot::Robot;

/// Checks a flat (N, dof) buffer of configurations and returns N.
pub fn check_batch(robot: &Robot, q: &[f64]) -> Result<usize> {
    let dof = robot.dof();
    if q.len() % dof != 0 {
        return Err(Error::input(
            "q",
            format!("{} values", q.len()),
            format!("expected a multiple of dof = {dof}"),
        ));
    }
    let n = q.len() / dof;
    for (r, row) in q.chunks_exact(dof).enumerate() {
        if let Some((c, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::input(format!("q[{r}][{c}]"), v, "joint values must be finite"));
        }
    }
    Ok(n)
}

/// Writes `pose` as a row-major 4x4 homogeneous matrix into `out[..16]`.
pub fn write_pose(pose: &Pose, out: &mut [f64]) {
    for r in 0..3 {
        out[4 * r..4 * r + 3].copy_from_slice(&pose.rotation[r]);
        out[4 * r + 3] = pose.translation[r];
    }
    out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
}

/// Frames of the base, every link and the tool, as (N, dof + 2, 4, 4) into `out`.
pub fn forward_kinematics_batch(robot: &Robot, q: &[f64], out: &mut [f64]) -> Result<()> {
    let n = check_batch(robot, q)?;
    let per = (robot.dof() + 2) * 16;
    if out.len() != n * per {
        return Err(Error::input("out", out.len(), format!("expected {}", n * per)));
    }
    let mut frames = Frames::new(robot);
    for (qi, o) in q.chunks_exact(robot.dof()).zip(out.chunks_exact_mut(per)) {
        forward_kinematics_into(robot, qi, &mut frames);
        for (k, pose) in frames.links.iter().chain(std::iter::once(&frames.tool)).enumerate() {
            write_pose(pose, &mut o[16 * k..16 * (k + 1)]);
        }
    }
    Ok(())
}

/// Output buffers of `mass_properties_batch`: (N, 3), (N, 3, 3) and (N,).
pub struct MassPropertiesOut<'a> {
    /// Robot CoM per configuration [m], (N, 3).
    pub com: &'a mut [f64],
    /// I_b per configuration [kg m^2], (N, 3, 3).
    pub base_inertia: &'a mut [f64],
    /// The robot's scalar inertia measure per configuration [kg m^2], (N,).
    pub measure: &'a mut [f64],
}

/// FK + CoM + I_b + the scalar inertia measure for every configuration of a (N, dof) batch.
/// Runs `LANES` configurations at a time through the lane kernel (`lanes::Kernel`) and
/// the last N % `LANES` through the scalar path (`forward_kinematics_into` + `mass_properties`
/// + `inertia_measure`), which the kernel equals to rounding.
pub fn mass_properties_batch(robot: &Robot, q: &[f64], out: MassPropertiesOut) -> Result<()> {
    let n = check_batch(robot, q)?;
    if out.com.len() != 3 * n || out.base_inertia.len() != 9 * n || out.measure.len() != n {
        return Err(Error::input("out", n, "buffers must be (N, 3), (N, 3, 3) and (N,)"));
    }
    let dof = robot.dof();
    let rows =
        out.com.chunks_exact_mut(3).zip(out.base_inertia.chunks_exact_mut(9)).zip(out.measure.iter_mut());
    let mut rows = rows.map(|((com, base_inertia), measure)| Row { com, base_inertia, measure });
    let kernel = lanes::Kernel::new(robot);
    let mut blocks = q.chunks_exact(LANES * dof);
    for block in blocks.by_ref() {
        let sums = kernel.mass_properties(block);
        for (lane, row) in rows.by_ref().take(LANES).enumerate() {
            let base_inertia = kernel.base_inertia(&sums, lane);
            let measure = kernel.inertia_measure(&sums, lane, &base_inertia);
            row.write(&kernel.com(&sums, lane), &base_inertia, measure);
        }
    }
    let mut frames = Frames::new(robot);
    for (qi, row) in blocks.remainder().chunks_exact(dof).zip(rows) {
        forward_kinematics_into(robot, qi, &mut frames);
        let mp = mass_properties(robot, &frames);
        row.write(&mp.com, &mp.base_inertia, inertia_measure(robot, &frames, &mp.base_inertia));
    }
    Ok(())
}

/// Calls `f` with `base_from_link` of links 1..=dof (what `&frames.links[1..]` holds after
/// `forward_kinematics_into`) for every configuration of a flat (N, dof) batch `q` that
/// `check_batch` accepted, in order. Runs `LANES` configurations at a time through the lane
/// kernel (poses only) and the last N % `LANES` through `forward_kinematics_into`; both give
/// the same poses bit for bit.
pub(crate) fn for_each_link_poses(robot: &Robot, q: &[f64], mut f: impl FnMut(&[Pose])) {
    let dof = robot.dof();
    let kernel = lanes::Kernel::new(robot);
    let mut poses = vec![Pose::IDENTITY; LANES * dof];
    let mut blocks = q.chunks_exact(LANES * dof);
    for block in blocks.by_ref() {
        kernel.link_poses(block, &mut poses);
        for lane in poses.chunks_exact(dof) {
            f(lane);
        }
    }
    let mut frames = Frames::new(robot);
    for qi in blocks.remainder().chunks_exact(dof) {
        forward_kinematics_into(robot, qi, &mut frames);
        f(&frames.links[1..]);
    }
}

/// One configuration's slots in `MassPropertiesOut`.
struct Row<'a> {
    com: &'a mut [f64],
    base_inertia: &'a mut [f64],
    measure: &'a mut f64,
}

impl Row<'_> {
    fn write(self, com: &Vec3, base_inertia: &Mat3, measure: f64) {
        self.com.copy_from_slice(com);
        for r in 0..3 {
            self.base_inertia[3 * r..3 * r + 3].copy_from_slice(&base_inertia[r]);
        }
        *self.measure = measure;
    }
}

/// Configurations the lane kernel runs at once: one SSE2 register (baseline x86-64 is 2-wide).
/// Two lanes keep a whole `LanePose` in the 16 xmm registers; 4 and 8 lanes spill it and ran
/// about 10% and 25% slower on the PUMA560 (EPYC, same instruction count).
pub const LANES: usize = 2;

/// The lane kernel: the scalar path's FK and mass properties, written over `LANES`
/// configurations in struct-of-arrays form (`Lane` per scalar) so that every operation is a
/// plain loop over lanes, which LLVM vectorises. It evaluates the same products and sums in the
/// same order as the scalar path, leaving out only products with a constant factor 0 or 1.
mod lanes {
    use super::LANES;
    use crate::inertia::{max_eigenvalue, sagittal_inertia, sagittal_normal_in};
    use crate::kinematics::JointShape;
    use crate::math::{sin_cos_lanes, Mat3, Pose, Vec3};
    use crate::robot::{InertiaMeasure, Joint, JointKind, Link, Robot};
    use std::ops::{Add, Mul, Neg};

    /// One scalar for each of the `LANES` configurations.
    #[derive(Debug, Clone, Copy)]
    pub struct Lane(pub [f64; LANES]);

    impl Lane {
        const ZERO: Lane = Lane([0.0; LANES]);
        const ONE: Lane = Lane([1.0; LANES]);
    }

    /// A lane-wise operation as a plain loop (`array::from_fn` and `map` are not always inlined).
    macro_rules! lanewise {
        (|$l:ident| $value:expr) => {{
            let mut out = [0.0; LANES];
            for $l in 0..LANES {
                out[$l] = $value;
            }
            Lane(out)
        }};
    }

    impl Add for Lane {
        type Output = Lane;
        #[inline(always)]
        fn add(self, b: Lane) -> Lane {
            lanewise!(|l| self.0[l] + b.0[l])
        }
    }

    impl Mul for Lane {
        type Output = Lane;
        #[inline(always)]
        fn mul(self, b: Lane) -> Lane {
            lanewise!(|l| self.0[l] * b.0[l])
        }
    }

    impl Mul<f64> for Lane {
        type Output = Lane;
        #[inline(always)]
        fn mul(self, b: f64) -> Lane {
            lanewise!(|l| self.0[l] * b)
        }
    }

    impl Mul<Lane> for f64 {
        type Output = Lane;
        #[inline(always)]
        fn mul(self, b: Lane) -> Lane {
            lanewise!(|l| self * b.0[l])
        }
    }

    impl Neg for Lane {
        type Output = Lane;
        #[inline(always)]
        fn neg(self) -> Lane {
            lanewise!(|l| -self.0[l])
        }
    }

    type LaneVec3 = [Lane; 3];
    type LaneMat3 = [[Lane; 3]; 3];

    const LANE_IDENTITY: LaneMat3 = [
        [Lane::ONE, Lane::ZERO, Lane::ZERO],
        [Lane::ZERO, Lane::ONE, Lane::ZERO],
        [Lane::ZERO, Lane::ZERO, Lane::ONE],
    ];

    /// A `Pose` per lane.
    struct LanePose {
        rotation: LaneMat3,
        translation: LaneVec3,
    }

    impl LanePose {
        /// The pose of one lane.
        #[inline(always)]
        fn lane(&self, lane: usize) -> Pose {
            let mut pose = Pose::IDENTITY;
            for r in 0..3 {
                for c in 0..3 {
                    pose.rotation[r][c] = self.rotation[r][c].0[lane];
                }
                pose.translation[r] = self.translation[r].0[lane];
            }
            pose
        }
    }

    /// r . c for a constant c, summed left to right as `mat_vec` does, leaving out c_k = 0.
    #[inline(always)]
    fn dot_const(r: &LaneVec3, c: Vec3) -> Lane {
        let mut sum = Lane::ZERO;
        for k in 0..3 {
            if c[k] != 0.0 {
                sum = sum + r[k] * c[k];
            }
        }
        sum
    }

    /// r . c, summed left to right.
    #[inline(always)]
    fn dot(r: &LaneVec3, c: &LaneVec3) -> Lane {
        r[0] * c[0] + r[1] * c[1] + r[2] * c[2]
    }

    /// How the kernel applies a joint's constant `pre` or `post` transform.
    #[derive(Clone, Copy)]
    enum Fixed {
        /// The identity: nothing to do.
        Identity,
        /// Rotation `rot_x` with cosine c and sine s, as DH twists are, then a translation [m].
        RotX { c: f64, s: f64, translation: Vec3 },
        /// Any other pose.
        General(Pose),
    }

    impl Fixed {
        fn of(pose: &Pose) -> Fixed {
            let [_, [_, c, minus_s], [_, s, _]] = pose.rotation;
            let rot_x = [[1.0, 0.0, 0.0], [0.0, c, minus_s], [0.0, s, c]];
            if *pose == Pose::IDENTITY {
                Fixed::Identity
            } else if pose.rotation == rot_x && minus_s == -s {
                Fixed::RotX { c, s, translation: pose.translation }
            } else {
                Fixed::General(*pose)
            }
        }

        /// a := a * self.
        #[inline(always)]
        fn apply(&self, a: &mut LanePose) {
            match self {
                Fixed::Identity => {}
                Fixed::RotX { c, s, translation } => {
                    translate(a, *translation);
                    // Columns 1 and 2 turn about column 0; mat_mul's zero terms left out.
                    for row in &mut a.rotation {
                        let (y, z) = (row[1], row[2]);
                        row[1] = y * *c + z * *s;
                        row[2] = y * -*s + z * *c;
                    }
                }
                Fixed::General(pose) => {
                    translate(a, pose.translation);
                    for row in &mut a.rotation {
                        let r = *row;
                        for j in 0..3 {
                            row[j] = dot_const(
                                &r,
                                [pose.rotation[0][j], pose.rotation[1][j], pose.rotation[2][j]],
                            );
                        }
                    }
                }
            }
        }
    }

    /// a's translation := a * t, for the constant offset t [m] of a child frame.
    #[inline(always)]
    fn translate(a: &mut LanePose, t: Vec3) {
        for i in 0..3 {
            a.translation[i] = dot_const(&a.rotation[i], t) + a.translation[i];
        }
    }

    /// a * Rz(angle) from its sine and cosine: only the first two rotation columns change.
    #[inline(always)]
    fn compose_rz(a: &mut LanePose, s: Lane, c: Lane) {
        for row in &mut a.rotation {
            let (x, y) = (row[0], row[1]);
            row[0] = x * c + y * s;
            row[1] = -x * s + y * c;
        }
    }

    /// a * (rotation about the unit `axis` by the angle of sine s and cosine c), Rodrigues as
    /// `math::axis_angle_sin_cos`.
    #[inline(always)]
    fn compose_axis_angle(a: &mut LanePose, axis: Vec3, s: Lane, c: Lane) {
        let v = Lane::ONE + -c;
        let [x, y, z] = axis;
        let m = [
            [c + x * x * v, x * y * v + -(z * s), x * z * v + y * s],
            [y * x * v + z * s, c + y * y * v, y * z * v + -(x * s)],
            [z * x * v + -(y * s), z * y * v + x * s, c + z * z * v],
        ];
        for row in &mut a.rotation {
            let r = *row;
            for j in 0..3 {
                row[j] = dot(&r, &[m[0][j], m[1][j], m[2][j]]);
            }
        }
    }

    /// a * (translation by `offset` [m] along the unit `axis`).
    #[inline(always)]
    fn compose_slide(a: &mut LanePose, axis: Vec3, offset: Lane) {
        let d = [offset * axis[0], offset * axis[1], offset * axis[2]];
        for i in 0..3 {
            let mut sum = Lane::ZERO;
            for k in 0..3 {
                if axis[k] != 0.0 {
                    sum = sum + a.rotation[i][k] * d[k];
                }
            }
            a.translation[i] = sum + a.translation[i];
        }
    }

    /// One joint and its link, as the kernel runs them.
    struct Step<'a> {
        joint: &'a Joint,
        shape: JointShape,
        pre: Fixed,
        post: Fixed,
        link: &'a Link,
        /// The link's CoM inertia when it is diagonal [kg m^2].
        diagonal_inertia: Option<Vec3>,
    }

    impl Step<'_> {
        /// `base_from_parent` := `base_from_link` for joint values `value` (+ offset).
        #[inline(always)]
        fn advance(&self, pose: &mut LanePose, value: Lane) {
            self.pre.apply(pose);
            match self.joint.kind {
                JointKind::Revolute => {
                    let (s, c) = sin_cos_lanes(&value.0);
                    if self.shape.revolute_z {
                        compose_rz(pose, Lane(s), Lane(c));
                    } else {
                        compose_axis_angle(pose, self.joint.axis, Lane(s), Lane(c));
                    }
                }
                JointKind::Prismatic => compose_slide(pose, self.joint.axis, value),
            }
            self.post.apply(pose);
        }

        /// R I R^T (`rotate_symmetric`): the link's CoM inertia in base axes, upper triangle.
        #[inline(always)]
        fn rotated_inertia(&self, r: &LaneMat3) -> [Lane; 6] {
            let mut ri = [[Lane::ZERO; 3]; 3];
            for a in 0..3 {
                ri[a] = match self.diagonal_inertia {
                    Some(d) => [r[a][0] * d[0], r[a][1] * d[1], r[a][2] * d[2]],
                    None => {
                        let i = &self.link.inertia;
                        let mut row = [Lane::ZERO; 3];
                        for j in 0..3 {
                            row[j] = dot_const(&r[a], [i[0][j], i[1][j], i[2][j]]);
                        }
                        row
                    }
                };
            }
            let mut upper = [Lane::ZERO; 6];
            for (k, (a, b)) in UPPER_PAIRS.into_iter().enumerate() {
                upper[k] = dot(&ri[a], &r[b]);
            }
            upper
        }
    }

    /// (row, column) of each entry of an upper triangle: (0,0) (0,1) (0,2) (1,1) (1,2) (2,2).
    const UPPER_PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
    /// Index of (a, b) in an upper triangle.
    const UPPER: [[usize; 3]; 3] = [[0, 1, 2], [1, 3, 4], [2, 4, 5]];

    /// The lane kernel for one robot: its joints, links and measure, classified once.
    pub struct Kernel<'a> {
        robot: &'a Robot,
        steps: Vec<Step<'a>>,
        /// The link whose frame carries the sagittal normal (0 = base).
        measure_link: usize,
    }

    /// Mass properties summed over the links, per lane, and the frame that carries the
    /// sagittal normal.
    pub struct Sums {
        /// Σ m_i c_i [kg m].
        weighted: LaneVec3,
        /// Upper triangle of I_b [kg m^2], in `UPPER_PAIRS` order.
        inertia: [Lane; 6],
        /// Rotation `base_from_frame` of the robot's `InertiaMeasure::Sagittal` frame.
        measure_frame: LaneMat3,
    }

    impl Sums {
        /// Adds `inertia::mass_properties`'s terms for `step`'s link at `pose`.
        #[inline(always)]
        fn add_link(&mut self, step: &Step, pose: &LanePose) {
            let mut about = step.rotated_inertia(&pose.rotation);
            let m = step.link.mass;
            if m != 0.0 {
                let mut c = [Lane::ZERO; 3];
                for i in 0..3 {
                    c[i] = dot_const(&pose.rotation[i], step.link.com) + pose.translation[i];
                    self.weighted[i] = self.weighted[i] + m * c[i];
                }
                // Parallel-axis term m (|c|^2 E - c c^T), as `point_mass_inertia` writes it.
                let [x, y, z] = c;
                let point = [
                    m * (y * y + z * z),
                    -m * x * y,
                    -m * x * z,
                    m * (x * x + z * z),
                    -m * y * z,
                    m * (x * x + y * y),
                ];
                for k in 0..6 {
                    about[k] = about[k] + point[k];
                }
            }
            for k in 0..6 {
                self.inertia[k] = self.inertia[k] + about[k];
            }
        }
    }

    impl<'a> Kernel<'a> {
        /// Classifies `robot`'s joints and links for the kernel.
        pub fn new(robot: &'a Robot) -> Kernel<'a> {
            let parts = robot.joints.iter().zip(&robot.joint_shapes).zip(&robot.links);
            let steps = parts
                .map(|((joint, shape), link)| {
                    let i = &link.inertia;
                    let off_diagonal = [i[0][1], i[0][2], i[1][0], i[1][2], i[2][0], i[2][1]];
                    let diagonal = off_diagonal.iter().all(|v| *v == 0.0);
                    Step {
                        joint,
                        shape: *shape,
                        pre: Fixed::of(&joint.pre),
                        post: Fixed::of(&joint.post),
                        link,
                        diagonal_inertia: diagonal.then_some([i[0][0], i[1][1], i[2][2]]),
                    }
                })
                .collect();
            let measure_link = match robot.inertia_measure {
                InertiaMeasure::Sagittal { frame, .. } => frame,
                InertiaMeasure::MaxEigenvalue => 0,
            };
            Kernel { robot, steps, measure_link }
        }

        /// FK and mass properties of `LANES` configurations, `q` holding their (LANES, dof) rows.
        pub fn mass_properties(&self, q: &[f64]) -> Sums {
            let dof = self.robot.dof();
            let zero = [Lane::ZERO; 3];
            let mut sums = Sums { weighted: zero, inertia: [Lane::ZERO; 6], measure_frame: LANE_IDENTITY };
            let mut pose = LanePose { rotation: LANE_IDENTITY, translation: zero };
            for (i, step) in self.steps.iter().enumerate() {
                let value = lanewise!(|l| q[l * dof + i] + step.joint.offset);
                step.advance(&mut pose, value);
                sums.add_link(step, &pose);
                if i + 1 == self.measure_link {
                    sums.measure_frame = pose.rotation;
                }
            }
            sums
        }

        /// FK alone of `LANES` configurations (`q`: their (LANES, dof) rows): `out[lane * dof
        /// + i]` := `base_from_link` of link i + 1 in `lane`.
        pub fn link_poses(&self, q: &[f64], out: &mut [Pose]) {
            let dof = self.robot.dof();
            let zero = [Lane::ZERO; 3];
            let mut pose = LanePose { rotation: LANE_IDENTITY, translation: zero };
            for (i, step) in self.steps.iter().enumerate() {
                let value = lanewise!(|l| q[l * dof + i] + step.joint.offset);
                step.advance(&mut pose, value);
                for lane in 0..LANES {
                    out[lane * dof + i] = pose.lane(lane);
                }
            }
        }

        /// The robot's CoM in `lane` [m].
        pub fn com(&self, sums: &Sums, lane: usize) -> Vec3 {
            let inv = 1.0 / self.robot.total_mass;
            let mut com = [0.0; 3];
            for i in 0..3 {
                com[i] = inv * sums.weighted[i].0[lane];
            }
            com
        }

        /// I_b in `lane` [kg m^2].
        pub fn base_inertia(&self, sums: &Sums, lane: usize) -> Mat3 {
            let mut base_inertia = [[0.0; 3]; 3];
            for a in 0..3 {
                for b in 0..3 {
                    base_inertia[a][b] = sums.inertia[UPPER[a][b]].0[lane];
                }
            }
            base_inertia
        }

        /// `inertia::inertia_measure` in `lane`, from the lane's I_b [kg m^2].
        pub fn inertia_measure(&self, sums: &Sums, lane: usize, base_inertia: &Mat3) -> f64 {
            match self.robot.inertia_measure {
                InertiaMeasure::Sagittal { axis, .. } => {
                    let mut rotation = [[0.0; 3]; 3];
                    for a in 0..3 {
                        for b in 0..3 {
                            rotation[a][b] = sums.measure_frame[a][b].0[lane];
                        }
                    }
                    sagittal_inertia(base_inertia, sagittal_normal_in(&rotation, axis))
                }
                InertiaMeasure::MaxEigenvalue => max_eigenvalue(base_inertia),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin;

    #[test]
    fn lane_poses_equal_scalar_forward_kinematics_bit_for_bit() {
        let robot = builtin::puma560().expect("built-in model is valid");
        // Seven configurations: three lane blocks and a remainder, angles past half turns.
        let q: Vec<f64> = (0..7 * robot.dof()).map(|k| -4.0 + 1.37 * k as f64).collect();
        let mut frames = Frames::new(&robot);
        let mut rows = q.chunks_exact(robot.dof());
        for_each_link_poses(&robot, &q, |poses| {
            let qi = rows.next().expect("one call per configuration");
            forward_kinematics_into(&robot, qi, &mut frames);
            assert_eq!(poses, &frames.links[1..]);
        });
        assert!(rows.next().is_none());
    }
}
