//! Anytime improvement of a found path (ours; the paper stops at the search and a shortcut
//! smoother, Sec. 3): lowers the integral of the danger criterion along the path, and with it
//! the path's mean and peak danger, by danger-aware shortcuts and by descent of the
//! waypoints (steepest-descent steps against the danger gradient, then coordinate steps where
//! those find too little), within a counted budget of trial moves.
//!
//! A trial move is priced in two phases: first by its danger alone along its new edges
//! (`Landscape::danger_inputs`: FK, inertia and CoM distance, no clearance query), refused as
//! soon as its objective or peak is; only a move that passes is sampled, certified and
//! checked against the clearance floor. The verdict is the same as a single full pass's.
//!
//! The objective is the path integral of `D + length_weight * D_ref` over the joint-space
//! arc length (the largest joint change, as a dense re-measure steps it), `D_ref` being the
//! input path's peak danger. A change is accepted only when it lowers the objective and keeps
//! every invariant:
//! - the path's peak danger (sampled every `check_step`) never rises;
//! - every new edge is collision-free at every `check_step` sample and certified between
//!   them by the landscape's edge check;
//! - a changed stretch keeps a clearance of at least min(its old clearance, D_Omin), as the
//!   smoother does;
//! - the start never moves; the end moves only when `free_end` (a position goal) and then
//!   stays in the goal set, and only to a lower danger;
//! - no clock decides anything but the `max_time` guard: the same input and budget give the
//!   same path.

use std::time::Instant;

use crate::cost::{danger, Cost};
use crate::error::{Error, Result};
use crate::planning::deadline::Deadline;
use crate::planning::goal_candidate::Candidate;
use crate::planning::landscape::{Landscape, Sample};
use crate::planning::scene::{Problem, SceneLandscape};
use crate::planning::segment::{clearance_floor, lerp, lerp_into, span, EPS};
use crate::planning::settings::PlannerSettings;

/// Ours: a radian of path costs as much as a radian spent at 5 % of the input's peak danger,
/// so the descent does not lengthen the path where the danger is flat (e.g. beyond D_max).
pub const LENGTH_WEIGHT: f64 = 0.05;
/// Ours: a radian of path costs as much as a radian spent at the input's peak danger, so
/// shortcuts that cut a low-danger detour short are taken when they add less danger than the
/// length they save.
pub const SHORT_LENGTH_WEIGHT: f64 = 1.0;
/// Ours: a round of shortcuts and descent at one step that lowers the objective by less than
/// this fraction (and not the peak) has converged at that step, and the step is halved: the
/// last rounds at a step polish by tiny amounts at the full cost of a sweep.
pub const CONVERGED_GAIN: f64 = 1e-3;
/// Ours: the forward-difference step of the danger gradient [rad] (the danger is smooth in
/// q; 1e-6 of the grid step's effect is far above rounding).
const GRADIENT_STEP: f64 = 1e-5;
/// Ours: the goal-set descent refines its step down to a quarter of the check step.
const SETTLE_FINEST: f64 = 0.25;
/// Ours: the goal-set descent tries every diagonal (3^n - 1 directions) up to this many
/// active joints, and the 2n axis directions beyond.
const SETTLE_FULL_JOINTS: usize = 4;

/// Settings of one improvement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImproveSettings {
    /// Budget: trial moves (shortcuts and waypoint steps) evaluated.
    pub iterations: usize,
    /// Largest joint step between two checked configurations of an edge [rad].
    pub check_step: f64,
    /// Largest joint step between two output waypoints [rad] (the grid).
    pub output_step: f64,
    /// Joints moved by the descent: the first `active`.
    pub active: usize,
    /// Whether the end may move within the goal set (a position goal with a tolerance).
    pub free_end: bool,
    /// Wall-time guard [s]; the budget of `iterations` normally ends the improvement first.
    pub max_time: f64,
    /// What a radian of path costs, as a fraction of the input path's peak danger
    /// (`LENGTH_WEIGHT` by default; the portfolio's short candidate uses `SHORT_LENGTH_WEIGHT`).
    pub length_weight: f64,
    /// D_ref, the danger the length is priced at [-]: `None` = the input's peak (a continued
    /// improvement passes its first run's, so both optimise one objective).
    pub length_reference: Option<f64>,
}

/// The improved path and what the improvement did.
#[derive(Debug, Clone, PartialEq)]
pub struct Improved {
    /// Configurations from start to end.
    pub path: Vec<Vec<f64>>,
    /// Their samples.
    pub samples: Vec<Sample>,
    /// Index of the waypoint kept as the stage switch (the input's `anchor`, moved along).
    pub anchor: Option<usize>,
    /// Trial moves evaluated.
    pub iterations: usize,
    /// Trial moves accepted.
    pub accepted: usize,
    /// The objective before and after.
    pub objective: (f64, f64),
    /// The peak danger after, sampled every `check_step`.
    pub peak: f64,
    /// The D_ref the length was priced at.
    pub length_reference: f64,
}

impl Improved {
    /// Whether this path is the safer of two: the lower peak, then the lower objective.
    pub fn safer_than(&self, other: &Improved) -> bool {
        self.peak < other.peak - EPS
            || (self.peak <= other.peak + EPS && self.objective.1 < other.objective.1)
    }
}

#[derive(Debug, Clone)]
struct Point {
    q: Vec<f64>,
    s: Sample,
    danger: f64,
}

/// What one edge contributes: its objective, peak danger, least clearance, and whether each
/// of its samples was free and each step between them certified.
#[derive(Debug, Clone, Copy)]
struct EdgeStats {
    objective: f64,
    max_danger: f64,
    min_clearance: f64,
    free: bool,
}

impl EdgeStats {
    fn join(self, o: EdgeStats) -> EdgeStats {
        EdgeStats {
            objective: self.objective + o.objective,
            max_danger: self.max_danger.max(o.max_danger),
            min_clearance: self.min_clearance.min(o.min_clearance),
            free: self.free && o.free,
        }
    }
}

/// An edge priced by its danger alone (a trial move's first phase): its objective and peak,
/// and the configurations between its ends, `check_step` apart, still to be certified (one
/// after another in one buffer: a trial allocates once per edge, not once per configuration).
#[derive(Debug, Clone)]
struct Priced {
    objective: f64,
    max_danger: f64,
    inner: Vec<f64>,
}

impl Priced {
    /// As edge stats, before the clearance phase: free, with no clearance bound yet.
    fn stats(&self) -> EdgeStats {
        EdgeStats {
            objective: self.objective,
            max_danger: self.max_danger,
            min_clearance: f64::INFINITY,
            free: true,
        }
    }
}

