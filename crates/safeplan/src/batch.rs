//! Batched kinematics and inertia over N configurations, written into flat row-major buffers
//! (the layout numpy uses) with one scratch workspace, so the loop never allocates.

use crate::error::{Error, Result};
use crate::inertia::{inertia_measure, mass_properties};
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::{Mat3, Pose, Vec3};
use crate::robot::model::Robot;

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
    let mut scratch = kernel.link_scratch();
    let mut blocks = q.chunks_exact(LANES * dof);
    for block in blocks.by_ref() {
        kernel.link_poses(block, &mut scratch, &mut poses);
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
pub(crate) mod lanes {
    use super::LANES;
    use crate::inertia::{max_eigenvalue, sagittal_inertia, sagittal_normal_in};
    use crate::math::{sin_cos_is_fast, sin_cos_lanes, sin_cos_lanes_unchecked, Mat3, Pose, Vec3};
    use crate::robot::joint::{Joint, JointKind};
    use crate::robot::joint_shape::JointShape;
    use crate::robot::link::Link;
    use crate::robot::model::Robot;
    use crate::robot::options::InertiaMeasure;
    use std::ops::{Add, Mul, Neg};

    /// Scratch of `Kernel::link_poses`.
    pub struct LinkScratch {
        /// Per joint, its value, sine and cosine in every lane.
        motions: Vec<Motion>,
        /// The last link's pose in every lane. Kept so that `link_poses` stores each entry as
        /// one `Lane` after its loop: LLVM's SLP vectoriser works back from stores, and this
        /// one leads it to pair the lanes of every entry through the loop. From the per-lane
        /// stores of `LanePose::write_lanes` alone it pairs the entries of one lane instead,
        /// with shuffles at every step (about 35% more instructions on the PUMA560).
        last: LanePose,
    }

    /// One scalar for each of the `LANES` configurations.
    #[derive(Debug, Clone, Copy)]
    pub struct Lane(pub [f64; LANES]);

    impl Lane {
        const ZERO: Lane = Lane([0.0; LANES]);
        const ONE: Lane = Lane([1.0; LANES]);

        /// v in every lane.
        const fn splat(v: f64) -> Lane {
            Lane([v; LANES])
        }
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
    #[derive(Clone, Copy)]
    struct LanePose {
        rotation: LaneMat3,
        translation: LaneVec3,
    }

    impl LanePose {
        /// The identity in every lane.
        const IDENTITY: LanePose = LanePose { rotation: LANE_IDENTITY, translation: [Lane::ZERO; 3] };

        /// `out[lane]` := the pose of `lane`, for every lane, entry by entry with the lanes
        /// innermost. LLVM cannot prove the lanes' poses disjoint, so it keeps these stores in
        /// order, each straight from its `Lane` (one per lane), instead of shuffling entries of
        /// one lane together for wider stores (`Kernel::link_poses`: 24 stores per link instead
        /// of 35 instructions).
        #[inline(always)]
        fn write_lanes(&self, mut out: [&mut Pose; LANES]) {
            for r in 0..3 {
                for c in 0..3 {
                    for (l, o) in out.iter_mut().enumerate() {
                        o.rotation[r][c] = self.rotation[r][c].0[l];
                    }
                }
                for (l, o) in out.iter_mut().enumerate() {
                    o.translation[r] = self.translation[r].0[l];
                }
            }
        }
    }

    /// One joint's value (+ offset) [rad] or [m] per lane, with its sine and cosine.
    #[derive(Clone, Copy)]
    struct Motion {
        /// q + offset [rad] or [m].
        value: Lane,
        /// sin(value) (revolute joints).
        sin: Lane,
        /// cos(value) (revolute joints).
        cos: Lane,
    }

    impl Motion {
        /// A joint at 0.
        const ZERO: Motion = Motion { value: Lane::ZERO, sin: Lane::ZERO, cos: Lane::ONE };

        /// The motion of a joint at `value` (+ offset) [rad] or [m].
        #[inline(always)]
        fn of(value: Lane) -> Motion {
            let (sin, cos) = sin_cos_lanes(&value.0);
            Motion { value, sin: Lane(sin), cos: Lane(cos) }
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

    /// How the kernel applies a joint's constant `pre` or `post` transform, its constants
    /// broadcast to every lane once.
    #[derive(Clone, Copy)]
    enum Fixed {
        /// The identity: nothing to do.
        Identity,
        /// A translation [a, 0, d] [m] alone, as a DH row with no twist has.
        Shift { a: Lane, d: Lane },
        /// Rotation `rot_x` with cosine c and sine s, as DH twists are, after a translation
        /// [a, 0, d] [m].
        RotX { c: Lane, s: Lane, a: Lane, d: Lane },
        /// Any other pose, as `Pose::compose` applies it (every product).
        General { rotation: LaneMat3, translation: LaneVec3 },
    }

    impl Fixed {
        /// How the kernel applies `pose`.
        fn of(pose: &Pose) -> Fixed {
            let [_, [_, c, minus_s], [_, s, _]] = pose.rotation;
            let rot_x = [[1.0, 0.0, 0.0], [0.0, c, minus_s], [0.0, s, c]];
            let [a, y, d] = pose.translation;
            let (a, d) = (Lane::splat(a), Lane::splat(d));
            if *pose == Pose::IDENTITY {
                Fixed::Identity
            } else if y == 0.0 && pose.rotation == crate::math::IDENTITY {
                Fixed::Shift { a, d }
            } else if y == 0.0 && pose.rotation == rot_x && minus_s == -s {
                Fixed::RotX { c: Lane::splat(c), s: Lane::splat(s), a, d }
            } else {
                Fixed::General {
                    rotation: pose.rotation.map(|row| row.map(Lane::splat)),
                    translation: pose.translation.map(Lane::splat),
                }
            }
        }

        /// a := a * self.
        #[inline(always)]
        fn apply(&self, a: &mut LanePose) {
            match self {
                Fixed::Identity => {}
                Fixed::Shift { a: x, d: z } => shift_xz(a, *x, *z),
                Fixed::RotX { c, s, a: x, d: z } => rot_x(a, *c, *s, *x, *z),
                Fixed::General { rotation, translation } => {
                    for i in 0..3 {
                        a.translation[i] = dot(&a.rotation[i], translation) + a.translation[i];
                    }
                    for row in &mut a.rotation {
                        let r = *row;
                        for j in 0..3 {
                            row[j] = dot(&r, &[rotation[0][j], rotation[1][j], rotation[2][j]]);
                        }
                    }
                }
            }
        }
    }

    /// a := a * (`rot_x` of cosine c and sine s, after the translation [x, 0, z] [m]).
    #[inline(always)]
    fn rot_x(a: &mut LanePose, c: Lane, s: Lane, x: Lane, z: Lane) {
        shift_xz(a, x, z);
        // Columns 1 and 2 turn about column 0; mat_mul's zero terms left out.
        for row in &mut a.rotation {
            let (y, z) = (row[1], row[2]);
            row[1] = y * c + z * s;
            row[2] = y * -s + z * c;
        }
    }

    /// a's translation := a * [x, 0, z], for the constant offset [x, 0, z] [m] of a child
    /// frame: `mat_vec`'s sum with its zero middle term left out.
    #[inline(always)]
    fn shift_xz(a: &mut LanePose, x: Lane, z: Lane) {
        for i in 0..3 {
            let r = &a.rotation[i];
            a.translation[i] = (r[0] * x + r[2] * z) + a.translation[i];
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
        /// `joint.offset` in every lane [rad] or [m].
        offset: Lane,
        shape: JointShape,
        pre: Fixed,
        post: Fixed,
        link: &'a Link,
        /// The link's CoM inertia when it is diagonal [kg m^2].
        diagonal_inertia: Option<Vec3>,
        /// A DH step: `pre` the identity, the joint revolute about z and `post` no
        /// `Fixed::General`.
        dh: bool,
    }

    impl Step<'_> {
        /// `base_from_parent` := `base_from_link` for the joint's `Motion`.
        #[inline(always)]
        fn advance(&self, pose: &mut LanePose, motion: &Motion) {
            self.pre.apply(pose);
            match self.joint.kind {
                JointKind::Revolute => {
                    if self.shape.revolute_z {
                        compose_rz(pose, motion.sin, motion.cos);
                    } else {
                        compose_axis_angle(pose, self.joint.axis, motion.sin, motion.cos);
                    }
                }
                JointKind::Prismatic => compose_slide(pose, self.joint.axis, motion.value),
            }
            self.post.apply(pose);
        }

        /// `advance`, with a DH step (`dh`) inline and any other out of line, so that the loop
        /// around it keeps the pose in registers (the call spills it only for other steps).
        #[inline(always)]
        fn advance_dh(&self, pose: &mut LanePose, motion: &Motion) {
            if self.dh {
                compose_rz(pose, motion.sin, motion.cos);
                match &self.post {
                    Fixed::Identity => {}
                    Fixed::Shift { a, d } => shift_xz(pose, *a, *d),
                    Fixed::RotX { c, s, a, d } => rot_x(pose, *c, *s, *a, *d),
                    // Never: `dh` excludes it (and `apply` here would inline it).
                    Fixed::General { .. } => {}
                }
            } else {
                *pose = self.advance_out_of_line(*pose, motion);
            }
        }

        /// `advance`, not inlined, on a copy of the pose.
        #[inline(never)]
        fn advance_out_of_line(&self, mut pose: LanePose, motion: &Motion) -> LanePose {
            self.advance(&mut pose, motion);
            pose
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
                    let (pre, post) = (Fixed::of(&joint.pre), Fixed::of(&joint.post));
                    let dh = matches!(pre, Fixed::Identity)
                        && shape.revolute_z
                        && !matches!(post, Fixed::General { .. });
                    Step {
                        joint,
                        offset: Lane::splat(joint.offset),
                        shape: *shape,
                        pre,
                        post,
                        dh,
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
                step.advance(&mut pose, &Motion::of(value));
                sums.add_link(step, &pose);
                if i + 1 == self.measure_link {
                    sums.measure_frame = pose.rotation;
                }
            }
            sums
        }

        /// FK alone of `LANES` configurations (`q`: their (LANES, dof) rows):
        /// `out[lane * dof + i]` := `base_from_link` of link i + 1 in `lane`, with `scratch`
        /// from `link_scratch`. First every joint's sine and cosine (`sin_cos_lanes` bit for
        /// bit, with one test for its slow path after the loop), then the chain of transforms.
        pub fn link_poses(&self, q: &[f64], scratch: &mut LinkScratch, out: &mut [Pose]) {
            let dof = self.robot.dof();
            let rows: [&[f64]; LANES] = std::array::from_fn(|l| &q[l * dof..(l + 1) * dof]);
            // Σ |value| per lane bounds every |value| and is NaN if any value is: when it is
            // below `sin_cos`'s limit, every lane of every joint took the fast path.
            let mut reach = Lane::ZERO;
            for (i, (step, motion)) in self.steps.iter().zip(scratch.motions.iter_mut()).enumerate() {
                let value = lanewise!(|l| rows[l][i] + step.offset.0[l]);
                reach = reach + lanewise!(|l| value.0[l].abs());
                let (sin, cos) = sin_cos_lanes_unchecked(&value.0);
                *motion = Motion { value, sin: Lane(sin), cos: Lane(cos) };
            }
            if !reach.0.iter().all(|r| sin_cos_is_fast(*r)) {
                for motion in scratch.motions.iter_mut() {
                    *motion = Motion::of(motion.value);
                }
            }
            let mut pose = LanePose::IDENTITY;
            // One row of `out` per lane (`write_lanes` takes `LANES` of them: two).
            let (out0, out1) = out.split_at_mut(dof);
            let steps = self.steps.iter().zip(&scratch.motions);
            for ((step, motion), (o0, o1)) in steps.zip(out0.iter_mut().zip(out1)) {
                step.advance_dh(&mut pose, motion);
                pose.write_lanes([o0, o1]);
            }
            scratch.last = pose;
        }

        /// Scratch for `link_poses`.
        pub fn link_scratch(&self) -> LinkScratch {
            LinkScratch { motions: vec![Motion::ZERO; self.steps.len()], last: LanePose::IDENTITY }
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
    use crate::math::rpy;
    use crate::robot::builtin;
    use crate::robot::dh::{from_dh, DhConvention, DhRow};
    use crate::robot::joint::{Joint, JointKind, JointLimits};
    use crate::robot::link::Link;
    use crate::robot::options::RobotOptions;
    use std::f64::consts::FRAC_PI_2;

    /// Asserts that `for_each_link_poses` gives `forward_kinematics_into`'s poses for `q`.
    fn assert_lane_poses_equal_scalar(robot: &Robot, q: &[f64]) {
        let mut frames = Frames::new(robot);
        let mut rows = q.chunks_exact(robot.dof());
        for_each_link_poses(robot, q, |poses| {
            let qi = rows.next().expect("one call per configuration");
            forward_kinematics_into(robot, qi, &mut frames);
            assert_eq!(poses, &frames.links[1..], "{} at {qi:?}", robot.name);
        });
        assert!(rows.next().is_none());
    }

    #[test]
    fn lane_poses_equal_scalar_forward_kinematics_bit_for_bit() {
        let robot = builtin::puma560().expect("built-in model is valid");
        // Seven configurations: three lane blocks and a remainder, angles past half turns.
        let q: Vec<f64> = (0..7 * robot.dof()).map(|k| -4.0 + 1.37 * k as f64).collect();
        assert_lane_poses_equal_scalar(&robot, &q);
    }

    #[test]
    fn lane_poses_equal_scalar_forward_kinematics_for_every_kind_of_step() {
        let robots = [
            builtin::planar3().expect("built-in model is valid"),
            builtin::crs_a465().expect("built-in model is valid"),
            dh_chain(DhConvention::Standard),
            dh_chain(DhConvention::Modified),
            general_chain(),
        ];
        for robot in &robots {
            let dof = robot.dof();
            let mut q: Vec<f64> = (0..7 * dof).map(|k| -4.0 + 1.37 * k as f64).collect();
            assert_lane_poses_equal_scalar(robot, &q);
            // Angles beyond `sin_cos`'s fast range, in one lane of the second block.
            q[3 * dof] = 3.0e7;
            q[3 * dof + 1] = -1.0e5;
            assert_lane_poses_equal_scalar(robot, &q);
        }
    }

    /// Limits wide enough for the tests' joint values [rad] or [m].
    const WIDE: JointLimits =
        JointLimits { lower: -50.0, upper: 50.0, max_velocity: 1.0, max_acceleration: 1.0, max_jerk: 1.0 };

    /// A DH chain with twists of 0, +-pi/2 and others, offsets and a prismatic joint.
    fn dh_chain(convention: DhConvention) -> Robot {
        let rows = [
            (0.0, FRAC_PI_2, 0.3, 0.1, JointKind::Revolute),
            (0.4, 0.3, 0.0, 0.0, JointKind::Revolute),
            (0.05, -FRAC_PI_2, 0.1, -0.2, JointKind::Prismatic),
            (0.0, 0.0, 0.2, 0.0, JointKind::Revolute),
            (0.1, -0.7, 0.0, 0.4, JointKind::Revolute),
        ];
        let rows: Vec<DhRow> = rows
            .into_iter()
            .map(|(a, alpha, d, theta, kind)| DhRow {
                a,
                alpha,
                d,
                theta,
                kind,
                mass: 1.0,
                com: [0.0; 3],
                inertia: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
                limits: WIDE,
                collision: Vec::new(),
            })
            .collect();
        from_dh("dh_chain", convention, &rows, RobotOptions::default()).expect("valid chain")
    }

    /// Joints about x and an oblique axis, with general `pre` and `post` transforms.
    fn general_chain() -> Robot {
        let s = 1.0 / 3f64.sqrt();
        let joints = [[1.0, 0.0, 0.0], [s, -s, s], [0.0, 0.0, 1.0]]
            .into_iter()
            .enumerate()
            .map(|(i, axis)| {
                let f = i as f64;
                Joint {
                    name: format!("joint{i}"),
                    kind: JointKind::Revolute,
                    pre: Pose::new(rpy(0.2 * f, -0.3, 0.1 + f), [0.1, -0.05 * f, 0.2]),
                    axis,
                    post: Pose::new(rpy(-0.4, 0.1 * f, 0.7), [0.0, 0.15, 0.05 * f]),
                    offset: 0.1 * f - 0.2,
                    limits: WIDE,
                }
            })
            .collect();
        let links = (0..3)
            .map(|i| Link {
                name: format!("link{i}"),
                mass: 1.0,
                com: [0.0; 3],
                inertia: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
                collision: Vec::new(),
            })
            .collect();
        Robot::new("general_chain", joints, links, RobotOptions::default()).expect("valid chain")
    }
}
