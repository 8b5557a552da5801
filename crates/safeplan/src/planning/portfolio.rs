//! The default safe planner's last step (ours; the paper stops at the search and its
//! smoother, Sec. 3): a portfolio of candidate paths, each improved by `improve`, and the
//! one returned chosen by a fixed rule.
//!
//! The candidates, in this order:
//! - `searched`: the two-stage search's path (backwards or forwards, Secs. 3-4);
//! - `danger_blind`: the same search without the danger term (one stage with the stage-2
//!   goal and obstacle weights, W_D = 0: the paper's no-danger baseline, Sec. 5), run on the
//!   same problem with the same settings and budget; it enters three times, as searched, and
//!   improved with the default length weight and with the length priced at its peak
//!   (`SHORT_LENGTH_WEIGHT`: the shortest route made safer, a short low-danger candidate);
//! - `straight`: the straight motion from the start through the searched path's stage switch
//!   (when it has one) to its end, and the straight motions to the danger-blind path's end
//!   and to the goal posture (below), each only when every leg is collision-free, certified,
//!   and keeps the clearance of the path it is drawn from (at least min(its least clearance,
//!   D_Omin), the smoother's rule);
//! - `goal_posture`: for a position goal, the danger-blind search (improved with both length
//!   weights) and the two-stage search to the goal posture of least danger (every IK branch
//!   settled in the goal set, `backwards::goal_postures`), and the straight motion to it,
//!   only where that posture's danger is more than `PEAK_TIE` below the end of every
//!   candidate above that the rule could choose (`choosable`: eligible and within the length
//!   bound, as improved; `lowers_the_end`). The other searches end in whatever posture their
//!   route arrives in, and on the safety benchmark the peak danger of most paths is their last
//!   configuration: a route to the least-danger posture lowers the peak where the others
//!   cannot; where it cannot, it would only add a longer route. A candidate the rule cannot
//!   choose (longer than the bound, or above the danger-blind peak) cannot end the returned
//!   path, however low its end, so its end does not keep the posture routes out.
//!
//! Each candidate is improved with `SCOUT_SHARE` of the budget (one improved from the same
//! input as an earlier one is that one's copy: the improvement is deterministic), the rule
//! picks one, that one is improved with the rest of the budget, and the rule picks again.
//! Every candidate is measured densely (`measure_path` at `DENSE_STEP`). Under a `max_time`
//! (`safe::plan_safe` gives the portfolio what its deadline leaves) the candidates are
//! improved in this order while time remains; once it is spent none is improved or drawn, and
//! the searches' plans not yet in enter as searched (their dense measures are the searches').
//!
//! The rule (`choose`), ours: only candidates whose peak danger is at most the danger-blind
//! search's are eligible (that plan itself always is), so **the returned path's dense peak
//! danger is never above that of the danger-blind plan of the same problem and settings**
//! (the benchmark's `no_danger` planner) where that search solved; a `max_time` spent before
//! it did leaves no such plan and no bound (`safe::SafePlan::searches` says which searches
//! ran); of those no longer than `length_bound` times the
//! shortest eligible one (a backstop), the one of least `score` wins: the product of its peak
//! danger P, its mean danger M and its danger integral I = M * L (L its joint-space length),
//! P * M * I = P * M^2 * L, the three danger measures of a path counted alike. The rule is
//! thus an explicit trade-off of length against danger: a path twice as long is chosen over a
//! shorter one only when it halves P * M^2 (e.g. a 21 % lower peak and mean), a path 10 %
//! longer when it lowers P * M^2 by 9 %. Scores within `PEAK_TIE` of the least count
//! as equal, and the mean danger decides between them. The peak alone (the rule before,
//! within a bound of 2.5 x the shortest) took long routes for a 2 % lower peak, and, once the
//! goal-posture routes (often 2-10 x longer: a lower-danger posture in another IK branch, the
//! straight motion to it as long) could enter wherever they lower the end, pushed the median
//! length over 1.5 x the danger-blind plan's on the safety benchmark's seeds 5 and 7; the
//! product keeps the routes whose danger pays for their length. Its cost: where every
//! improvement lengthens the danger-blind plan more than it lowers P * M^2, that plan is
//! returned as searched (2-3 of 40 scenes on those seeds).

use std::time::Instant;

