//! Holding a tool orientation along a path (Sec. 3): "after the position path is generated,
//! the remaining joints can be used to maintain a desired end-effector orientation". The
//! search runs over the gross-motion joints; afterwards each waypoint's other joints are
//! solved for the orientation by damped least squares, seeded by the previous waypoint so the
//! wrist moves continuously.

use crate::cost::Cost;
use crate::error::{Error, Result};
use crate::kinematics::{forward_kinematics_into, jacobian_column, Frames};
use crate::math::{mat_mul, transpose, Mat3};
use crate::planning::landscape::Landscape;
use crate::planning::result::{PlanResult, Waypoint};
use crate::planning::scene::{Problem, SceneLandscape};
use crate::planning::settings::PlannerSettings;
use crate::robot::Robot;

/// Iterations of the orientation solve per waypoint (ours).
const ITERATIONS: usize = 100;
/// Converged below this orientation error [rad] (ours).
const TOLERANCE: f64 = 1e-8;
/// Damping of the least-squares step (ours).
const DAMPING: f64 = 1e-3;

/// The rotation vector taking `current` to `target`, in base axes [rad].
fn rotation_error(target: &Mat3, current: &Mat3) -> [f64; 3] {
    crate::math::rotation_log(&mat_mul(target, &transpose(current)))
}

/// Offsets of the first two solved joints tried after the given seed [rad]: from a rotation
/// error near a half turn, or a singular wrist (q5 = 0 aligns joints 4 and 6), the descent
/// direction is ambiguous or missing, so a few starts are tried (ours).
const SEED_TURNS: [(f64, f64); 6] = [
    (0.0, 0.0),
    (0.0, 0.5),
    (0.0, -0.5),
    (std::f64::consts::FRAC_PI_2, 0.5),
    (-std::f64::consts::FRAC_PI_2, 0.5),
    (std::f64::consts::PI, 0.5),
];

/// Solves joints `from..dof` of `q` so the tool has orientation `target`; true on success
/// (then `q` holds the solution; otherwise it is unchanged).
fn solve_wrist(robot: &Robot, q: &mut [f64], from: usize, target: &Mat3, frames: &mut Frames) -> bool {
    for (first, second) in SEED_TURNS {
        let mut trial = q.to_vec();
        for (j, turn) in [(from, first), (from + 1, second)] {
            if let Some(joint) = robot.joints.get(j) {
                trial[j] = (trial[j] + turn).clamp(joint.limits.lower, joint.limits.upper);
            }
        }
        if descend_wrist(robot, &mut trial, from, target, frames) {
            q.copy_from_slice(&trial);
            return true;
        }
    }
    false
}

fn descend_wrist(robot: &Robot, q: &mut [f64], from: usize, target: &Mat3, frames: &mut Frames) -> bool {
    let n = robot.dof() - from;
    for _ in 0..ITERATIONS {
        forward_kinematics_into(robot, q, frames);
        let e = rotation_error(target, &frames.tool.rotation);
        if e.iter().map(|v| v * v).sum::<f64>().sqrt() < TOLERANCE {
            return robot.within_limits(q);
        }
        let p = frames.tool.translation;
        let cols: Vec<[f64; 6]> =
            (from..robot.dof()).map(|i| jacobian_column(&robot.joints[i], &frames.joints[i], p)).collect();
        // dq = Jw^T (Jw Jw^T + lambda^2 I)^-1 e on the angular rows.
        let mut a = [[0.0; 3]; 3];
        for (r, row) in a.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                *cell = cols.iter().map(|col| col[3 + r] * col[3 + c]).sum::<f64>()
                    + if r == c { DAMPING * DAMPING } else { 0.0 };
            }
        }
        let Some(y) = solve3(&a, e) else { return false };
        for k in 0..n {
            let dq: f64 = (0..3).map(|r| cols[k][3 + r] * y[r]).sum();
            let l = &robot.joints[from + k].limits;
            q[from + k] = (q[from + k] + dq.clamp(-0.5, 0.5)).clamp(l.lower, l.upper);
        }
    }
    false
}

