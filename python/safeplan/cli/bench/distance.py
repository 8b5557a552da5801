"""``safeplan bench distance``: the robot-scene distance query of the PUMA560 against a seated
person and a table, hierarchical (branch and bound) beside brute force over the finest balls,
single calls and batched, per configuration (FK included), on one core."""

from __future__ import annotations

import argparse
import time

import numpy as np

from .. import plain
from ..arguments import count
from . import machine

#: Seed of the random configurations (ours).
SEED = 20240611


def puma_scene():
    """The benchmark scene: PUMA560, a person seated in front, a table beside (ours)."""
    import safeplan as sp

    robot = sp.robots.puma560()
    person = sp.Human.seated(
        position=[1.15, 0.1, -0.66], facing=[-1, 0, 0], right_hand=[0.7, 0.25, 0.05]
    )
    table = sp.Box(center=[0.55, -0.65, -0.38], size=[0.6, 0.6, 0.56])
    return sp.Scene(robot, humans=[person], obstacles=[("table", table)])


def _configurations(robot, n: int) -> np.ndarray:
    rng = np.random.default_rng(SEED)
    lim = robot.limits
    return rng.uniform(lim["lower"], lim["upper"], size=(n, robot.dof))


def _batched(fn, q: np.ndarray, repeats: int) -> np.ndarray:
    """ns per configuration of each of `repeats` batched calls."""
    out = []
    for _ in range(repeats):
        t = time.perf_counter_ns()
        fn(q)
        out.append((time.perf_counter_ns() - t) / len(q))
    return np.array(out)


def _single(fn, q: np.ndarray) -> np.ndarray:
    """ns of each one-configuration call."""
    out = np.empty(len(q))
    for i, qi in enumerate(q):
        t = time.perf_counter_ns()
        fn(qi)
        out[i] = time.perf_counter_ns() - t
    return out


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="safeplan bench distance", description=plain(__doc__))
    ap.add_argument(
        "--n", type=count("the batch size"), default=20_000, help="configurations per batch"
    )
    ap.add_argument(
        "--repeats", type=count("the repeat count"), default=15, help="batched calls timed"
    )
    ap.add_argument(
        "--single", type=count("the single-call count"), default=2_000, help="single calls timed"
    )
    args = ap.parse_args(argv)

    scene = puma_scene()
    core = scene.core
    q = _configurations(scene.robot, args.n)
    q_brute = q[: max(args.n // 20, 100)]
    fast, slow = core.distance(q), core.distance_brute_force(q_brute)
    agree = np.abs(fast.distance[: len(q_brute)] - slow.distance).max()
    same_flag = bool((fast.collision[: len(q_brute)] == slow.collision).all())
    rows = [
        ("hierarchical", "batched", args.n, _batched(core.distance, q, args.repeats)),
        (
            "brute force",
            "batched",
            len(q_brute),
            _batched(core.distance_brute_force, q_brute, max(args.repeats // 5, 3)),
        ),
        ("hierarchical", "single", args.single, _single(core.distance, q[: args.single])),
        (
            "brute force",
            "single",
            args.single // 10,
            _single(core.distance_brute_force, q[: args.single // 10]),
        ),
    ]
    robot_balls, env_balls = core.leaf_counts
    print("distance query: PUMA560 vs a seated person and a table (FK + query, one core)")
    print(f"machine: {machine()}")
    print(
        f"finest balls: robot {robot_balls}, scene {env_balls}; "
        f"{float(fast.collision.mean()):.0%} of "
        f"configurations collide; max |hierarchical - brute force| = {agree:.1e} m on "
        f"{len(q_brute)}, collision flags agree: {same_flag}"
    )
    print(
        f"{'query':<14}{'calls':<9}{'configs':>9}{'median [ns/config]':>21}{'p90 [ns/config]':>18}"
    )
    for name, mode, n, t in rows:
        print(f"{name:<14}{mode:<9}{n:>9}{np.median(t):>21.0f}{np.percentile(t, 90):>18.0f}")
    speedup = np.median(rows[1][3]) / np.median(rows[0][3])
    print(f"hierarchical batched is {speedup:.0f}x faster than brute force batched")
    return 0