use crate::cost::{Cost, Weights};
use crate::error::Result;
use crate::planning::improve::{improve, ImproveSettings, Improved, LENGTH_WEIGHT, SHORT_LENGTH_WEIGHT};
use crate::planning::landscape::{Landscape, Sample};
use crate::planning::memo::Memo;
use crate::planning::path_metrics::{measure_path, DENSE_STEP};
use crate::planning::result::{PathMetrics, PlanResult, Status, Waypoint};
use crate::planning::scene::{Goal, Problem, SceneLandscape};
use crate::planning::segment::{clearance_floor, cut, segment_within, Bounds, EPS};
use crate::planning::settings::PlannerSettings;

/// Ours: scores (`score`) within this fraction of the least count as equal, and the mean
/// danger decides between them (a 1 % lower score is not worth a path that stays near it).
pub const PEAK_TIE: f64 = 0.01;
/// Ours: every candidate is first improved with this share of `improve_iterations`; the one
/// the rule then chooses is improved on with the rest. An improvement never raises a peak,
/// so the continued candidate stays eligible, and the budget goes where it can matter. Half,
/// not a quarter: on the safety benchmark's development seeds 5 and 7 (20 scenes each, not
/// the seeds 1 and 2 it reports) a quarter raised the median mean-danger ratio by up to 0.03,
/// half kept it within 0.016 of improving every candidate fully.
pub const SCOUT_SHARE: f64 = 0.5;

/// Where a candidate path comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// The two-stage search.
    Searched,
    /// The search without the danger term.
    DangerBlind,
    /// The two-stage search with the paper's absolute stage-1 threshold alone.
    PaperStages,
    /// A straight motion to a searched path's end.
    Straight,
    /// The danger-blind search to the goal posture of least danger.
    GoalPosture,
}

impl Origin {
    /// The origin as a snake_case word.
    pub fn as_str(self) -> &'static str {
        match self {
            Origin::Searched => "searched",
            Origin::DangerBlind => "danger_blind",
            Origin::PaperStages => "paper_stages",
            Origin::Straight => "straight",
            Origin::GoalPosture => "goal_posture",
        }
    }
}

/// One candidate as the rule saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CandidateReport {
    /// Where it comes from.
    pub origin: Origin,
    /// Whether it is the improved path (else the path as searched).
    pub improved: bool,
    /// The improvement's length weight (`ImproveSettings::length_weight`; 0 when not improved).
    pub length_weight: f64,
    /// Its peak danger, densely measured.
    pub max_danger: f64,
    /// Its mean danger, densely measured.
    pub mean_danger: f64,
    /// Its joint-space length (Euclidean, over all joints) [rad].
    pub length: f64,
}

/// What the portfolio did, for the result's report.
#[derive(Debug, Clone, PartialEq)]
pub struct ImproveReport {
    /// Trial moves evaluated, over all candidates.
    pub iterations: usize,
    /// Trial moves accepted, over all candidates.
    pub accepted: usize,
    /// The chosen candidate's objective before and after its improvement.
    pub objective: (f64, f64),
    /// Every candidate the rule compared.
    pub candidates: Vec<CandidateReport>,
    /// Index of the chosen one in `candidates`.
    pub chosen: usize,
}

/// A candidate path with its measures.
#[derive(Clone)]
struct Entry {
    report: CandidateReport,
    path: Vec<Vec<f64>>,
    samples: Vec<Sample>,
    anchor: Option<usize>,
    staged: bool,
    along: PathMetrics,
    objective: (f64, f64),
    /// The D_ref its improvement priced the length at.
    length_reference: f64,
}

impl Entry {
    /// A search's plan `r` as it was searched (not improved), with `samples` of its waypoints
    /// on this problem; its dense measure is the search's.
    fn searched(
        origin: Origin,
        r: &PlanResult,
        samples: Vec<Sample>,
        anchor: Option<usize>,
        staged: bool,
    ) -> Entry {
        let report = CandidateReport {
            origin,
            improved: false,
            length_weight: 0.0,
            max_danger: r.along_path.max_danger,
            mean_danger: r.along_path.mean_danger,
            length: path_length(&r.path),
        };
        Entry {
            report,
            path: r.path.clone(),
            samples,
            anchor,
            staged,
            along: r.along_path,
            objective: (f64::NAN, f64::NAN),
            length_reference: f64::NAN,
        }
    }
}

/// The joint-space length of `path` (Euclidean per edge, summed) [rad].
pub fn path_length(path: &[Vec<f64>]) -> f64 {
    path.windows(2).map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (b - a).powi(2)).sum::<f64>().sqrt()).sum()
}

