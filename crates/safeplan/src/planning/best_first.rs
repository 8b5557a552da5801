//! Best-first search (Latombe 1991, as in Sec. 2.1) over a grid of the active joints, in two
//! stages (Sec. 3): it repeatedly expands the lowest-cost leaf, so it follows the steepest
//! descent of J and escapes local minima by well-filling. Resolution complete, deterministic
//! (ties break by insertion order), and bounded by a node and a time budget.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};
use std::time::Instant;

use crate::cost::{Cost, Weights};
use crate::error::{Error, Result};
use crate::planning::landscape::{Landscape, Sample};
use crate::planning::result::{PathMetrics, PlanResult, Status, Waypoint};
use crate::planning::settings::{Neighbourhood, PlannerSettings, CLIMB_OFFSET};

/// Most joints one grid may span: cells pack into a u128 key, 16 bits a joint.
pub const MAX_ACTIVE_JOINTS: usize = 8;
/// Ours: samples of cells kept (`Search::known`) before that memory is cleared (about 30 MB).
const KNOWN_CAPACITY: usize = 1 << 18;

type Cell = [i16; MAX_ACTIVE_JOINTS];

struct Node {
    cell: Cell,
    parent: Option<u32>,
    sample: Sample,
    stage: u8,
}

#[derive(PartialEq)]
struct Entry {
    cost: f64,
    seq: u64,
    node: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: reverse so the lowest cost (then the oldest) pops first.
        other.cost.total_cmp(&self.cost).then_with(|| other.seq.cmp(&self.seq))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Hashes a cell's key by MurmurHash3's finaliser of its two halves instead of the default
/// SipHash (a tenth of the search's time): the keys are the search's own cells, no
/// adversary, and the table is only probed, never iterated, so no result depends on it.
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        // Only `u128` keys are hashed, through `write_u128`; any other input still hashes.
        for b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(*b)).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
    }
    fn write_u128(&mut self, k: u128) {
        // Joint 0 in the low 16 bits, joint 1 above...: every bit reaches the low bits the
        // table indexes by.
        let mut h = (k as u64) ^ ((k >> 64) as u64).rotate_left(32);
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        self.0 = h ^ (h >> 33);
    }
}

/// The cells one stage has generated, by key.
type Visited = HashMap<u128, u32, BuildHasherDefault<CellHasher>>;
/// The samples of the cells the search measured, by key.
type Known = HashMap<u128, Sample, BuildHasherDefault<CellHasher>>;

fn key(cell: &Cell) -> u128 {
    cell.iter().enumerate().fold(0u128, |k, (i, c)| k | (u128::from(*c as u16) << (16 * i)))
}

fn offsets(active: usize, neighbourhood: Neighbourhood) -> Vec<Cell> {
    let mut out = Vec::new();
    match neighbourhood {
        Neighbourhood::Axis => {
            for j in 0..active {
                for s in [-1i16, 1] {
                    let mut c = [0; MAX_ACTIVE_JOINTS];
                    c[j] = s;
                    out.push(c);
                }
            }
        }
        Neighbourhood::Full => {
            let total = 3usize.pow(active as u32);
            for code in 0..total {
                let mut c = [0; MAX_ACTIVE_JOINTS];
                let mut rest = code;
                for cj in c.iter_mut().take(active) {
                    *cj = (rest % 3) as i16 - 1;
                    rest /= 3;
                }
                if c.iter().any(|v| *v != 0) {
                    out.push(c);
                }
            }
        }
    }
    out
}

/// One best-first search: the grid, its nodes, and the budget shared by both stages.
struct Search<'a, L: Landscape> {
    landscape: &'a mut L,
    cost: &'a Cost,
    settings: &'a PlannerSettings,
    start: Vec<f64>,
    active: usize,
    offsets: Vec<Cell>,
    nodes: Vec<Node>,
    expansions: usize,
    evaluations: usize,
    clock: Instant,
    q: Vec<f64>,
    q_parent: Vec<f64>,
    /// Configurations after the goal node that end the path exactly on the goal.
    tail: Vec<(Vec<f64>, Sample)>,
    /// Stage 1 ends below this danger (`PlannerSettings::stage1_target`).
    switch_below: f64,
    /// The running stage stops at this many expansions (all of them but for a relative stage 1).
    stage_limit: usize,
    /// The running stage stops after this wall time [s] (all of it but for a relative stage 1).
    stage_time: f64,
    /// Stage 2 keeps to the progress rule (`PlannerSettings::progress_rule`).
    progress_rule: bool,
    /// The sample of every cell measured so far (a function of the cell alone: the grid is
    /// the start's in both stages): a cell refused from one parent (by the progress rule or
    /// its edge) is tried again from the next, and stage 2 (twice, where the progress rule
    /// leaves no path) generates stage 1's cells again; each is measured once.
    known: Known,
}

