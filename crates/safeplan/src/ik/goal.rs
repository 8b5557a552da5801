//! What IK is asked (`IkGoal`), how (`IkSettings`), and the comparison of solutions modulo
//! 2 pi that the solvers share: the base of `ik`, imported by `closed_form`, `numeric` and
//! `solve`, importing none of them.

use crate::math::{Mat3, Vec3};
use crate::robot::{JointKind, Robot};

/// What the tool must reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkGoal {
    /// Tool position [m].
    pub position: Vec3,
    /// Tool orientation (base_from_tool rotation), when it matters.
    pub orientation: Option<Mat3>,
}

/// Settings of the solvers. All values are ours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Starts of the numeric solver after the reference and the home configuration: points of
    /// a Halton sequence over the limits (within -pi..pi), shifted by `seed`.
    pub starts: usize,
    /// Damped-least-squares iterations per start (closed-form answers are polished with the
    /// same steps, converging in one or two).
    pub max_iterations: usize,
    /// Converged when the position error is below this [m] and the orientation error below
    /// this [rad].
    pub tolerance: f64,
    /// Damping lambda of the least-squares step.
    pub damping: f64,
    /// Two solutions are the same when no joint differs by more than this [rad or m].
    pub distinct: f64,
    /// Seed of the shift of the numeric starts.
    pub seed: u64,
    /// The numeric solver stops after this many starts in a row found nothing new (once
    /// something was found).
    pub patience: usize,
    /// Wall time the numeric solver may use [s]: it starts no start past it, and answers what
    /// it found by then (no limit by default; the safe planner gives it what its
    /// `PlannerSettings::max_time` leaves). The closed form takes microseconds and ignores it.
    pub max_time: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            starts: 64,
            max_iterations: 200,
            tolerance: 1e-9,
            damping: 1e-3,
            distinct: 1e-4,
            seed: 7,
            patience: 24,
            max_time: f64::INFINITY,
        }
    }
}

/// Adds `q` unless an equal solution (modulo 2 pi) is already there; true when added.
pub(crate) fn push_distinct(robot: &Robot, found: &mut Vec<Vec<f64>>, q: Vec<f64>, tol: f64) -> bool {
    if found.iter().any(|f| same(robot, f, &q, tol)) {
        return false;
    }
    found.push(q);
    true
}

/// Wraps revolute joints into their limits closest to 0, so 2 pi copies compare equal.
pub(crate) fn canonical(robot: &Robot, mut q: Vec<f64>) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    for (v, j) in q.iter_mut().zip(&robot.joints) {
        if j.kind == JointKind::Revolute {
            let mut best = *v;
            let mut inside = *v >= j.limits.lower && *v <= j.limits.upper;
            for k in -2..=2 {
                let c = *v + f64::from(k) * tau;
                let fits = c >= j.limits.lower && c <= j.limits.upper;
                if fits && (!inside || c.abs() < best.abs()) {
                    best = c;
                    inside = true;
                }
            }
            *v = best;
        }
    }
    q
}

pub(crate) fn same(robot: &Robot, a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).zip(&robot.joints).all(|((x, y), j)| {
        let d = (x - y).abs();
        match j.kind {
            JointKind::Revolute => {
                let m = d.rem_euclid(std::f64::consts::TAU);
                m.min(std::f64::consts::TAU - m) <= tol
            }
            JointKind::Prismatic => d <= tol,
        }
    })
}
