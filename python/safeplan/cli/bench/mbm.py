"""``safeplan bench mbm``: MotionBenchMaker problems (MoveIt planning scenes and requests for the
Panda, read by ``safeplan.moveit``), planned by our RRT-Connect over all joints
(``RRTConnectPlanner``, in the engine) beside OMPL's RRT-Connect calling the same collision
query (``Scene.distance``) from Python, in one run.

Per family and planner: problems solved within the time limit, median and 95th percentile wall
time per problem (one core, each call timed from Python), and paths that collide when checked
by brute force over the finest balls (``Scene.distance_brute_force``) every 0.01 rad. The
archive is extracted to a temporary folder. Problems whose start or goal already collides
(with the scene's primitives, measured exactly, or with itself) are counted apart and not
planned. The spherized Panda (``panda_spherized.urdf`` beside the archive) is the geometry;
each scene's allowed collision matrix is applied (``MoveItScene.link_pairs``).

``--person``: a seated or standing person near each goal (``benchmark.mbm_person``: drawn
from (seed, family, problem) alone, clear of the objects, the start and the goal; the ranges,
ours, are printed), the Panda with example-robot-data's mass properties, and on each problem
our RRT-Connect danger-aware (its shortcuts never raise the peak danger, then the anytime
optimisation of the safe planner's objective, ``IMPROVE_ITERATIONS`` trial moves),
danger-aware without the optimisation, and danger-blind (the person a plain obstacle: the
same search and shortcuts).
Per family: solved, times, and the median and 90th percentile of the per-problem ratios of
the max and mean danger (product criterion, re-measured every 0.01 rad) to the danger-blind
path's, with the share of problems where it is lower. The optimisation's budget is counted,
so a run is seeded and deterministic unless the time limit cuts a search or an optimisation.
"""

from __future__ import annotations

import argparse
import math
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

from ... import moveit, robots
from ...benchmark import mbm_person, measure, ompl_peer
from ...planner import RRTConnectPlanner, SamplingSettings
from ...scene import Scene
from .. import plain
from ..arguments import count, positive, seed, whole
from . import machine

ARCHIVE = "panda-table_pick-box-bookshelf_small.tar.bz2"
TIP = "panda_grasptarget"
FAMILIES = ("table_pick", "box", "bookshelf_small")
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
#: The planners of the table: ours with its default shortcuts, ours without, OMPL's.
NAMES = {
    "ours": "safeplan RRT-Connect",
    "bare": "safeplan, no shortcuts",
    "ompl": "OMPL RRT-Connect, our query",
}
#: The dense check's joint step [rad] (the issue's: every 0.01 rad).
CHECK_STEP = 0.01


