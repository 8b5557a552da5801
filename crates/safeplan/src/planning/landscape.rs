//! What a search needs to know of the world: the cost measures at a configuration, and
//! whether the straight joint-space motion between two configurations is free.

use crate::cost::Measures;
use crate::math::Vec3;

/// The measured quantities of one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Inputs of the cost terms (eqs. 9-12).
    pub measures: Measures,
    /// True when the robot's finest spheres intersect an obstacle (or itself).
    pub collision: bool,
    /// Decomposition level of the sphere hierarchies the distance query needed.
    pub level: usize,
    /// Tool position [m].
    pub tool: Vec3,
}

/// A cost landscape over full configurations (all joints).
pub trait Landscape {
    /// Number of joints.
    fn dof(&self) -> usize;
    /// Joint position limits (lower, upper) [rad or m].
    fn limits(&self, joint: usize) -> (f64, f64);
    /// Measures at q.
    fn sample(&mut self, q: &[f64]) -> Sample;
    /// The inputs of the danger criterion at q (eqs. 5-8): (inertia measure, CoM distance to
    /// the nearest person [m]), as `sample` gives them, without the clearance query (ours: the
    /// improvement prices a trial move by its danger first and queries clearance only for
    /// moves that pass). The default asks `sample`.
    fn danger_inputs(&mut self, q: &[f64]) -> (f64, f64) {
        let s = self.sample(q);
        (s.measures.inertia, s.measures.com_distance)
    }
    /// `sample` at q, whose danger inputs (`danger_inputs` at q, bit for bit) the caller knows
    /// already: a landscape may take them as given instead of measuring them again. The
    /// default asks `sample`.
    fn sample_with_danger(&mut self, q: &[f64], _danger_inputs: (f64, f64)) -> Sample {
        self.sample(q)
    }
    /// `danger_inputs` at `a` and at `b`, bit for bit (ours: the improvement prices an edge's
    /// configurations two at a time, which a landscape may measure together). The default asks
    /// `danger_inputs` twice.
    fn danger_inputs_pair(&mut self, a: &[f64], b: &[f64]) -> [(f64, f64); 2] {
        [self.danger_inputs(a), self.danger_inputs(b)]
    }
    /// `danger_inputs` at every configuration of `qs` (rows of `dof` values) into `out`, bit for
    /// bit; `spare` is a configuration the caller asks for next, which a landscape that
    /// measures configurations in pairs may measure with one left alone (ours: the
    /// improvement's danger gradient asks one configuration per active joint). The default asks
    /// `danger_inputs` for each row and leaves `spare` alone.
    fn danger_inputs_each(&mut self, qs: &[f64], out: &mut [(f64, f64)], _spare: Option<&[f64]>) {
        let n = self.dof();
        for (q, o) in qs.chunks_exact(n).zip(out.iter_mut()) {
            *o = self.danger_inputs(q);
        }
    }
    /// `sample` at q, except that an obstacle distance at or above `cap` [m] may come back as
    /// any value at or above it (ours: a path's dense measure needs only its least clearance,
    /// so a configuration farther than the least so far is not measured exactly). Collision,
    /// the danger's inputs and the tool are `sample`'s (a clearance goal's distance is not).
    /// The default asks `sample`.
    fn sample_below(&mut self, q: &[f64], _cap: f64) -> Sample {
        self.sample(q)
    }
    /// True when the straight motion from `a` to `b` is collision-free. `clearance_a` and
    /// `clearance_b` are the obstacle distances at the ends [m], already known to the caller.
    fn edge_is_free(&mut self, a: &[f64], b: &[f64], clearance_a: f64, clearance_b: f64) -> bool;
    /// True when the goal is reached at this sample (e.g. tool within tolerance of the goal).
    fn at_goal(&self, q: &[f64], sample: &Sample) -> bool;
    /// The configurations that take a path from `q` (at the goal by `at_goal`) exactly onto
    /// the goal, each with its sample, through checked edges; `None` when that motion is not
    /// free. Empty when `q` itself ends the path (the default: goals reached within a tolerance).
    fn goal_tail(&mut self, _q: &[f64], _sample: &Sample) -> Option<Vec<(Vec<f64>, Sample)>> {
        Some(Vec::new())
    }
}
