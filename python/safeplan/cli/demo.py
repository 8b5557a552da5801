"""``safeplan demo --out DIR``: the paper's simulations (Sec. 5) and experiment trajectories
(Sec. 6.1), computed afresh on each run from the packaged scene files
(``safeplan/data/scenes/``), with figures, a "Matches the paper?" verdict per result, and
``DIR/index.html``.

The paper gives the weights (Tables 1, 2), the speed factors (Sec. 6.1.1) and the tasks in
words; every scene geometry, start pose and location is ours (the scene files say so).
Failures are data: a plan that does not reach its goal is a row with its status.
"""

from __future__ import annotations

import argparse
import html
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

import safeplan as sp

from .. import atomic, report
from ..atomic import write_text
from ..command import segments_equal
from ..command.describe import describe_step
from ..data import SCENES
from ..scene import SceneFile
from ..task import segments_for
from ..trajectory import SPEEDS as SPEED_FACTORS
from ..trajectory import TrajectoryMetrics
from ..viewer import ViewPlan, segment_excluded, write_viewer
from . import command, out_folder, plain

#: Search budget of every plan [s] (ours: keeps the whole demo under 2 minutes).
MAX_TIME = 5.0
SPEEDS = tuple(SPEED_FACTORS)
SCENE_DIR = SCENES
#: Fig. 10's start (ours, as crates/safeplan/tests/paper_claims.rs): the arm folded back over
#: its base, "the reverse of the required final pose".
REVERSED_START = (0.0, 2.9, -2.7, 0.0, 0.0, 0.0)
#: Stage switch of the planar product run, Fig. 6 (ours; the scene file's 0.3 is the sum's).
PRODUCT_THRESHOLD = 0.05
#: Potential-field settings of the experiments (ours). With the default attractive gain 1.0
#: the field stalls 7 cm short of PP's place point; 2.0 reaches every pick and place point.
#: Ours: the potential field reaches every task point with this attraction; its dense descent is
#: shortcut by the same smoother as the safe paths before timing, as both planners hand path
#: points to the trajectory generator (Sec. 6.1.1).
PF_GAINS = {"attractive_gain": 2.0, "repulsive_gain": 1e-4, "max_step": 0.02, "smooth": True}
#: "Significantly reducing the robot's inertia" (Fig. 9), read as: by more than this (ours).
SIGNIFICANT_INERTIA_DROP = 0.05
#: "The peak speeds ... are the same" (Sec. 6.1.1), read as: within this fraction (ours).
PEAK_TOLERANCE = 0.02
AVERAGE_TOLERANCE = 0.10


@dataclass
class Setup:
    """One run of a scene file: the file, a start and the task segments that are planned."""

    name: str
    sf: SceneFile
    start: np.ndarray
    segments: list[dict]
    planar: bool = False

    @property
    def scene(self) -> sp.Scene:
        return self.sf.scene


@dataclass
class Plan:
    """One planned task: a PlanResult per segment, joined into one path for the figures."""

    key: str
    setup: Setup
    planner: str
    criterion: str
    status: str
    results: list
    trajectories: dict = field(default_factory=dict)
    speeds: dict = field(default_factory=dict)

    @property
    def path(self) -> np.ndarray:
        if not self.results:
            return np.asarray(self.setup.start, float)[None, :]
        return np.vstack([self.results[0].path] + [r.path[1:] for r in self.results[1:]])

    @property
    def metrics(self) -> dict[str, np.ndarray]:
        if not self.results:
            return {}
        first = self.results[0].metrics
        return {
            k: np.concatenate([first[k]] + [r.metrics[k][1:] for r in self.results[1:]])
            for k in first
        }

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    @property
    def seconds(self) -> float:
        return sum(r.seconds for r in self.results)

    @property
    def expansions(self) -> int:
        return sum(r.expansions for r in self.results)

    @property
    def backwards(self) -> dict:
        """The first segment's backwards-search report ({} when it was not asked for)."""
        return (self.results[0].backwards or {}) if self.results else {}


def load_setup(file: str, name: str | None = None, start=None, segments: int | None = None,
               planar: bool = False) -> Setup:  # fmt: skip
    """``examples/scenes/FILE.toml``, from ``start`` (default: the file's), planning its first
    ``segments`` task segments (default: all)."""
    sf = sp.load_scene(SCENE_DIR / f"{file}.toml")
    goals = sf.goals if segments is None else sf.goals[:segments]
    q0 = sf.start if start is None else np.asarray(start, float)
    return Setup(name or file, sf, q0, goals, planar)


def file_planner(sf: SceneFile, settings: sp.PlannerSettings, threshold: float | None = None):
    """The safe planner of the scene file's ``[planner]`` and ``[cost]`` tables (criterion,
    weights, threshold, resolution); the search budget is the demo's."""
    stages = sf.stages if threshold is None else sf.stages.replace(threshold=threshold)
    return sp.SafePlanner(
        None, stages, settings.replace(resolution=sf.settings.resolution), sf.cost
    )


# ----- planning ----------------------------------------------------------------------------------


def _settings() -> sp.PlannerSettings:
    # The paper's algorithm as published (no improvement, no self-collision,
    # ``PlannerSettings.paper``): the demo reproduces its figures.
    return sp.PlannerSettings.paper(max_time=MAX_TIME)


def _goal(g: dict):
    return g["position"] if "position" in g else {"configuration": list(g["configuration"])}


