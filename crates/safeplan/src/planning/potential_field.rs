//! The conventional potential-field planner of the experiments (Khatib 1986, Sec. 6.1.1): an
//! attractive potential on the end effector and a repulsive one on the arm, descended in joint
//! space. The joint-space gradient is taken by central differences of the same measures the
//! best-first planner uses; for the attractive term this is the Jacobian-transpose mapping
//! J^T F of the operational-space force, and for the repulsive term that of the force at the
//! closest point. It reports `local_minimum` when it stalls away from the goal.

use std::time::Instant;

use crate::cost::{goal_potential, obstacle_potential, Cost, Weights};
use crate::error::{Error, Result};
use crate::planning::landscape::{Landscape, Sample};
use crate::planning::result::{PathMetrics, PlanResult, Status, Waypoint};

/// Settings of the potential-field descent. All values are ours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PotentialFieldSettings {
    /// Gain of the attractive potential (k_p; f_G of eq. 9 scaled).
    pub attractive_gain: f64,
    /// Gain of the repulsive potential (eta; f_O of eq. 10 scaled), with D_Omin as rho_0.
    pub repulsive_gain: f64,
    /// Largest joint step per iteration [rad].
    pub max_step: f64,
    /// Step per unit gradient [rad per unit potential gradient]: steps shrink as the
    /// gradient does near the goal, so the descent converges instead of circling it.
    pub step_gain: f64,
    /// Finite-difference step of the gradient [rad].
    pub gradient_step: f64,
    /// Iteration budget.
    pub max_iterations: usize,
    /// Stop as a local minimum when the goal distance has not improved by `stall_distance`
    /// within this many iterations.
    pub stall_iterations: usize,
    /// Improvement that counts as progress [m].
    pub stall_distance: f64,
    /// Keep a waypoint whenever some joint has moved this far since the last one [rad].
    pub output_step: f64,
}

impl Default for PotentialFieldSettings {
    fn default() -> Self {
        PotentialFieldSettings {
            attractive_gain: 1.0,
            repulsive_gain: 1e-4,
            max_step: 0.02,
            step_gain: 2.0,
            gradient_step: 1e-4,
            max_iterations: 20_000,
            stall_iterations: 300,
            stall_distance: 1e-3,
            output_step: 0.05,
        }
    }
}

impl PotentialFieldSettings {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<()> {
        let settings = self;
        for (name, v) in [
            ("potential_field.attractive_gain", settings.attractive_gain),
            ("potential_field.repulsive_gain", settings.repulsive_gain),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::input(name, v, "gains must be finite and >= 0"));
            }
        }
        for (name, v) in [
            ("potential_field.max_step", settings.max_step),
            ("potential_field.step_gain", settings.step_gain),
            ("potential_field.gradient_step", settings.gradient_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::input(name, v, "must be > 0 [rad]"));
            }
        }
        for (name, v) in [
            ("potential_field.max_iterations", settings.max_iterations),
            ("potential_field.stall_iterations", settings.stall_iterations),
        ] {
            if v == 0 {
                return Err(Error::input(name, v, "budgets must be > 0"));
            }
        }
        for (name, v) in [
            ("potential_field.stall_distance", settings.stall_distance),
            ("potential_field.output_step", settings.output_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::input(name, v, "must be > 0"));
            }
        }
        Ok(())
    }
}

fn potential(cost: &Cost, s: &PotentialFieldSettings, sample: &Sample) -> f64 {
    s.attractive_gain * goal_potential(sample.measures.goal_distance)
        + s.repulsive_gain * obstacle_potential(sample.measures.obstacle_distance, cost.influence_distance)
}

