"""``safeplan bench dynamics``: the Panda's effective mass at the tool along a direction, and
M(q), per configuration: safeplan batched and single calls beside Pinocchio doing the same work
(``crba``, ``computeFrameJacobian``, a solve with M) in a Python loop, in the same run."""

from __future__ import annotations

import argparse
import time

import numpy as np

from safeplan import robots
from safeplan.cli.arguments import count
from safeplan.cli.bench import machine
from safeplan.cli.bench.timing import stats as _stats
from safeplan.cli.bench.timing import time_each

#: The direction u of the benchmark (ours: any fixed unit vector does).
DIRECTION = np.array([0.48, -0.6, 0.64])


def _time_batch(fn, qs: np.ndarray, reps: int, chunk: int) -> list[float]:
    """Per-configuration times of batched calls on ``chunk`` configurations at a time."""
    fn(qs[:100])  # warm up
    out = []
    for _ in range(reps):
        for start in range(0, len(qs), chunk):
            part = qs[start : start + chunk]
            t0 = time.perf_counter_ns()
            fn(part)
            out.append((time.perf_counter_ns() - t0) / len(part))
    return out


def _pinocchio():
    """Pinocchio's effective mass at the Panda's TCP, or None when it is not installed."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    import xml.etree.ElementTree as ET

    root = ET.parse(robots.panda_urdf_path()).getroot()
    for el in list(root):
        if "finger" in el.get("name", ""):
            root.remove(el)  # the chain safeplan builds (tests/test_kinematics.py does the same)
    model = pin.buildModelFromXML(ET.tostring(root, encoding="unicode"))
    data = model.createData()
    tcp = model.getFrameId("panda_hand_tcp")

    def effective_mass(q):
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        a = pin.computeFrameJacobian(model, data, q, tcp, pin.LOCAL_WORLD_ALIGNED)[:3].T @ DIRECTION
        return 1.0 / float(a @ np.linalg.solve(m, a))

    def mass_matrix(q):
        return pin.crba(model, data, q)

    return effective_mass, mass_matrix


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="safeplan bench dynamics")
    parser.add_argument(
        "--batch", type=count("the batch size"), default=50_000, help="configurations timed"
    )
    parser.add_argument(
        "--reps", type=count("the repetition count"), default=7, help="repetitions of the batch"
    )
    parser.add_argument(
        "--singles", type=count("the single-call count"), default=2000, help="single calls timed"
    )
    parser.add_argument(
        "--chunk",
        type=count("the chunk size"),
        default=1000,
        help="configurations per batched call",
    )
    args = parser.parse_args(argv)
    robot = robots.panda()
    lim = robot.limits
    qs = np.random.default_rng(0).uniform(lim["lower"], lim["upper"], (args.batch, robot.dof))
    tool = robot.dof + 1

    def ours(q):
        return robot.effective_mass(q, tool, (0.0, 0.0, 0.0), DIRECTION)

    rows = [
        (
            f"safeplan effective mass, batched ({args.chunk:,} per call)",
            *_stats(_time_batch(ours, qs, args.reps, args.chunk)),
        ),
        ("safeplan effective mass, single call", *_stats(time_each(ours, qs[: args.singles]))),
        (
            "safeplan FK + CoM + I_b, batched (load reference)",
            *_stats(_time_batch(robot.mass_properties, qs, args.reps, args.chunk)),
        ),
        (
            "safeplan M(q), batched",
            *_stats(_time_batch(robot.mass_matrix, qs, args.reps, args.chunk)),
        ),
    ]
    peer = _pinocchio()
    if peer is None:
        rows.append(("Pinocchio (not installed)", float("nan"), float("nan"), float("nan")))
    else:
        pin_mu, pin_m = peer
        rows.append(
            (
                "Pinocchio effective mass, Python loop",
                *_stats(time_each(pin_mu, qs[: args.singles])),
            )
        )
        rows.append(("Pinocchio crba, Python loop", *_stats(time_each(pin_m, qs[: args.singles]))))
    print("Panda, effective mass at the TCP along u and M(q), per configuration, one thread.")
    print(f"Machine: {machine()}")
    print(f"{'implementation':<46} {'median [ns]':>12} {'p90 [ns]':>12} {'best [ns]':>12}")
    for name, med, p90, best in rows:
        print(f"{name:<46} {med:>12.0f} {p90:>12.0f} {best:>12.0f}")
    return 0
