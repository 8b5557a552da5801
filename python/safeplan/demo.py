"""``safeplan demo --out DIR``: the paper's simulations (Sec. 5) and experiment trajectories
(Sec. 6.1), computed afresh on each run, with figures and ``DIR/index.html``.

The paper gives the weights (Tables 1, 2), the speed factors (Sec. 6.1.1) and the tasks in
words; every scene geometry, start pose and location below is ours and is marked so.
Failures are data: a plan that does not reach its goal is a row with its status.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

import safeplan as sp

from . import report

#: Search budget of every plan [s] (ours: keeps the whole demo under 2 minutes).
MAX_TIME = 5.0
SPEEDS = ("slow", "medium", "fast")
SCENE_DIR = Path(__file__).resolve().parents[2] / "examples" / "scenes"


@dataclass
class Setup:
    """One paper setup: a scene, a start and the goals of its segments."""

    name: str
    scene: sp.Scene
    start: np.ndarray
    goals: list
    interactive: list[bool]
    planar: bool = False
    notes: dict = field(default_factory=dict)


@dataclass
class Plan:
    """One planned path (one or more segments joined) and its figures."""

    key: str
    setup: Setup
    planner: str
    criterion: str
    status: str
    path: np.ndarray
    metrics: dict
    seconds: float
    expansions: int
    backwards: str = ""
    trajectories: dict = field(default_factory=dict)


# ----- scenes (geometry is ours; the paper describes it in words) --------------------------------


def _from_file(name: str):
    path = SCENE_DIR / f"{name}.toml"
    return sp.load_scene(path) if path.exists() else None


def planar_handover_setup() -> Setup:
    """Sec. 5, Figs. 5-7: the planar arm takes an object from a standing person's hand."""
    person = sp.Human.standing(
        position=[1.15, 0.35, -1.3], facing=[-1, 0, 0], right_hand=[0.72, 0.3, 0.0]
    )
    scene = sp.Scene(sp.robots.planar3(), humans=[person])
    return Setup("planar_handover", scene, np.array([-1.2, 0.5, 0.3]), ["right_hand"], [True], True)


def puma_handover_setup(reversed_start: bool = False) -> Setup:
    """Sec. 5, Figs. 8-10: the PUMA560 reaches a seated person's right hand between two
    upright boards (ours), from the ready pose or, for Fig. 10, a pose facing away."""
    person = sp.Human.seated(position=[1.1, 0, -0.66], facing=[-1, 0, 0])
    h = person.hand_position("right")
    boards = [
        sp.Box(center=[h[0], h[1] + dy, h[2] + 0.1], size=[0.2, 0.05, 0.3]) for dy in (-0.25, 0.25)
    ]
    scene = sp.Scene(sp.robots.puma560(), humans=[person], obstacles=boards)
    q1 = 2.6 if reversed_start else 0.0
    start = np.array([q1, np.pi / 2, -np.pi / 2, 0, 0, 0])
    name = "puma_reversed" if reversed_start else "puma_handover"
    return Setup(name, scene, start, ["right_hand"], [True])


#: Sec. 6.1.1 locations (ours, in the robot base frame [m]): pick to the right of and away
#: from the person, place directly in front of and close to the person.
PICK = (0.25, 0.45, 0.2)
PLACE = (0.55, 0.0, 0.15)


def crs_experiment_setup(task: str) -> Setup:
    """Sec. 6.1: the CRS A465 on a table (top 1 cm under its base), a seated person facing
    it; PP = home, pick, place, home; RR = home, reach the place location, home."""
    sf = _from_file(f"crs_{task.lower()}")
    if sf is not None:
        goals = [g.get("position", g) for g in sf.goals]
        return Setup(f"crs_{task}", sf.scene, sf.start, goals, [False] * len(goals))
    person = sp.Human.seated(position=[0.95, 0, -0.75], facing=[-1, 0, 0])
    table = sp.Box(center=[0.3, 0, -0.06], size=[1.0, 1.2, 0.08])
    scene = sp.Scene(sp.robots.crs_a465(), humans=[person], obstacles=[table])
    home = {"configuration": [0.0] * 6}
    goals = [list(PICK), list(PLACE), home] if task == "PP" else [list(PLACE), home]
    return Setup(f"crs_{task}", scene, np.zeros(6), goals, [False] * len(goals))


# ----- planning ----------------------------------------------------------------------------------


def _settings() -> sp.PlannerSettings:
    return sp.PlannerSettings(max_time=MAX_TIME)


