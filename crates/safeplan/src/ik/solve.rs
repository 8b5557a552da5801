//! `solve_all`: the goal checked, the reach bound first, then the closed form where the model
//! allows it and the numeric solver otherwise; every answer confirmed by FK within the limits.

use super::closed_form::solve_closed_form;
use super::goal::{canonical, push_distinct};
pub use super::goal::{IkGoal, IkSettings};
use super::numeric::{converge, solve_numeric};
use crate::error::{Error, Result};
use crate::kinematics::Frames;
use crate::math::Mat3;
use crate::planning::reach::Reach;
use crate::robot::Robot;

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

fn sorted(mut found: Vec<Vec<f64>>, reference: &[f64]) -> Vec<Vec<f64>> {
    let dist = |q: &Vec<f64>| q.iter().zip(reference).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
    found.sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    found
}