def _target(setup: Setup, g: dict):
    names = [h.name for h in setup.scene.humans]
    return [(names[i], region) for i, region in g["excluded"]] or None


def run_plan(key: str, setup: Setup, planner, criterion: str, **kw) -> Plan:
    """Plans every segment of ``setup`` in turn, each from where the previous ended; the
    plan's status is the first unsolved segment's (or "solved")."""
    q, results, status = np.asarray(setup.start, float), [], "solved"
    for g in setup.segments:
        try:
            res = planner.plan(
                setup.scene, q, _goal(g), interactive=g["interactive"], target=_target(setup, g),
                **kw,
            )  # fmt: skip
        except sp.SafeplanError as err:
            status = f"error: {err}"
            break
        results.append(res)
        if not res.solved and status == "solved":
            status = res.status
        q = res.path[-1]
    return Plan(key, setup, planner.name, criterion, status, results)


def simulation_plans(progress) -> list[Plan]:
    """Sec. 5 on the hand-over segment of each scene: planar sum vs product (Table 1, Figs.
    5-7), PUMA safe vs best-first (Table 2, Figs. 8-9), and from the reversed start the
    backwards search against forward search only (Fig. 10)."""
    planar = load_setup("planar_handover", segments=1, planar=True)
    puma = load_setup("puma_person", "puma_handover", segments=1)
    reverse = load_setup("puma_person", "puma_reversed", start=REVERSED_START, segments=1)
    s = _settings()
    # Figs. 5, 6 and 8 are "the basic algorithm (i.e., without the backwards search)".
    basic = {"backwards": False}
    jobs = [
        ("planar_sum", planar, file_planner(planar.sf, s), basic),
        ("planar_product", planar, _product(planar.sf, s), basic),
        ("puma_safe", puma, file_planner(puma.sf, s), basic),
        ("puma_best_first", puma, sp.BestFirstPlanner(settings=s), {}),
        ("puma_backwards", reverse, file_planner(reverse.sf, s), {"backwards": True}),
        ("puma_forward_only", reverse, file_planner(reverse.sf, s), basic),
    ]
    plans = []
    for key, setup, planner, kw in jobs:
        progress.set_description(key)
        criterion = planner.cost.criterion if planner.name == "safe" else "none"
        plans.append(run_plan(key, setup, planner, criterion, **kw))
        progress.update()
    return plans


def _product(sf: SceneFile, settings: sp.PlannerSettings) -> sp.SafePlanner:
    p = file_planner(sf, settings, PRODUCT_THRESHOLD)
    return sp.SafePlanner("product", p.stages, p.settings)


def experiment_plans(progress) -> list[Plan]:
    """Sec. 6.1: PP and RR (home, the task's points, home), each with the potential-field and
    the safe planner."""
    plans = []
    for task in ("PP", "RR"):
        setup = load_setup(f"crs_{task.lower()}", f"crs_{task}")
        for key, planner, criterion in (
            ("PF", sp.PotentialFieldPlanner(settings=_settings(), **PF_GAINS), "none"),
            ("S", file_planner(setup.sf, _settings()), setup.sf.cost.criterion),
        ):
            progress.set_description(f"{task}-{key}")
            plans.append(run_plan(f"{task}-{key}", setup, planner, criterion))
            progress.update()
    return plans


# ----- the command interpreter (Sec. 2, Fig. 1) ------------------------------------------------

#: The Sec. 6 PP task as a person would say it, after the paper's "pick up the red cup"
#: (Sec. 2); crs_pp.toml names the cup and the table it is put on.
PP_COMMAND = "Please pick up the red cup, put it on the table and then go home."
COMMAND_COLUMNS = ("segment", "in words", "goal", "interactive", "action", "scene file's goal")


def _goal_text(goal) -> str:
    if isinstance(goal, dict):
        return "q = [" + ", ".join(f"{v:.3f}" for v in goal["configuration"]) + "] rad"
    return "[" + ", ".join(f"{v:.3f}" for v in np.asarray(goal, float)) + "] m"


def command_section(by: dict[str, Plan]) -> tuple[dict, list[dict]]:
    """PP_COMMAND interpreted in crs_pp.toml: its segments beside the file's, and whether
    they are the same. The same segments are the same plans: the PP-S plan above is this
    command's (nothing is planned again); different ones are planned as PP-S was."""
    sf = by["PP-S"].setup.sf
    task = sp.interpret(sf, PP_COMMAND)
    theirs = segments_for(sf)
    same = segments_equal(task.segments, theirs)
    rows = [
        {"segment": step.segment.name, "in words": describe_step(step, before),
         "goal": _goal_text(step.segment.goal), "interactive": step.segment.interactive,
         "action": step.segment.action,
         "scene file's goal": _goal_text(theirs[k].goal) if k < len(theirs) else "-"}
        for k, (step, before) in enumerate(zip(task.steps, (None, *task.steps), strict=False))
    ]  # fmt: skip
    if same:
        status = by["PP-S"].status
        run = (
            f"the same {len(theirs)} segments as crs_pp.toml's task: the PP-S plan is its "
            f"plan ({status})"
        )
    else:
        plan = sp.plan_task(file_planner(sf, _settings()), sf.scene, sf.start, task.segments)
        status = "solved" if plan.solved else "not solved"
        run = f"segments differ from crs_pp.toml's; planned afresh: {status}"
    claim = _claim("the command interpreter turns the command into target locations and "
                   "grip or release actions at the segment end points (Sec. 2, Fig. 1)",
                   run, same)  # fmt: skip
    doc = {"command": PP_COMMAND, "task": task.describe(), "same_as_file": same,
           "status": status, "segments": rows}  # fmt: skip
    return doc, [claim]


