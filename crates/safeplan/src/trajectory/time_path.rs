//! `time_path`: the minimum-time, jerk-limited timing of a joint path, in named steps.
//!
//! 1. validate the path, the limits, the speed factor and the settings;
//! 2. merge repeated and collinear path points into corners;
//! 3. time each corner-to-corner segment as a rest-to-rest move (7 phases per joint,
//!    trapezoidal acceleration, minimum time under the limits): time-synchronised (every joint
//!    stretched to the slowest joint's minimum time) between neighbouring path points, and
//!    along the straight chord (joints in proportion) where a segment stands for collinear
//!    points, so that those points are passed too;
//!    this is done twice, once with the ends where segments meet softened to half the
//!    acceleration and jerk limits (so that neighbours can overlap), and the faster kept;
//! 4. start each segment as early as the tolerance and the limits allow, overlapping the end
//!    of the ones before (superposition blending): the sum of rest-to-rest moves is again C2 and
//!    piecewise cubic, and every candidate overlap is checked exactly against the limits;
//! 5. add the segments into one piecewise cubic (eq. 13) over the union of their phase knots;
//! 6. scale time by the speed factor, r = k t (eq. 14).
//!
//! [`time_path_scaled`] gives each path segment its own speed factor c in (0, 1] on top of k:
//! that segment is timed under the limits scaled as eq. 14 scales them (velocity by c,
//! acceleration by c^2, jerk by c^3), so alone it is the unscaled move slowed by 1/c; the
//! placement (step 4) still checks the summed motion against the robot's own limits.
//! Collinear points merge only between segments of equal factor.
//!
//! Why the tolerance holds: when segment k starts, the distance the earlier segments still
//! have to go, summed per joint as magnitudes, is at most `tolerance`; that sum only falls
//! afterwards (every rest-to-rest move is monotone per joint), so every corner is passed within
//! `tolerance` per joint, and so is every point of a chord that merged collinear points (`Trajectory::max_deviation` is the bound
//! reached). With `tolerance = 0` the arm stops at every corner.

use std::time::Instant;

use super::segment::{Segment, Softening};
use super::settings::{check_speed, KinematicLimits, TrajectorySettings};
use super::Trajectory;
use crate::error::{Error, Result};

/// Two path points closer than this per joint are one point [rad] (ours: rounding of grid
/// arithmetic, far below any joint resolution).
pub const REPEAT_TOLERANCE: f64 = 1e-12;
/// A point whose distance per joint from the chord of its neighbours is below this is merged
/// into the chord [rad] (ours: rounding of grid arithmetic; planner paths on a grid have long
/// exactly collinear runs).
pub const COLLINEAR_TOLERANCE: f64 = 1e-9;
/// Relative allowance on the limits for floating-point rounding in the exact limit check (ours).
pub const LIMIT_SLACK: f64 = 1e-9;
/// Bisection steps when searching the earliest admissible start of a segment (ours: resolves
/// the start to about 1e-9 of the search window).
const START_SEARCH_STEPS: usize = 30;
/// Candidate starts scanned between the earliest start and no overlap (ours).
const START_SCAN: usize = 24;

/// Times a joint path: `path` is row-major (N, dof) [rad or m]; the result rests at the first
/// and last point, passes every intermediate point within `settings.tolerance` per joint,
/// never exceeds `limits` scaled by the speed factor (velocity by k, acceleration by k^2,
/// jerk by k^3), and lasts T / k where T is its duration at k = 1.
pub fn time_path(
    path: &[f64],
    dof: usize,
    limits: &KinematicLimits,
    speed: f64,
    settings: &TrajectorySettings,
) -> Result<Trajectory> {
    time_path_scaled(path, dof, limits, speed, settings, None)
}

