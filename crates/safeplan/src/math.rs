//! Small fixed-size linear algebra: 3-vectors, 3x3 matrices and rigid poses.
//! Hand-written so that the hot loops (FK, inertia, distances) never allocate.

/// A 3-vector [x, y, z].
pub type Vec3 = [f64; 3];
/// A 3x3 matrix, row-major: `m[row][col]`.
pub type Mat3 = [[f64; 3]; 3];

/// The 3x3 identity.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// The 3x3 zero matrix.
pub const ZERO3: Mat3 = [[0.0; 3]; 3];

/// a + b
#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// a - b
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// s * a
#[inline]
pub fn scale(s: f64, a: Vec3) -> Vec3 {
    [s * a[0], s * a[1], s * a[2]]
}

/// a . b
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a x b
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// |a|
#[inline]
pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// |a - b|
#[inline]
pub fn distance(a: Vec3, b: Vec3) -> f64 {
    norm(sub(a, b))
}

/// The parameter t in [0, 1] of the point `a + t ab` of a segment nearest a point `p`, from
/// `ap = p - a` and `ab = b - a`: the projection onto the line, clamped to the ends; 0 for a
/// segment of zero length.
#[inline]
pub fn segment_parameter(ap: Vec3, ab: Vec3) -> f64 {
    let length2 = dot(ab, ab);
    if length2 > 0.0 {
        (dot(ap, ab) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// The point of segment `a`-`b` nearest `p`.
#[inline]
pub fn segment_point(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let ab = sub(b, a);
    add(a, scale(segment_parameter(sub(p, a), ab), ab))
}

/// Distance [m] from `p` to segment `a`-`b`.
///
/// ```
/// use safeplan::math::point_segment_distance;
/// let (a, b) = ([0.0; 3], [1.0, 0.0, 0.0]);
/// assert_eq!(point_segment_distance([0.5, 2.0, 0.0], a, b), 2.0);
/// assert_eq!(point_segment_distance([3.0, 0.0, 0.0], a, b), 2.0);
/// ```
#[inline]
pub fn point_segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f64 {
    let (ap, ab) = (sub(p, a), sub(b, a));
    norm(sub(ap, scale(segment_parameter(ap, ab), ab)))
}

/// m v
#[inline(always)]
pub fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// m^T v
#[inline]
pub fn mat_t_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// a b
#[inline(always)]
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let row = |r: &[f64; 3]| {
        [
            r[0] * b[0][0] + r[1] * b[1][0] + r[2] * b[2][0],
            r[0] * b[0][1] + r[1] * b[1][1] + r[2] * b[2][1],
            r[0] * b[0][2] + r[1] * b[1][2] + r[2] * b[2][2],
        ]
    };
    [row(&a[0]), row(&a[1]), row(&a[2])]
}

/// m^T
#[inline]
pub fn transpose(m: &Mat3) -> Mat3 {
    [[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]]
}

/// a + b, elementwise.
#[inline]
pub fn mat_add(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = *a;
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] += b[i][j];
        }
    }
    c
}

/// R I R^T for a symmetric I: the inertia I rotated into the frame of R.
#[inline]
pub fn rotate_symmetric(r: &Mat3, i: &Mat3) -> Mat3 {
    let ri = mat_mul(r, i);
    let mut out = ZERO3;
    for a in 0..3 {
        for b in a..3 {
            let v = ri[a][0] * r[b][0] + ri[a][1] * r[b][1] + ri[a][2] * r[b][2];
            out[a][b] = v;
            out[b][a] = v;
        }
    }
    out
}

/// The parallel-axis term m (|c|^2 E - c c^T): the inertia of a point mass m at c about the origin.
#[inline]
pub fn point_mass_inertia(m: f64, c: Vec3) -> Mat3 {
    let [x, y, z] = c;
    [
        [m * (y * y + z * z), -m * x * y, -m * x * z],
        [-m * x * y, m * (x * x + z * z), -m * y * z],
        [-m * x * z, -m * y * z, m * (x * x + y * y)],
    ]
}