/// The index of the chosen candidate by the rule of the module doc; `reference` is the
/// danger-blind plan's peak danger when it solved (the bound every choice keeps).
pub fn choose(candidates: &[CandidateReport], reference: Option<f64>, length_bound: f64) -> Option<usize> {
    let within = choosable(candidates, reference, length_bound);
    let least = within.iter().map(|&i| score(&candidates[i])).fold(f64::INFINITY, f64::min);
    within
        .into_iter()
        .filter(|&i| score(&candidates[i]) <= least + PEAK_TIE.ln_1p() + EPS)
        .min_by(|&a, &b| candidates[a].mean_danger.total_cmp(&candidates[b].mean_danger))
}

/// The candidates the rule chooses among: peak danger at most `reference` (the danger-blind
/// plan's), length at most `length_bound` times the shortest of those.
pub fn choosable(candidates: &[CandidateReport], reference: Option<f64>, length_bound: f64) -> Vec<usize> {
    let eligible: Vec<usize> = (0..candidates.len())
        .filter(|&i| reference.is_none_or(|r| candidates[i].max_danger <= r + EPS))
        .collect();
    let shortest = eligible.iter().map(|&i| candidates[i].length).fold(f64::INFINITY, f64::min);
    eligible.into_iter().filter(|&i| candidates[i].length <= length_bound * shortest + EPS).collect()
}

/// The rule's score of a candidate, ln(P * M * I) = ln P + 2 ln M + ln L (module doc); each
/// factor floored at the least positive number, so a zero danger or length stays finite.
pub fn score(c: &CandidateReport) -> f64 {
    let ln = |x: f64| x.max(f64::MIN_POSITIVE).ln();
    ln(c.max_danger) + 2.0 * ln(c.mean_danger) + ln(c.length)
}

struct Portfolio<'a> {
    problem: &'a Problem,
    cost: &'a Cost,
    settings: &'a PlannerSettings,
    land: Memo<SceneLandscape<'a>>,
    clock: Instant,
    spent_ns: u64,
    iterations: usize,
    accepted: usize,
    entries: Vec<Entry>,
    /// What each improved entry was improved from: (path, anchor, length weight, index).
    inputs: Vec<Input>,
    /// The solved searches' plans, which enter as searched once the time is spent.
    searches: Vec<&'a PlanResult>,
}

/// An improvement's input, for the dedup of candidates searched twice alike.
struct Input {
    path: Vec<Vec<f64>>,
    anchor: Option<usize>,
    length_weight: f64,
    entry: usize,
}