struct Improver<'a, L: Landscape> {
    land: &'a mut L,
    cost: &'a Cost,
    settings: ImproveSettings,
    points: Vec<Point>,
    edges: Vec<EdgeStats>,
    anchor: Option<usize>,
    peak: f64,
    length_cost: f64,
    influence: f64,
    used: usize,
    accepted: usize,
    clock: Instant,
    /// The second configuration of a pair priced together (`price`).
    ahead: Vec<f64>,
}

impl<L: Landscape> Improver<'_, L> {
    fn point(&mut self, q: Vec<f64>) -> Point {
        let s = self.land.sample(&q);
        let danger = danger(&self.cost.danger, s.measures.inertia, s.measures.com_distance);
        Point { q, s, danger }
    }

    fn danger_at(&mut self, q: &[f64]) -> f64 {
        let (inertia, com_distance) = self.land.danger_inputs(q);
        danger(&self.cost.danger, inertia, com_distance)
    }

    /// `danger_at` a and at b, measured together (`Landscape::danger_inputs_pair`).
    fn danger_pair(land: &mut L, cost: &Cost, a: &[f64], b: &[f64]) -> [f64; 2] {
        land.danger_inputs_pair(a, b)
            .map(|(inertia, com_distance)| danger(&cost.danger, inertia, com_distance))
    }

    /// The first phase of a trial edge a -> b (each end a configuration and its danger): the
    /// danger every `check_step`, summed into the objective as `edge` sums it, bit for bit;
    /// `None` as soon as `limit` refuses its peak or objective. No clearance query: most
    /// trial moves end here.
    fn price(&mut self, a: (&[f64], f64), b: (&[f64], f64), limit: &Limit) -> Option<Priced> {
        self.price_from(a, b, limit, None)
    }

    /// The danger at q and, when the edge `from` -> q has configurations between its ends, at
    /// the first of them (`price_from`'s `first`), measured together.
    fn danger_with_first(&mut self, from: &[f64], q: &[f64]) -> (f64, Option<f64>) {
        let n = self.pieces(from, q);
        if n == 1 {
            return (self.danger_at(q), None);
        }
        self.ahead.resize(q.len(), 0.0);
        // `price`'s configuration 1 of n, bit for bit.
        lerp_into(from, q, 1.0 / n as f64, &mut self.ahead);
        let [d, first] = Self::danger_pair(self.land, self.cost, q, &self.ahead);
        (d, Some(first))
    }

    /// The number of pieces `price` and `edge` cut the edge a -> b into.
    fn pieces(&self, a: &[f64], b: &[f64]) -> usize {
        (span(a, b) / self.settings.check_step).ceil().max(1.0) as usize
    }

    /// `price`, with the danger of the edge's first configuration after a (at 1 / `pieces`)
    /// given as `first` when the caller measured it already.
    fn price_from(
        &mut self,
        a: (&[f64], f64),
        b: (&[f64], f64),
        limit: &Limit,
        first: Option<f64>,
    ) -> Option<Priced> {
        let len = span(a.0, b.0);
        let n = (len / self.settings.check_step).ceil().max(1.0) as usize;
        let sub = len / n as f64;
        let dof = a.0.len();
        let mut out =
            Priced { objective: 0.0, max_danger: a.1.max(b.1), inner: Vec::with_capacity((n - 1) * dof) };
        let mut prev = a.1;
        // The danger of configuration k + 1, priced with k's (of the first, given).
        let mut ahead = first.filter(|_| n > 1);
        for k in 1..=n {
            let d = if k == n {
                b.1
            } else {
                let at = out.inner.len();
                out.inner.resize(at + dof, 0.0);
                // `lerp`'s expression, bit for bit.
                lerp_into(a.0, b.0, k as f64 / n as f64, &mut out.inner[at..]);
                match ahead.take() {
                    Some(d) => d,
                    // Two configurations at once (the next one is asked next, unless this one
                    // refuses the edge: then it is remembered for nothing).
                    None if k + 1 < n => {
                        self.ahead.resize(dof, 0.0);
                        lerp_into(a.0, b.0, (k + 1) as f64 / n as f64, &mut self.ahead);
                        let [d, next] =
                            Self::danger_pair(self.land, self.cost, &out.inner[at..], &self.ahead);
                        ahead = Some(next);
                        d
                    }
                    None => self.danger_at(&out.inner[at..]),
                }
            };
            out.objective += sub * (0.5 * (prev + d) + self.length_cost);
            out.max_danger = out.max_danger.max(d);
            if out.max_danger > limit.max_danger || out.objective > limit.objective {
                return None;
            }
            prev = d;
        }
        Some(out)
    }

    /// The second phase of a priced edge a -> b: every configuration `inner` between its ends
    /// sampled, each collision-free with a clearance of at least `floor`, each step between
    /// two certified by the landscape's edge check; the least clearance, or `None` at the
    /// first failure. With `price`, the same verdict and stats as `edge`.
    fn certify(&mut self, a: &Point, b: &Point, inner: &[f64], floor: f64) -> Option<f64> {
        let mut least = a.s.measures.obstacle_distance.min(b.s.measures.obstacle_distance);
        if a.s.collision || b.s.collision || least < floor {
            return None;
        }
        let (mut prev, mut prev_clear) = (&a.q[..], a.s.measures.obstacle_distance);
        // The inner configurations, sampled here, then b, already sampled.
        for q in inner.chunks_exact(a.q.len()).map(Some).chain([None]) {
            let (q, s) = match q {
                Some(q) => (q, self.land.sample(q)),
                None => (&b.q[..], b.s),
            };
            let clear = s.measures.obstacle_distance;
            least = least.min(clear);
            if s.collision || least < floor || !self.land.edge_is_free(prev, q, prev_clear, clear) {
                return None;
            }
            (prev, prev_clear) = (q, clear);
        }
        Some(least)
    }

    fn out_of_budget(&self) -> bool {
        self.used >= self.settings.iterations || self.clock.elapsed().as_secs_f64() > self.settings.max_time
    }

    /// The straight edge a -> b sampled every `check_step`; stops early (marked not free) as
    /// soon as a sample collides, a step is not certified, or `limit` is passed.
    fn edge(&mut self, a: &Point, b: &Point, limit: &Limit) -> EdgeStats {
        let len = span(&a.q, &b.q);
        let n = (len / self.settings.check_step).ceil().max(1.0) as usize;
        let sub = len / n as f64;
        let mut st = EdgeStats {
            objective: 0.0,
            max_danger: a.danger.max(b.danger),
            min_clearance: a.s.measures.obstacle_distance.min(b.s.measures.obstacle_distance),
            free: !(a.s.collision || b.s.collision),
        };
        let mut prev = (a.q.clone(), a.danger, a.s.measures.obstacle_distance);
        for k in 1..=n {
            let p = if k == n { b.clone() } else { self.point(lerp(&a.q, &b.q, k as f64 / n as f64)) };
            let clear = p.s.measures.obstacle_distance;
            st.objective += sub * (0.5 * (prev.1 + p.danger) + self.length_cost);
            st.max_danger = st.max_danger.max(p.danger);
            st.min_clearance = st.min_clearance.min(clear);
            if p.s.collision || !self.land.edge_is_free(&prev.0, &p.q, prev.2, clear) {
                st.free = false;
            }
            if limit.refuses(&st) {
                st.free = false;
                return st;
            }
            prev = (p.q, p.danger, clear);
        }
        st
    }

    fn stretch(&self, i: usize, j: usize) -> EdgeStats {
        self.edges[i..j].iter().copied().reduce(EdgeStats::join).unwrap_or(EdgeStats {
            objective: 0.0,
            max_danger: 0.0,
            min_clearance: f64::INFINITY,
            free: true,
        })
    }

    /// What a replacement of the edges `range` (with stats `old`) must keep. When those edges
    /// alone hold the path's peak, a replacement that lowers the peak is accepted even if the
    /// objective rises (the peak first, then the integral).
    fn limit_for(&self, range: std::ops::Range<usize>, old: &EdgeStats, need_lower: bool) -> Limit {
        let rest = self.edges[..range.start]
            .iter()
            .chain(&self.edges[range.end..])
            .map(|e| e.max_danger)
            .fold(0.0, f64::max);
        let target = if need_lower { old.objective - EPS } else { f64::INFINITY };
        let holds_peak = need_lower && rest < self.peak - EPS;
        Limit {
            objective: if holds_peak { f64::INFINITY } else { target },
            target,
            peak_below: if holds_peak { self.peak - EPS } else { f64::NEG_INFINITY },
            rest_peak: rest,
            max_danger: self.peak + EPS,
            min_clearance: clearance_floor(old.min_clearance, self.influence) - EPS,
        }
    }

    fn accepts(limit: &Limit, new: &EdgeStats) -> bool {
        new.free
            && !limit.refuses(new)
            && (new.objective <= limit.target || new.max_danger.max(limit.rest_peak) < limit.peak_below)
    }

    fn refresh_peak(&mut self) {
        self.peak = self.edges.iter().map(|e| e.max_danger).fold(0.0, f64::max);
    }

    /// Straight shortcuts i -> j for jumps of n-1-i, then halved, down to 2 waypoints, the
    /// first one that lowers the objective taken; never across the anchor.
    fn shortcut_pass(&mut self) -> bool {
        let mut changed = false;
        let mut i = 0;
        while i + 2 < self.points.len() {
            let mut jump = self.points.len() - 1 - i;
            while jump >= 2 {
                if self.out_of_budget() {
                    return changed;
                }
                let j = i + jump;
                jump /= 2;
                if self.anchor.is_some_and(|a| i < a && a < j) {
                    continue;
                }
                self.used += 1;
                if self.try_shortcut(i, j) {
                    changed = true;
                    break;
                }
            }
            i += 1;
        }
        changed
    }

    fn try_shortcut(&mut self, i: usize, j: usize) -> bool {
        let old = self.stretch(i, j);
        let limit = self.limit_for(i..j, &old, true);
        let (a, b) = (self.points[i].clone(), self.points[j].clone());
        let pieces = (span(&a.q, &b.q) / self.settings.output_step).ceil().max(1.0) as usize;
        // Phase 1: the danger of every piece, refused as soon as the objective or peak is.
        let mut priced: Vec<(Vec<f64>, Priced)> = Vec::with_capacity(pieces);
        let mut total: Option<EdgeStats> = None;
        let mut prev = (a.q.clone(), a.danger);
        for k in 1..=pieces {
            let (p, first) = if k == pieces {
                ((b.q.clone(), b.danger), None)
            } else {
                let q = lerp(&a.q, &b.q, k as f64 / pieces as f64);
                let (d, first) = self.danger_with_first(&prev.0, &q);
                ((q, d), first)
            };
            let budget = Limit { objective: limit.objective - total.map_or(0.0, |t| t.objective), ..limit };
            let Some(e) = self.price_from((&prev.0, prev.1), (&p.0, p.1), &budget, first) else {
                return false;
            };
            total = Some(total.map_or(e.stats(), |t| t.join(e.stats())));
            if !Self::accepts(&limit, total.as_ref().unwrap_or(&e.stats())) {
                return false;
            }
            priced.push((p.0.clone(), e));
            prev = p;
        }
        // Phase 2: the clearance and the certified edges of the pieces that passed.
        let mut inner = Vec::new();
        let mut stats = Vec::new();
        let mut total: Option<EdgeStats> = None;
        let mut prev = a;
        for (k, (q, e)) in priced.into_iter().enumerate() {
            let p = if k + 1 == pieces { b.clone() } else { self.point(q) };
            let Some(clear) = self.certify(&prev, &p, &e.inner, limit.min_clearance) else { return false };
            let e = EdgeStats { min_clearance: clear, ..e.stats() };
            total = Some(total.map_or(e, |t| t.join(e)));
            if !Self::accepts(&limit, total.as_ref().unwrap_or(&e)) {
                return false;
            }
            stats.push(e);
            if k + 1 < pieces {
                inner.push(p.clone());
            }
            prev = p;
        }
        let added = inner.len() as isize - (j - i - 1) as isize;
        self.points.splice(i + 1..j, inner);
        self.edges.splice(i..j, stats);
        if let Some(a) = self.anchor.as_mut() {
            if *a >= j {
                *a = (*a as isize + added) as usize;
            }
        }
        self.accepted += 1;
        self.refresh_peak();
        true
    }

    /// One sweep of coordinate descent with step `h`: each movable waypoint, each active
    /// joint, both directions; a move is kept when it lowers the objective of its two edges.
    fn descent_pass(&mut self, h: f64) -> bool {
        let mut changed = false;
        let last = self.points.len() - 1;
        let end = if self.settings.free_end { last } else { last.saturating_sub(1) };
        for i in 1..=end {
            for j in 0..self.settings.active {
                for dir in [1.0, -1.0] {
                    if self.out_of_budget() {
                        return changed;
                    }
                    self.used += 1;
                    if self.try_move(i, j, dir * h) {
                        changed = true;
                        break;
                    }
                }
            }
        }
        changed
    }

    fn try_move(&mut self, i: usize, joint: usize, delta: f64) -> bool {
        let mut q = self.points[i].q.clone();
        q[joint] += delta;
        let (lo, hi) = self.land.limits(joint);
        if q[joint] < lo || q[joint] > hi {
            return false;
        }
        self.try_place(i, q)
    }

    /// One sweep of steepest descent with step `h` (ours, as CHOMP's and TrajOpt's
    /// gradient steps, one waypoint at a time): each inner waypoint moved by `h` (max-norm)
    /// against the gradient of the danger at it, estimated by forward differences over the
    /// active joints (danger alone, no clearance query); a move is kept on the same test as a
    /// coordinate step's. One trial per waypoint where a sweep of coordinates takes up to
    /// 2 per joint.
    fn gradient_pass(&mut self, h: f64) -> bool {
        let mut changed = false;
        for i in 1..self.points.len().saturating_sub(1) {
            if self.out_of_budget() {
                return changed;
            }
            let Some(q) = self.downhill(i, h) else { continue };
            self.used += 1;
            changed |= self.try_place(i, q);
        }
        changed
    }

    /// Waypoint i moved by `h` (max-norm) against its danger gradient, or None where the
    /// danger is flat there or the step leaves the joint limits.
    fn downhill(&mut self, i: usize, h: f64) -> Option<Vec<f64>> {
        let (q0, d0) = (self.points[i].q.clone(), self.points[i].danger);
        let (active, dof) = (self.settings.active, q0.len());
        // One configuration per active joint, asked together (`danger_inputs_each`), with the
        // next inner waypoint's first one as the spare: the sweep asks it next.
        let mut qs = std::mem::take(&mut self.ahead);
        qs.clear();
        for j in 0..active {
            qs.extend_from_slice(&q0);
            qs[j * dof + j] = q0[j] + GRADIENT_STEP;
        }
        let next = (i + 2 < self.points.len()).then(|| {
            let mut s = self.points[i + 1].q.clone();
            s[0] += GRADIENT_STEP;
            s
        });
        let mut inputs = vec![(0.0, 0.0); active];
        self.land.danger_inputs_each(&qs, &mut inputs, next.as_deref());
        self.ahead = qs;
        let g: Vec<f64> = inputs
            .iter()
            .map(|&(inertia, com)| (danger(&self.cost.danger, inertia, com) - d0) / GRADIENT_STEP)
            .collect();
        let mut q = q0.clone();
        let top = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(top > 0.0 && top.is_finite()) {
            return None;
        }
        for (j, gj) in g.iter().enumerate() {
            q[j] = q0[j] - h * gj / top;
            let (lo, hi) = self.land.limits(j);
            if q[j] < lo || q[j] > hi {
                return None;
            }
        }
        Some(q)
    }

    /// Waypoint i moved to `q` when the move keeps the invariants and lowers the objective of
    /// its edges (the end: stays in the goal set at a lower danger).
    fn try_place(&mut self, i: usize, q: Vec<f64>) -> bool {
        let is_end = i + 1 == self.points.len();
        // The end must stay in the goal set (a sample's question); an inner waypoint is
        // priced by its danger first and sampled only when its edges pass.
        let end = if is_end {
            let p = self.point(q.clone());
            if p.s.collision || !(self.land.at_goal(&p.q, &p.s) && p.danger < self.points[i].danger - EPS) {
                return false;
            }
            Some(p)
        } else {
            None
        };
        let before = self.points[i - 1].clone();
        // An inner waypoint's danger with that of the first configuration of its edge from the
        // one before, which `price` asks first whenever the edge has one.
        let (qd, first) = match &end {
            Some(p) => (p.danger, None),
            None => self.danger_with_first(&before.q, &q),
        };
        let old = if is_end { self.edges[i - 1] } else { self.edges[i - 1].join(self.edges[i]) };
        let range = if is_end { i - 1..i } else { i - 1..i + 1 };
        let limit = self.limit_for(range, &old, !is_end);
        let Some(p1) = self.price_from((&before.q, before.danger), (&q, qd), &limit, first) else {
            return false;
        };
        if !Self::accepts(&limit, &p1.stats()) {
            return false;
        }
        let second = if is_end {
            None
        } else {
            let after = self.points[i + 1].clone();
            let rest = Limit { objective: limit.objective - p1.objective, ..limit };
            let Some(p2) = self.price((&q, qd), (&after.q, after.danger), &rest) else { return false };
            if !Self::accepts(&limit, &p1.stats().join(p2.stats())) {
                return false;
            }
            Some((after, p2))
        };
        let p = match end {
            Some(p) => p,
            None => self.point(q),
        };
        let Some(c1) = self.certify(&before, &p, &p1.inner, limit.min_clearance) else { return false };
        let e1 = EdgeStats { min_clearance: c1, ..p1.stats() };
        if !Self::accepts(&limit, &e1) {
            return false;
        }
        let e2 = match second {
            None => None,
            Some((after, p2)) => {
                let Some(c2) = self.certify(&p, &after, &p2.inner, limit.min_clearance) else { return false };
                let e2 = EdgeStats { min_clearance: c2, ..p2.stats() };
                if !Self::accepts(&limit, &e1.join(e2)) {
                    return false;
                }
                Some(e2)
            }
        };
        self.points[i] = p;
        self.edges[i - 1] = e1;
        if let Some(e2) = e2 {
            self.edges[i] = e2;
        }
        self.accepted += 1;
        self.refresh_peak();
        true
    }

    /// The goal posture with the lowest danger nearby (ours): a pattern search from the
    /// path's end over the active joints, each step within the goal set, collision-free, to a
    /// lower danger, and appended to the path as a certified edge that keeps the peak and the
    /// end's clearance (or D_Omin); the shortcuts then cut the walk short.
    fn settle_end(&mut self) -> bool {
        let mut changed = false;
        let dirs = directions(self.settings.active);
        let mut h = self.settings.output_step;
        while self.settings.free_end && h >= SETTLE_FINEST * self.settings.check_step {
            let mut moved = false;
            for d in &dirs {
                if self.out_of_budget() {
                    return changed;
                }
                self.used += 1;
                if self.try_extend(d, h) {
                    moved = true;
                }
            }
            changed |= moved;
            if !moved {
                h *= 0.5;
            }
        }
        changed
    }

    fn try_extend(&mut self, dir: &[f64], h: f64) -> bool {
        let Some(end) = self.points.last().cloned() else { return false };
        let Some(q) = stepped(self.land, &end.q, dir, h) else { return false };
        let p = self.point(q);
        if p.s.collision || !self.land.at_goal(&p.q, &p.s) || p.danger >= end.danger - EPS {
            return false;
        }
        let limit = Limit {
            min_clearance: clearance_floor(end.s.measures.obstacle_distance, self.influence) - EPS,
            ..Limit::open(self.peak + EPS)
        };
        let e = self.edge(&end, &p, &limit);
        if !Self::accepts(&limit, &e) {
            return false;
        }
        self.points.push(p);
        self.edges.push(e);
        self.accepted += 1;
        true
    }

    /// Splits every edge longer than `output_step` into equal straight pieces (the same
    /// motion, so its checks still hold), moving the anchor along.
    fn resample(&mut self) {
        let mut out = vec![self.points[0].clone()];
        let mut anchor = self.anchor;
        for i in 1..self.points.len() {
            let (a, b) = (self.points[i - 1].q.clone(), self.points[i].clone());
            let pieces = (span(&a, &b.q) / self.settings.output_step - 1e-9).ceil().max(1.0) as usize;
            for k in 1..pieces {
                let p = self.point(lerp(&a, &b.q, k as f64 / pieces as f64));
                out.push(p);
            }
            if self.anchor == Some(i) {
                anchor = Some(out.len());
            }
            out.push(b);
        }
        self.points = out;
        self.anchor = anchor;
    }

    fn objective(&self) -> f64 {
        self.edges.iter().map(|e| e.objective).sum()
    }
}