def _goal(setup: Setup, goal):
    if isinstance(goal, str):
        return setup.scene.humans[0].point(goal), goal
    return goal, None


def run_plan(key: str, setup: Setup, planner, criterion: str, **kw) -> Plan:
    """Plans every segment of ``setup`` in turn, each from where the previous ended; the
    plan's status is the first unsolved segment's (or "solved")."""
    q = np.asarray(setup.start, float)
    paths, metrics, status, secs, exp, back = [], [], "solved", 0.0, 0, ""
    for goal, interactive in zip(setup.goals, setup.interactive, strict=True):
        g, region = _goal(setup, goal)
        try:
            res = planner.plan(setup.scene, q, g, interactive=interactive, target=region, **kw)
        except sp.SafeplanError as err:
            status = f"error: {err}"
            break
        paths.append(res.path if not paths else res.path[1:])
        metrics.append({k: (v if not paths[1:] else v[1:]) for k, v in res.metrics.items()})
        secs, exp = secs + res.seconds, exp + res.expansions
        if res.backwards:
            back = "used" if res.backwards.get("used") else "not used"
        if not res.solved and status == "solved":
            status = res.status
        q = res.path[-1]
    path = np.vstack(paths) if paths else q[None, :]
    joined = {k: np.concatenate([m[k] for m in metrics]) for k in metrics[0]} if metrics else {}
    return Plan(key, setup, planner.name, criterion, status, path, joined, secs, exp, back)


def simulation_plans(progress) -> list[Plan]:
    """Sec. 5: planar sum/product (Table 1), PUMA safe vs best-first (Table 2), and the
    PUMA backwards search from a reversed start (Fig. 10)."""
    planar = planar_handover_setup()
    puma = puma_handover_setup()
    reverse = puma_handover_setup(reversed_start=True)
    jobs = [
        ("planar_sum", planar, sp.SafePlanner("sum", sp.Stages.table1(), _settings()), "sum"),
        (
            "planar_product",
            planar,
            sp.SafePlanner("product", sp.Stages.table1(), _settings()),
            "product",
        ),
        ("puma_safe", puma, sp.SafePlanner("product", sp.Stages.table2(), _settings()), "product"),
        ("puma_best_first", puma, sp.BestFirstPlanner(settings=_settings()), "none"),
        (
            "puma_backwards",
            reverse,
            sp.SafePlanner("product", sp.Stages.table2(), _settings()),
            "product",
        ),
    ]
    plans = []
    for key, setup, planner, criterion in jobs:
        progress.set_description(key)
        # Figs. 5, 6 and 8 are the basic algorithm; Fig. 10 adds the backwards search.
        kw = {} if key in ("puma_backwards", "puma_best_first") else {"backwards": False}
        plans.append(run_plan(key, setup, planner, criterion, **kw))
        progress.update()
    return plans


def experiment_plans(progress) -> list[Plan]:
    """Sec. 6.1: PP and RR, each with the potential-field and the safe planner."""
    plans = []
    for task in ("PP", "RR"):
        setup = crs_experiment_setup(task)
        for key, planner, criterion in (
            ("PF", sp.PotentialFieldPlanner(settings=_settings()), "none"),
            ("S", sp.SafePlanner("product", sp.Stages.table2(), _settings()), "product"),
        ):
            progress.set_description(f"{task}-{key}")
            plans.append(run_plan(f"{task}-{key}", setup, planner, criterion))
            progress.update()
    return plans


def time_trajectories(plans: list[Plan], out: Path) -> list[dict]:
    """Times each experiment path at the three speeds (Sec. 6.1.1), exports CSV and
    JointTrajectory JSON, and compares PF and S average speeds per task and speed."""
    rows = []
    (out / "trajectories").mkdir(parents=True, exist_ok=True)
    for plan in plans:
        robot = plan.setup.scene.robot
        for speed in SPEEDS:
            traj = sp.Trajectory.from_path(plan.path, robot, speed=speed)
            name = f"{plan.key}_{speed}"
            traj.to_csv(out / "trajectories" / f"{name}.csv")
            traj.to_joint_trajectory(out / "trajectories" / f"{name}.json", fmt="json")
            plan.trajectories[speed] = (traj, traj.metrics(robot))
    for task in ("PP", "RR"):
        pf = next(p for p in plans if p.key == f"{task}-PF")
        s = next(p for p in plans if p.key == f"{task}-S")
        for speed in SPEEDS:
            cmp = sp.compare_speeds(pf.trajectories[speed][1], s.trajectories[speed][1])
            rows.append(
                {
                    "task": task,
                    "speed": speed,
                    "PF duration [s]": pf.trajectories[speed][0].duration,
                    "S duration [s]": s.trajectories[speed][0].duration,
                    "PF peak [m/s]": cmp.peak_a,
                    "S peak [m/s]": cmp.peak_b,
                    "PF mean [m/s]": cmp.mean_a,
                    "S mean [m/s]": cmp.mean_b,
                    "relative difference": cmp.relative_difference,
                    "within 10%": "yes" if cmp.within else "no",
                }
            )
    return rows