impl Portfolio<'_> {
    /// Every candidate's report as it stands (the entries change as candidates are added and
    /// continued, so each choice reads them afresh).
    fn reports(&self) -> Vec<CandidateReport> {
        self.entries.iter().map(|e| e.report).collect()
    }

    fn improve_settings(&self) -> ImproveSettings {
        ImproveSettings {
            iterations: scout_budget(self.settings.improve_iterations),
            check_step: self.settings.check_step,
            output_step: self.settings.resolution,
            active: self.problem.active_joints,
            free_end: matches!(self.problem.goal, Goal::Position(_)),
            max_time: left(self.settings.max_time, &self.clock),
            length_weight: LENGTH_WEIGHT,
            length_reference: None,
        }
    }

    fn push(&mut self, origin: Origin, improved: Improved, staged: bool, length_weight: f64) {
        self.iterations += improved.iterations;
        self.accepted += improved.accepted;
        let along = measure_path(&mut self.land, self.cost, &improved.path, DENSE_STEP);
        let report = CandidateReport {
            origin,
            improved: true,
            length_weight,
            max_danger: along.max_danger,
            mean_danger: along.mean_danger,
            length: path_length(&improved.path),
        };
        self.entries.push(Entry {
            report,
            path: improved.path,
            samples: improved.samples,
            anchor: improved.anchor,
            staged,
            along,
            objective: improved.objective,
            length_reference: improved.length_reference,
        });
    }

    /// The rest of the budget on entry `i` (when it is an improved one), in place.
    fn continue_entry(&mut self, i: usize) -> Result<()> {
        let rest =
            self.settings.improve_iterations.saturating_sub(scout_budget(self.settings.improve_iterations));
        let e = self.entries[i].clone();
        if !e.report.improved || rest == 0 || self.out_of_time() {
            return Ok(());
        }
        let im = ImproveSettings {
            iterations: rest,
            length_weight: e.report.length_weight,
            length_reference: Some(e.length_reference),
            ..self.improve_settings()
        };
        let out = improve(&mut self.land, self.cost, &e.path, &e.samples, e.anchor, &im)?;
        self.iterations += out.iterations;
        self.accepted += out.accepted;
        let along = measure_path(&mut self.land, self.cost, &out.path, DENSE_STEP);
        let entry = &mut self.entries[i];
        entry.report.max_danger = along.max_danger;
        entry.report.mean_danger = along.mean_danger;
        entry.report.length = path_length(&out.path);
        entry.objective = (e.objective.0, out.objective.1);
        entry.along = along;
        entry.path = out.path;
        entry.samples = out.samples;
        entry.anchor = out.anchor;
        Ok(())
    }

    /// `path` improved, as a candidate of `origin`; its samples measured on this problem (a
    /// backwards plan's waypoints carry the intermediate location's goal distances).
    fn add(&mut self, origin: Origin, path: &[Vec<f64>], anchor: Option<usize>, staged: bool) -> Result<()> {
        self.add_weighted(origin, path, anchor, staged, LENGTH_WEIGHT)
    }

    fn add_weighted(
        &mut self,
        origin: Origin,
        path: &[Vec<f64>],
        anchor: Option<usize>,
        staged: bool,
        length_weight: f64,
    ) -> Result<()> {
        // The improvement is deterministic: the same input (e.g. the paper-stage search found
        // the danger-blind route) gives the same candidate, improved once.
        let same = |i: &&Input| i.path == path && i.anchor == anchor && i.length_weight == length_weight;
        if let Some(i) = self.inputs.iter().find(same) {
            let mut e = self.entries[i.entry].clone();
            e.report.origin = origin;
            e.staged = staged;
            self.entries.push(e);
            return Ok(());
        }
        if self.out_of_time() {
            self.enter_as_searched(origin, path, anchor, staged);
            return Ok(());
        }
        self.inputs.push(Input { path: path.to_vec(), anchor, length_weight, entry: self.entries.len() });
        let samples: Vec<Sample> = path.iter().map(|q| self.land.sample(q)).collect();
        let im = ImproveSettings { length_weight, ..self.improve_settings() };
        let out = improve(&mut self.land, self.cost, path, &samples, anchor, &im)?;
        self.push(origin, out, staged, length_weight);
        Ok(())
    }

    /// Whether `settings.max_time` (what the caller's budget left for this call) is spent.
    fn out_of_time(&self) -> bool {
        self.clock.elapsed().as_secs_f64() > self.settings.max_time
    }

    /// Out of time: `path`, when it is a solved search's plan, enters as searched (its dense
    /// measure is the search's), once however many improvements of it were due; any other
    /// path stays out.
    fn enter_as_searched(&mut self, origin: Origin, path: &[Vec<f64>], anchor: Option<usize>, staged: bool) {
        let Some(r) = self.searches.iter().find(|r| r.path == path) else { return };
        if self.entries.iter().any(|e| !e.report.improved && e.path == path) {
            return;
        }
        // Sampled on this problem: a backwards plan's waypoints carry the intermediate
        // location's posture term.
        let samples: Vec<Sample> = path.iter().map(|q| self.land.sample(q)).collect();
        self.entries.push(Entry::searched(origin, r, samples, anchor, staged));
    }

    /// The straight legs start -> `via` (when given) -> `end`, when every leg is free,
    /// certified and keeps min(`clearance`, D_Omin); the via point is the anchor.
    fn straight(&mut self, start: &[f64], via: Option<&[f64]>, end: &[f64], clearance: f64) -> Result<()> {
        if self.out_of_time() {
            return Ok(());
        }
        let bounds = Bounds::clearance(clearance_floor(clearance, self.cost.influence_distance));
        let corners: Vec<&[f64]> = [Some(start), via, Some(end)].into_iter().flatten().collect();
        let (check, out) = (self.settings.check_step, self.settings.resolution);
        match straight_legs(&mut self.land, self.cost, &corners, &bounds, check, out) {
            Some((path, anchor)) => self.add(Origin::Straight, &path, anchor, true),
            None => Ok(()),
        }
    }
}