/// Bounds a replacement must keep; checked as the edge is sampled, to stop early.
#[derive(Debug, Clone, Copy)]
struct Limit {
    /// Sampling stops once the objective passes this.
    objective: f64,
    /// The objective a replacement must stay below to be accepted...
    target: f64,
    /// ... unless its peak (with the rest of the path's, `rest_peak`) is below this.
    peak_below: f64,
    rest_peak: f64,
    max_danger: f64,
    min_clearance: f64,
}

impl Limit {
    /// No bound on the objective; the peak at most `max_danger`.
    fn open(max_danger: f64) -> Limit {
        Limit {
            objective: f64::INFINITY,
            target: f64::INFINITY,
            peak_below: f64::NEG_INFINITY,
            rest_peak: 0.0,
            max_danger,
            min_clearance: f64::NEG_INFINITY,
        }
    }

    fn refuses(&self, st: &EdgeStats) -> bool {
        st.max_danger > self.max_danger
            || st.min_clearance < self.min_clearance
            || st.objective > self.objective
    }
}

/// Improves `path` (with its `samples`, one per waypoint) within `settings.iterations` trial
/// moves; `anchor` is a waypoint that shortcuts never skip (the stage switch). The result
/// keeps the invariants of the module doc.
pub fn improve<L: Landscape>(
    land: &mut L,
    cost: &Cost,
    path: &[Vec<f64>],
    samples: &[Sample],
    anchor: Option<usize>,
    settings: &ImproveSettings,
) -> Result<Improved> {
    validate(path, samples, settings, land.dof())?;
    let clock = Instant::now();
    let points: Vec<Point> = path
        .iter()
        .zip(samples)
        .map(|(q, s)| Point {
            q: q.clone(),
            s: *s,
            danger: danger(&cost.danger, s.measures.inertia, s.measures.com_distance),
        })
        .collect();
    let mut im = Improver {
        land,
        cost,
        settings: *settings,
        points,
        edges: Vec::new(),
        anchor: anchor.filter(|a| *a < path.len()),
        peak: f64::INFINITY,
        length_cost: 0.0,
        influence: cost.influence_distance,
        used: 0,
        accepted: 0,
        clock,
        ahead: Vec::new(),
    };
    let peak0 = im.points.iter().map(|p| p.danger).fold(0.0, f64::max);
    let reference = settings.length_reference.unwrap_or(peak0).max(f64::MIN_POSITIVE);
    im.length_cost = settings.length_weight * reference;
    let open = Limit::open(f64::INFINITY);
    for i in 1..im.points.len() {
        let (a, b) = (im.points[i - 1].clone(), im.points[i].clone());
        let e = im.edge(&a, &b, &open);
        im.edges.push(e);
    }
    im.refresh_peak();
    let before = im.objective();
    if im.points.len() >= 2 {
        run(&mut im);
    }
    let after = im.objective();
    im.resample();
    Ok(Improved {
        path: im.points.iter().map(|p| p.q.clone()).collect(),
        samples: im.points.iter().map(|p| p.s).collect(),
        anchor: im.anchor,
        iterations: im.used,
        accepted: im.accepted,
        objective: (before, after),
        peak: im.peak,
        length_reference: reference,
    })
}