# ----- figures and page --------------------------------------------------------------------------


def plan_row(plan: Plan) -> dict:
    m = plan.metrics
    finite = lambda k: float(np.min(m[k])) if k in m and len(m[k]) else float("nan")  # noqa: E731
    row = {
        "plan": plan.key,
        "robot": plan.setup.scene.robot.name,
        "planner": plan.planner,
        "criterion": plan.criterion,
        "status": plan.status,
        "waypoints": len(plan.path),
        "path length [rad]": float(np.abs(np.diff(plan.path, axis=0)).sum()),
        "max danger": float(np.max(m["danger"])) if m else float("nan"),
        "mean danger": float(np.mean(m["danger"])) if m else float("nan"),
        "min D_CM [m]": finite("com_distance"),
        "min obstacle distance [m]": finite("obstacle_distance"),
        "planning [ms]": plan.seconds * 1e3,
        "expansions": plan.expansions,
        "backwards search": plan.backwards or "—",
    }
    for speed in SPEEDS:
        traj = plan.trajectories.get(speed)
        if traj is None:
            traj = (sp.Trajectory.from_path(plan.path, plan.setup.scene.robot, speed=speed), None)
        row[f"duration {speed} [s]"] = traj[0].duration if len(plan.path) > 1 else 0.0
    return row


def figures(plans: list[Plan], out: Path, progress) -> dict[str, list[str]]:
    """Frame sequence and GIF per plan, then the comparison plots; returns names by section."""
    figs: dict[str, list[str]] = {"sim": [], "exp": []}
    by_key = {p.key: p for p in plans}
    for plan in plans:
        progress.set_description(f"figures {plan.key}")
        section = "exp" if plan.key[:2] in ("PP", "RR") else "sim"
        title = f"{plan.key}: {plan.planner} ({plan.criterion}), {plan.status}"
        seq = f"{plan.key}_frames.png"
        report.frame_sequence(out / seq, plan.setup.scene, plan.path, title, plan.setup.planar)
        gif = f"{plan.key}.gif"
        report.animation(out / gif, plan.setup.scene, plan.path, plan.key, plan.setup.planar)
        figs[section] += [seq, gif]
        progress.update()
    pairs = [
        ("fig7_planar_factors.png", "Fig. 7: sum vs product", ["planar_sum", "planar_product"]),
        ("fig9_puma_factors.png", "Fig. 9: safe vs best-first", ["puma_safe", "puma_best_first"]),
        ("pp_factors.png", "PP: potential field vs safe", ["PP-PF", "PP-S"]),
        ("rr_factors.png", "RR: potential field vs safe", ["RR-PF", "RR-S"]),
    ]
    for name, title, keys in pairs:
        ps = [by_key[k] for k in keys if k in by_key and by_key[k].metrics]
        section = "exp" if keys[0][:2] in ("PP", "RR") else "sim"
        report.factor_plot(out / name, [(p.key, p.metrics) for p in ps], title)
        dname = name.replace("factors", "danger")
        report.danger_plot(out / dname, [(p.key, p.metrics["danger"]) for p in ps], title)
        figs[section] += [name, dname]
    for task in ("PP", "RR"):
        ps = [by_key[f"{task}-{k}"] for k in ("PF", "S")]
        series = [
            (f"{p.key} {s}", p.trajectories[s][1].t, p.trajectories[s][1].tool_speed)
            for p in ps
            for s in SPEEDS
        ]
        name = f"{task.lower()}_speeds.png"
        report.speed_plot(out / name, series, f"{task}: end-effector speed")
        figs["exp"].append(name)
    return figs


