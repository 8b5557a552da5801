//! Numerical inverse kinematics that collects every distinct solution it can find for a goal
//! pose: damped least squares from many seeded starts, kept within the joint limits, and
//! deduplicated (revolute joints modulo 2 pi).

use crate::error::{Error, Result};
use crate::kinematics::{forward_kinematics_into, jacobian_column, Frames};
use crate::math::{mat_mul, sub, transpose, Mat3, Vec3};
use crate::robot::{JointKind, Robot};

/// What the tool must reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkGoal {
    /// Tool position [m].
    pub position: Vec3,
    /// Tool orientation (base_from_tool rotation), when it matters.
    pub orientation: Option<Mat3>,
}

/// Settings of the multi-start solver. All values are ours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Number of seeded random starts (the reference configuration is always tried first).
    pub starts: usize,
    /// Damped-least-squares iterations per start.
    pub max_iterations: usize,
    /// Converged when the position error is below this [m] and the orientation error below
    /// this [rad].
    pub tolerance: f64,
    /// Damping lambda of the least-squares step.
    pub damping: f64,
    /// Two solutions are the same when no joint differs by more than this [rad or m].
    pub distinct: f64,
    /// Seed of the random starts.
    pub seed: u64,
    /// Stop after this many starts in a row found nothing new (once something was found).
    pub patience: usize,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            starts: 600,
            max_iterations: 200,
            tolerance: 1e-9,
            damping: 1e-3,
            distinct: 1e-4,
            seed: 7,
            patience: 300,
        }
    }
}

/// Distinct IK solutions for `goal`, moving only the first `joints` joints; the others keep
/// their values in `reference`. Sorted by distance from `reference`.
pub fn solve_all(
    robot: &Robot,
    goal: &IkGoal,
    reference: &[f64],
    joints: usize,
    settings: &IkSettings,
) -> Result<Vec<Vec<f64>>> {
    robot.check_q(reference, "reference")?;
    if joints == 0 || joints > robot.dof() {
        return Err(Error::input("joints", joints, format!("must be in 1..={}", robot.dof())));
    }
    if goal.position.iter().any(|v| !v.is_finite()) {
        return Err(Error::input("goal.position", format!("{:?}", goal.position), "must be finite [m]"));
    }
    let mut frames = Frames::new(robot);
    let mut state = settings.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut found: Vec<Vec<f64>> = Vec::new();
    let mut since_new = 0;
    for start in 0..=settings.starts {
        if !found.is_empty() && since_new >= settings.patience {
            break;
        }
        since_new += 1;
        let mut q = reference.to_vec();
        if start > 0 {
            for (i, j) in robot.joints.iter().enumerate().take(joints) {
                state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                let (lo, hi) =
                    (j.limits.lower.max(-std::f64::consts::PI), j.limits.upper.min(std::f64::consts::PI));
                q[i] = lo + u * (hi - lo);
            }
        }
        if let Some(sol) = descend(robot, goal, q, joints, settings, &mut frames) {
            let sol = canonical(robot, sol);
            if !found.iter().any(|f| same(robot, f, &sol, settings.distinct)) {
                found.push(sol);
                since_new = 0;
            }
        }
    }
    let dist = |q: &Vec<f64>| q.iter().zip(reference).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
    found.sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    Ok(found)
}

/// Wraps revolute joints into their limits closest to 0, so 2 pi copies compare equal.
fn canonical(robot: &Robot, mut q: Vec<f64>) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    for (v, j) in q.iter_mut().zip(&robot.joints) {
        if j.kind == JointKind::Revolute {
            let mut best = *v;
            for k in -2..=2 {
                let c = *v + f64::from(k) * tau;
                if c >= j.limits.lower && c <= j.limits.upper && c.abs() < best.abs() {
                    best = c;
                }
            }
            *v = best;
        }
    }
    q
}

fn same(robot: &Robot, a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).zip(&robot.joints).all(|((x, y), j)| {
        let d = (x - y).abs();
        match j.kind {
            JointKind::Revolute => d.min((d - std::f64::consts::TAU).abs()) <= tol,
            JointKind::Prismatic => d <= tol,
        }
    })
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

fn descend(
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
            q[i] = (q[i] + dq.clamp(-0.5, 0.5)).clamp(l.lower, l.upper);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::forward_kinematics;
    use crate::robot::builtin::puma560;

    fn pose_solutions(robot: &Robot, q0: &[f64]) -> Vec<Vec<f64>> {
        let f = forward_kinematics(robot, q0).unwrap();
        let goal = IkGoal { position: f.tool.translation, orientation: Some(f.tool.rotation) };
        let sols = solve_all(robot, &goal, &robot.home, 6, &IkSettings::default()).unwrap();
        for s in &sols {
            let fs = forward_kinematics(robot, s).unwrap();
            assert!(crate::math::distance(fs.tool.translation, goal.position) < 1e-8);
        }
        sols
    }

    #[test]
    fn puma560_full_pose_has_all_eight_branches_when_the_limits_allow() {
        let robot = puma560().unwrap();
        let wide: Vec<_> = robot
            .joints
            .iter()
            .map(|j| crate::robot::JointLimits {
                lower: -std::f64::consts::PI,
                upper: std::f64::consts::PI,
                ..j.limits
            })
            .collect();
        let wide = robot.with_limits(&wide).unwrap();
        let sols = pose_solutions(&wide, &[1.2, 0.6, -0.9, 1.5, 0.7, -0.2]);
        assert_eq!(sols.len(), 8, "{sols:?}");
    }

    #[test]
    fn puma560_wrist_flips_are_found_unless_outside_the_limits() {
        let robot = puma560().unwrap();
        let sols = pose_solutions(&robot, &[1.2, 0.6, -0.9, 1.5, 0.7, -0.2]);
        let pi = std::f64::consts::PI;
        for s in &sols {
            let mut flip = s.clone();
            flip[3] += pi;
            flip[4] = -s[4];
            flip[5] += pi;
            let flip = canonical(&robot, flip);
            let found = sols.iter().any(|o| same(&robot, o, &flip, 1e-6));
            assert!(found || !robot.within_limits(&flip), "wrist flip of {s:?} missing");
        }
        assert!(sols.len() >= 4);
    }

    #[test]
    fn puma560_position_of_the_wrist_has_four_arm_branches() {
        let robot = puma560().unwrap();
        let q0 = [1.2, 0.6, -0.9, 0.0, 0.0, 0.0];
        let f = forward_kinematics(&robot, &q0).unwrap();
        let goal = IkGoal { position: f.tool.translation, orientation: None };
        let sols = solve_all(&robot, &goal, &q0, 3, &IkSettings::default()).unwrap();
        assert_eq!(sols.len(), 4, "{sols:?}");
    }
}