/// [`time_path`] with a speed factor per path segment (N - 1 of them, each in (0, 1], the
/// move from point i to point i + 1; all 1 when `None`): the segment is timed under `limits`
/// scaled by c (velocity), c^2 (acceleration) and c^3 (jerk), and blended with its neighbours
/// within the robot's own limits. With every factor 1 the result is `time_path`'s.
pub fn time_path_scaled(
    path: &[f64],
    dof: usize,
    limits: &KinematicLimits,
    speed: f64,
    settings: &TrajectorySettings,
    segment_speeds: Option<&[f64]>,
) -> Result<Trajectory> {
    let started = Instant::now();
    step1_validate(path, dof, limits, speed, settings)?;
    if let Some(factors) = segment_speeds {
        check_segment_speeds(factors, path.len() / dof)?;
    }
    let corners = step2_corners(path, dof, segment_speeds);
    let n = corners.points.len() / dof;
    if n < 2 {
        return Err(Error::input(
            "path",
            format!("{} points", path.len() / dof),
            "needs at least two distinct points (every point repeats the first)",
        ));
    }
    let mut timing = timed(&corners, dof, limits, settings.tolerance, false);
    if settings.tolerance > 0.0 && n > 2 {
        let softened = timed(&corners, dof, limits, settings.tolerance, true);
        if softened.end < timing.end {
            timing = softened;
        }
    }
    let (segments, placement) = (timing.segments, timing.placement);
    let (knots, coefficients) = step5_pieces(&corners.points[..dof], &segments, &placement.starts);
    let (knots, coefficients) = step6_scale(knots, coefficients, speed);
    Ok(Trajectory {
        dof,
        speed,
        limits: limits.clone(),
        settings: *settings,
        knots,
        coefficients,
        corners: corners.points,
        max_deviation: placement.deviation
            + if corners.straight.contains(&true) { COLLINEAR_TOLERANCE } else { 0.0 },
        nanoseconds: started.elapsed().as_nanos() as u64,
    })
}

/// Segments and their placement: steps 3 and 4.
struct Timing {
    /// The corner-to-corner moves.
    segments: Vec<Segment>,
    /// When each starts.
    placement: Placement,
    /// When the last one ends [s].
    end: f64,
}

/// Steps 3 and 4, with the ends where segments meet softened or not.
fn timed(corners: &Corners, dof: usize, limits: &KinematicLimits, tolerance: f64, soften: bool) -> Timing {
    let segments = step3_segments(corners, dof, limits, soften);
    let placement = step4_place(&segments, limits, tolerance);
    let end = placement.starts.iter().zip(&segments).map(|(s, seg)| s + seg.duration).fold(0.0, f64::max);
    Timing { segments, placement, end }
}

/// The segment factors: one per path segment (N - 1), each in (0, 1].
fn check_segment_speeds(factors: &[f64], points: usize) -> Result<()> {
    if factors.len() + 1 != points {
        return Err(Error::input(
            "segment_speeds",
            format!("{} values", factors.len()),
            format!("expected {}, one per path segment", points.saturating_sub(1)),
        ));
    }
    if let Some((i, c)) =
        factors.iter().enumerate().find(|(_, c)| !(c.is_finite() && **c > 0.0 && **c <= 1.0))
    {
        return Err(Error::input(
            format!("segment_speeds[{i}]"),
            c,
            "a segment's speed factor must lie in (0, 1]",
        ));
    }
    Ok(())
}

/// Step 1: shapes, finiteness, limits, speed factor and settings.
fn step1_validate(
    path: &[f64],
    dof: usize,
    limits: &KinematicLimits,
    speed: f64,
    settings: &TrajectorySettings,
) -> Result<()> {
    if dof == 0 || path.len() % dof != 0 || path.is_empty() {
        return Err(Error::input(
            "path",
            format!("{} values", path.len()),
            format!("expected (N, {dof}), N >= 2"),
        ));
    }
    for (r, row) in path.chunks_exact(dof).enumerate() {
        if let Some((c, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::input(format!("path[{r}][{c}]"), v, "path points must be finite"));
        }
    }
    limits.validate(dof)?;
    check_speed(speed)?;
    settings.validate()
}

/// The path reduced to its corners.
struct Corners {
    /// Corner points, row-major (M, dof) [rad].
    points: Vec<f64>,
    /// Per segment (M - 1): whether it stands for several collinear path points, so it must
    /// move along its chord.
    straight: Vec<bool>,
    /// Per segment (M - 1): its speed factor (1 unless `time_path_scaled` gave one).
    factors: Vec<f64>,
}