/// The straight legs through `corners` (the start, the stage switch when there is one, the
/// end) cut into pieces of at most `output_step`, when every leg keeps `bounds` at every
/// sample `check_step` apart, collision-free and certified between (`segment_within`); with
/// the index of the second corner when there are three (the stage switch, kept as the anchor).
pub fn straight_legs<L: Landscape>(
    land: &mut L,
    cost: &Cost,
    corners: &[&[f64]],
    bounds: &Bounds,
    check_step: f64,
    output_step: f64,
) -> Option<(Vec<Vec<f64>>, Option<usize>)> {
    let mut path = vec![corners.first()?.to_vec()];
    let mut anchor = None;
    for (k, leg) in corners.windows(2).enumerate() {
        let a = land.sample(leg[0]);
        if !segment_within(land, cost, (leg[0], &a), leg[1], bounds, check_step) {
            return None;
        }
        path.extend(cut(leg[0], leg[1], output_step));
        if k == 0 && corners.len() == 3 {
            anchor = Some(path.len() - 1);
        }
    }
    Some((path, anchor))
}

/// The trial moves each candidate is first improved with (`SCOUT_SHARE`, at least one).
fn scout_budget(iterations: usize) -> usize {
    ((iterations as f64 * SCOUT_SHARE).ceil() as usize).clamp(iterations.min(1), iterations)
}

/// Whether a goal posture of danger `posture` is more than `PEAK_TIE` below `lowest_end`, the
/// lowest danger any choosable candidate ends at (`choosable`): only then can a route to it
/// lower a peak at the end beyond the tie.
pub fn lowers_the_end(posture: f64, lowest_end: f64) -> bool {
    posture * (1.0 + PEAK_TIE) < lowest_end
}

/// The lowest of `ends` (the danger each candidate ends at) over the candidates the rule
/// could choose (`choosable`); infinite when there is none.
pub fn lowest_choosable_end(
    candidates: &[CandidateReport],
    ends: &[f64],
    reference: Option<f64>,
    length_bound: f64,
) -> f64 {
    choosable(candidates, reference, length_bound).into_iter().map(|i| ends[i]).fold(f64::INFINITY, f64::min)
}

/// The danger criterion at `s`.
fn sample_danger(cost: &Cost, s: &Sample) -> f64 {
    crate::cost::danger(&cost.danger, s.measures.inertia, s.measures.com_distance)
}

/// The searches beside the two-stage one, each of the same problem and settings unless said.
#[derive(Clone, Copy, Default)]
pub struct Others<'a> {
    /// The danger-blind search (its peak bounds every choice).
    pub blind: Option<&'a PlanResult>,
    /// The two-stage search with the paper's absolute threshold alone.
    pub paper: Option<&'a PlanResult>,
    /// The danger-blind search to the goal posture of least danger (a configuration goal).
    pub posture: Option<&'a PlanResult>,
    /// The two-stage search to that goal posture.
    pub staged_posture: Option<&'a PlanResult>,
}

/// What `max_time` [s] leaves after this call so far (a positive floor: the improvement then
/// stops at once).
fn left(max_time: f64, clock: &Instant) -> f64 {
    (max_time - clock.elapsed().as_secs_f64()).max(f64::MIN_POSITIVE)
}