enum StageEnd {
    Goal(u32),
    Switch(u32),
    Exhausted,
    Budget,
}

impl<'a, L: Landscape> Search<'a, L> {
    fn config_into(&self, cell: &Cell, out: &mut [f64]) {
        out.copy_from_slice(&self.start);
        for j in 0..self.active {
            out[j] = self.start[j] + self.settings.resolution * f64::from(cell[j]);
        }
    }

    fn config(&self, node: u32) -> Vec<f64> {
        let mut q = self.start.clone();
        let cell = self.nodes[node as usize].cell;
        self.config_into(&cell, &mut q);
        q
    }

    fn in_limits(&self, q: &[f64]) -> bool {
        (0..self.active).all(|j| {
            let (lo, hi) = self.landscape.limits(j);
            q[j] >= lo && q[j] <= hi
        })
    }

    /// Whether the search must stop: its expansion budget is spent, or its time would be by
    /// the end of the next expansion (the elapsed time plus the mean expansion so far, so that
    /// a tight `max_time` is kept, not overrun by one expansion). The clock is read every
    /// expansion: a read (~40 ns) is about 1 % of the cheapest (~3 us: every neighbour
    /// sampled, its edge certified) and far less of the usual ones (~35 us on the PUMA
    /// hand-over with the self-collision check); a read every 256 overran a 3 ms budget there
    /// by 2 ms, every 4 by ~0.1 ms.
    fn over_budget(&self) -> bool {
        if self.expansions >= self.settings.max_expansions.min(self.stage_limit) {
            return true;
        }
        let elapsed = self.clock.elapsed().as_secs_f64();
        let next = elapsed / self.expansions.max(1) as f64;
        elapsed + next > self.settings.max_time.min(self.stage_time)
    }

    /// The progress rule (`PlannerSettings::progress_rule`): a move from `parent` to `child`
    /// that raises danger keeps (D + `CLIMB_OFFSET`) * goal distance from rising.
    fn progress_allows(&self, parent: &Sample, child: &Sample) -> bool {
        let (dp, dc) = (danger_of(self.cost, parent), danger_of(self.cost, child));
        dc <= dp
            || (dc + CLIMB_OFFSET) * child.measures.goal_distance
                <= (dp + CLIMB_OFFSET) * parent.measures.goal_distance
    }

    fn switch_reached(&self, sample: &Sample) -> bool {
        let d = self.cost.danger;
        crate::cost::danger(&d, sample.measures.inertia, sample.measures.com_distance) < self.switch_below
            && sample.measures.posture == 0.0
    }

