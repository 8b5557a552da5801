//! Straight joint-space segments, shared by the two path improvers (the paper's smoother,
//! `smoothing`, and our anytime improvement, `improve`): the max-norm span, interpolation,
//! the clearance rule a replaced stretch keeps, and the certified check of one segment
//! against bounds.

use crate::cost::{danger, Cost};
use crate::planning::landscape::{Landscape, Sample};

/// Tolerance of the bound comparisons (danger and clearance are O(1e-3..1)).
pub const EPS: f64 = 1e-12;

/// The largest joint change from a to b [rad] (max-norm: what a dense re-measure steps).
pub fn span(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (y - x).abs()).fold(0.0, f64::max)
}

/// The configuration a fraction `t` of the way from a to b.
pub fn lerp(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
}

/// The configuration a fraction `t` of the way from a to b: `a + t (b - a)`, joint by joint,
/// into `out` (the expression `lerp` uses and a reference resampling must use to reproduce
/// the samples bit for bit).
pub fn lerp_into(a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
    for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
        *o = x + t * (y - x);
    }
}

/// The number of equal pieces that cut a -> b into steps of at most `step` (max-norm).
pub fn steps(a: &[f64], b: &[f64], step: f64) -> usize {
    (span(a, b) / step).ceil().max(1.0) as usize
}

/// The clearance a changed stretch must keep (Sec. 3's smoother; the improvement keeps the
/// same rule): its old least clearance, or D_Omin, the influence distance, where the old
/// stretch kept more — moving away from obstacles beyond their influence is free.
pub fn clearance_floor(old: f64, influence: f64) -> f64 {
    old.min(influence)
}

/// What a new segment must keep at every checked sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Highest danger criterion allowed.
    pub max_danger: f64,
    /// Least obstacle distance D_O allowed [m].
    pub min_clearance: f64,
}

impl Bounds {
    /// No bound on the danger; the clearance at least `min_clearance` [m].
    pub fn clearance(min_clearance: f64) -> Bounds {
        Bounds { max_danger: f64::INFINITY, min_clearance }
    }
}

/// Whether the straight segment from `a` (with its sample) to `b` keeps `bounds` at every
/// sample `step` apart, each sample collision-free and each step between two samples
/// certified free by the landscape's edge check.
pub fn segment_within<L: Landscape>(
    land: &mut L,
    cost: &Cost,
    a: (&[f64], &Sample),
    b: &[f64],
    bounds: &Bounds,
    step: f64,
) -> bool {
    let n = steps(a.0, b, step);
    let (mut prev_q, mut prev_clear) = (a.0.to_vec(), a.1.measures.obstacle_distance);
    for k in 1..=n {
        let q = lerp(a.0, b, k as f64 / n as f64);
        let s = land.sample(&q);
        let dc = danger(&cost.danger, s.measures.inertia, s.measures.com_distance);
        if s.collision
            || dc > bounds.max_danger + EPS
            || s.measures.obstacle_distance < bounds.min_clearance - EPS
            || !land.edge_is_free(&prev_q, &q, prev_clear, s.measures.obstacle_distance)
        {
            return false;
        }
        prev_q = q;
        prev_clear = s.measures.obstacle_distance;
    }
    true
}

/// The straight segment a -> b cut into equal pieces of at most `step` (b included, a not).
pub fn cut(a: &[f64], b: &[f64], step: f64) -> Vec<Vec<f64>> {
    let n = steps(a, b, step);
    (1..=n).map(|k| if k == n { b.to_vec() } else { lerp(a, b, k as f64 / n as f64) }).collect()
}