/// The goal posture first, then rounds of shortcuts and descent sweeps from half a grid step,
/// halving the step whenever a round finds nothing, down to half the check step.
/// A round that lowers the objective by less than `CONVERGED_GAIN` of it, and not the peak,
/// counts as finding nothing.
fn run<L: Landscape>(im: &mut Improver<'_, L>) {
    im.settle_end();
    let mut h = 0.5 * im.settings.output_step;
    let h_min = 0.5 * im.settings.check_step;
    while h >= h_min && !im.out_of_budget() {
        let (objective, peak) = (im.objective(), im.peak);
        im.shortcut_pass();
        let gained = |im: &Improver<'_, L>| {
            objective - im.objective() >= CONVERGED_GAIN * objective || im.peak < peak - EPS
        };
        // The gradient steps first; the coordinate steps where they found too little.
        let mut moved = im.gradient_pass(h);
        if !(moved && gained(im)) {
            moved |= im.descent_pass(h);
        }
        let gained = gained(im);
        if !(moved && gained) {
            h *= 0.5;
        }
    }
}

fn validate(path: &[Vec<f64>], samples: &[Sample], s: &ImproveSettings, dof: usize) -> Result<()> {
    if path.len() != samples.len() || path.is_empty() {
        return Err(Error::input(
            "samples",
            samples.len(),
            format!("expected one per waypoint ({})", path.len()),
        ));
    }
    if path.iter().any(|q| q.len() != dof) {
        return Err(Error::input("path", path.len(), format!("every waypoint needs {dof} values")));
    }
    for (name, v) in [("check_step", s.check_step), ("output_step", s.output_step), ("max_time", s.max_time)]
    {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::input(name, v, "must be > 0"));
        }
    }
    if !(s.length_weight.is_finite() && s.length_weight >= 0.0) {
        return Err(Error::input("length_weight", s.length_weight, "must be >= 0"));
    }
    if s.active == 0 || s.active > dof {
        return Err(Error::input("active_joints", s.active, format!("must be in 1..={dof}")));
    }
    Ok(())
}

