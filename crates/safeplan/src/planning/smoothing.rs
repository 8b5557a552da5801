//! Path smoothing (Sec. 3): shortcut the grid path without raising its danger, without
//! collision (checked finer than the grid), and without clearance dropping below the influence
//! distance where the grid path kept it.

use crate::cost::{danger, Cost};
use crate::error::{Error, Result};
use crate::planning::deadline::Deadline;
use crate::planning::landscape::{Landscape, Sample};
use crate::planning::segment::{clearance_floor, lerp, segment_within, steps, Bounds};

/// Settings of the shortcut smoother.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingSettings {
    /// Largest joint step between two checked configurations of a shortcut [rad]
    /// (ours: 0.025 rad, a quarter of the paper's grid).
    pub check_step: f64,
    /// Largest joint step between two output waypoints [rad] (ours: 0.1 rad, the grid).
    pub output_step: f64,
}

impl Default for SmoothingSettings {
    fn default() -> Self {
        SmoothingSettings { check_step: 0.025, output_step: 0.1 }
    }
}

/// Shortcuts `path` (with its `samples`), returning the new path and its samples. Greedy:
/// from each kept waypoint, jump to the furthest later waypoint whose straight connection
/// keeps the bounds of the stretch it replaces.
pub fn smooth<L: Landscape>(
    land: &mut L,
    cost: &Cost,
    path: &[Vec<f64>],
    samples: &[Sample],
    settings: &SmoothingSettings,
) -> Result<(Vec<Vec<f64>>, Vec<Sample>)> {
    smooth_until(land, cost, path, samples, settings, &Deadline::never())
}

/// `smooth` until `deadline`: once it passes, the rest of the path is kept as it is.
pub fn smooth_until<L: Landscape>(
    land: &mut L,
    cost: &Cost,
    path: &[Vec<f64>],
    samples: &[Sample],
    settings: &SmoothingSettings,
    deadline: &Deadline,
) -> Result<(Vec<Vec<f64>>, Vec<Sample>)> {
    if path.len() != samples.len() {
        return Err(Error::input(
            "samples",
            samples.len(),
            format!("expected one per waypoint ({})", path.len()),
        ));
    }
    for (name, v) in [("check_step", settings.check_step), ("output_step", settings.output_step)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::input(name, v, "must be > 0 [rad]"));
        }
    }
    if path.len() < 3 {
        return Ok((path.to_vec(), samples.to_vec()));
    }
    let dangers: Vec<f64> =
        samples.iter().map(|s| danger(&cost.danger, s.measures.inertia, s.measures.com_distance)).collect();
    let (mut out_q, mut out_s) = (vec![path[0].clone()], vec![samples[0]]);
    let mut i = 0;
    while i < path.len() - 1 {
        let mut next = i + 1;
        for j in (i + 2..path.len()).rev() {
            if deadline.passed() {
                break;
            }
            let max_danger = dangers[i..=j].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let stretch_clear =
                samples[i..=j].iter().map(|s| s.measures.obstacle_distance).fold(f64::INFINITY, f64::min);
            let min_clearance = clearance_floor(stretch_clear, cost.influence_distance);
            let bounds = Bounds { max_danger, min_clearance };
            if segment_within(land, cost, (&path[i], &samples[i]), &path[j], &bounds, settings.check_step) {
                next = j;
                break;
            }
        }
        if next == i + 1 {
            out_q.push(path[next].clone());
            out_s.push(samples[next]);
        } else {
            let n = steps(&path[i], &path[next], settings.output_step);
            for k in 1..=n {
                let q = if k == n {
                    path[next].clone()
                } else {
                    lerp(&path[i], &path[next], k as f64 / n as f64)
                };
                out_s.push(if k == n { samples[next] } else { land.sample(&q) });
                out_q.push(q);
            }
        }
        i = next;
    }
    Ok((out_q, out_s))
}