# ----- trajectories (Sec. 6.1.1) -----------------------------------------------------------------


def time_plan(plan: Plan, k: float) -> tuple[list[sp.Trajectory], TrajectoryMetrics]:
    """One rest-to-rest trajectory per segment at speed factor ``k`` (the robot stops at
    every grip and release point, Sec. 1.2), and their tool speed on one time axis."""
    robot = plan.setup.scene.robot
    trajs = [sp.Trajectory.from_path(r.path, robot, speed=k) for r in plan.results]
    ts, vs, offset = [], [], 0.0
    for traj in trajs:
        m = traj.metrics(robot)
        ts.append(m.t + offset)
        vs.append(m.tool_speed)
        offset += traj.duration
    t, v = (np.concatenate(a) if a else np.zeros(1) for a in (ts, vs))
    return trajs, TrajectoryMetrics(t=t, tool_speed=v, duration=offset)


def export_trajectories(plan: Plan, speed: str, out: Path) -> None:
    """trajectories/KEY_SPEED/segmentN_ACTION.{csv,json}: samples and JointTrajectory JSON."""
    folder = out / "trajectories" / f"{plan.key}_{speed}"
    folder.mkdir(parents=True, exist_ok=True)
    # A plan that failed part-way has fewer trajectories than segments.
    segments = zip(plan.trajectories[speed], plan.setup.segments, strict=False)
    for i, (traj, g) in enumerate(segments):
        stem = f"segment{i}_{g['action']}"
        traj.to_csv(folder / f"{stem}.csv")
        traj.to_joint_trajectory(folder / f"{stem}.json", fmt="json")


def _speed_row(task: str, speed: str, k: tuple[float, float], pf, s) -> dict:
    cmp = sp.compare_speeds(pf, s, tolerance=AVERAGE_TOLERANCE)
    peak_diff = abs(cmp.peak_a - cmp.peak_b) / max(cmp.peak_a, cmp.peak_b, 1e-12)
    return {
        "task": task, "speed": speed, "k PF": k[0], "k S": k[1],
        "PF duration [s]": pf.duration, "S duration [s]": s.duration,
        "PF peak [m/s]": cmp.peak_a, "S peak [m/s]": cmp.peak_b,
        "peak difference": peak_diff,
        "PF mean [m/s]": cmp.mean_a, "S mean [m/s]": cmp.mean_b,
        "mean difference": cmp.relative_difference,
        "within 10%": "yes" if cmp.within else "no",
    }  # fmt: skip


def time_trajectories(plans: list[Plan], out: Path) -> tuple[list[dict], list[dict]]:
    """Times each experiment plan at the paper's three k (Sec. 6.1.1) and exports it; then
    compares PF and S per task and speed: at the paper's k, and (ours) with the faster plan
    slowed so that both have the same peak tool speed."""
    for plan in plans:
        for speed in SPEEDS:
            plan.trajectories[speed], plan.speeds[speed] = time_plan(plan, SPEED_FACTORS[speed])
            export_trajectories(plan, speed, out)
    paper, equal = [], []
    for task in ("PP", "RR"):
        pf, s = (next(p for p in plans if p.key == f"{task}-{k}") for k in ("PF", "S"))
        for speed in SPEEDS:
            k = SPEED_FACTORS[speed]
            a, b = pf.speeds[speed], s.speeds[speed]
            paper.append(_speed_row(task, speed, (k, k), a, b))
            ka, kb = _equal_peak_factors(k, a.peak_speed, b.peak_speed)
            a2 = a if ka == k else time_plan(pf, ka)[1]
            b2 = b if kb == k else time_plan(s, kb)[1]
            equal.append(_speed_row(task, speed, (ka, kb), a2, b2))
    return paper, equal


def _equal_peak_factors(k: float, peak_a: float, peak_b: float) -> tuple[float, float]:
    """eq. 14 scales speed by k: the plan with the higher peak gets k * (lower / higher)."""
    if peak_a <= 0 or peak_b <= 0:
        return k, k
    return (k * min(1.0, peak_b / peak_a), k * min(1.0, peak_a / peak_b))


# ----- does the run match the paper? -------------------------------------------------------------


def _claim(paper: str, run: str, ok: bool | None) -> dict:
    verdict = "n/a" if ok is None else ("yes" if ok else "no")
    return {"the paper says": paper, "this run": run, "matches?": verdict}


def _tail(v: np.ndarray, frac: float = 1 / 3) -> np.ndarray:
    return v[int(len(v) * (1 - frac)) :] if len(v) else v


def _on_fraction(v: np.ndarray, n: int = 101) -> np.ndarray:
    """v resampled at n evenly spaced fractions of its path (paths differ in length)."""
    return np.interp(np.linspace(0, 1, n), np.linspace(0, 1, len(v)), v)


def _unsolved(*plans: Plan) -> list[dict]:
    bad = [f"{p.key}: {p.status}" for p in plans if p.status != "solved"]
    return [_claim("(every plan reaches its goal)", "; ".join(bad), False)] if bad else []