/// The directions of the goal-set descent over `active` joints, in a fixed order: every
/// diagonal of {-1, 0, 1}^n when n <= SETTLE_FULL_JOINTS (a goal ball's boundary is seldom
/// left along one joint), else the axes.
fn directions(active: usize) -> Vec<Vec<f64>> {
    if active > SETTLE_FULL_JOINTS {
        return (0..2 * active)
            .map(|k| {
                let mut d = vec![0.0; active];
                d[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 };
                d
            })
            .collect();
    }
    let total = 3usize.pow(active as u32);
    (1..total)
        .map(|code| {
            let mut rest = code;
            (0..active)
                .map(|_| {
                    let v = (rest % 3) as f64 - 1.0;
                    rest /= 3;
                    v
                })
                .collect::<Vec<f64>>()
        })
        .filter(|d| d.iter().any(|v| *v != 0.0))
        .collect()
}

/// q moved by h along `dir` (over the first joints), or None past a joint limit.
fn stepped<L: Landscape>(land: &L, q: &[f64], dir: &[f64], h: f64) -> Option<Vec<f64>> {
    let mut out = q.to_vec();
    for (j, d) in dir.iter().enumerate() {
        out[j] += d * h;
        let (lo, hi) = land.limits(j);
        if out[j] < lo || out[j] > hi {
            return None;
        }
    }
    Some(out)
}

