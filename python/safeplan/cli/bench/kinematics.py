"""``safeplan bench kinematics``: FK + CoM + I_b for the PUMA560 per configuration, single
calls and a batch of 100k, beside Pinocchio's Python calls doing the same work."""

from __future__ import annotations

import argparse
import time

import numpy as np

from safeplan import robots
from safeplan.cli.arguments import count
from safeplan.cli.bench import machine
from safeplan.cli.bench.timing import stats, time_each

BATCH = 100_000


def _stats(samples_ns: list[float]) -> tuple[float, float]:
    """Median and p90."""
    return stats(samples_ns)[:2]


def _pinocchio():
    try:
        import pinocchio as pin
    except ImportError:
        return None
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[4] / "tests"))
    try:
        from test_kinematics import pinocchio_puma
    except ImportError:
        return None
    model = pinocchio_puma()
    data = model.createData()

    def work(q):
        pin.crba(model, data, q, pin.Convention.WORLD)  # runs FK; fills oYcrb
        y = data.oYcrb[1]
        return y.lever, y.matrix()[3:, 3:]

    return work


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="safeplan bench kinematics")
    parser.add_argument(
        "--reps", type=count("the repetition count"), default=15, help="repetitions of the batch"
    )
    parser.add_argument(
        "--singles", type=count("the single-call count"), default=3000, help="single calls timed"
    )
    args = parser.parse_args(argv)
    robot = robots.puma560()
    rng = np.random.default_rng(0)
    lim = robot.limits
    qs = rng.uniform(np.maximum(lim["lower"], -np.pi), np.minimum(lim["upper"], np.pi), (BATCH, 6))
    rows = []
    single = time_each(robot.mass_properties, qs[: args.singles])
    rows.append(("safeplan, single call (Python -> Rust)", *_stats(single)))
    robot.mass_properties(qs[:1000])  # warm up
    batch = []
    for _ in range(args.reps):
        t0 = time.perf_counter_ns()
        robot.mass_properties(qs)
        batch.append((time.perf_counter_ns() - t0) / BATCH)
    rows.append((f"safeplan, batched ({BATCH:,} per call)", *_stats(batch)))
    pin_work = _pinocchio()
    if pin_work is not None:
        rows.append(
            (
                "Pinocchio crba WORLD, Python loop",
                *_stats(time_each(pin_work, qs[: args.singles])),
            )
        )
    else:
        rows.append(("Pinocchio (not installed)", float("nan"), float("nan")))
    print(f"FK + CoM + I_b, PUMA560, per configuration, one thread. Machine: {machine()}")
    print(f"{'implementation':<44} {'median [ns]':>12} {'p90 [ns]':>12}")
    for name, med, p90 in rows:
        print(f"{name:<44} {med:>12.0f} {p90:>12.0f}")
    return 0