    /// Runs best-first from `root` with `weights` until the goal, the switch condition (when
    /// `switching`), exhaustion or the budget.
    fn run_stage(&mut self, root: u32, weights: Weights, stage: u8, switching: bool) -> StageEnd {
        let mut visited = Visited::default();
        let mut heap = BinaryHeap::new();
        let mut seq = 0u64;
        visited.insert(key(&self.nodes[root as usize].cell), root);
        let root_cost = Waypoint::new(self.cost, &weights, self.nodes[root as usize].sample).cost;
        heap.push(Entry { cost: root_cost, seq, node: root });
        while let Some(Entry { node, .. }) = heap.pop() {
            let sample = self.nodes[node as usize].sample;
            let cell = self.nodes[node as usize].cell;
            // The node's configuration, in `q_parent` (which this expansion's edges start from).
            let mut q_node = std::mem::take(&mut self.q_parent);
            self.config_into(&cell, &mut q_node);
            // Stage 1 ends only at the switch: the goal alone is not a safe arrival (Sec. 3).
            // Generated nodes were tested for the goal already; this catches the root.
            let end = if switching {
                self.switch_reached(&sample).then_some(StageEnd::Switch(node))
            } else {
                self.ends_at(&q_node, &sample).then_some(StageEnd::Goal(node))
            };
            self.q_parent = q_node;
            if let Some(end) = end {
                return end;
            }
            if self.over_budget() {
                return StageEnd::Budget;
            }
            self.expansions += 1;
            for k in 0..self.offsets.len() {
                let mut next = cell;
                for j in 0..self.active {
                    next[j] += self.offsets[k][j];
                }
                let nk = key(&next);
                if visited.contains_key(&nk) {
                    continue;
                }
                let mut q = std::mem::take(&mut self.q);
                self.config_into(&next, &mut q);
                // Not marked visited when refused: another parent may reach the cell (without
                // the climb, under the progress rule).
                let accepted = self.try_cell(&q, nk, &sample, stage == 2 && self.progress_rule);
                let Some(s) = accepted else {
                    self.q = q;
                    continue;
                };
                let id = self.nodes.len() as u32;
                self.nodes.push(Node { cell: next, parent: Some(node), sample: s, stage });
                visited.insert(nk, id);
                // The goal is tested when a node is generated (Latombe's BFP), so a path that
                // already ends at the goal is not lost to the budget before it is popped.
                let at_goal = !switching && self.ends_at(&q, &s);
                self.q = q;
                if at_goal {
                    return StageEnd::Goal(id);
                }
                seq += 1;
                let c = Waypoint::new(self.cost, &weights, s).cost;
                if c.is_finite() {
                    heap.push(Entry { cost: c, seq, node: id });
                }
            }
        }
        StageEnd::Exhausted
    }

    /// Whether the path may end at `q`: at the goal, and joined exactly onto it when the goal
    /// asks for that (`Landscape::goal_tail`, kept in `tail`).
    fn ends_at(&mut self, q: &[f64], sample: &Sample) -> bool {
        if !self.landscape.at_goal(q, sample) {
            return false;
        }
        match self.landscape.goal_tail(q, sample) {
            Some(tail) => {
                self.tail = tail;
                true
            }
            None => false,
        }
    }

    /// The sample of a neighbour cell when it is within limits, collision-free, allowed by the
    /// progress rule when `progress` (tested before the edge, the costliest check) and
    /// reachable from its parent by a free straight motion.
    fn try_cell(&mut self, q: &[f64], key: u128, parent: &Sample, progress: bool) -> Option<Sample> {
        if !self.in_limits(q) {
            return None;
        }
        self.evaluations += 1;
        let s = match self.known.get(&key) {
            Some(s) => *s,
            None => {
                let s = self.landscape.sample(q);
                if self.known.len() >= KNOWN_CAPACITY {
                    self.known.clear();
                }
                self.known.insert(key, s);
                s
            }
        };
        if s.collision || (progress && !self.progress_allows(parent, &s)) {
            return None;
        }
        let (a, b) = (parent.measures.obstacle_distance, s.measures.obstacle_distance);
        if !self.landscape.edge_is_free(&self.q_parent, q, a, b) {
            return None;
        }
        Some(s)
    }

    fn path_to(&self, node: u32) -> (Vec<Vec<f64>>, Vec<(Sample, u8)>) {
        let mut ids = vec![node];
        while let Some(p) = self.nodes[*ids.last().unwrap_or(&node) as usize].parent {
            ids.push(p);
        }
        ids.reverse();
        let mut path: Vec<Vec<f64>> = ids.iter().map(|&i| self.config(i)).collect();
        let mut samples: Vec<(Sample, u8)> =
            ids.iter().map(|&i| (self.nodes[i as usize].sample, self.nodes[i as usize].stage)).collect();
        let stage = self.nodes[node as usize].stage;
        for (q, s) in &self.tail {
            path.push(q.clone());
            samples.push((*s, stage));
        }
        (path, samples)
    }

    fn stage2(&mut self, from: u32, weights: Weights) -> (Status, u32) {
        let mut end = self.run_stage(from, weights, 2, false);
        if matches!(end, StageEnd::Exhausted) && self.progress_rule {
            // The rule is a preference: where it leaves no path, stage 2 runs again without it.
            self.progress_rule = false;
            end = self.run_stage(from, weights, 2, false);
        }
        match end {
            StageEnd::Goal(g) => (Status::Solved, g),
            StageEnd::Exhausted => (Status::NoPath, self.best_node(|s| s.measures.goal_distance)),
            _ => (Status::BudgetExhausted, self.best_node(|s| s.measures.goal_distance)),
        }
    }