/// Rotation about the unit axis `k` by `angle` [rad] (Rodrigues).
pub fn axis_angle(k: Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    axis_angle_sin_cos(k, s, c)
}

/// Rotation about the unit axis `k` by the angle whose sine is s and cosine c (Rodrigues).
#[inline]
pub fn axis_angle_sin_cos(k: Vec3, s: f64, c: f64) -> Mat3 {
    let v = 1.0 - c;
    let [x, y, z] = k;
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
}

/// Rotation about x by `a` [rad].
pub fn rot_x(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// Rotation about y by `a` [rad].
pub fn rot_y(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

/// Rotation about z by `a` [rad].
pub fn rot_z(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// Rotation from roll-pitch-yaw [rad] as URDF defines it: R = Rz(yaw) Ry(pitch) Rx(roll).
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> Mat3 {
    mat_mul(&rot_z(yaw), &mat_mul(&rot_y(pitch), &rot_x(roll)))
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (closed form, Smith 1961).
pub fn symmetric_eigenvalues(a: &Mat3) -> [f64; 3] {
    let p1 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    if p1 <= 1e-30 * (1.0 + q * q) {
        let mut e = [a[0][0], a[1][1], a[2][2]];
        e.sort_by(f64::total_cmp);
        return e;
    }
    let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let mut b = *a;
    for (i, row) in b.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = (*cell - if i == j { q } else { 0.0 }) / p;
        }
    }
    let det_b = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
        - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    let r = (det_b / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e_max = q + 2.0 * p * phi.cos();
    let e_min = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let e_mid = 3.0 * q - e_max - e_min;
    [e_min, e_mid, e_max]
}

/// A rigid transform `parent_from_child`: p_parent = rotation p_child + translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation matrix, child axes in parent coordinates.
    pub rotation: Mat3,
    /// Origin of the child in parent coordinates [m].
    pub translation: Vec3,
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose { rotation: IDENTITY, translation: [0.0; 3] };

    /// A transform from a rotation and a translation [m].
    pub fn new(rotation: Mat3, translation: Vec3) -> Self {
        Pose { rotation, translation }
    }

    /// A pure translation [m].
    pub fn from_translation(t: Vec3) -> Self {
        Pose { rotation: IDENTITY, translation: t }
    }

    /// A pure rotation.
    pub fn from_rotation(r: Mat3) -> Self {
        Pose { rotation: r, translation: [0.0; 3] }
    }

    /// self * other: `a_from_c = a_from_b * b_from_c`.
    #[inline(always)]
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: add(mat_vec(&self.rotation, other.translation), self.translation),
        }
    }

    /// The point p (child coordinates) in parent coordinates.
    #[inline]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        add(mat_vec(&self.rotation, p), self.translation)
    }

    /// The inverse transform `child_from_parent`.
    pub fn inverse(&self) -> Pose {
        let rt = transpose(&self.rotation);
        Pose { rotation: rt, translation: scale(-1.0, mat_vec(&rt, self.translation)) }
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.translation.iter().all(|v| v.is_finite())
            && self.rotation.iter().flatten().all(|v| v.is_finite())
    }
}

/// A 64-bit linear congruential generator (Knuth's MMIX multiplier and increment): the
/// seeded draws of the engine's sampled checks, the same numbers on every platform. Public for
/// the crate's own tests and examples (the same draws there), not part of the API.
#[doc(hidden)]
#[derive(Debug, Clone)]
pub struct Lcg(pub u64);