def fig7_claims(by: dict[str, Plan]) -> list[dict]:
    """Sec. 5: "near the point of interaction, the sum based criterion results in a higher
    inertia" (Fig. 7)."""
    s, p = by["planar_sum"].metrics, by["planar_product"].metrics
    if not s or not p:
        return _unsolved(by["planar_sum"], by["planar_product"])
    end_s, end_p = s["inertia"][-1], p["inertia"][-1]
    tail_s, tail_p = _tail(s["inertia"]).mean(), _tail(p["inertia"]).mean()
    return _unsolved(by["planar_sum"], by["planar_product"]) + [
        _claim("near the point of interaction, the sum-based criterion results in a higher "
               "inertia (Fig. 7)",
               f"inertia at the hand: sum {end_s:.3f}, product {end_p:.3f} kg m²",
               bool(end_s > end_p)),
        _claim("(the same, over the last third of each path)",
               f"mean inertia: sum {tail_s:.3f}, product {tail_p:.3f} kg m²",
               bool(tail_s > tail_p)),
    ]  # fmt: skip


def fig9_claims(by: dict[str, Plan]) -> list[dict]:
    """Sec. 5: the danger criterion "pushes the CoM of the robot away from the person along
    the majority of the path, as well as significantly reducing the robot's inertia"."""
    safe, plain = by["puma_safe"], by["puma_best_first"]
    if not safe.metrics or not plain.metrics:
        return _unsolved(safe, plain)
    a, b = safe.metrics, plain.metrics
    farther = float(np.mean(_on_fraction(a["com_distance"]) > _on_fraction(b["com_distance"])))
    ia, ib = a["inertia"].mean(), b["inertia"].mean()
    drop = 1 - ia / ib
    return _unsolved(safe, plain) + [
        _claim("the danger criterion pushes the robot's CoM away from the person along the "
               "majority of the path (Fig. 9)",
               f"safe D_CM larger on {farther:.0%} of the path; mean D_CM "
               f"{a['com_distance'].mean():.3f} vs {b['com_distance'].mean():.3f} m",
               farther > 0.5),
        _claim("... as well as significantly reducing the robot's inertia (ours: by > "
               f"{SIGNIFICANT_INERTIA_DROP:.0%})",
               f"mean inertia {ia:.3f} vs {ib:.3f} kg m² ({drop:.1%} lower)",
               bool(drop > SIGNIFICANT_INERTIA_DROP)),
    ]  # fmt: skip


def fig10_claims(by: dict[str, Plan]) -> list[dict]:
    """Sec. 4-5: backwards search for a goal among obstacles; fewer expansions; posture
    corrected while the danger is low."""
    back, fwd = by["puma_backwards"], by["puma_forward_only"]
    report_ = back.backwards
    rows = _unsolved(back, fwd)
    rows.append(_claim(
        "the backwards search is only performed when the goal location is within the "
        "influence distance of obstacles",
        f"used: {bool(report_.get('used'))} ({report_.get('reason', 'no report')})",
        bool(report_.get("used")),
    ))  # fmt: skip
    rows.append(_claim(
        "the backwards search improves the search time: the basic planner must find the "
        "entrance into an obstacle region",
        f"{back.expansions} expansions ({back.seconds * 1e3:.0f} ms) with it, "
        f"{fwd.expansions} ({fwd.seconds * 1e3:.0f} ms, {fwd.status}) forward only",
        bool(back.solved and back.expansions < fwd.expansions),
    ))  # fmt: skip
    m = back.metrics
    if m and "posture" in m and report_.get("used"):
        zero = np.flatnonzero(m["posture"] == 0)
        peak = int(np.argmax(m["danger"]))
        first = int(zero[0]) if len(zero) else None
        rows.append(_claim(
            "posture correction is performed during low danger sections of the path",
            f"posture potential zero from waypoint {first}; danger peaks at waypoint {peak} "
            f"of {len(m['danger']) - 1}",
            first is not None and first <= peak,
        ))  # fmt: skip
    return rows


def experiment_claims(by: dict[str, Plan]) -> list[dict]:
    """Sec. 6.1: both planners do both tasks, the robot stops in front of the person, and
    (the point of the safe planner) the safe paths are less dangerous."""
    rows = []
    for task in ("PP", "RR"):
        pf, s = by[f"{task}-PF"], by[f"{task}-S"]
        done = {p.key: sum(r.solved for r in p.results) for p in (pf, s)}
        n = len(s.setup.segments)
        rows.append(_claim(
            f"{task}: both planners reach every point of the task and return home",
            ", ".join(f"{k}: {v}/{n} segments solved ({by[k].status})" for k, v in done.items()),
            all(v == n for v in done.values()),
        ))  # fmt: skip
        if pf.metrics and s.metrics:
            dp, ds = pf.metrics["danger"], s.metrics["danger"]
            rows.append(_claim(
                f"{task}: the safe plan is less dangerous than the potential field's (the "
                "premise of Sec. 6; the paper gives no number): mean danger",
                f"S {ds.mean():.4f} vs PF {dp.mean():.4f} ({1 - ds.mean() / dp.mean():.0%} "
                "lower)",
                bool(ds.mean() < dp.mean()),
            ))  # fmt: skip
            rows.append(_claim(
                f"{task}: (the same) peak danger",
                f"S {ds.max():.4f} at waypoint {int(np.argmax(ds))} vs PF {dp.max():.4f} at "
                f"waypoint {int(np.argmax(dp))}",
                bool(ds.max() <= dp.max()),
            ))  # fmt: skip
    return rows