/// Step 2: drops repeated points and merges exactly collinear runs (same direction) into one
/// chord (of equal segment factors).
fn step2_corners(path: &[f64], dof: usize, segment_speeds: Option<&[f64]>) -> Corners {
    let mut c = Corners { points: Vec::with_capacity(path.len()), straight: Vec::new(), factors: Vec::new() };
    for (i, p) in path.chunks_exact(dof).enumerate() {
        let n = c.points.len() / dof;
        if n >= 1 && max_gap(&c.points[(n - 1) * dof..], p) <= REPEAT_TOLERANCE {
            continue;
        }
        // The factor of the move from the previous path point to this one.
        let factor = match segment_speeds {
            Some(f) if i > 0 => f[i - 1],
            _ => 1.0,
        };
        if n >= 2
            && c.factors[n - 2] == factor
            && on_chord(&c.points[(n - 2) * dof..(n - 1) * dof], &c.points[(n - 1) * dof..], p)
        {
            c.points.truncate((n - 1) * dof);
            c.straight[n - 2] = true;
        } else if n >= 1 {
            c.straight.push(false);
            c.factors.push(factor);
        }
        c.points.extend_from_slice(p);
    }
    c
}

/// Largest per-joint difference of two points.
fn max_gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// True when `b` lies strictly between `a` and `c` on their chord, within `COLLINEAR_TOLERANCE`.
fn on_chord(a: &[f64], b: &[f64], c: &[f64]) -> bool {
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..a.len() {
        num += (b[i] - a[i]) * (c[i] - a[i]);
        den += (c[i] - a[i]) * (c[i] - a[i]);
    }
    if den == 0.0 {
        return false;
    }
    let s = num / den;
    s > 0.0 && s < 1.0 && (0..a.len()).all(|i| (a[i] + s * (c[i] - a[i]) - b[i]).abs() <= COLLINEAR_TOLERANCE)
}

/// Step 3: one minimum-time rest-to-rest move per pair of corners: along the chord where it
/// stands for collinear path points, time-synchronised otherwise. With `soften`, the ends
/// where segments meet use a share of the acceleration and jerk limits, so that neighbours
/// may overlap without their jerks adding past the limit.
fn step3_segments(corners: &Corners, dof: usize, limits: &KinematicLimits, soften: bool) -> Vec<Segment> {
    let points = &corners.points;
    let last = corners.straight.len().saturating_sub(1);
    points
        .chunks_exact(dof)
        .zip(points.chunks_exact(dof).skip(1))
        .zip(corners.straight.iter().zip(&corners.factors))
        .enumerate()
        .map(|(i, ((a, b), (straight, factor)))| {
            let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
            let soft = Softening { head: soften && i > 0, tail: soften && i < last };
            let scaled;
            let limits = if *factor == 1.0 {
                limits
            } else {
                scaled = scaled_limits(limits, *factor);
                &scaled
            };
            if *straight {
                Segment::straight(&delta, limits, soft)
            } else {
                Segment::synchronized(&delta, limits, soft)
            }
        })
        .collect()
}

/// The limits as a speed factor c scales them (eq. 14): velocity by c, acceleration by c^2,
/// jerk by c^3.
fn scaled_limits(limits: &KinematicLimits, c: f64) -> KinematicLimits {
    let scale = |v: &[f64], p: f64| v.iter().map(|x| x * p).collect();
    KinematicLimits {
        max_velocity: scale(&limits.max_velocity, c),
        max_acceleration: scale(&limits.max_acceleration, c * c),
        max_jerk: scale(&limits.max_jerk, c * c * c),
    }
}

/// Start times of the segments and the deviation bound they reach.
struct Placement {
    /// Start of each segment [s] (at k = 1).
    starts: Vec<f64>,
    /// The largest summed remaining distance at a segment start [rad]: the deviation bound.
    deviation: f64,
}

/// Step 4: starts each segment at the earliest time that keeps the remaining distance of the
/// earlier ones within `tolerance` and the summed motion within the limits.
fn step4_place(segments: &[Segment], limits: &KinematicLimits, tolerance: f64) -> Placement {
    let mut starts: Vec<f64> = Vec::with_capacity(segments.len());
    let (mut end, mut deviation) = (0.0_f64, 0.0_f64);
    for (k, segment) in segments.iter().enumerate() {
        let start = match starts.last() {
            None => 0.0,
            Some(&previous) => {
                let within = earliest_within_tolerance(segments, &starts, previous, end, tolerance);
                earliest_within_limits(segments, &starts, k, within, end, limits)
            }
        };
        deviation = deviation.max(remaining(segments, &starts, start));
        starts.push(start);
        end = end.max(start + segment.duration);
    }
    Placement { starts, deviation }
}