/// The lowest-danger configuration the goal-set descent reaches from `q` (collision-free, at
/// the goal), with its sample and danger, in at most `budget` trials and by `deadline`: how the
/// improved planner ranks the IK solutions of a position goal (its goal posture).
pub fn settle_goal<L: Landscape>(
    land: &mut L,
    cost: &Cost,
    q: &[f64],
    active: usize,
    step: f64,
    budget: usize,
    deadline: &Deadline,
) -> (Vec<f64>, Sample, f64) {
    let dirs = directions(active);
    let dc = |s: &Sample| danger(&cost.danger, s.measures.inertia, s.measures.com_distance);
    let mut best = (q.to_vec(), land.sample(q));
    let mut best_d = dc(&best.1);
    let (mut h, mut used) = (step, 0);
    // The deadline is read once a sweep of the directions (~26 danger questions, ~15 us for
    // three joints): a settling started near it ends within one sweep.
    while h >= SETTLE_FINEST * 0.25 * step && used < budget && !deadline.passed() {
        let mut moved = false;
        for d in &dirs {
            used += 1;
            let Some(c) = stepped(land, &best.0, d, h) else { continue };
            // The danger first (no clearance query): most steps do not lower it, and a sample's
            // danger inputs are `danger_inputs`' bit for bit, so the verdict is the same.
            let (inertia, com_distance) = land.danger_inputs(&c);
            let lower = danger(&cost.danger, inertia, com_distance) < best_d - EPS;
            if !lower {
                continue;
            }
            let s = land.sample(&c);
            if !s.collision && land.at_goal(&c, &s) {
                best_d = dc(&s);
                best = (c, s);
                moved = true;
            }
        }
        if !moved {
            h *= 0.5;
        }
    }
    (best.0, best.1, best_d)
}

/// Ours: trials of the goal-set descent per IK solution.
const SETTLE_BUDGET: usize = 2_000;