def trajectory_claims(paper: list[dict], equal: list[dict], plans: list[Plan]) -> list[dict]:
    """Sec. 6.1.1: stops in front of the person; same peak speeds; averages within 10%."""
    stops = [
        max(float(tr.metrics().tool_speed[-1]) for tr in p.trajectories["fast"])
        for p in plans
        if p.trajectories.get("fast")
    ]
    peak_ok = [r["peak difference"] <= PEAK_TOLERANCE for r in paper]
    mean_ok = [r["within 10%"] == "yes" for r in paper]
    eq_ok = [r["within 10%"] == "yes" for r in equal]
    worst = max((r["peak difference"] for r in paper), default=float("nan"))
    return [
        _claim("for both tasks and both planners, the robot comes to a stop in front of the "
               "person",
               f"one rest-to-rest trajectory per segment; largest tool speed at a segment's "
               f"end {max(stops, default=0.0):.1e} m/s",
               bool(stops) and max(stops) < 1e-6),
        _claim(f"the peak speeds along the path for both planners are the same (ours: within "
               f"{PEAK_TOLERANCE:.0%}), at the paper's k",
               f"{sum(peak_ok)}/{len(peak_ok)} task-speed pairs; largest difference "
               f"{worst:.1%}",
               all(peak_ok)),
        _claim("the average speed along the path is within 10% for the two planners, at the "
               "paper's k",
               f"{sum(mean_ok)}/{len(mean_ok)} task-speed pairs: "
               + ", ".join(f"{r['task']} {r['speed']} {r['mean difference']:.1%}"
                           for r in paper),
               all(mean_ok)),
        _claim("(ours, why) a path is timed corner to corner, blending within the tolerance: "
               "many corners, lower speeds",
               "corners of the joint paths: " + ", ".join(
                   f"{p.key} {sum(len(tr.corners) for tr in p.trajectories['fast'])}"
                   for p in plans),
               None),
        _claim("(ours) the same, with k chosen per plan so that the peak speeds are equal",
               f"{sum(eq_ok)}/{len(eq_ok)} task-speed pairs: "
               + ", ".join(f"{r['task']} {r['speed']} {r['mean difference']:.1%}"
                           for r in equal),
               all(eq_ok)),
    ]  # fmt: skip


# ----- figures and page --------------------------------------------------------------------------


def plan_row(plan: Plan) -> dict:
    m = plan.metrics
    least = lambda k: float(np.min(m[k])) if k in m and len(m[k]) else float("nan")  # noqa: E731
    row = {
        "plan": plan.key,
        "scene": f"{plan.setup.sf.path.name}",
        "robot": plan.setup.scene.robot.name,
        "planner": plan.planner,
        "criterion": plan.criterion,
        "status": plan.status,
        "segments": len(plan.results),
        "waypoints": len(plan.path),
        "path length [rad]": float(np.abs(np.diff(plan.path, axis=0)).sum()),
        "max danger": float(np.max(m["danger"])) if m else float("nan"),
        "mean danger": float(np.mean(m["danger"])) if m else float("nan"),
        "mean inertia [kg m²]": float(np.mean(m["inertia"])) if m else float("nan"),
        "mean D_CM [m]": float(np.mean(m["com_distance"])) if m else float("nan"),
        "min obstacle distance [m]": least("obstacle_distance"),
        "planning [ms]": plan.seconds * 1e3,
        "expansions": plan.expansions,
        "backwards search": _backwards_label(plan),
    }
    return row


def _backwards_label(plan: Plan) -> str:
    b = plan.backwards
    if not b:
        return "—"
    return "used" if b.get("used") else "not used"


def viewers(plans: list[Plan], out: Path) -> dict[str, str]:
    """A 3-D viewer page per plan (``view/KEY.html``, ``safeplan.viewer``): one slider per
    segment, timed at k = 0.5, with its danger and clearance; returns the pages by key."""
    pages = {}
    for plan in plans:
        views = [
            ViewPlan(f"{plan.key} segment {k}", r.path, r.status,
                     segment_excluded(plan.setup.sf, k))
            for k, r in enumerate(plan.results)
        ]  # fmt: skip
        if not views:
            views = [ViewPlan(plan.key, plan.path, plan.status)]
        name = f"view/{plan.key}.html"
        write_viewer(plan.setup.scene, views, out / name, title=f"{plan.key}: {plan.planner}")
        pages[plan.key] = name
    return pages