/// The largest per-joint sum of the distances the placed segments still have to go at `t`.
fn remaining(segments: &[Segment], starts: &[f64], t: f64) -> f64 {
    let dof = segments.first().map_or(0, |s| s.delta.len());
    (0..dof)
        .map(|j| starts.iter().zip(segments).map(|(s, seg)| seg.profiles[j].remaining(t - s)).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The earliest time in [from, to] at which the remaining distance is within `tolerance`
/// (it falls monotonically, and is zero at `to`, when every placed segment has ended).
fn earliest_within_tolerance(
    segments: &[Segment],
    starts: &[f64],
    from: f64,
    to: f64,
    tolerance: f64,
) -> f64 {
    if tolerance == 0.0 {
        return to;
    }
    if remaining(segments, starts, from) <= tolerance {
        return from;
    }
    let (mut lo, mut hi) = (from, to);
    for _ in 0..START_SEARCH_STEPS * 2 {
        let mid = 0.5 * (lo + hi);
        if remaining(segments, starts, mid) <= tolerance {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The earliest start in [from, to] at which segment `k` fits the limits beside the placed
/// ones. Feasibility is not monotone in the start (jerks of the same sign add when only the
/// tails overlap, and cancel when the overlap is longer), so a scan from the earliest start
/// finds the first feasible candidate and a bisection refines it towards the one before.
/// `to` (no overlap) always fits; every returned start was checked.
fn earliest_within_limits(
    segments: &[Segment],
    starts: &[f64],
    k: usize,
    from: f64,
    to: f64,
    limits: &KinematicLimits,
) -> f64 {
    if from >= to {
        return to;
    }
    let candidate = |i: usize| from + (to - from) * i as f64 / START_SCAN as f64;
    let Some(first) =
        (0..=START_SCAN).find(|i| *i == START_SCAN || fits(segments, starts, k, candidate(*i), limits))
    else {
        return to;
    };
    if first == 0 || first == START_SCAN {
        return candidate(first);
    }
    let (mut lo, mut hi) = (candidate(first - 1), candidate(first));
    for _ in 0..START_SEARCH_STEPS {
        let mid = 0.5 * (lo + hi);
        if fits(segments, starts, k, mid, limits) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// Exact check that segment `k` started at `start`, added to the placed segments still moving,
/// keeps every joint within its limits: on each interval between knots the summed jerk is
/// constant, the acceleration linear and the velocity quadratic, so their extremes are at the
/// knots or where the acceleration crosses zero.
fn fits(segments: &[Segment], starts: &[f64], k: usize, start: f64, limits: &KinematicLimits) -> bool {
    let mut active: Vec<(f64, &Segment)> = starts
        .iter()
        .zip(segments)
        .filter(|(s, seg)| *s + seg.duration > start)
        .map(|(s, seg)| (*s, seg))
        .collect();
    active.push((start, &segments[k]));
    let window_end = active.iter().map(|(s, seg)| s + seg.duration).fold(start, f64::max);
    let mut knots: Vec<f64> = active
        .iter()
        .flat_map(|(s, seg)| seg.boundaries().map(move |b| s + b))
        .filter(|t| *t > start && *t < window_end)
        .collect();
    knots.push(start);
    knots.push(window_end);
    knots.sort_by(f64::total_cmp);
    let dof = segments[k].delta.len();
    // Every interval, however short: the assembled trajectory (step 5) has the same knots.
    knots
        .windows(2)
        .filter(|w| w[1] > w[0])
        .all(|w| (0..dof).all(|j| interval_fits(&active, j, w[0], w[1], limits)))
}

/// The summed velocity, acceleration and jerk of joint `j` over [t0, t1] stay within limits.
fn interval_fits(active: &[(f64, &Segment)], j: usize, t0: f64, t1: f64, limits: &KinematicLimits) -> bool {
    let sum = |t: f64| {
        active.iter().fold((0.0, 0.0, 0.0), |(v, a, jk), (s, seg)| {
            let (state, jerk) = seg.joint_at(j, t - s);
            (v + state.v, a + state.a, jk + jerk)
        })
    };
    let (v0, a0, _) = sum(t0);
    let (v1, a1, _) = sum(t1);
    let (_, _, jerk) = sum(0.5 * (t0 + t1));
    let slack = 1.0 + LIMIT_SLACK;
    let (vmax, amax, jmax) =
        (limits.max_velocity[j] * slack, limits.max_acceleration[j] * slack, limits.max_jerk[j] * slack);
    if jerk.abs() > jmax || a0.abs() > amax || a1.abs() > amax || v0.abs() > vmax || v1.abs() > vmax {
        return false;
    }
    // The velocity's extreme inside the interval, where the acceleration crosses zero.
    if jerk != 0.0 {
        let tau = -a0 / jerk;
        if tau > 0.0 && tau < t1 - t0 && (v0 + 0.5 * a0 * tau).abs() > vmax {
            return false;
        }
    }
    true
}

/// Step 5: adds the placed segments into one piecewise cubic over the union of their phase
/// knots. Returns the knots [s] and, per piece and joint, b0..b3 of eq. 13 in local time.
fn step5_pieces(first: &[f64], segments: &[Segment], starts: &[f64]) -> (Vec<f64>, Vec<[f64; 4]>) {
    let dof = first.len();
    let end = starts.iter().zip(segments).map(|(s, seg)| s + seg.duration).fold(0.0, f64::max);
    let mut knots: Vec<f64> =
        starts.iter().zip(segments).flat_map(|(s, seg)| seg.boundaries().map(move |b| s + b)).collect();
    knots.extend_from_slice(starts);
    knots.push(end);
    knots.retain(|t| *t >= 0.0 && *t <= end);
    knots.sort_by(f64::total_cmp);
    // Only exact repeats merge, so that every piece lies inside an interval step 4 checked.
    knots.dedup();
    if let Some(last) = knots.last_mut() {
        *last = end;
    }
    let pieces = knots.len() - 1;
    let mut coefficients = vec![[0.0; 4]; pieces * dof];
    // Positions reached by segments that have ended, added from the first knot at their end.
    let mut ended = vec![0.0; (pieces + 1) * dof];
    for (s, seg) in starts.iter().zip(segments) {
        // The first piece that ends after the start (a merged knot may sit just before it).
        let first_piece = knots.partition_point(|t| *t <= *s).saturating_sub(1);
        let after = knots.partition_point(|t| *t < s + seg.duration);
        for j in 0..dof {
            // Every time read is later than the one before: one walk over the phases.
            let mut cursor = seg.profiles[j].cursor();
            for m in first_piece..after.min(pieces) {
                let t = knots[m];
                let mid = 0.5 * (t + knots[m + 1]);
                let (state, _) = cursor.at(t - s);
                let (_, jerk) = cursor.at(mid - s);
                let c = &mut coefficients[m * dof + j];
                c[0] += state.p;
                c[1] += state.v;
                c[2] += 0.5 * state.a;
                c[3] += jerk / 6.0;
            }
        }
        for j in 0..dof {
            ended[after.min(pieces) * dof + j] += seg.delta[j];
        }
    }
    let mut base = first.to_vec();
    for m in 0..pieces {
        for j in 0..dof {
            base[j] += ended[m * dof + j];
            coefficients[m * dof + j][0] += base[j];
        }
    }
    (knots, coefficients)
}

/// Step 6: the trajectory Q(k t) of eq. 14: times divide by k, the coefficient of r^n
/// multiplies by k^n.
fn step6_scale(knots: Vec<f64>, coefficients: Vec<[f64; 4]>, speed: f64) -> (Vec<f64>, Vec<[f64; 4]>) {
    if speed == 1.0 {
        return (knots, coefficients);
    }
    let knots = knots.into_iter().map(|t| t / speed).collect();
    let coefficients = coefficients
        .into_iter()
        .map(|[b0, b1, b2, b3]| [b0, b1 * speed, b2 * speed * speed, b3 * speed * speed * speed])
        .collect();
    (knots, coefficients)
}