#: Parameters shown on the page: (name, value, source).
def parameters() -> list[dict]:
    cost = sp.CostSettings()
    t1, t2 = sp.Stages.table1(), sp.Stages.table2()
    rows = [
        ("planar weights stage 1 / 2 (W_G, W_O, W_D)",
         f"{t1.stage1} / {t1.stage2}",
         "paper, Table 1"),
        ("PUMA/CRS weights stage 1 / 2",
         f"{t2.stage1} / {t2.stage2}",
         "paper, Table 2"),
        ("stage switch threshold",
         t2.threshold,
         "ours"),
        ("K (sum criterion)",
         1.0,
         "paper, Sec. 5"),
        ("K (product criterion)",
         sp.planner.PRODUCT_DANGER_SCALE,
         "ours (eq. 11)"),
        ("D_min, D_max [m]",
         f"{cost.min_distance}, {cost.max_distance}",
         "ours (eqs. 3, 6, 7)"),
        ("D_Omin [m]",
         cost.influence_distance,
         "ours (eq. 10)"),
        ("W_i, W_d (sum)",
         f"{cost.inertia_weight}, {cost.distance_weight}",
         "ours (eq. 4)"),
        ("grid resolution [rad]",
         sp.PlannerSettings().resolution,
         "paper, Sec. 2.1"),
        ("search budget [s]",
         MAX_TIME,
         "ours"),
        ("speed factors k slow / medium / fast",
         "0.1 / 0.5 / 1.0",
         "paper, Sec. 6.1.1 (eq. 14)"),
        ("average-speed tolerance",
         "10%",
         "paper, Sec. 6.1.1"),
        ("scenes, start poses, pick and place locations",
         f"pick {PICK}, place {PLACE}",
         "ours"),
    ]  # fmt: skip
    return [{"parameter": n, "value": v, "source": src} for n, v, src in rows]


PLAN_COLUMNS = (
    "plan", "robot", "planner", "criterion", "status", "waypoints", "path length [rad]",
    "max danger", "mean danger", "min D_CM [m]", "min obstacle distance [m]", "planning [ms]",
    "expansions", "backwards search", "duration slow [s]", "duration medium [s]",
    "duration fast [s]",
)  # fmt: skip
SPEED_COLUMNS = (
    "task", "speed", "PF duration [s]", "S duration [s]", "PF peak [m/s]", "S peak [m/s]",
    "PF mean [m/s]", "S mean [m/s]", "relative difference", "within 10%",
)  # fmt: skip


def write_page(out: Path, plans, speed_rows, figs, seconds: float) -> Path:
    rows = [plan_row(p) for p in plans]
    sim = [r for r, p in zip(rows, plans, strict=True) if p.key[:2] not in ("PP", "RR")]
    exp = [r for r, p in zip(rows, plans, strict=True) if p.key[:2] in ("PP", "RR")]
    sections = [
        ("Sec. 5 simulations", report.table(sim, PLAN_COLUMNS, "simulations")
         + "".join(report.image(f, f) for f in figs["sim"])),
        ("Sec. 6.1 experiment paths", report.table(exp, PLAN_COLUMNS, "experiments")
         + "".join(report.image(f, f) for f in figs["exp"])),
        ("Sec. 6.1.1 trajectories (12: CSV and JointTrajectory JSON in trajectories/)",
         report.table(speed_rows, SPEED_COLUMNS, "speeds")),
        ("Parameters", report.table(parameters(), ("parameter", "value", "source"), "parameters")),
        ("Run", f"<p>computed in {seconds:.1f} s by safeplan {sp.__version__}; nothing is "
         "precomputed.</p>"),
    ]  # fmt: skip
    report.write_text(
        out / "summary.json", json.dumps({"plans": rows, "speeds": speed_rows}, indent=1)
    )
    return report.write_text(out / "index.html", report.page("safeplan demo", sections))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="safeplan demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo", help="output folder (default: demo)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    with tqdm(total=9 + 9, unit="step") as progress:
        plans = simulation_plans(progress) + experiment_plans(progress)
        for p in plans:
            report.write_text(out / "paths" / f"{p.key}.csv", _path_csv(p))
        speed_rows = time_trajectories([p for p in plans if p.key[:2] in ("PP", "RR")], out)
        figs = figures(plans, out, progress)
    page = write_page(out, plans, speed_rows, figs, time.perf_counter() - started)
    print(f"wrote {page} in {time.perf_counter() - started:.1f} s")
    return 0


def _path_csv(plan: Plan) -> str:
    cols = [f"q{i + 1}" for i in range(plan.path.shape[1])]
    scalar = [k for k, v in plan.metrics.items() if np.ndim(v) == 1]
    lines = [",".join(cols + scalar)]
    for i, q in enumerate(plan.path):
        vals = (
            [*q, *(plan.metrics[k][i] for k in scalar)]
            if i < len(plan.metrics.get("danger", []))
            else list(q)
        )
        lines.append(",".join(f"{v:.9g}" for v in vals))
    return "\n".join(lines) + "\n"
