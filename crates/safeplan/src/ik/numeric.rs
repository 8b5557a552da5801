//! Numeric inverse kinematics for arms the closed form does not cover: damped least squares
//! from a few deterministic starts, kept within the joint limits.
//!
//! The starts, in order: the reference (a plan's start: the nearest solution is found
//! first), the robot's home configuration, then `starts` points of a Halton sequence over
//! the limits (within -pi..pi), shifted by the seed (Cranley-Patterson rotation). A
//! low-discrepancy set spreads the starts over the joint space evenly, so far fewer reach
//! every basin than independent random starts do (64 against the 600 random starts used
//! before; ours); `patience` starts in a row with nothing new end the search, and so does
//! `max_time`.

use std::time::Instant;

use super::goal::{canonical, push_distinct, IkGoal, IkSettings};
use crate::kinematics::{forward_kinematics_into, jacobian_column, Frames};
use crate::math::{mat_mul, sub, transpose, SplitMix64};
use crate::robot::Robot;

/// The first primes: one Halton base per joint (joints past them draw from the seed alone).
const HALTON_BASES: [u32; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];
/// Largest joint step of one least-squares update [rad or m] (ours).
const MAX_STEP: f64 = 0.5;

/// Distinct solutions found from the starts (unsorted, each confirmed by FK within the
/// limits). Inputs are not checked: `solve_all` checks them.
pub fn solve_numeric(
    robot: &Robot,
    goal: &IkGoal,
    reference: &[f64],
    joints: usize,
    settings: &IkSettings,
) -> Vec<Vec<f64>> {
    let clock = Instant::now();
    let mut frames = Frames::new(robot);
    let mut found: Vec<Vec<f64>> = Vec::new();
    let mut since_new = 0;
    for q in starts(robot, reference, joints, settings) {
        let patience_spent = !found.is_empty() && since_new >= settings.patience;
        if patience_spent || clock.elapsed().as_secs_f64() > settings.max_time {
            break;
        }
        since_new += 1;
        if let Some(sol) = converge(robot, goal, q, joints, settings, &mut frames) {
            if push_distinct(robot, &mut found, canonical(robot, sol), settings.distinct) {
                since_new = 0;
            }
        }
    }
    found
}

/// The reference, home (its first `joints` values), then the shifted Halton points.
fn starts<'a>(
    robot: &'a Robot,
    reference: &'a [f64],
    joints: usize,
    s: &IkSettings,
) -> impl Iterator<Item = Vec<f64>> + 'a {
    let mut home = reference.to_vec();
    home[..joints].copy_from_slice(&robot.home[..joints]);
    let mut rng = SplitMix64(s.seed);
    let shift: Vec<f64> = (0..joints).map(|_| rng.unit()).collect();
    let halton = (1..=s.starts).map(move |k| {
        let mut q = reference.to_vec();
        for (i, j) in robot.joints.iter().enumerate().take(joints) {
            let u = match HALTON_BASES.get(i) {
                Some(&b) => (radical_inverse(k as u64, b) + shift[i]).fract(),
                None => rng.unit(),
            };
            q[i] = j.limits.within_one_turn(u);
        }
        q
    });
    [reference.to_vec(), home].into_iter().chain(halton)
}

/// The base-b digits of k mirrored behind the point: the Halton sequence's coordinate.
fn radical_inverse(mut k: u64, base: u32) -> f64 {
    let b = f64::from(base);
    let (mut x, mut f) = (0.0, 1.0 / b);
    while k > 0 {
        x += f * (k % u64::from(base)) as f64;
        k /= u64::from(base);
        f /= b;
    }
    x
}

fn error(goal: &IkGoal, frames: &Frames) -> Vec<f64> {
    let p = sub(goal.position, frames.tool.translation);
    let mut e = vec![p[0], p[1], p[2]];
    if let Some(r) = goal.orientation {
        let w = crate::math::rotation_log(&mat_mul(&r, &transpose(&frames.tool.rotation)));
        e.extend_from_slice(&w);
    }
    e
}

/// Damped least squares from `q` until FK meets the goal within the tolerance, inside the
/// limits; None when it does not within `max_iterations`.
pub(crate) fn converge(
    robot: &Robot,
    goal: &IkGoal,
    mut q: Vec<f64>,
    joints: usize,
    s: &IkSettings,
    frames: &mut Frames,
) -> Option<Vec<f64>> {
    for _ in 0..s.max_iterations {
        forward_kinematics_into(robot, &q, frames);
        let e = error(goal, frames);
        let (ep, eo) = (
            e[..3].iter().map(|v| v * v).sum::<f64>().sqrt(),
            e[3..].iter().map(|v| v * v).sum::<f64>().sqrt(),
        );
        if ep < s.tolerance.max(1e-12) && eo < s.tolerance.max(1e-12) {
            return robot.within_limits(&q).then_some(q);
        }
        let rows = e.len();
        let p = frames.tool.translation;
        let cols: Vec<[f64; 6]> =
            (0..joints).map(|i| jacobian_column(&robot.joints[i], &frames.joints[i], p)).collect();
        // Damped least squares: dq = J^T (J J^T + lambda^2 I)^-1 e.
        let mut a = vec![0.0; rows * rows];
        for r in 0..rows {
            for c in 0..rows {
                a[r * rows + c] = cols.iter().map(|col| col[r] * col[c]).sum::<f64>()
                    + if r == c { s.damping * s.damping } else { 0.0 };
            }
        }
        let y = solve(&mut a, e.clone(), rows)?;
        for (i, col) in cols.iter().enumerate() {
            let dq: f64 = (0..rows).map(|r| col[r] * y[r]).sum();
            let l = &robot.joints[i].limits;
            q[i] = (q[i] + dq.clamp(-MAX_STEP, MAX_STEP)).clamp(l.lower, l.upper);
        }
    }
    None
}

/// Solves a x = b for a small dense system by Gaussian elimination with partial pivoting.
fn solve(a: &mut [f64], mut b: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    for k in 0..n {
        let p = (k..n).max_by(|i, j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))?;
        if a[p * n + k].abs() < 1e-300 {
            return None;
        }
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
            b.swap(k, p);
        }
        for r in k + 1..n {
            let f = a[r * n + k] / a[k * n + k];
            for c in k..n {
                a[r * n + c] -= f * a[k * n + c];
            }
            b[r] -= f * b[k];
        }
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|c| a[k * n + c] * x[c]).sum();
        x[k] = (b[k] - s) / a[k * n + k];
    }
    Some(x)
}
