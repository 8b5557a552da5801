//! `solve_all`: the goal checked, the reach bound first, then the closed form where the model
//! allows it and the numeric solver otherwise; every answer confirmed by FK within the limits.

use super::closed_form::solve_closed_form;
use super::numeric::{converge, solve_numeric};
use crate::error::{Error, Result};
use crate::kinematics::Frames;
use crate::math::Mat3;
use crate::math::Vec3;
use crate::planning::reach::Reach;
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
        }
    }
}

/// Which solver answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IkMethod {
    /// The closed form where it applies, the numeric solver otherwise.
    #[default]
    Auto,
    /// The closed form only: an input error where it does not apply.
    ClosedForm,
    /// The numeric solver only (to compare with the closed form).
    Numeric,
}

/// Distinct IK solutions for `goal` within the joint limits, moving only the first `joints`
/// joints; the others keep their values in `reference`. Sorted by distance from `reference`.
///
/// A goal position outside the arm's `Reach` has none, found before any IK. A position with
/// three revolute joints, or a pose with six and a spherical wrist (`spherical_wrist`), is
/// solved in closed form (all branches: up to 4 arm and 8 pose solutions), other goals by
/// `solve_numeric`. Errors name the field: a reference of the wrong length or not finite,
/// `joints` out of range, a goal position not finite, an orientation that is no rotation.
pub fn solve_all(
    robot: &Robot,
    goal: &IkGoal,
    reference: &[f64],
    joints: usize,
    settings: &IkSettings,
) -> Result<Vec<Vec<f64>>> {
    solve_with(robot, goal, reference, joints, settings, IkMethod::Auto)
}

/// `solve_all` with the solver chosen by `method`.
pub fn solve_with(
    robot: &Robot,
    goal: &IkGoal,
    reference: &[f64],
    joints: usize,
    settings: &IkSettings,
    method: IkMethod,
) -> Result<Vec<Vec<f64>>> {
    check(robot, goal, reference, joints)?;
    if !Reach::of(robot).may_reach(goal.position, settings.tolerance) {
        return Ok(Vec::new());
    }
    let closed = match method {
        IkMethod::Numeric => None,
        _ => solve_closed_form(robot, goal, reference, joints),
    };
    let found = match (closed, method) {
        (Some(raw), _) => confirm(robot, goal, raw, joints, settings),
        (None, IkMethod::ClosedForm) => return Err(no_closed_form(robot, goal, joints)),
        (None, _) => solve_numeric(robot, goal, reference, joints, settings),
    };
    Ok(sorted(found, reference))
}

fn no_closed_form(robot: &Robot, goal: &IkGoal, joints: usize) -> Error {
    let kind = if goal.orientation.is_some() { "a pose" } else { "a position" };
    Error::input(
        "method",
        "closed_form",
        format!(
            "no closed form for robot '{}' moving {joints} joints to {kind}: it needs 3 revolute joints \
             placing a point (not all parallel) for a position, or 6 with a spherical wrist for a pose",
            robot.name
        ),
    )
}

fn check(robot: &Robot, goal: &IkGoal, reference: &[f64], joints: usize) -> Result<()> {
    robot.check_q(reference, "reference")?;
    if joints == 0 || joints > robot.dof() {
        return Err(Error::input("joints", joints, format!("must be in 1..={}", robot.dof())));
    }
    if goal.position.iter().any(|v| !v.is_finite()) {
        return Err(Error::input("goal.position", format!("{:?}", goal.position), "must be finite [m]"));
    }
    if let Some(r) = &goal.orientation {
        crate::limits::rotation("goal.orientation", r).map_err(|_| {
            Error::input("goal.orientation", format!("{r:?}"), "must be a rotation (orthonormal, finite)")
        })?;
        if det(r) < 0.0 {
            return Err(Error::input(
                "goal.orientation",
                format!("{r:?}"),
                "is a reflection (determinant -1)",
            ));
        }
    }
    Ok(())
}

fn det(r: &Mat3) -> f64 {
    r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
}

/// The closed-form answers wrapped into the limits, each polished and confirmed by FK
/// (`converge`), duplicates dropped.
fn confirm(robot: &Robot, goal: &IkGoal, raw: Vec<Vec<f64>>, joints: usize, s: &IkSettings) -> Vec<Vec<f64>> {
    let mut frames = Frames::new(robot);
    let mut found: Vec<Vec<f64>> = Vec::new();
    for q in raw {
        let q = canonical(robot, q);
        if !robot.within_limits(&q) {
            continue;
        }
        if let Some(sol) = converge(robot, goal, q, joints, s, &mut frames) {
            push_distinct(robot, &mut found, canonical(robot, sol), s.distinct);
        }
    }
    found
}

/// Adds `q` unless an equal solution (modulo 2 pi) is already there; true when added.
pub(crate) fn push_distinct(robot: &Robot, found: &mut Vec<Vec<f64>>, q: Vec<f64>, tol: f64) -> bool {
    if found.iter().any(|f| same(robot, f, &q, tol)) {
        return false;
    }
    found.push(q);
    true
}

fn sorted(mut found: Vec<Vec<f64>>, reference: &[f64]) -> Vec<Vec<f64>> {
    let dist = |q: &Vec<f64>| q.iter().zip(reference).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
    found.sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    found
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
