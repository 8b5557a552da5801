"""``safeplan bench trajectory``: our durations beside two peers, on the same paths, same run.

- Ruckig (jerk-limited, exact minimum time from state to state) on single rest-to-rest
  segments: the durations must agree within 1%.
- TOPP-RA (velocity and acceleration limits only, time-optimal along a cubic spline through
  the same path points; without a jerk limit it is a lower bound in spirit, though its spline
  is not our blended path) on multi-point, planner-like paths: ours must be within 25%.

The helpers here are also what ``tests/test_trajectory.py`` asserts with (untimed).
"""

from __future__ import annotations

import argparse
import logging
import time

import numpy as np

from ... import robots
from ...trajectory import Trajectory, TrajectorySettings
from .. import plain
from ..arguments import count, seed
from . import machine

#: Allowed relative difference from Ruckig on single segments (the issue's 1%).
RUCKIG_TOLERANCE = 0.01
#: Allowed ratio of our duration to TOPP-RA's on multi-point paths (the issue's 25%).
TOPPRA_RATIO = 1.25
#: Grid step of planner-like paths [rad] (the planner's default, DESIGN.md).
GRID_STEP = 0.1
#: TOPP-RA grid points along the path (ours: fine enough that its duration settles).
TOPPRA_GRIDPOINTS = 1000
#: Robots the benchmark runs on.
ROBOTS = ("planar3", "puma560", "crs_a465")


def limits_of(robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(max_velocity, max_acceleration, max_jerk) of a robot as arrays."""
    lim = robot.limits
    return tuple(np.array(lim[k]) for k in ("max_velocity", "max_acceleration", "max_jerk"))


def random_segment(rng: np.random.Generator, robot) -> np.ndarray:
    """Two configurations inside the position limits: (2, dof)."""
    lim = robot.limits
    lo, hi = np.array(lim["lower"]), np.array(lim["upper"])
    return rng.uniform(lo, hi, size=(2, robot.dof))


def random_grid_path(rng: np.random.Generator, robot, active: int | None = None) -> np.ndarray:
    """A planner-like path from home: straight runs on a 0.1 rad grid of the first
    ``active`` joints (the gross-motion joints when None), 2-5 runs of 1-7 steps."""
    active = active or robot.gross_joints
    q = np.array(robot.q_home, dtype=float)
    out = [q.copy()]
    for _ in range(rng.integers(2, 6)):
        step = np.zeros(robot.dof)
        step[:active] = rng.integers(-1, 2, active) * GRID_STEP
        if not step.any():
            step[rng.integers(active)] = GRID_STEP
        for _ in range(rng.integers(1, 8)):
            q = q + step
            out.append(q.copy())
    return np.array(out)


def ruckig_solver(robot):
    """Ruckig's end-to-end call from Python for ``robot``, its limits read once: a function of
    a path whose result is the minimum duration from rest at path[0] to rest at path[-1] [s]
    (input set up, ``calculate``, duration read: what a caller of Ruckig does per segment)."""
    from ruckig import InputParameter, Result, Ruckig
    from ruckig import Trajectory as RuckigTrajectory

    v, a, j = (list(x) for x in limits_of(robot))
    dof = robot.dof

    def solve(path: np.ndarray) -> float:
        inp = InputParameter(dof)
        inp.current_position, inp.target_position = path[0].tolist(), path[-1].tolist()
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = v, a, j
        traj = RuckigTrajectory(dof)
        result = Ruckig(dof).calculate(inp, traj)
        if result not in (Result.Working, Result.Finished):
            raise RuntimeError(f"ruckig failed: {result}")
        return traj.duration

    return solve


def ruckig_duration(path: np.ndarray, robot) -> float:
    """Ruckig's minimum duration from rest at path[0] to rest at path[-1] [s]."""
    from ruckig import InputParameter, Result, Ruckig
    from ruckig import Trajectory as RuckigTrajectory

    v, a, j = limits_of(robot)
    inp = InputParameter(robot.dof)
    inp.current_position, inp.target_position = list(path[0]), list(path[-1])
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(v), list(a), list(j)
    traj = RuckigTrajectory(robot.dof)
    result = Ruckig(robot.dof).calculate(inp, traj)
    if result not in (Result.Working, Result.Finished):
        raise RuntimeError(f"ruckig failed: {result}")
    return traj.duration


def toppra_duration(path: np.ndarray, robot) -> float:
    """TOPP-RA's time-optimal duration along a cubic spline through the path points, under
    the velocity and acceleration limits only [s]."""
    import toppra
    import toppra.algorithm
    import toppra.constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    v, a, _ = limits_of(robot)
    pts = np.asarray(path, dtype=float)
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    spline = toppra.SplineInterpolator(ss, pts)
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.column_stack([-v, v])),
        toppra.constraint.JointAccelerationConstraint(np.column_stack([-a, a])),
    ]
    grid = np.linspace(0.0, ss[-1], TOPPRA_GRIDPOINTS)
    instance = toppra.algorithm.TOPPRA(
        constraints, spline, gridpoints=grid, parametrizer="ParametrizeConstAccel"
    )
    traj = instance.compute_trajectory(0, 0)
    if traj is None:
        raise RuntimeError("toppra failed")
    return float(traj.duration)