def figures(plans: list[Plan], out: Path, progress, quick: bool = False) -> dict[str, list[str]]:
    """A viewer page, a frame sequence and a GIF per plan (the last two not when ``quick``),
    then the comparison plots; returns names by key."""
    figs: dict[str, list[str]] = {k: [v] for k, v in viewers(plans, out).items()}
    by = {p.key: p for p in plans}
    for plan in [] if quick else plans:
        progress.set_description(f"figures {plan.key}")
        title = f"{plan.key}: {plan.planner} ({plan.criterion}), {plan.status}"
        seq, gif = f"{plan.key}_frames.png", f"{plan.key}.gif"
        report.frame_sequence(
            out / seq, plan.setup.scene, plan.path, title, plan.setup.planar, _stops(plan)
        )
        report.animation(out / gif, plan.setup.scene, plan.path, plan.key, plan.setup.planar)
        figs[plan.key] += [seq, gif]
        progress.update()
    for name, title, keys in COMPARISONS:
        ps = [by[k] for k in keys if by[k].metrics]
        report.factor_plot(out / name, [(p.key, p.metrics) for p in ps], title)
        dname = name.replace("factors", "danger")
        report.danger_plot(out / dname, [(p.key, p.metrics["danger"]) for p in ps], title)
        figs[name] = [name, dname]
    for task in ("PP", "RR"):
        series = [
            (f"{p.key} {s}", p.speeds[s].t, p.speeds[s].tool_speed)
            for p in (by[f"{task}-PF"], by[f"{task}-S"])
            for s in SPEEDS
        ]
        name = f"{task.lower()}_speeds.png"
        report.speed_plot(out / name, series, f"{task}: end-effector speed (stops at each point)")
        figs[name] = [name]
    return figs


def _stops(plan: Plan) -> list[tuple[int, str]] | None:
    """Where each segment of a multi-segment task ends in the joined path, and its action."""
    if len(plan.results) < 2:
        return None
    ends = np.cumsum([len(r.path) - 1 for r in plan.results])
    return [(int(e), g["action"]) for e, g in zip(ends, plan.setup.segments, strict=False)]


#: Comparison plots: (file, title, plans).
COMPARISONS = (
    ("fig7_planar_factors.png", "Fig. 7: sum vs product", ("planar_sum", "planar_product")),
    ("fig9_puma_factors.png", "Fig. 9: safe vs best-first", ("puma_safe", "puma_best_first")),
    ("fig10_puma_factors.png", "Fig. 10: backwards + forwards vs forwards only",
     ("puma_backwards", "puma_forward_only")),
    ("pp_factors.png", "PP: potential field vs safe", ("PP-PF", "PP-S")),
    ("rr_factors.png", "RR: potential field vs safe", ("RR-PF", "RR-S")),
)  # fmt: skip


def parameters() -> list[dict]:
    """Parameters shown on the page: (name, value, source)."""
    cost = sp.CostSettings()
    t1, t2 = sp.Stages.table1(), sp.Stages.table2()
    rows = [
        ("planar weights stage 1 / 2 (W_G, W_O, W_D)", f"{t1.stage1} / {t1.stage2}",
         "paper, Table 1 (planar_handover.toml)"),
        ("PUMA/CRS weights stage 1 / 2", f"{t2.stage1} / {t2.stage2}",
         "paper, Table 2 (puma_person.toml, crs_*.toml)"),
        ("stage switch threshold: sum / product", f"0.3 / {PRODUCT_THRESHOLD}",
         "ours (scene files)"),
        ("K (sum criterion)", 1.0, "paper, Sec. 5"),
        ("K (product criterion)", sp.CostSettings(criterion="product").effective_danger_scale,
         "ours (eq. 11)"),
        ("D_min, D_max [m]", f"{cost.min_distance}, {cost.max_distance}", "ours (eqs. 3, 6, 7)"),
        ("D_Omin [m]", cost.influence_distance, "ours (eq. 10)"),
        ("W_i, W_d (sum)", f"{cost.inertia_weight}, {cost.distance_weight}", "ours (eq. 4)"),
        ("grid resolution [rad]", sp.PlannerSettings().resolution, "paper, Sec. 2.1"),
        ("search budget [s]", MAX_TIME, "ours"),
        ("potential field: gains, step [rad]", ", ".join(f"{k} {v}" for k, v in PF_GAINS.items()),
         "ours"),
        ("Fig. 10 start [rad]", str(REVERSED_START), "ours"),
        ("speed factors k slow / medium / fast",
         " / ".join(str(SPEED_FACTORS[s]) for s in SPEEDS), "paper, Sec. 6.1.1 (eq. 14)"),
        ("average-speed tolerance", f"{AVERAGE_TOLERANCE:.0%}", "paper, Sec. 6.1.1"),
        ("peak-speed tolerance; significant inertia drop",
         f"{PEAK_TOLERANCE:.0%}; {SIGNIFICANT_INERTIA_DROP:.0%}", "ours"),
        ("scenes, start poses, pick and place locations", "examples/scenes/*.toml", "ours"),
    ]  # fmt: skip
    return [{"parameter": n, "value": v, "source": src} for n, v, src in rows]


PLAN_COLUMNS = (
    "plan", "scene", "planner", "criterion", "status", "segments", "waypoints",
    "path length [rad]", "max danger", "mean danger", "mean inertia [kg m²]", "mean D_CM [m]",
    "min obstacle distance [m]", "planning [ms]", "expansions", "backwards search",
)  # fmt: skip
SPEED_COLUMNS = (
    "task", "speed", "k PF", "k S", "PF duration [s]", "S duration [s]", "PF peak [m/s]",
    "S peak [m/s]", "peak difference", "PF mean [m/s]", "S mean [m/s]", "mean difference",
    "within 10%",
)  # fmt: skip
CLAIM_COLUMNS = ("the paper says", "this run", "matches?")