/// Moves each collision-free IK solution of a position goal to the lowest danger its
/// goal-set descent reaches (tool still within the tolerance), so the backwards search picks
/// the goal posture of lowest danger in the goal set, not only at the exact goal point.
pub fn settle_candidates(
    problem: &Problem,
    cost: &Cost,
    settings: &PlannerSettings,
    cands: &mut [Candidate],
) {
    let deadline = Deadline::after(settings.max_time);
    let mut land = SceneLandscape::new(problem);
    for c in cands.iter_mut().filter(|c| !c.collision) {
        // Within `settings.max_time`: the ones left when it is spent keep their IK solution,
        // the one it ends in keeps where its descent had reached.
        if deadline.passed() {
            break;
        }
        let (active, step) = (problem.active_joints, settings.resolution);
        let (q, s, d) = settle_goal(&mut land, cost, &c.q, active, step, SETTLE_BUDGET, &deadline);
        // The clearance stays the IK solution's: whether to search backwards is still the
        // paper's test of the exact goal (Sec. 4), only the posture searched from moves.
        c.q = q;
        c.danger = d;
        c.collision = s.collision;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::{DangerCriterion, DangerSettings, Measures};

    /// A point robot in the plane (q is its position) beside a disc obstacle, a person at a
    /// fixed point and a goal disc: the danger rises toward the person and with |q_1|.
    struct Plane {
        obstacle: [f64; 2],
        radius: f64,
        person: [f64; 2],
        goal: [f64; 2],
    }

    fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
    }

    impl Landscape for Plane {
        fn dof(&self) -> usize {
            2
        }
        fn limits(&self, _joint: usize) -> (f64, f64) {
            (-3.0, 3.0)
        }
        fn sample(&mut self, q: &[f64]) -> Sample {
            let p = [q[0], q[1]];
            let clearance = dist(p, self.obstacle) - self.radius;
            Sample {
                measures: Measures {
                    goal_distance: dist(p, self.goal),
                    obstacle_distance: clearance.max(0.0),
                    inertia: 1.0 + 0.2 * q[1].abs(),
                    com_distance: dist(p, self.person),
                    posture: 0.0,
                },
                collision: clearance <= 0.0,
                level: 0,
                tool: [q[0], q[1], 0.0],
            }
        }
        fn edge_is_free(&mut self, a: &[f64], b: &[f64], ca: f64, cb: f64) -> bool {
            ca + cb > dist([a[0], a[1]], [b[0], b[1]])
        }
        fn at_goal(&self, _q: &[f64], s: &Sample) -> bool {
            s.measures.goal_distance < 0.08
        }
    }

    fn plane() -> Plane {
        Plane { obstacle: [1.0, 0.0], radius: 0.4, person: [1.0, 1.2], goal: [2.0, 0.0] }
    }

    fn cost() -> Cost {
        Cost {
            danger: DangerSettings {
                criterion: DangerCriterion::Product { max_inertia: 1.6 },
                min_distance: 0.3,
                max_distance: 2.5,
            },
            ..Default::default()
        }
    }

    fn settings(free_end: bool) -> ImproveSettings {
        ImproveSettings {
            iterations: 3_000,
            check_step: 0.025,
            output_step: 0.1,
            active: 2,
            free_end,
            max_time: 60.0,
            length_weight: LENGTH_WEIGHT,
            length_reference: None,
        }
    }

    /// A seeded detour from (0, 0) over the obstacle (toward the person) to the goal, cut into
    /// steps of 0.1 with a jitter, or None where the jitter made it collide.
    fn detour(seed: u64, land: &mut Plane) -> Option<(Vec<Vec<f64>>, Vec<Sample>)> {
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut noise = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let corners = [[0.0, 0.0], [0.4, 0.6 + 0.2 * noise()], [1.6, 0.6 + 0.2 * noise()], [2.0, 0.0]];
        let mut path = vec![vec![0.0, 0.0]];
        for w in corners.windows(2) {
            let n = (dist(w[0], w[1]) / 0.1).ceil() as usize;
            for k in 1..=n {
                let t = k as f64 / n as f64;
                let jitter = if k == n { 0.0 } else { 0.03 * noise() };
                path.push(vec![
                    w[0][0] + t * (w[1][0] - w[0][0]) + jitter,
                    w[0][1] + t * (w[1][1] - w[0][1]) - jitter,
                ]);
            }
        }
        let samples: Vec<Sample> = path.iter().map(|q| land.sample(q)).collect();
        let free = samples.iter().all(|s| !s.collision)
            && (1..path.len()).all(|i| {
                let (a, b) =
                    (samples[i - 1].measures.obstacle_distance, samples[i].measures.obstacle_distance);
                land.edge_is_free(&path[i - 1], &path[i], a, b)
            });
        free.then_some((path, samples))
    }

    fn danger_at(land: &mut Plane, q: &[f64]) -> f64 {
        let s = land.sample(q);
        danger(&cost().danger, s.measures.inertia, s.measures.com_distance)
    }

    /// The path's peak danger and every edge's checks, sampled every `step`.
    fn dense(land: &mut Plane, path: &[Vec<f64>], step: f64) -> (f64, bool) {
        let (mut peak, mut free) = (danger_at(land, &path[0]), true);
        for w in path.windows(2) {
            let n = (span(&w[0], &w[1]) / step).ceil().max(1.0) as usize;
            let mut prev = w[0].clone();
            for k in 1..=n {
                let q = lerp(&w[0], &w[1], k as f64 / n as f64);
                let (sa, sb) = (land.sample(&prev), land.sample(&q));
                peak = peak.max(danger_at(land, &q));
                free &= !sb.collision
                    && land.edge_is_free(
                        &prev,
                        &q,
                        sa.measures.obstacle_distance,
                        sb.measures.obstacle_distance,
                    );
                prev = q;
            }
        }
        (peak, free)
    }

    fn cases() -> impl Iterator<Item = (Plane, Vec<Vec<f64>>, Vec<Sample>)> {
        (0..12u64).filter_map(|seed| {
            let mut land = plane();
            detour(seed, &mut land).map(|(p, s)| (land, p, s))
        })
    }

    #[test]
    fn the_improvement_never_raises_the_peak_danger_and_lowers_the_integral() {
        let mut n = 0;
        for (mut land, path, samples) in cases() {
            let (peak0, _) = dense(&mut land, &path, 0.025);
            let out = improve(&mut land, &cost(), &path, &samples, None, &settings(false)).unwrap();
            let (peak1, _) = dense(&mut land, &out.path, 0.025);
            assert!(peak1 <= peak0 + 1e-9, "peak rose: {peak0} -> {peak1}");
            assert!(out.objective.1 < out.objective.0, "objective {:?}", out.objective);
            assert!(out.accepted > 0);
            n += 1;
        }
        assert!(n >= 6, "only {n} seeded detours were free");
    }

    #[test]
    fn every_edge_of_an_improved_path_stays_collision_free_and_certified() {
        for (mut land, path, samples) in cases() {
            let out = improve(&mut land, &cost(), &path, &samples, None, &settings(true)).unwrap();
            let (_, free) = dense(&mut land, &out.path, 0.025);
            assert!(free);
            for w in out.path.windows(2) {
                assert!(span(&w[0], &w[1]) <= 0.1 + 1e-9, "an output step is longer than the grid");
            }
        }
    }

    #[test]
    fn the_start_stays_and_the_end_stays_or_moves_within_the_goal_set_to_lower_danger() {
        for (mut land, path, samples) in cases() {
            let fixed = improve(&mut land, &cost(), &path, &samples, None, &settings(false)).unwrap();
            assert_eq!(fixed.path[0], path[0]);
            assert_eq!(fixed.path.last(), path.last());
            let free = improve(&mut land, &cost(), &path, &samples, None, &settings(true)).unwrap();
            assert_eq!(free.path[0], path[0]);
            let end = free.path.last().unwrap().clone();
            let s = land.sample(&end);
            assert!(land.at_goal(&end, &s));
            assert!(danger_at(&mut land, &end) <= danger_at(&mut land, path.last().unwrap()));
        }
    }

    #[test]
    fn the_improvement_is_deterministic_and_keeps_the_anchor_a_waypoint() {
        for (mut land, path, samples) in cases() {
            let anchor = Some(path.len() / 2);
            let a = improve(&mut land, &cost(), &path, &samples, anchor, &settings(true)).unwrap();
            let b = improve(&mut land, &cost(), &path, &samples, anchor, &settings(true)).unwrap();
            assert_eq!(a, b);
            let i = a.anchor.expect("the anchor is kept");
            assert!(i > 0 && i < a.path.len() - 1);
        }
    }

    #[test]
    fn a_gradient_step_goes_downhill_in_danger_and_a_gradient_pass_keeps_every_invariant() {
        let mut stepped = 0;
        for (mut land, path, samples) in cases() {
            let c = cost();
            let (peak0, _) = dense(&mut land, &path, 0.025);
            let points: Vec<Point> = path
                .iter()
                .zip(&samples)
                .map(|(q, s)| Point {
                    q: q.clone(),
                    s: *s,
                    danger: danger(&c.danger, s.measures.inertia, s.measures.com_distance),
                })
                .collect();
            let mut im = Improver {
                land: &mut land,
                cost: &c,
                settings: settings(false),
                points,
                edges: Vec::new(),
                anchor: None,
                peak: f64::INFINITY,
                length_cost: 0.0,
                influence: c.influence_distance,
                used: 0,
                accepted: 0,
                clock: Instant::now(),
                ahead: Vec::new(),
            };
            for i in 1..im.points.len() - 1 {
                if let Some(q) = im.downhill(i, 0.005) {
                    assert!(im.danger_at(&q) < im.points[i].danger, "waypoint {i} went uphill");
                    assert!((span(&q, &im.points[i].q) - 0.005).abs() < 1e-12);
                    stepped += 1;
                }
            }
            for i in 1..im.points.len() {
                let (a, b) = (im.points[i - 1].clone(), im.points[i].clone());
                let e = im.edge(&a, &b, &Limit::open(f64::INFINITY));
                im.edges.push(e);
            }
            im.refresh_peak();
            let before = im.objective();
            assert!(im.gradient_pass(0.05), "a sweep of gradient steps moved nothing");
            assert!(im.objective() < before);
            let path: Vec<Vec<f64>> = im.points.iter().map(|p| p.q.clone()).collect();
            let (peak1, free) = dense(&mut land, &path, 0.025);
            assert!(free && peak1 <= peak0 + 1e-9, "peak {peak0} -> {peak1}, free {free}");
        }
        assert!(stepped > 20, "only {stepped} gradient steps");
    }

    /// The plane, counting its samples, answering the danger inputs without one.
    struct Counted(Plane, usize);

    impl Landscape for Counted {
        fn dof(&self) -> usize {
            2
        }
        fn limits(&self, joint: usize) -> (f64, f64) {
            self.0.limits(joint)
        }
        fn sample(&mut self, q: &[f64]) -> Sample {
            self.1 += 1;
            self.0.sample(q)
        }
        fn danger_inputs(&mut self, q: &[f64]) -> (f64, f64) {
            (1.0 + 0.2 * q[1].abs(), dist([q[0], q[1]], self.0.person))
        }
        fn edge_is_free(&mut self, a: &[f64], b: &[f64], ca: f64, cb: f64) -> bool {
            self.0.edge_is_free(a, b, ca, cb)
        }
        fn at_goal(&self, q: &[f64], s: &Sample) -> bool {
            self.0.at_goal(q, s)
        }
    }

    #[test]
    fn pricing_by_danger_first_changes_no_result_and_samples_far_fewer_configurations() {
        for (land, path, samples) in cases() {
            let mut full = Counted(land, 0);
            // The default `danger_inputs` asks `sample`: every priced configuration is sampled.
            struct Full<'a>(&'a mut Counted);
            impl Landscape for Full<'_> {
                fn dof(&self) -> usize {
                    2
                }
                fn limits(&self, joint: usize) -> (f64, f64) {
                    self.0.limits(joint)
                }
                fn sample(&mut self, q: &[f64]) -> Sample {
                    self.0.sample(q)
                }
                fn edge_is_free(&mut self, a: &[f64], b: &[f64], ca: f64, cb: f64) -> bool {
                    self.0.edge_is_free(a, b, ca, cb)
                }
                fn at_goal(&self, q: &[f64], s: &Sample) -> bool {
                    self.0.at_goal(q, s)
                }
            }
            let a = improve(&mut Full(&mut full), &cost(), &path, &samples, None, &settings(true)).unwrap();
            let all = std::mem::take(&mut full.1);
            let b = improve(&mut full, &cost(), &path, &samples, None, &settings(true)).unwrap();
            assert_eq!(a, b);
            assert!(2 * full.1 < all, "{} samples priced first, {all} sampled", full.1);
        }
    }

    /// `price` then `certify` against `edge` on one landscape: random edges near the obstacle
    /// and the person, random limits and clearance floors; the same verdict, and where both
    /// accept, the same objective, peak and least clearance, bit for bit. Returns the
    /// (accepted, refused) counts.
    fn two_phases_agree_with_edge<L: Landscape>(land: &mut L, seed: u64) -> (usize, usize) {
        let c = cost();
        let mut im = Improver {
            land,
            cost: &c,
            settings: settings(false),
            points: Vec::new(),
            edges: Vec::new(),
            anchor: None,
            peak: f64::INFINITY,
            length_cost: LENGTH_WEIGHT * 0.7,
            influence: c.influence_distance,
            used: 0,
            accepted: 0,
            clock: Instant::now(),
            ahead: Vec::new(),
        };
        let mut rng = crate::math::SplitMix64(seed);
        let mut between = |lo: f64, hi: f64| lo + (hi - lo) * rng.unit();
        let (mut accepted, mut refused) = (0, 0);
        for _ in 0..1000 {
            let qa = vec![between(-0.5, 2.5), between(-1.0, 1.5)];
            let reach = between(0.0, 0.6);
            let qb = vec![qa[0] + between(-reach, reach), qa[1] + between(-reach, reach)];
            let (a, b) = (im.point(qa), im.point(qb));
            let open = im.edge(&a, &b, &Limit::open(f64::INFINITY));
            // Each bound either open or drawn around the open edge's own value.
            let mut limit = Limit::open(f64::INFINITY);
            if between(0.0, 1.0) < 0.5 {
                limit.max_danger = open.max_danger * between(0.8, 1.2);
            }
            if between(0.0, 1.0) < 0.5 {
                limit.objective = open.objective * between(0.8, 1.2);
            }
            let ends = a.s.measures.obstacle_distance.min(b.s.measures.obstacle_distance);
            let coin = between(0.0, 1.0);
            if coin < 0.25 {
                limit.min_clearance = open.min_clearance * between(0.8, 1.2);
            } else if coin < 0.5 {
                // Below the ends' clearance: a configuration between them must decide.
                limit.min_clearance = ends * between(0.0, 1.1);
            }
            let one = im.edge(&a, &b, &limit);
            let two = im
                .price((&a.q, a.danger), (&b.q, b.danger), &limit)
                .and_then(|p| im.certify(&a, &b, &p.inner, limit.min_clearance).map(|c| (p, c)));
            assert_eq!(one.free, two.is_some(), "{:?} -> {:?} under {limit:?}: {one:?}", a.q, b.q);
            match two {
                Some((p, clear)) => {
                    let st = EdgeStats { min_clearance: clear, ..p.stats() };
                    assert_eq!(one.objective.to_bits(), st.objective.to_bits());
                    assert_eq!(one.max_danger.to_bits(), st.max_danger.to_bits());
                    assert_eq!(one.min_clearance.to_bits(), st.min_clearance.to_bits());
                    assert!(Improver::<L>::accepts(&limit, &one) == Improver::<L>::accepts(&limit, &st));
                    accepted += 1;
                }
                None => refused += 1,
            }
        }
        (accepted, refused)
    }

    #[test]
    fn pricing_then_certifying_an_edge_gives_the_verdict_and_stats_of_one_full_pass() {
        for seed in 0..4u64 {
            // The plane's own `danger_inputs` (a sample), then the counted plane's (none).
            let (a1, r1) = two_phases_agree_with_edge(&mut plane(), seed);
            let (a2, r2) = two_phases_agree_with_edge(&mut Counted(plane(), 0), seed);
            assert!(a1 > 40 && r1 > 40, "seed {seed}: {a1} accepted, {r1} refused");
            assert_eq!((a1, r1), (a2, r2));
        }
    }

    #[test]
    fn a_budget_of_zero_trials_leaves_the_path_as_it_was_but_cut_at_the_grid_step() {
        let (mut land, path, samples) = cases().next().unwrap();
        let none = ImproveSettings { iterations: 0, ..settings(true) };
        let out = improve(&mut land, &cost(), &path, &samples, None, &none).unwrap();
        assert_eq!((out.iterations, out.accepted), (0, 0));
        let mut kept = out.path.iter();
        assert!(path.iter().all(|q| kept.any(|p| p == q)), "every waypoint is kept, in order");
    }
}
