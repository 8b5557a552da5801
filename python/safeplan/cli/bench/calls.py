"""``safeplan bench calls``: what a single small call costs from Python beside the engine's own
work, for ``scene.distance(q)``, ``robot.mass_properties(q)`` and ``Trajectory.from_path`` on a
single segment, with Ruckig's end-to-end call beside the last.

Engine: the same work in a batch of many configurations, per configuration (the engine's loop,
no Python per call); for ``from_path``, the time the engine itself measured (``nanoseconds``).
Python call: one call per configuration from a Python loop over the same configurations, with
the result's fields read ("+ read") or not. Every number is the minimum over several runs
(``timeit``), each of many repetitions, so that other load on the machine counts least.
Printed, never asserted: the tests check the results, not the times.
"""

from __future__ import annotations

import argparse
import timeit

import numpy as np

from ... import robots
from ...trajectory import Trajectory
from .. import plain
from ..arguments import count
from . import machine
from .distance import puma_scene
from .trajectory import random_segment, ruckig_solver

#: Configurations (and segments) each measurement loops over (ours).
CONFIGS = 200
#: Seed of the configurations (ours).
SEED = 17


def best_us(fn, calls: int, runs: int) -> float:
    """Minimum over ``runs`` runs of ``fn()``'s time per call [us], ``fn`` making ``calls``."""
    return min(timeit.repeat(fn, number=1, repeat=runs)) / calls * 1e6


def _configurations(robot, n: int) -> np.ndarray:
    lim = robot.limits
    return np.random.default_rng(SEED).uniform(lim["lower"], lim["upper"], size=(n, robot.dof))


def _call_rows(name: str, batch_fn, call_fn, fields: tuple[str, ...], batch, runs: int):
    """Rows for one small call: the engine's batch per configuration beside one Python call per
    configuration, with its result's ``fields`` read ("+ read") or not."""
    singles = list(batch)
    engine = best_us(lambda: batch_fn(batch), CONFIGS, runs)

    def call():
        for q in singles:
            call_fn(q)

    def read():
        for q in singles:
            result = call_fn(q)
            for f in fields:
                getattr(result, f)

    return [
        (name, engine, best_us(call, CONFIGS, runs)),
        (f"{name} + read", engine, best_us(read, CONFIGS, runs)),
    ]


def _distance_rows(runs: int) -> list[tuple[str, float, float]]:
    scene = puma_scene()
    batch = _configurations(scene.robot, CONFIGS)
    fields = ("distance", "collision", "closest")
    return _call_rows("scene.distance(q)", scene.core.distance, scene.distance, fields, batch, runs)


def _mass_rows(runs: int) -> list[tuple[str, float, float]]:
    robot = robots.puma560()
    batch = _configurations(robot, CONFIGS)
    fields = ("com", "base_inertia", "inertia")
    fn = robot.mass_properties
    return _call_rows("robot.mass_properties(q)", fn, fn, fields, batch, runs)


def trajectory_rows(runs: int, robot_name: str = "puma560") -> list[tuple[str, float, float]]:
    """(name, engine [us], end to end [us]) of ours and Ruckig's on single segments."""
    robot = robots.builtin(robot_name)
    rng = np.random.default_rng(SEED)
    segments = [random_segment(rng, robot) for _ in range(CONFIGS)]
    engine = min(
        sum(Trajectory.from_path(s, robot, speed=1.0).nanoseconds for s in segments)
        for _ in range(runs)
    ) / (1e3 * CONFIGS)

    def ours():
        for s in segments:
            Trajectory.from_path(s, robot, speed=1.0).duration  # noqa: B018

    rows = [(f"Trajectory.from_path, {robot_name}", engine, best_us(ours, CONFIGS, runs))]
    try:
        ruckig = ruckig_solver(robot)
    except ImportError:
        return rows

    def theirs():
        for s in segments:
            ruckig(s)

    rows.append((f"Ruckig calculate, {robot_name}", float("nan"), best_us(theirs, CONFIGS, runs)))
    return rows


def print_table(rows: list[tuple[str, float, float]]) -> None:
    """Name, engine [us], Python call [us] and their difference [us]."""
    print(f"{'call':<36}{'engine [us]':>13}{'Python call [us]':>18}{'added [us]':>12}")
    for name, engine, call in rows:
        added = call - engine if np.isfinite(engine) else float("nan")
        print(f"{name:<36}{engine:>13.3f}{call:>18.3f}{added:>12.3f}")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="safeplan bench calls", description=plain(__doc__))
    ap.add_argument(
        "--runs", type=count("the run count"), default=30, help="runs per measurement, minimum kept"
    )
    args = ap.parse_args(argv)
    print(f"single calls from Python beside the engine, one core. Machine: {machine()}")
    print(f"{CONFIGS} configurations per run, minimum of {args.runs} runs")
    rows = _distance_rows(args.runs) + _mass_rows(args.runs) + trajectory_rows(args.runs)
    print_table(rows)
    ours, theirs = rows[-2][2], rows[-1][2]
    if "Ruckig" in rows[-1][0]:
        print(f"from_path / Ruckig end to end: {ours / theirs:.2f} (issue 17: at most 1.5)")
    return 0