impl Lcg {
    /// The next draw, uniform in [0, 1) (the state's top 53 bits).
    #[inline]
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// SplitMix64 (Steele, Lea and Flood 2014): the generator of the searches and solvers whose
/// settings give a seed, the same numbers on every platform. Public for the crate's own tests
/// and examples (the same draws there), not part of the API.
#[doc(hidden)]
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// The next draw, uniform in [0, 1) (the top 53 bits).
    #[inline]
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_segment_distance_clamps_to_the_ends() {
        let (a, b) = ([0.0; 3], [1.0, 0.0, 0.0]);
        assert_eq!(point_segment_distance([0.5, 2.0, 0.0], a, b), 2.0);
        assert_eq!(point_segment_distance([3.0, 0.0, 0.0], a, b), 2.0);
        assert_eq!(point_segment_distance([0.0, 0.0, 1.0], a, a), 1.0);
        assert_eq!(segment_point([0.5, 2.0, 0.0], a, b), [0.5, 0.0, 0.0]);
        assert_eq!(segment_point([-1.0, 0.0, 0.0], a, b), a);
    }

    #[test]
    fn eigenvalues_of_a_rotated_diagonal_are_the_diagonal() {
        let r = rpy(0.3, -0.7, 1.1);
        let d = [[1.0, 0.0, 0.0], [0.0, 2.5, 0.0], [0.0, 0.0, 4.0]];
        let e = symmetric_eigenvalues(&rotate_symmetric(&r, &d));
        for (got, want) in e.iter().zip([1.0, 2.5, 4.0]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn rotation_log_inverts_axis_angle_up_to_a_half_turn() {
        for (axis, angle) in [
            ([0.0, 0.0, 1.0], 0.3),
            ([0.6, 0.0, 0.8], 3.0),
            ([0.0, 0.6, 0.8], std::f64::consts::PI),
            ([1.0, 0.0, 0.0], 1e-12),
        ] {
            let r = axis_angle(axis, angle);
            let w = rotation_log(&r);
            let n = norm(w);
            let back = if n > 0.0 { axis_angle(scale(1.0 / n, w), n) } else { IDENTITY };
            for a in 0..3 {
                for b in 0..3 {
                    assert!((back[a][b] - r[a][b]).abs() < 1e-12, "{axis:?} {angle}: {w:?}");
                }
            }
        }
    }

    #[test]
    fn pose_inverse_composes_to_identity() {
        let p = Pose::new(rpy(0.1, 0.2, 0.3), [1.0, -2.0, 0.5]);
        let i = p.compose(&p.inverse());
        for a in 0..3 {
            assert!(i.translation[a].abs() < 1e-14);
            for b in 0..3 {
                assert!((i.rotation[a][b] - IDENTITY[a][b]).abs() < 1e-14);
            }
        }
    }
}

/// The rotation vector (axis * angle) of R [rad], accurate up to and at a half turn.
pub fn rotation_log(r: &Mat3) -> Vec3 {
    let c = ((r[0][0] + r[1][1] + r[2][2] - 1.0) * 0.5).clamp(-1.0, 1.0);
    // v = 2 sin(angle) a, the antisymmetric part of R; atan2 keeps the angle accurate near
    // a half turn, where acos(c) loses half the digits.
    let v = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let angle = (0.5 * norm(v)).atan2(c);
    if angle < 1e-6 {
        return [0.5 * v[0], 0.5 * v[1], 0.5 * v[2]];
    }
    if angle < LOG_SYMMETRIC_BRANCH {
        let k = angle / (2.0 * angle.sin());
        return [k * v[0], k * v[1], k * v[2]];
    }
    // Near a half turn sin(angle) is small: a a^T = ((R + R^T)/2 - cos(angle) E) / (1 - cos(angle)),
    // read off the column of its largest diagonal entry; the sign of a comes from v.
    let m = |i: usize, j: usize| (0.5 * (r[i][j] + r[j][i]) - if i == j { c } else { 0.0 }) / (1.0 - c);
    let p = (0..3).max_by(|&x, &y| m(x, x).total_cmp(&m(y, y))).unwrap_or(0);
    let ap = m(p, p).max(0.0).sqrt();
    let mut axis = [0.0; 3];
    for (j, a) in axis.iter_mut().enumerate() {
        *a = if j == p { ap } else { m(p, j) / ap };
    }
    if dot(axis, v) < 0.0 {
        axis = scale(-1.0, axis);
    }
    scale(angle, axis)
}

/// Above this angle [rad] `rotation_log` reads the axis from the symmetric part of R.
const LOG_SYMMETRIC_BRANCH: f64 = 2.5;

/// Beyond this |x| [rad], `sin_cos` falls back to the standard library's reduction.
const FAST_SIN_COS_LIMIT: f64 = 1.0e5;

// fdlibm's three-part pi/2 for the Cody-Waite reduction.
#[allow(clippy::excessive_precision)]
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
#[allow(clippy::excessive_precision)]
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
#[allow(clippy::excessive_precision)]
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
/// 1.5 * 2^52: adding it rounds to the nearest integer (`f64::round` is a libm call on baseline
/// x86-64), and the sum's low mantissa bits are that integer modulo 4.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// Cody-Waite reduction of x [rad]: (r, t) with x = k pi/2 + r, |r| <= pi/4, and
/// t = k + `ROUNDER`, whose low two mantissa bits are k mod 4 (the quadrant).
#[inline(always)]
fn reduce_by_half_pi(x: f64) -> (f64, f64) {
    let t = x * std::f64::consts::FRAC_2_PI + ROUNDER;
    let k = t - ROUNDER;
    (((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T, t)
}

/// fdlibm's minimax sin and cos of r on [-pi/4, pi/4].
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's constants, digit for digit
fn sin_cos_kernel(r: f64) -> (f64, f64) {
    let z = r * r;
    let s = r + r
        * z
        * (-1.666_666_666_666_663_243_48e-01
            + z * (8.333_333_333_322_489_461_24e-03
                + z * (-1.984_126_982_985_794_931_34e-04
                    + z * (2.755_731_370_707_006_767_89e-06
                        + z * (-2.505_076_025_340_686_341_95e-08 + z * 1.589_690_995_211_550_102_21e-10)))));
    let c = 1.0 - 0.5 * z
        + z * z
            * (4.166_666_666_666_660_190_37e-02
                + z * (-1.388_888_888_887_410_957_49e-03
                    + z * (2.480_158_728_947_672_941_78e-05
                        + z * (-2.755_731_435_139_066_330_35e-07
                            + z * (2.087_572_321_298_174_827_90e-09
                                + z * -1.135_964_755_778_819_482_65e-11)))));
    (s, c)
}

/// sin and cos of x [rad], about 4x faster than libm's `sincos` for the joint angles of FK,
/// accurate to a few ulp. Cody-Waite reduction by pi/2 (three parts, fdlibm's constants),
/// then fdlibm's minimax kernels on [-pi/4, pi/4].
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= FAST_SIN_COS_LIMIT {
        return x.sin_cos();
    }
    let (r, t) = reduce_by_half_pi(x);
    let (s, c) = sin_cos_kernel(r);
    match t.to_bits() & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `sin_cos` of every lane of x [rad], bit for bit, with the quadrant chosen by bit masks
/// instead of branches so that the loop vectorises (SSE2: no 64-bit compares needed) and random
/// angles cost no mispredicted branches.
#[inline(always)]
pub fn sin_cos_lanes<const L: usize>(x: &[f64; L]) -> ([f64; L], [f64; L]) {
    let (mut sin, mut cos) = sin_cos_lanes_unchecked(x);
    // `|` over the lanes (no early exit) lets the test vectorise.
    if x.iter().fold(false, |any, v| any | !sin_cos_is_fast(*v)) {
        sin_cos_lanes_slow(x, &mut sin, &mut cos);
    }
    (sin, cos)
}

/// `sin_cos_lanes` in the lanes where `sin_cos_is_fast`, and garbage in any other: for loops
/// over many angles that test them once, after the loop, so that no call (which clobbers every
/// xmm register) sits inside it.
#[inline(always)]
pub fn sin_cos_lanes_unchecked<const L: usize>(x: &[f64; L]) -> ([f64; L], [f64; L]) {
    const SIGN: u32 = 63;
    let (mut sin, mut cos) = ([0.0; L], [0.0; L]);
    for l in 0..L {
        let (r, t) = reduce_by_half_pi(x[l]);
        let (s, c) = sin_cos_kernel(r);
        let quadrant = t.to_bits() & 3;
        // All ones in odd quadrants, where sin and cos swap (by xor: s ^ (s ^ c) = c).
        let swap = 0u64.wrapping_sub(quadrant & 1);
        let (s, c) = (s.to_bits(), c.to_bits());
        let flip = (s ^ c) & swap;
        let (s, c) = (s ^ flip, c ^ flip);
        // sin is negative in quadrants 2 and 3, cos in 1 and 2.
        sin[l] = f64::from_bits(s ^ ((quadrant >> 1) << SIGN));
        cos[l] = f64::from_bits(c ^ ((((quadrant + 1) >> 1) & 1) << SIGN));
    }
    (sin, cos)
}

/// Gives the lanes of x where `sin_cos_is_fast` fails their `sin_cos` (the standard library's).
#[cold]
#[inline(never)]
fn sin_cos_lanes_slow<const L: usize>(x: &[f64; L], sin: &mut [f64; L], cos: &mut [f64; L]) {
    for l in 0..L {
        if !sin_cos_is_fast(x[l]) {
            (sin[l], cos[l]) = x[l].sin_cos();
        }
    }
}

/// Whether `sin_cos(x)` takes the fast path: |x| < `FAST_SIN_COS_LIMIT`, false for NaN (the
/// negation of `sin_cos`'s `x.is_nan() || x.abs() >= FAST_SIN_COS_LIMIT`).
#[inline(always)]
pub fn sin_cos_is_fast(x: f64) -> bool {
    x.abs() < FAST_SIN_COS_LIMIT
}

#[cfg(test)]
mod sin_cos_tests {
    #[test]
    fn fast_sin_cos_matches_the_standard_library_to_1e_15() {
        let mut rng = super::Lcg(99);
        for i in 0..200_000 {
            let u = rng.unit();
            let x = if i % 2 == 0 { (u - 0.5) * 20.0 } else { (u - 0.5) * 2.0e5 };
            let (s, c) = super::sin_cos(x);
            let (ws, wc) = x.sin_cos();
            assert!((s - ws).abs() < 1e-15 && (c - wc).abs() < 1e-15, "x = {x}: {s} {c} vs {ws} {wc}");
        }
        assert!(super::sin_cos(f64::INFINITY).0.is_nan());
    }

    #[test]
    fn lane_sin_cos_equals_scalar_sin_cos_bit_for_bit() {
        let mut rng = super::Lcg(7);
        for i in 0..50_000 {
            let mut x = [0.0; 4];
            for v in x.iter_mut() {
                let u = rng.unit();
                *v = if i % 2 == 0 { (u - 0.5) * 20.0 } else { (u - 0.5) * 4.0e5 };
            }
            if i == 0 {
                x = [f64::NAN, f64::INFINITY, -0.0, super::FAST_SIN_COS_LIMIT];
            }
            let (s, c) = super::sin_cos_lanes(&x);
            for l in 0..4 {
                let (ws, wc) = super::sin_cos(x[l]);
                assert!(s[l].to_bits() == ws.to_bits() || (s[l].is_nan() && ws.is_nan()), "sin {}", x[l]);
                assert!(c[l].to_bits() == wc.to_bits() || (c[l].is_nan() && wc.is_nan()), "cos {}", x[l]);
            }
        }
    }
}