def _result(title: str, rows: list[dict], keys, figs, claims: list[dict], table_id: str):
    """One section: the plans' rows, their figures, and whether the run matches the paper."""
    imgs = [f for k in keys for f in figs.get(k, [])]
    body = (
        report.table(rows, PLAN_COLUMNS, table_id)
        + "".join(report.viewer(f) if f.endswith(".html") else report.image(f, f) for f in imgs)
        + "<h3>Matches the paper?</h3>"
        + report.table(claims, CLAIM_COLUMNS, f"{table_id}-matches")
    )
    return title, body


def write_page(out: Path, plans, speed_rows, figs, seconds: float) -> Path:
    paper_rows, equal_rows = speed_rows
    by = {p.key: p for p in plans}
    rows = {p.key: plan_row(p) for p in plans}
    pick = lambda *ks: [rows[k] for k in ks]  # noqa: E731
    exp_keys = ("PP-PF", "PP-S", "RR-PF", "RR-S")
    claims = {
        "fig7": fig7_claims(by), "fig9": fig9_claims(by), "fig10": fig10_claims(by),
        "exp": experiment_claims(by),
        "traj": trajectory_claims(paper_rows, equal_rows, [by[k] for k in exp_keys]),
    }  # fmt: skip
    spoken, claims["command"] = command_section(by)
    sections = [
        _result("Sec. 5, Figs. 5-7: planar arm, sum vs product danger criterion",
                pick("planar_sum", "planar_product"),
                ("planar_sum", "planar_product", "fig7_planar_factors.png"), figs,
                claims["fig7"], "fig7"),
        _result("Sec. 5, Figs. 8-9: PUMA560, safe planner vs best-first without danger",
                pick("puma_safe", "puma_best_first"),
                ("puma_safe", "puma_best_first", "fig9_puma_factors.png"), figs,
                claims["fig9"], "fig9"),
        _result("Sec. 5, Fig. 10: PUMA560 from a reversed start, backwards search",
                pick("puma_backwards", "puma_forward_only"),
                ("puma_backwards", "puma_forward_only", "fig10_puma_factors.png"), figs,
                claims["fig10"], "fig10"),
        _result("Sec. 6.1: experiment paths, potential field (PF) vs safe (S)", pick(*exp_keys),
                (*exp_keys, "pp_factors.png", "rr_factors.png"), figs, claims["exp"],
                "experiments"),
        ("Sec. 6.1.1: trajectories (CSV and JointTrajectory JSON per segment in "
         "trajectories/)",
         "<p>At the paper's speed factors k:</p>"
         + report.table(paper_rows, SPEED_COLUMNS, "speeds")
         + "<p>Ours, not the paper's: k chosen per plan so that both plans have the same "
           "peak tool speed (the faster plan is slowed):</p>"
         + report.table(equal_rows, SPEED_COLUMNS, "speeds-equal-peaks")
         + "".join(report.image(f, f) for k in ("pp_speeds.png", "rr_speeds.png")
                   for f in figs[k])
         + "<h3>Matches the paper?</h3>"
         + report.table(claims["traj"], CLAIM_COLUMNS, "trajectories-matches")),
        iso_section(by, out),
        ("Sec. 2, Fig. 1: the PP task as a command",
         f"<p>Command: <q>{html.escape(PP_COMMAND)}</q> in crs_pp.toml (safeplan do), "
         "interpreted without planning:</p>"
         + report.table(spoken["segments"], COMMAND_COLUMNS, "command")
         + "<h3>Matches the paper?</h3>"
         + report.table(claims["command"], CLAIM_COLUMNS, "command-matches")),
        ("Parameters", report.table(parameters(), ("parameter", "value", "source"), "parameters")),
        ("Run", f"<p>computed in {seconds:.1f} s by safeplan {sp.__version__}; nothing is "
         "precomputed. Robots are drawn as the planner sees them: the balls of its finest "
         "level; each plan's 3-D viewer (view/) plays it timed at k = 0.5.</p>"),
    ]  # fmt: skip
    summary = {"plans": list(rows.values()), "speeds": paper_rows,
               "speeds_equal_peaks": equal_rows, "command": spoken, "matches": claims}  # fmt: skip
    atomic.write_json(out / "summary.json", summary)
    return write_text(out / "index.html", report.page("safeplan demo", sections))


# ----- ISO/TS 15066 (issue 14): harm-aware timing and the quasi-static ISO criterion ------------

ISO_PLANS = ("puma_safe", "PP-S", "RR-S")
ISO_COLUMNS = (
    "plan", "k", "speed limit", "duration [s]", "peak tool speed [m/s]",
    "min ISO margin [m/s]", "binding region", "at [s]", "link", "timing [s]",
)  # fmt: skip
ISO_CRITERION_COLUMNS = (
    "plan", "criterion", "waypoints", "max DC_ISO", "mean DC_ISO", "max criterion",
    "correlation", "region of max DC_ISO", "DC_ISO [us/config]",
)  # fmt: skip