def _ompl(scene: Scene, start, goal, seconds: float, seed: int):
    """OMPL's RRT-Connect over all joints, validity by ``scene.distance`` (our query)."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed + 1)
    robot = scene.robot
    dof = robot.dof
    lim = robot.limits
    space = ob.RealVectorStateSpace(dof)
    bounds = ob.RealVectorBounds(dof)
    for i in range(dof):
        bounds.setLow(i, float(lim["lower"][i]))
        bounds.setHigh(i, float(lim["upper"][i]))
    space.setBounds(bounds)
    # OMPL's own motion check: states every 0.05 rad along the longest extent (ours: its
    # default is 1 % of the space's extent, ~0.1 rad for the Panda).
    space.setLongestValidSegmentFraction(0.05 / space.getMaximumExtent())
    si = ob.SpaceInformation(space)
    q = np.zeros(dof)

    def valid(state) -> bool:
        for i in range(dof):
            q[i] = state[i]
        return not bool(scene.distance(q).collision)

    si.setStateValidityChecker(valid)
    si.setup()
    q_of = lambda state: [state[i] for i in range(dof)]  # noqa: E731
    return ompl_peer.solve(space, si, start, goal, og.RRTConnect, seconds, q_of)


def _row(name: str, family: str, n: int, times: list, solved: int, colliding: int) -> str:
    t = np.asarray(times) * 1e3 if times else np.array([np.nan])
    return (
        f"{family:16s} {name:28s} {n:5d} {solved:6d} {100.0 * solved / max(n, 1):6.1f}% "
        f"{np.median(t):9.2f} {np.percentile(t, 95):9.2f} {colliding:9d}"
    )


def _robots(build):
    """``robot_for(scene)``: the robot with the scene's allowed link pairs
    (``MoveItScene.link_pairs``, applied as an SRDF's), built once per distinct matrix."""
    cache: dict = {}

    def robot_for(ms: moveit.MoveItScene):
        key = tuple(ms.link_pairs)
        if key not in cache:
            cache[key] = build(key)
        return cache[key]

    return robot_for


def _scene(ms: moveit.MoveItScene, robot, levels: int, humans=(), obstacles=None) -> Scene:
    """Our scene of MoveIt scene ``ms`` for ``robot``: its obstacles (or ``obstacles``), with
    the (obstacle, link) contacts its matrix allows."""
    return Scene(
        robot,
        humans=humans,
        obstacles=ms.obstacles if obstacles is None else obstacles,
        levels=levels,
        allowed_contacts=ms.contacts(robot.urdf_link_names or robot.link_names),
    )


def run(data: Path, families, count: int, seconds: float, seed: int, levels: int, peer: bool):
    urdf = data / "panda_spherized.urdf"
    robot_for = _robots(
        lambda pairs: robots.from_urdf(
            urdf, "panda_link0", TIP, allowed_pairs=pairs, allow_massless=True
        )
    )
    print(f"MotionBenchMaker, {count} problems per family, {seconds:g} s each; {machine()}")
    print(
        f"{'family':16s} {'planner':28s} {'valid':>5s} {'solved':>6s} {'':>7s} "
        f"{'median ms':>9s} {'p95 ms':>9s} {'colliding':>9s}"
    )
    with tempfile.TemporaryDirectory() as tmp, tarfile.open(data / ARCHIVE) as tar:
        tar.extractall(tmp, filter="data")
        for family in families:
            folder = Path(tmp) / "problems" / f"{family}_panda"
            stats = {name: ([], 0, 0) for name in NAMES}
            planned = list(NAMES) if peer else [n for n in NAMES if n != "ompl"]
            valid = skipped = 0
            for k in range(1, count + 1):
                ms = moveit.read_scene(folder / f"scene{k:04d}.yaml")
                robot = robot_for(ms)
                req = moveit.read_request(folder / f"request{k:04d}.yaml", robot, ignore=FINGERS)
                scene = _scene(ms, robot, levels)
                # Our planner checks self-collision by default: an end touching itself is not
                # a problem we can plan, as one touching the scene.
                ends = np.stack([req.start, req.goal])
                if bool(np.any(scene.distance(ends).collision)) or bool(
                    np.any(scene.self_distance(ends).collision)
                ):
                    skipped += 1
                    continue
                valid += 1
                for name in planned:
                    if name != "ompl":
                        sampling = SamplingSettings(seed=seed + k, max_time=seconds)
                        if name == "bare":
                            sampling = sampling.replace(shortcut_attempts=0)
                        p = RRTConnectPlanner(sampling=sampling)
                        t0 = time.perf_counter()
                        r = p.plan(scene, req.start, {"configuration": req.goal})
                        elapsed = time.perf_counter() - t0
                        path = np.asarray(r.path) if r.status == "solved" else None
                    else:
                        path, elapsed = _ompl(scene, req.start, req.goal, seconds, seed + k)
                    times, solved, colliding = stats[name]
                    ok = path is not None and elapsed <= seconds
                    times.append(elapsed if ok else seconds)
                    if path is not None:
                        hit = np.asarray(
                            scene.distance_brute_force(
                                measure.densify(path, CHECK_STEP)[0]
                            ).collision
                        )
                        colliding += int(hit.any())
                    stats[name] = (times, solved + int(ok), colliding)
            for name in planned:
                print(_row(NAMES[name], family, valid, *stats[name]))
            if skipped:
                print(f"{'':16s} {skipped} problems not planned: start or goal in collision")
    print(
        "solved: within the limit; times: wall per problem (unsolved counted at the limit); "
        f"colliding: paths with a collision by brute force every {CHECK_STEP} rad"
    )


# ----- --person: the danger-aware planner against the danger-blind one ------------------------

#: Trial moves of the danger-aware planner's anytime optimisation (ours; counted, so the runs
#: are deterministic; the time limit also bounds it).
IMPROVE_ITERATIONS = 500
#: Relative margin under which a danger counts as lower (rounding) (ours).
LOWER = 1e-9


def _settings(name: str, seed: int, seconds: float) -> SamplingSettings:
    """``aware``: RRT-Connect, its danger-aware shortcuts (on where the scene has a person) and
    the anytime optimisation of the safe planner's objective (``improve_iterations``);
    ``shortcuts``: without the optimisation; ``blind``: the same search and shortcuts in a
    scene where the person is a plain obstacle."""
    improve = IMPROVE_ITERATIONS if name == "aware" else 0
    return SamplingSettings(seed=seed, max_time=seconds, improve_iterations=improve)


#: The planners of ``--person``: name -> label (``_settings`` says what each is).
PERSON_PLANNERS = {
    "aware": "danger-aware",
    "shortcuts": "aware, no optim.",
    "blind": "danger-blind",
}


def _timed(scene: Scene, sampling: SamplingSettings, start, goal, seconds: float):
    """(path or None, wall time [s], solved within ``seconds``)."""
    t0 = time.perf_counter()
    r = RRTConnectPlanner(sampling=sampling).plan(scene, start, {"configuration": goal})
    elapsed = time.perf_counter() - t0
    path = np.asarray(r.path) if r.status == "solved" else None
    return path, elapsed, path is not None and elapsed <= seconds


def _ratio(aware: float, blind: float) -> float | None:
    """aware / blind; None when neither path meets any danger, inf when only aware's does."""
    if blind > 0.0:
        return aware / blind
    return None if aware <= 0.0 else math.inf


def _spread(values) -> str:
    v = np.asarray(values, dtype=float)
    if not v.size:
        return f"{'-':>8s} {'-':>8s} {'-':>7s}"
    lower = 100.0 * float(np.mean(v < 1.0 - LOWER))
    p90 = np.percentile(v, 90, method="higher")
    return f"{np.median(v):8.3f} {p90:8.3f} {lower:6.1f}%"


class _Family:
    """One family's counts, times and per-problem danger ratios against the blind planner."""

    def __init__(self):
        self.valid = self.placed = self.seated = 0
        self.times: dict = {n: [] for n in PERSON_PLANNERS}
        self.solved = dict.fromkeys(PERSON_PLANNERS, 0)
        self.colliding = dict.fromkeys(PERSON_PLANNERS, 0)
        #: Per planner but the blind one: (max ratios, mean ratios, problems with no danger).
        self.ratios: dict = {n: ([], [], [0]) for n in PERSON_PLANNERS if n != "blind"}
        #: Per problem with a danger-blind path that meets danger: whether its peak is at the
        #: start or the goal (which no planner can lower).
        self.end_peak: list[bool] = []

    def rows(self, family: str) -> list[str]:
        out = []
        for name, label in PERSON_PLANNERS.items():
            t = np.asarray(self.times[name] or [np.nan]) * 1e3
            out.append(
                f"{family:16s} {label:16s} {self.valid:5d} {self.placed:6d} {self.seated:6d} "
                f"{self.solved[name]:6d} "
                f"{np.median(t):9.2f} {np.percentile(t, 95):9.2f} {self.colliding[name]:9d}"
            )
        return out

    def ratio_rows(self, family: str) -> list[str]:
        out = []
        ends = 100.0 * float(np.mean(self.end_peak)) if self.end_peak else float("nan")
        for name, (rmax, rmean, none) in self.ratios.items():
            out.append(
                f"{family:16s} {PERSON_PLANNERS[name]:16s} {len(rmax):5d} {_spread(rmax)} "
                f"{_spread(rmean)} {none[0]:9d} {ends:7.1f}%"
            )
        return out

    def add(self, name: str, aware, blind) -> str:
        """Records the ratios of planner ``name``'s dense measure ``aware`` to ``blind``'s."""
        rmax, rmean, none = self.ratios[name]
        r = _ratio(aware.max_danger, blind.max_danger)
        if r is None:
            none[0] += 1
            return f"{name}: no danger on either path"
        rmax.append(r)
        rmean.append(_ratio(aware.mean_danger, blind.mean_danger))
        return (
            f"{name}: max danger {aware.max_danger:.4g} / {blind.max_danger:.4g}, "
            f"mean {aware.mean_danger:.4g} / {blind.mean_danger:.4g}"
        )


def person_run(
    data: Path, families, count: int, seconds: float, seed: int, levels: int, per_problem: bool
):
    """``--person``: per problem a person (``benchmark.mbm_person``), the danger-aware
    planners and the danger-blind one on the same problem, every path re-measured every
    0.01 rad (``benchmark.measure.dense_measure``: the product criterion, eq. 8, with the
    default ``CostSettings``)."""
    urdf = data / "panda_spherized.urdf"
    robot_for = _robots(lambda pairs: mbm_person.panda_with_mass(urdf, TIP, pairs))
    print(
        f"MotionBenchMaker with a person, {count} problems per family, {seconds:g} s each, "
        f"seed {seed}; {machine()}"
    )
    print(f"person placement (ours): {mbm_person.parameters()}")
    print(
        "danger-aware: RRT-Connect, danger-aware shortcuts, then the optimisation of the safe "
        f"planner's objective for improve_iterations = {IMPROVE_ITERATIONS} (ours); "
        "aware, no optim.: without it; danger-blind: the same search and shortcuts, the person "
        "a plain obstacle"
    )
    header = f"{'family':16s} {'planner':16s} {'valid':>5s} {'placed':>6s} {'seated':>6s} "
    header += f"{'solved':>6s} "
    print(header + f"{'median ms':>9s} {'p95 ms':>9s} {'colliding':>9s}")
    stats = {}
    with tempfile.TemporaryDirectory() as tmp, tarfile.open(data / ARCHIVE) as tar:
        tar.extractall(tmp, filter="data")
        for family in families:
            folder = Path(tmp) / "problems" / f"{family}_panda"
            fam = stats[family] = _Family()
            for k in range(1, count + 1):
                line = _person_problem(folder, FAMILIES.index(family), k, robot_for, fam,
                                       seed, seconds, levels)  # fmt: skip
                if per_problem:
                    print(f"  {family} {k}: {line}")
            for row in fam.rows(family):
                print(row)
    print(
        "valid: start and goal free; placed: of those, with a person placed (seated: how "
        "many sit); solved: within the limit; times: wall per problem (unsolved at the "
        "limit); colliding: paths in collision by the dense re-measure"
    )
    print("\nper-problem ratio to the danger-blind path (both solved), every 0.01 rad:")
    print(
        f"{'family':16s} {'planner':16s} {'both':>5s} {'max med':>8s} {'max p90':>8s} "
        f"{'lower':>7s} {'mean med':>8s} {'mean p90':>8s} {'lower':>7s} {'no danger':>9s} "
        f"{'end peak':>8s}"
    )
    for family, fam in stats.items():
        for row in fam.ratio_rows(family):
            print(row)
    print(
        "max/mean: of the product danger along the path; lower: share of problems where the "
        "planner's is lower than the danger-blind one's; no danger: neither path within "
        "D_max of the person (no ratio); end peak: share of the danger-blind paths whose "
        "peak is at the start or the goal configuration (no planner can lower it there)"
    )


def _person_problem(folder, family: int, k: int, robot_for, fam: _Family, seed, seconds, levels):
    """Plans problem ``k`` with a person by each planner into ``fam``; a line describing it."""
    ms = moveit.read_scene(folder / f"scene{k:04d}.yaml")
    robot = robot_for(ms)
    req = moveit.read_request(folder / f"request{k:04d}.yaml", robot, ignore=FINGERS)
    plain = _scene(ms, robot, levels)
    ends = np.stack([req.start, req.goal])
    if bool(np.any(plain.distance(ends).collision)) or bool(
        np.any(plain.self_distance(ends).collision)
    ):
        return "not planned: start or goal touches our geometry"
    fam.valid += 1
    placed = mbm_person.place_person(seed, family, k, robot, ms.obstacles, req.start, req.goal)
    if placed is None:
        return "not planned: no person placed"
    fam.placed += 1
    fam.seated += int(placed.seated)
    person = placed.person
    aware_scene = _scene(ms, robot, levels, humans=[person])
    blind_scene = _scene(
        ms, robot, levels, obstacles=[*ms.obstacles, mbm_person.person_obstacle(person)]
    )
    bench = mbm_person.PersonScene(aware_scene)
    dense = {}
    for name in PERSON_PLANNERS:
        scene = blind_scene if name == "blind" else aware_scene
        sampling = _settings(name, seed + k, seconds)
        path, elapsed, ok = _timed(scene, sampling, req.start, req.goal, seconds)
        fam.times[name].append(elapsed if ok else seconds)
        fam.solved[name] += int(ok)
        if path is not None:
            dense[name] = measure.dense_measure(bench, path)
            fam.colliding[name] += int(dense[name].collision or dense[name].self_collision)
    words = [str(placed.describe())]
    if "blind" in dense and dense["blind"].max_danger > 0.0:
        end = max(measure.dense_measure(bench, q[None]).max_danger for q in ends)
        fam.end_peak.append(end >= dense["blind"].max_danger * (1.0 - LOWER))
    for name in fam.ratios:
        if name in dense and "blind" in dense:
            words.append(fam.add(name, dense[name], dense["blind"]))
    return "; ".join(words)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="safeplan bench mbm", description=plain(__doc__))
    parser.add_argument(
        "--data",
        type=Path,
        default=Path("../shared/benchmarks/motionbenchmaker"),
        help=f"folder with {ARCHIVE} and panda_spherized.urdf "
        "(default ../shared/benchmarks/motionbenchmaker)",
    )
    parser.add_argument("--families", default=",".join(FAMILIES), help="comma-separated")
    parser.add_argument(
        "--problems",
        type=whole(1, 100, "problems per family"),
        default=100,
        help="per family (default 100)",
    )
    parser.add_argument(
        "--max-time", type=positive("the time budget [s]"), default=1.0, help="per problem [s] (1)"
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of both planners (0)")
    parser.add_argument(
        "--levels",
        type=count("the hierarchy levels"),
        default=4,
        help="obstacle hierarchy levels (4)",
    )
    parser.add_argument("--no-peer", action="store_true", help="skip OMPL")
    parser.add_argument(
        "--person",
        action="store_true",
        help="a person near each goal: the danger-aware planner against the danger-blind one "
        "(no OMPL)",
    )
    parser.add_argument(
        "--per-problem", action="store_true", help="with --person: one line per problem"
    )
    args = parser.parse_args(argv)
    families = [f for f in args.families.split(",") if f]
    unknown = [f for f in families if f not in FAMILIES]
    if unknown or not families:
        parser.error(f"argument --families: {args.families!r}: families must be among {FAMILIES}")
    if args.person:
        person_run(
            args.data, families, args.problems, args.max_time, args.seed, args.levels,
            args.per_problem,
        )  # fmt: skip
        return 0
    peer = not args.no_peer
    if peer:
        try:
            import ompl  # noqa: F401
        except ImportError:
            parser.error("the ompl package is not installed (pass --no-peer)")
    run(args.data, families, args.problems, args.max_time, args.seed, args.levels, peer)
    return 0
