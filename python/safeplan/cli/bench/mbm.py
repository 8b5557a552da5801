"""``safeplan bench mbm``: MotionBenchMaker problems (MoveIt planning scenes and requests for the
Panda, read by ``safeplan.moveit``), planned by our RRT-Connect over all joints
(``RRTConnectPlanner``, in the engine) beside OMPL's RRT-Connect calling the same collision
query (``Scene.distance``) from Python, in one run.

Per family and planner: problems solved within the time limit, median and 95th percentile wall
time per problem (one core, each call timed from Python), and paths that collide when checked
by brute force over the finest balls (``Scene.distance_brute_force``) every 0.01 rad. The
archive is extracted to a temporary folder. Problems whose start or goal already collides
(with the scene's primitives, measured exactly, or with itself) are counted apart and not
planned. The spherized Panda (``panda_spherized.urdf`` beside the archive) is the geometry.
"""

from __future__ import annotations

import argparse
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

from ... import moveit, robots
from ...benchmark import measure, ompl_peer
from ...planner import RRTConnectPlanner, SamplingSettings
from ...scene import Scene
from .. import plain
from . import machine

ARCHIVE = "panda-table_pick-box-bookshelf_small.tar.bz2"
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


def run(data: Path, families, count: int, seconds: float, seed: int, levels: int, peer: bool):
    urdf = data / "panda_spherized.urdf"
    robot = robots.from_urdf(urdf, "panda_link0", "panda_grasptarget", allow_massless=True)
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
                req = moveit.read_request(folder / f"request{k:04d}.yaml", robot, ignore=FINGERS)
                scene = Scene(robot, obstacles=ms.obstacles, levels=levels)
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
    parser.add_argument("--problems", type=int, default=100, help="per family (default 100)")
    parser.add_argument("--time-limit", type=float, default=1.0, help="per problem [s] (1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of both planners (0)")
    parser.add_argument("--levels", type=int, default=4, help="obstacle hierarchy levels (4)")
    parser.add_argument("--no-peer", action="store_true", help="skip OMPL")
    args = parser.parse_args(argv)
    families = [f for f in args.families.split(",") if f]
    unknown = [f for f in families if f not in FAMILIES]
    if unknown or not 1 <= args.problems <= 100:
        parser.error(f"families must be among {FAMILIES}; problems in [1, 100]")
    peer = not args.no_peer
    if peer:
        try:
            import ompl  # noqa: F401
        except ImportError:
            parser.error("the ompl package is not installed (pass --no-peer)")
    run(args.data, families, args.problems, args.time_limit, args.seed, args.levels, peer)
    return 0