fn solve3(a: &Mat3, b: [f64; 3]) -> Option<[f64; 3]> {
    let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if det.abs() < 1e-300 {
        return None;
    }
    let mut x = [0.0; 3];
    for (i, xi) in x.iter_mut().enumerate() {
        let mut m = *a;
        for r in 0..3 {
            m[r][i] = b[r];
        }
        let d = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        *xi = d / det;
    }
    Some(x)
}

/// Re-solves every waypoint's joints after the active ones (all but the start, which is where
/// the robot is) for the tool orientation `target` and re-measures the path. Returns, per waypoint, whether the orientation was held (a
/// waypoint whose solve fails, or whose solution collides, keeps the previous wrist values).
pub fn hold_orientation(
    problem: &Problem,
    result: &mut PlanResult,
    target: &Mat3,
    cost: &Cost,
    settings: &PlannerSettings,
) -> Result<Vec<bool>> {
    let robot = &problem.robot;
    let from = problem.active_joints;
    if from >= robot.dof() {
        return Err(Error::input("orientation", "given", "no joints are left outside the search to hold it"));
    }
    let mut frames = Frames::new(robot);
    let mut land = SceneLandscape::new(problem);
    let mut held = Vec::with_capacity(result.path.len());
    let mut wrist: Vec<f64> = result.path.first().map(|q| q[from..].to_vec()).unwrap_or_default();
    let start_wrist = wrist.clone();
    for (i, q) in result.path.iter_mut().enumerate() {
        if i == 0 {
            // The start is where the robot is: it is not changed.
            forward_kinematics_into(robot, q, &mut frames);
            let e = rotation_error(target, &frames.tool.rotation);
            held.push(e.iter().map(|v| v * v).sum::<f64>().sqrt() < TOLERANCE);
            continue;
        }
        // Seeds: the previous wrist (continuity first), then the start's, then zeros.
        let seeds = [wrist.clone(), start_wrist.clone(), vec![0.0; robot.dof() - from]];
        let mut ok = false;
        for seed in &seeds {
            let mut trial = q.clone();
            trial[from..].copy_from_slice(seed);
            if solve_wrist(robot, &mut trial, from, target, &mut frames) && !land.sample(&trial).collision {
                wrist.copy_from_slice(&trial[from..]);
                ok = true;
                break;
            }
        }
        q[from..].copy_from_slice(&wrist);
        held.push(ok);
        let s = land.sample(q);
        let weights = match (settings.two_stage, result.stage2_index) {
            (false, _) => settings.single_weights(),
            (true, Some(k)) if i > k => settings.stages.stage2,
            _ => settings.stages.stage1,
        };
        result.waypoints[i] = Waypoint::new(cost, &weights, s);
    }
    result.along_path = crate::planning::path_metrics::measure_path(
        &mut land,
        cost,
        &result.path,
        crate::planning::path_metrics::DENSE_STEP,
    );
    Ok(held)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin::puma560;

    #[test]
    fn the_puma_wrist_reaches_an_orientation_it_can_have_and_not_one_beyond_its_limits() {
        let robot = puma560().unwrap();
        let mut frames = Frames::new(&robot);
        // An orientation the wrist can have at this arm posture: that of other wrist angles.
        forward_kinematics_into(&robot, &[0.0, 0.2, -0.4, 0.4, 0.6, -0.3], &mut frames);
        let target = frames.tool.rotation;
        let mut q = vec![0.0, 0.2, -0.4, 0.0, 0.0, 0.0];
        assert!(solve_wrist(&robot, &mut q, 3, &target, &mut frames));
        forward_kinematics_into(&robot, &q, &mut frames);
        assert!(rotation_error(&target, &frames.tool.rotation).iter().all(|v| v.abs() < 1e-8));
        // Pointing the tool back along the forearm needs q5 = 180 deg, beyond its 100 deg.
        forward_kinematics_into(&robot, &[0.0, 0.2, -0.4, 0.0, 0.0, 0.0], &mut frames);
        let r = frames.tool.rotation;
        let back =
            [[r[0][0], -r[0][1], -r[0][2]], [r[1][0], -r[1][1], -r[1][2]], [r[2][0], -r[2][1], -r[2][2]]];
        let mut q = vec![0.0, 0.2, -0.4, 0.0, 0.0, 0.0];
        assert!(!solve_wrist(&robot, &mut q, 3, &back, &mut frames));
    }
}
