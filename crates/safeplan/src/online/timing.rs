//! The safety step timed inside the engine (`safeplan bench online --step`): steps run in a
//! loop with no caller in between, each timed on its own with `Instant`, so the numbers are the
//! engine's and not the binding's.

use std::hint::black_box;
use std::time::Instant;

use crate::cost::DangerSettings;
use crate::geometry::RobotGeometry;
use crate::robot::Robot;

use super::safety_step::{PersonFrame, SafetyWorkspace};

/// Runs `out.len()` steps, step i at configuration i mod N of `qs` (N x dof, row-major, checked
/// by the caller) against frame i mod len of `person`, `dt` [s] apart, and writes each step's
/// time [ns] into `out`. The workspace is reset first (the first step's speeds are 0).
#[allow(clippy::too_many_arguments)]
pub fn time_steps(
    workspace: &mut SafetyWorkspace,
    robot: &Robot,
    geometry: &RobotGeometry,
    qs: &[f64],
    person: &[PersonFrame<'_>],
    danger_settings: &DangerSettings,
    dt: f64,
    out: &mut [u64],
) {
    let dof = robot.dof();
    let rows = qs.len().checked_div(dof).unwrap_or(0);
    if rows == 0 || person.is_empty() {
        out.fill(0);
        return;
    }
    workspace.reset();
    for (i, slot) in out.iter_mut().enumerate() {
        let q = &qs[(i % rows) * dof..(i % rows + 1) * dof];
        let frame = &person[i % person.len()];
        let start = Instant::now();
        let measures = workspace.step(robot, geometry, black_box(q), frame, danger_settings, dt);
        *slot = start.elapsed().as_nanos() as u64;
        black_box(measures);
    }
}