def ours(path: np.ndarray, robot, settings: TrajectorySettings | None = None) -> Trajectory:
    """Our trajectory at speed factor k = 1."""
    return Trajectory.from_path(path, robot, speed=1.0, settings=settings)


def _timed(f):
    start = time.perf_counter_ns()
    value = f()
    return value, (time.perf_counter_ns() - start) / 1e3


def _row(cells, widths) -> str:
    return "  ".join(str(c).rjust(w) for c, w in zip(cells, widths, strict=True))


def _stats(x) -> tuple[float, float, float]:
    x = np.asarray(x)
    return float(np.median(x)), float(np.percentile(x, 90)), float(x.max())


def bench_ruckig(cases: int, seed: int) -> bool:
    print(f"\nsingle segments vs Ruckig ({cases} per robot, seed {seed}): duration difference [%],")
    print("time per call [us]: ours, the engine alone and end to end from Python")
    print("(Trajectory.from_path); Ruckig end to end from Python (input, calculate, duration);")
    print("ratio: ours / Ruckig end to end, medians (issue 17: at most 1.5)")
    widths = (10, 10, 10, 12, 12, 12, 12, 7)
    head = ("robot", "diff med", "diff max", "engine med", "ours med", "ours p90", "ruckig med")
    print(_row((*head, "ratio"), widths))
    ok = True
    for name in ROBOTS:
        robot, rng = robots.builtin(name), np.random.default_rng(seed)
        solve = ruckig_solver(robot)
        diffs, t_engine, t_ours, t_ruckig = [], [], [], []
        for _ in range(cases):
            path = random_segment(rng, robot)
            traj, us = _timed(lambda path=path, robot=robot: ours(path, robot))
            ref, ref_us = _timed(lambda path=path, solve=solve: solve(path))
            diffs.append(100 * abs(traj.duration - ref) / ref)
            t_engine.append(traj.nanoseconds / 1e3)
            t_ours.append(us)
            t_ruckig.append(ref_us)
        d, e, o, r = _stats(diffs), _stats(t_engine), _stats(t_ours), _stats(t_ruckig)
        ok &= d[2] <= 100 * RUCKIG_TOLERANCE
        cells = (
            name,
            f"{d[0]:.2e}",
            f"{d[2]:.2e}",
            f"{e[0]:.1f}",
            f"{o[0]:.1f}",
            f"{o[1]:.1f}",
            f"{r[0]:.1f}",
            f"{o[0] / r[0]:.2f}",
        )
        print(_row(cells, widths))
    return ok


def bench_toppra(cases: int, seed: int) -> bool:
    print(f"\nplanner-like grid paths vs TOPP-RA ({cases} per robot, seed {seed}): duration ratio")
    print("ours / TOPP-RA (must be <= 1.25), time per call [ms]")
    widths = (10, 9, 10, 10, 10, 12, 12, 12, 12)
    print(
        _row(
            (
                "robot",
                "points",
                "ratio med",
                "ratio p90",
                "ratio max",
                "ours med",
                "ours p90",
                "toppra med",
                "toppra p90",
            ),
            widths,
        )
    )
    ok = True
    for name in ROBOTS:
        robot, rng = robots.builtin(name), np.random.default_rng(seed)
        ratios, t_ours, t_toppra, points = [], [], [], []
        for _ in range(cases):
            path = random_grid_path(rng, robot)
            traj = ours(path, robot)
            ref, us = _timed(lambda path=path, robot=robot: toppra_duration(path, robot))
            ratios.append(traj.duration / ref)
            t_ours.append(traj.nanoseconds / 1e6)
            t_toppra.append(us / 1e3)
            points.append(len(path))
        q, o, t = _stats(ratios), _stats(t_ours), _stats(t_toppra)
        ok &= q[2] <= TOPPRA_RATIO
        cells = (
            name,
            f"{np.median(points):.0f}",
            f"{q[0]:.3f}",
            f"{q[1]:.3f}",
            f"{q[2]:.3f}",
            f"{o[0]:.2f}",
            f"{o[1]:.2f}",
            f"{t[0]:.1f}",
            f"{t[1]:.1f}",
        )
        print(_row(cells, widths))
    return ok


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="safeplan bench trajectory", description=plain(__doc__))
    parser.add_argument(
        "--cases",
        type=count("the case count"),
        default=100,
        help="random paths per robot (default 100)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="random seed (default 0)")
    args = parser.parse_args(argv)
    print(f"safeplan bench trajectory -- {machine()}")
    print(f"settings: {TrajectorySettings()} (defaults), speed factor k = 1")
    ok = bench_ruckig(args.cases, args.seed)
    ok &= bench_toppra(args.cases, args.seed)
    print("\nall within tolerance" if ok else "\nOUT OF TOLERANCE")
    return 0 if ok else 1
