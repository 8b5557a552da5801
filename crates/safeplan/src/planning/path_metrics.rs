//! Metrics along the whole path: every edge resampled finely, so the reported peak danger and
//! least clearance hold between waypoints too, not only at them.

use crate::cost::Cost;
use crate::planning::landscape::Landscape;
use crate::planning::result::PathMetrics;
use crate::planning::scene::{Problem, SceneLandscape};
use crate::planning::segment::{lerp_into, steps};

/// Ours: the largest joint step between two measured configurations of a path [rad]
/// (max-norm), a tenth of the paper's 0.1 rad grid.
pub const DENSE_STEP: f64 = 0.01;

/// Danger and clearance along `path`: its first configuration, then each edge i -> i+1 at
/// `k / n` for k = 1..=n, n = `segment::steps(q_i, q_i+1, step)`.
pub fn measure_path<L: Landscape>(land: &mut L, cost: &Cost, path: &[Vec<f64>], step: f64) -> PathMetrics {
    let mut m = PathMetrics {
        max_danger: f64::NEG_INFINITY,
        mean_danger: 0.0,
        min_clearance: f64::INFINITY,
        collision: false,
        samples: 0,
        step,
    };
    let Some(first) = path.first() else { return PathMetrics::UNMEASURED };
    let mut q = first.clone();
    let mut sum = 0.0;
    let mut add = |land: &mut L, q: &[f64]| {
        // Only the least clearance is kept: one at or above the least so far need not be exact.
        let s = land.sample_below(q, m.min_clearance);
        let d = cost.terms(&s.measures).danger;
        m.max_danger = m.max_danger.max(d);
        sum += d;
        m.min_clearance = m.min_clearance.min(s.measures.obstacle_distance);
        m.collision |= s.collision;
        m.samples += 1;
    };
    add(land, first);
    for edge in path.windows(2) {
        let n = steps(&edge[0], &edge[1], step);
        for k in 1..=n {
            lerp_into(&edge[0], &edge[1], k as f64 / n as f64, &mut q);
            add(land, &q);
        }
    }
    m.mean_danger = sum / m.samples as f64;
    m
}

/// `measure_path` over `problem` at `DENSE_STEP`.
pub fn measure_along(problem: &Problem, cost: &Cost, path: &[Vec<f64>]) -> PathMetrics {
    let mut land = SceneLandscape::new(problem);
    measure_path(&mut land, cost, path, DENSE_STEP)
}