    fn best_node(&self, by: impl Fn(&Sample) -> f64) -> u32 {
        (0..self.nodes.len())
            .min_by(|a, b| by(&self.nodes[*a].sample).total_cmp(&by(&self.nodes[*b].sample)))
            .unwrap_or(0) as u32
    }
}

/// Plans from `start` over the first `active` joints (the others stay at their start values).
/// `start` must be collision-free and within limits.
pub fn best_first<L: Landscape>(
    landscape: &mut L,
    start: &[f64],
    cost: &Cost,
    settings: &PlannerSettings,
    active: usize,
) -> Result<PlanResult> {
    settings.validate(landscape.dof())?;
    cost.validate()?;
    if settings.two_stage {
        settings.stages.validate_for(cost.criterion())?;
    }
    if start.len() != landscape.dof() || start.iter().any(|v| !v.is_finite()) {
        return Err(Error::input(
            "start",
            format!("{start:?}"),
            format!("expected {} finite values", landscape.dof()),
        ));
    }
    if active == 0 || active > MAX_ACTIVE_JOINTS.min(landscape.dof()) {
        return Err(Error::input(
            "active_joints",
            active,
            format!("must be in 1..={}", MAX_ACTIVE_JOINTS.min(landscape.dof())),
        ));
    }
    let clock = Instant::now();
    let root_sample = landscape.sample(start);
    if root_sample.collision {
        return Err(Error::input("start", format!("{start:?}"), "the start configuration is in collision"));
    }
    let mut search = Search {
        landscape,
        cost,
        settings,
        start: start.to_vec(),
        active,
        offsets: offsets(active, settings.neighbourhood),
        nodes: vec![Node { cell: [0; MAX_ACTIVE_JOINTS], parent: None, sample: root_sample, stage: 1 }],
        expansions: 0,
        evaluations: 1,
        clock,
        q: start.to_vec(),
        q_parent: start.to_vec(),
        tail: Vec::new(),
        switch_below: settings.stage1_target(danger_of(cost, &root_sample)),
        stage_limit: if settings.two_stage { settings.stage1_expansions() } else { usize::MAX },
        stage_time: if settings.two_stage { settings.stage1_time() } else { f64::INFINITY },
        progress_rule: settings.progress_rule,
        known: Known::default(),
    };
    let stages = settings.stages;
    let (status, end) = if settings.two_stage {
        let stage1 = search.run_stage(0, stages.stage1, 1, true);
        search.stage_limit = usize::MAX;
        search.stage_time = f64::INFINITY;
        // A relative stage 1 is a preference: short of its target, stage 2 goes on from the
        // lowest danger reached, when that is below the paper's threshold.
        let lowest = search.best_node(|s| danger_of(cost, s));
        let fallback = settings.relative_threshold > 0.0
            && danger_of(cost, &search.nodes[lowest as usize].sample) < stages.threshold;
        match stage1 {
            StageEnd::Goal(n) => (Status::Solved, n),
            StageEnd::Switch(n) => search.stage2(n, stages.stage2),
            _ if fallback => search.stage2(lowest, stages.stage2),
            _ => (Status::NoSafePath, lowest),
        }
    } else {
        match search.run_stage(0, settings.single_weights(), 1, false) {
            StageEnd::Goal(g) => (Status::Solved, g),
            StageEnd::Exhausted => (Status::NoPath, search.best_node(|s| s.measures.goal_distance)),
            _ => (Status::BudgetExhausted, search.best_node(|s| s.measures.goal_distance)),
        }
    };
    let (path, samples) = search.path_to(end);
    let waypoints = samples
        .iter()
        .map(|(s, stage)| {
            let weights = match (settings.two_stage, *stage) {
                (false, _) => settings.single_weights(),
                (true, 2) => stages.stage2,
                (true, _) => stages.stage1,
            };
            Waypoint::new(cost, &weights, *s)
        })
        .collect();
    let stage2_index = samples.iter().position(|(_, stage)| *stage == 2).map(|i| i.saturating_sub(1));
    Ok(PlanResult {
        status,
        path,
        waypoints,
        stage2_index,
        expansions: search.expansions,
        evaluations: search.evaluations,
        nanoseconds: search.clock.elapsed().as_nanos() as u64,
        along_path: PathMetrics::UNMEASURED,
    })
}

fn danger_of(cost: &Cost, s: &Sample) -> f64 {
    crate::cost::danger(&cost.danger, s.measures.inertia, s.measures.com_distance)
}