/// The portfolio of the module doc, in place: `result` (the two-stage search's plan) becomes
/// the chosen candidate; `others` are the other searches of the same problem. Does nothing
/// (and returns `None`) when `settings.improve_iterations` is 0 (the paper preset) or neither
/// the two-stage nor the danger-blind search solved. Within `settings.max_time` [s] from the
/// call (the caller gives it what its own budget leaves): candidates are improved in the
/// order of the module doc while time remains; once it is spent, no candidate is improved or
/// drawn (straight legs), and the solved searches' plans not yet in enter as searched, so the
/// choice still sees every one of them.
pub fn improve_plan(
    problem: &Problem,
    cost: &Cost,
    settings: &PlannerSettings,
    result: &mut PlanResult,
    others: Others,
) -> Result<Option<ImproveReport>> {
    let solved = |r: &PlanResult| r.status == Status::Solved && r.path.len() >= 2;
    let blind = others.blind.filter(|b| solved(b));
    let paper = others.paper.filter(|b| solved(b));
    let posture = others.posture.filter(|b| solved(b));
    let staged_posture = others.staged_posture.filter(|b| solved(b));
    let searched = solved(result).then_some(&*result);
    if settings.improve_iterations == 0 || (searched.is_none() && blind.is_none()) {
        return Ok(None);
    }
    let mut pf = Portfolio {
        problem,
        cost,
        settings,
        land: Memo::new(SceneLandscape::new(problem)),
        clock: Instant::now(),
        spent_ns: result.nanoseconds
            + [blind, paper, posture, staged_posture]
                .into_iter()
                .flatten()
                .map(|b| b.nanoseconds)
                .sum::<u64>(),
        iterations: 0,
        accepted: 0,
        entries: Vec::new(),
        inputs: Vec::new(),
        searches: [searched, paper, blind, posture, staged_posture].into_iter().flatten().collect(),
    };
    if let Some(s) = searched {
        pf.add(Origin::Searched, &s.path, s.stage2_index, true)?;
        pf.add_weighted(Origin::Searched, &s.path, s.stage2_index, true, SHORT_LENGTH_WEIGHT)?;
    }
    if let Some(p) = paper {
        pf.add(Origin::PaperStages, &p.path, p.stage2_index, true)?;
    }
    if let Some(b) = blind {
        let samples: Vec<Sample> = b.waypoints.iter().map(|w| w.sample).collect();
        pf.entries.push(Entry::searched(Origin::DangerBlind, b, samples, None, false));
        pf.add(Origin::DangerBlind, &b.path, None, false)?;
        // The short low-danger candidate: the shortest route, its length priced at its peak.
        pf.add_weighted(Origin::DangerBlind, &b.path, None, false, SHORT_LENGTH_WEIGHT)?;
    }
    for p in [searched, blind].into_iter().flatten() {
        let via = p.stage2_index.filter(|&i| i > 0 && i + 1 < p.path.len()).map(|i| p.path[i].as_slice());
        let (start, end) = (&p.path[0], &p.path[p.path.len() - 1]);
        pf.straight(start, via, end, p.along_path.min_clearance)?;
    }
    // The routes to the least-danger goal posture, only where that posture is more than the
    // tie below the end of every candidate the rule could choose (each settled in the goal set
    // by its improvement): elsewhere they cannot lower the peak at the end, and would only be
    // longer routes. An unchoosable candidate's end, however low, ends no returned path.
    let reference = blind.map(|b| b.along_path.max_danger);
    let end_danger = |e: &Entry| e.samples.last().map_or(f64::INFINITY, |s| sample_danger(cost, s));
    let reports = pf.reports();
    let ends: Vec<f64> = pf.entries.iter().map(end_danger).collect();
    let lowest_end = lowest_choosable_end(&reports, &ends, reference, settings.length_bound);
    let posture_danger = posture.and_then(|p| p.waypoints.last()).map(|w| sample_danger(cost, &w.sample));
    if posture_danger.is_some_and(|d| lowers_the_end(d, lowest_end)) {
        if let Some(p) = posture {
            pf.add(Origin::GoalPosture, &p.path, None, false)?;
            pf.add_weighted(Origin::GoalPosture, &p.path, None, false, SHORT_LENGTH_WEIGHT)?;
            let (start, end) = (&p.path[0], &p.path[p.path.len() - 1]);
            pf.straight(start, None, end, p.along_path.min_clearance)?;
        }
        if let Some(p) = staged_posture {
            pf.add(Origin::GoalPosture, &p.path, p.stage2_index, true)?;
        }
    }
    let reports = pf.reports();
    let Some(scouted) = choose(&reports, reference, settings.length_bound) else { return Ok(None) };
    pf.continue_entry(scouted)?;
    let reports = pf.reports();
    let Some(chosen) = choose(&reports, reference, settings.length_bound) else { return Ok(None) };
    let nanos = pf.spent_ns + pf.clock.elapsed().as_nanos() as u64;
    let (iterations, accepted) = (pf.iterations, pf.accepted);
    let evaluations = pf.land.inner.samples;
    let entry = pf.entries.swap_remove(chosen);
    let blind_weights = settings.danger_blind().single_weights();
    let weights = |i: usize| -> Weights {
        match (entry.staged, settings.two_stage, entry.anchor) {
            (false, _, _) => blind_weights,
            (true, false, _) => settings.single_weights(),
            (true, true, Some(a)) if i > a => settings.stages.stage2,
            (true, true, _) => settings.stages.stage1,
        }
    };
    result.waypoints =
        entry.samples.iter().enumerate().map(|(i, s)| Waypoint::new(cost, &weights(i), *s)).collect();
    result.path = entry.path;
    result.stage2_index = entry.anchor;
    result.along_path = entry.along;
    result.status = Status::Solved;
    for b in [blind, paper, posture, staged_posture].into_iter().flatten() {
        result.expansions += b.expansions;
        result.evaluations += b.evaluations;
    }
    result.evaluations += evaluations;
    result.nanoseconds = nanos;
    Ok(Some(ImproveReport { iterations, accepted, objective: entry.objective, candidates: reports, chosen }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::Measures;

    fn cand(origin: Origin, improved: bool, max: f64, mean: f64, length: f64) -> CandidateReport {
        CandidateReport { origin, improved, length_weight: 0.0, max_danger: max, mean_danger: mean, length }
    }

    #[test]
    fn no_candidate_above_the_danger_blind_peak_is_chosen_however_low_its_mean() {
        let c = [
            cand(Origin::Searched, true, 0.30, 0.01, 2.0),
            cand(Origin::DangerBlind, false, 0.20, 0.15, 2.0),
            cand(Origin::DangerBlind, true, 0.20, 0.12, 2.0),
        ];
        assert_eq!(choose(&c, Some(0.20), 1.5), Some(2));
        // Without a danger-blind plan there is no bound: the lowest peak wins.
        assert_eq!(choose(&c[..1], None, 1.5), Some(0));
    }

    #[test]
    fn a_path_longer_than_the_bound_times_the_shortest_is_never_chosen() {
        let c = [
            cand(Origin::Searched, true, 0.10, 0.02, 4.0),
            cand(Origin::DangerBlind, false, 0.20, 0.15, 2.0),
        ];
        assert_eq!(choose(&c, Some(0.20), 1.5), Some(1));
        assert_eq!(choose(&c, Some(0.20), 2.0), Some(0));
    }

    #[test]
    fn a_candidate_is_scouted_with_a_share_of_the_budget_never_more_than_all_of_it() {
        assert_eq!(scout_budget(4_000), 2_000);
        assert_eq!(scout_budget(3), 2);
        assert_eq!(scout_budget(1), 1);
        assert_eq!(scout_budget(0), 0);
    }

    #[test]
    fn scores_within_the_tie_are_decided_by_the_mean_danger() {
        // P * M^2 * L: 0.1 * 0.05^2 * 2 = 5.0e-4; 0.105 * 0.049^2 * 2 = 5.04e-4, within 1 %.
        let c = [
            cand(Origin::Searched, true, 0.100, 0.050, 2.0),
            cand(Origin::Straight, true, 0.105, 0.049, 2.0),
            cand(Origin::DangerBlind, true, 0.150, 0.060, 2.0),
        ];
        assert_eq!(choose(&c, Some(0.2), 3.0), Some(1));
        assert!(score(&c[1]) - score(&c[0]) < PEAK_TIE.ln_1p());
    }

    #[test]
    fn a_longer_candidate_wins_only_when_its_lower_danger_pays_for_its_length() {
        // Twice as long: chosen only when P * M^2 is less than half the shorter one's.
        let short = cand(Origin::DangerBlind, true, 0.100, 0.050, 2.0);
        let not_enough = cand(Origin::GoalPosture, true, 0.080, 0.040, 4.0);
        assert_eq!(choose(&[short, not_enough], Some(0.2), 3.0), Some(0));
        let enough = cand(Origin::GoalPosture, true, 0.075, 0.040, 4.0);
        assert_eq!(choose(&[short, enough], Some(0.2), 3.0), Some(1));
        // A shorter path with the same danger always wins; a lower mean can pay for a higher
        // peak at equal length.
        let shorter = cand(Origin::Straight, true, 0.100, 0.050, 1.8);
        assert_eq!(choose(&[short, shorter], Some(0.2), 3.0), Some(1));
        let flatter = cand(Origin::Searched, true, 0.110, 0.040, 2.0);
        assert_eq!(choose(&[short, flatter], Some(0.2), 3.0), Some(1));
        // Zero danger or length stays finite and lowest.
        let zero = cand(Origin::Straight, true, 0.0, 0.0, 0.0);
        assert!(score(&zero).is_finite());
        assert_eq!(choose(&[short, zero], Some(0.2), 3.0), Some(1));
    }

    #[test]
    fn only_choosable_ends_keep_the_goal_posture_out() {
        let c = [
            cand(Origin::DangerBlind, false, 0.20, 0.15, 2.0),
            cand(Origin::Searched, true, 0.10, 0.05, 7.0),
            cand(Origin::PaperStages, true, 0.25, 0.05, 2.0),
            cand(Origin::Straight, true, 0.18, 0.12, 2.2),
        ];
        // The searched route is too long (3.5 x) and the paper-stage one above the danger-blind
        // peak: neither can be chosen, so their low ends do not count.
        let ends = [0.20, 0.05, 0.06, 0.18];
        assert_eq!(choosable(&c, Some(0.20), 3.0), vec![0, 3]);
        let lowest = lowest_choosable_end(&c, &ends, Some(0.20), 3.0);
        assert_eq!(lowest, 0.18);
        assert!(lowers_the_end(0.10, lowest));
        // Within a bound of 4 the searched route is choosable, and its end keeps 0.10 out.
        assert_eq!(lowest_choosable_end(&c, &ends, Some(0.20), 4.0), 0.05);
        assert!(!lowers_the_end(0.10, 0.05));
        assert_eq!(lowest_choosable_end(&[], &[], None, 3.0), f64::INFINITY);
    }

    #[test]
    fn a_goal_posture_enters_only_more_than_the_tie_below_every_end() {
        assert!(lowers_the_end(0.0300, 0.0310));
        // Within the tie (1 %) of the lowest end: no gain at the end worth a route.
        assert!(!lowers_the_end(0.0300, 0.0302));
        assert!(!lowers_the_end(0.0310, 0.0300));
        // No candidate yet (no end): any posture enters.
        assert!(lowers_the_end(0.5, f64::INFINITY));
    }

    /// A point robot in the plane beside a disc obstacle of radius 0.5 at the origin.
    struct Disc;

    impl Landscape for Disc {
        fn dof(&self) -> usize {
            2
        }
        fn limits(&self, _joint: usize) -> (f64, f64) {
            (-3.0, 3.0)
        }
        fn sample(&mut self, q: &[f64]) -> Sample {
            let clearance = (q[0].hypot(q[1]) - 0.5).max(0.0);
            Sample {
                measures: Measures {
                    goal_distance: 1.0,
                    obstacle_distance: clearance,
                    inertia: 1.0,
                    com_distance: 1.0,
                    posture: 0.0,
                },
                collision: clearance <= 0.0,
                level: 0,
                tool: [q[0], q[1], 0.0],
            }
        }
        fn edge_is_free(&mut self, a: &[f64], b: &[f64], ca: f64, cb: f64) -> bool {
            ca + cb > (a[0] - b[0]).hypot(a[1] - b[1])
        }
        fn at_goal(&self, _q: &[f64], _s: &Sample) -> bool {
            false
        }
    }

    #[test]
    fn straight_legs_keep_the_clearance_rule_and_the_stage_switch_as_anchor() {
        let cost = Cost::default();
        let (start, via, end) = ([-1.0, 0.8], [0.0, 0.8], [1.0, 0.8]);
        // The legs pass 0.3 m from the disc: refused where the path kept 0.35 m (within D_Omin)...
        let floor = clearance_floor(0.35, 0.5);
        let kept =
            straight_legs(&mut Disc, &cost, &[&start, &via, &end], &Bounds::clearance(floor), 0.025, 0.1);
        assert!(kept.is_none());
        // ...taken where it kept 0.3 m or less, with the switch as the anchor.
        let floor = clearance_floor(0.25, 0.5);
        let (path, anchor) =
            straight_legs(&mut Disc, &cost, &[&start, &via, &end], &Bounds::clearance(floor), 0.025, 0.1)
                .expect("the legs keep 0.25 m");
        let a = anchor.expect("three corners give an anchor");
        assert_eq!(path[a], via.to_vec());
        assert_eq!((path[0].as_slice(), path[path.len() - 1].as_slice()), (&start[..], &end[..]));
        assert!(path.windows(2).all(|w| crate::planning::segment::span(&w[0], &w[1]) <= 0.1 + 1e-12));
        // Far from every obstacle the floor is D_Omin: a path that kept 2 m needs only 0.5 m.
        assert_eq!(clearance_floor(2.0, 0.5), 0.5);
        // Two corners: no anchor.
        let (_, none) = straight_legs(&mut Disc, &cost, &[&start, &end], &Bounds::clearance(0.0), 0.025, 0.1)
            .expect("free");
        assert_eq!(none, None);
    }
}