def _iso_rows(plan: Plan) -> list[dict]:
    """The plan timed per segment at each k, with and without speed_limit="iso_ts_15066":
    duration, peak tool speed and the smallest ISO margin over regions and segments."""
    scene, robot, rows = plan.setup.scene, plan.setup.scene.robot, []
    for k in SPEED_FACTORS.values():
        for limit in (None, "iso_ts_15066"):
            started, dur, peak, worst, t0 = time.perf_counter(), 0.0, 0.0, None, 0.0
            for r in plan.results:
                traj = sp.Trajectory.from_path(r.path, robot, speed=k, speed_limit=limit,
                                               scene=scene)  # fmt: skip
                m = traj.metrics(robot, scene=scene)
                row = m.iso_table()[0]
                if worst is None or row["margin"] < worst["margin"]:
                    worst = {**row, "t": row["t"] + t0}
                dur, peak, t0 = dur + traj.duration, max(peak, m.peak_speed), t0 + traj.duration
            rows.append({
                "plan": plan.key, "k": k, "speed limit": limit or "joint limits only",
                "duration [s]": dur, "peak tool speed [m/s]": peak,
                "min ISO margin [m/s]": worst["margin"], "binding region": worst["region"],
                "at [s]": worst["t"], "link": robot.link_names[worst["link"]],
                "timing [s]": time.perf_counter() - started,
            })  # fmt: skip
    return rows


def _iso_criterion_row(plan: Plan) -> dict:
    """DC_ISO (safeplan.iso.criterion) along the plan's waypoints beside the plan's own
    criterion, their Pearson correlation, and DC_ISO's cost per configuration."""
    from ..iso import iso_danger

    path, danger = plan.path, plan.metrics["danger"]
    started = time.perf_counter()
    d = iso_danger(plan.setup.scene, path)
    cost = (time.perf_counter() - started) / len(path) * 1e6
    corr = float(np.corrcoef(d.value, danger)[0, 1]) if np.std(d.value) * np.std(danger) else np.nan
    return {
        "plan": plan.key, "criterion": plan.criterion, "waypoints": len(path),
        "max DC_ISO": float(d.value.max()), "mean DC_ISO": float(d.value.mean()),
        "max criterion": float(np.max(danger)), "correlation": corr,
        "region of max DC_ISO": d.region[int(np.argmax(d.value))], "DC_ISO [us/config]": cost,
    }  # fmt: skip


def iso_section(by: dict[str, Plan], out: Path) -> tuple[str, str]:
    """Ours (issue 14): the hand-over and the CRS tasks timed with and without the ISO/TS
    15066 speed limit, and the quasi-static ISO criterion along the safe plans; also iso.json."""
    plans = [by[k] for k in ISO_PLANS if k in by and by[k].results]
    timing = [row for p in plans for row in _iso_rows(p)]
    criterion = [_iso_criterion_row(p) for p in plans if "danger" in p.metrics]
    atomic.write_json(out / "iso.json", {"timing": timing, "criterion": criterion})
    body = (
        "<p>Ours, not the paper's. Each safe plan timed per segment at the paper's k with the "
        'joint limits only, and with <code>speed_limit="iso_ts_15066"</code>: every robot '
        "point's approach speed toward every body region at most its permissible speed "
        "v_max = F_T / sqrt(mu k) (ISO/TS 15066 A.3.3, m_R the effective mass at the nearest "
        "point; the skull and face held to their quasi-static force). The margin is v_max "
        "less the approach speed; the binding region is where it is smallest.</p>"
        + report.table(timing, ISO_COLUMNS, "iso-timing")
        + "<p>The quasi-static ISO criterion DC_ISO (energy ratio at 0.25 m/s times a "
        "distance factor, max over regions; safeplan.iso.criterion) along the same plans' "
        "waypoints, beside the plan's own danger criterion, and their correlation:</p>"
        + report.table(criterion, ISO_CRITERION_COLUMNS, "iso-criterion")
    )
    return "ISO/TS 15066: harm-aware timing and the quasi-static criterion (ours)", body


#: What ``demo`` writes into its folder (a rerun may replace a folder holding only these).
OUTPUTS = ("index.html", "summary.json", "iso.json", "*.png", "*.gif", "paths", "trajectories",
           "view")  # fmt: skip


@command("demo")
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="safeplan demo", description=plain(__doc__))
    parser.add_argument(
        "--out",
        default="demo",
        type=out_folder,
        metavar="DIR",
        help="output folder, written whole (default: demo)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="every plan, table and verdict, but no animations or frame sequences",
    )
    args = parser.parse_args(argv)
    started = time.perf_counter()
    with (
        atomic.folder(args.out, owns=OUTPUTS) as out,
        tqdm(total=(1 if args.quick else 2) * 10 + 1, unit="step") as progress,
    ):
        plans = simulation_plans(progress) + experiment_plans(progress)
        for p in plans:
            write_text(out / "paths" / f"{p.key}.csv", _path_csv(p))
        progress.set_description("trajectories")
        speed_rows = time_trajectories([p for p in plans if p.key[:2] in ("PP", "RR")], out)
        progress.update()
        figs = figures(plans, out, progress, args.quick)
        page = write_page(out, plans, speed_rows, figs, time.perf_counter() - started)
    print(f"wrote {Path(args.out) / page.name} in {time.perf_counter() - started:.1f} s")
    return 0


def _path_csv(plan: Plan) -> str:
    path, metrics = plan.path, plan.metrics
    cols = [f"q{i + 1}" for i in range(path.shape[1])]
    scalar = [k for k, v in metrics.items() if np.ndim(v) == 1]
    lines = [",".join(cols + scalar)]
    for i, q in enumerate(path):
        vals = [*q, *(metrics[k][i] for k in scalar)] if i < len(metrics.get("danger", [])) else q
        lines.append(",".join(f"{v:.9g}" for v in vals))
    return "\n".join(lines) + "\n"