/// Descends the potential from `start` over the first `active` joints.
pub fn potential_field<L: Landscape>(
    land: &mut L,
    start: &[f64],
    cost: &Cost,
    settings: &PotentialFieldSettings,
    active: usize,
) -> Result<PlanResult> {
    if active == 0 || active > land.dof() {
        return Err(Error::input("active_joints", active, format!("must be in 1..={}", land.dof())));
    }
    settings.validate()?;
    let clock = Instant::now();
    let mut q = start.to_vec();
    let mut sample = land.sample(&q);
    if sample.collision {
        return Err(Error::input("start", format!("{start:?}"), "the start configuration is in collision"));
    }
    let (mut path, mut samples) = (vec![q.clone()], vec![sample]);
    let (mut evaluations, mut best, mut best_at) = (1usize, sample.measures.goal_distance, 0usize);
    let mut status = Status::BudgetExhausted;
    let mut iterations = 0;
    while iterations < settings.max_iterations {
        if land.at_goal(&q, &sample) {
            status = Status::Solved;
            break;
        }
        if iterations - best_at > settings.stall_iterations {
            status = Status::LocalMinimum;
            break;
        }
        iterations += 1;
        let mut grad = vec![0.0; active];
        for (j, g) in grad.iter_mut().enumerate() {
            let h = settings.gradient_step;
            let mut qp = q.clone();
            qp[j] += h;
            let mut qm = q.clone();
            qm[j] -= h;
            let (sp, sm) = (land.sample(&qp), land.sample(&qm));
            evaluations += 2;
            *g = (potential(cost, settings, &sp) - potential(cost, settings, &sm)) / (2.0 * h);
        }
        let norm = grad.iter().fold(0.0_f64, |m, g| m.max(g.abs()));
        if !(norm.is_finite() && norm > 1e-12) {
            status = Status::LocalMinimum;
            break;
        }
        let Some((next, next_sample)) = step(land, &q, &sample, &grad, norm, settings, active) else {
            status = Status::LocalMinimum;
            break;
        };
        evaluations += 1;
        q = next;
        sample = next_sample;
        if sample.measures.goal_distance < best - settings.stall_distance {
            best = sample.measures.goal_distance;
            best_at = iterations;
        }
        let moved = path
            .last()
            .map_or(0.0, |p: &Vec<f64>| p.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
        if moved >= settings.output_step {
            path.push(q.clone());
            samples.push(sample);
        }
    }
    if status == Status::Solved {
        // A configuration goal is joined exactly, as by best-first; when that motion is not
        // free the descent is not at the goal after all.
        match land.goal_tail(&q, &sample) {
            Some(tail) => {
                if path.last() != Some(&q) {
                    path.push(q.clone());
                    samples.push(sample);
                }
                for (tq, ts) in tail {
                    q = tq.clone();
                    sample = ts;
                    path.push(tq);
                    samples.push(ts);
                }
            }
            None => status = Status::LocalMinimum,
        }
    }
    if path.last() != Some(&q) {
        path.push(q);
        samples.push(sample);
    }
    let weights = Weights::new(settings.attractive_gain, settings.repulsive_gain, 0.0);
    let waypoints = samples.iter().map(|s| Waypoint::new(cost, &weights, *s)).collect();
    Ok(PlanResult {
        status,
        path,
        waypoints,
        stage2_index: None,
        expansions: iterations,
        evaluations,
        nanoseconds: clock.elapsed().as_nanos() as u64,
        along_path: PathMetrics::UNMEASURED,
    })
}

/// One descent step along -grad, halved until it is collision-free (at most 6 halvings).
fn step<L: Landscape>(
    land: &mut L,
    q: &[f64],
    sample: &Sample,
    grad: &[f64],
    norm: f64,
    settings: &PotentialFieldSettings,
    active: usize,
) -> Option<(Vec<f64>, Sample)> {
    let mut scale = (settings.max_step / norm).min(settings.step_gain);
    for _ in 0..6 {
        let mut next = q.to_vec();
        for j in 0..active {
            let (lo, hi) = land.limits(j);
            next[j] = (q[j] - scale * grad[j]).clamp(lo, hi);
        }
        let s = land.sample(&next);
        if !s.collision
            && land.edge_is_free(q, &next, sample.measures.obstacle_distance, s.measures.obstacle_distance)
        {
            return Some((next, s));
        }
        scale *= 0.5;
    }
    None
}
