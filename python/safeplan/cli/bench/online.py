"""``safeplan bench online``: the three executives (open loop, speed-and-separation only, the
full loop of Fig. 1) over seeded episodes (scripted motions x the shipped scenes x seeds), in
parallel processes; and the engine's safety step (``SafetyStepper.step``) beside the same
distance in numpy, in the same run."""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from safeplan.cli import plain
from safeplan.cli.bench import machine
from safeplan.cli.bench.timing import stats
from safeplan.online.compare import SCENES, _plan, compare, table
from safeplan.online.runner import BACKENDS


def _step_times(scene: str, n: int = 2000) -> tuple[list[float], list[float]]:
    from safeplan.online.motion import scripted_motion
    from safeplan.online.safety import SafetyModule
    from safeplan.online.separation import person_distance

    plan = _plan(scene)
    sf = plan.scene_file
    stream = scripted_motion("reach", sf.scene.humans[0], 0, n * 0.01 + 1)
    prims, _ = stream.at(np.arange(n) * 0.01)
    safety = SafetyModule(sf.scene, sf.cost)
    safety.set_motion(prims)
    rng = np.random.default_rng(0)
    path = np.vstack(plan.paths)
    qs = [list(path[i]) for i in rng.integers(0, len(path), n)]
    engine, numpy_ = [], []
    for i, q in enumerate(qs):
        t0 = time.perf_counter_ns()
        safety.stepper.step(q, i, 0.01)
        engine.append(time.perf_counter_ns() - t0)
    for i, q in enumerate(qs[:500]):
        t0 = time.perf_counter_ns()
        b = safety.balls(np.asarray(q))
        person_distance(b, prims.capsules[i], prims.boxes[i])
        numpy_.append(time.perf_counter_ns() - t0)
    return engine, numpy_


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="safeplan bench online", description=plain(__doc__))
    p.add_argument(
        "--seeds", type=int, default=5, help="seeds per motion and scene (5: 100 episodes)"
    )
    p.add_argument("--workers", type=int, default=None, help="processes (default: the cores)")
    p.add_argument("--backend", choices=BACKENDS, default="process", help="serial, process or ray")
    p.add_argument(
        "--iso13855", action="store_true", help="also run with v_h = 1.6 m/s (ISO 13855)"
    )
    args = p.parse_args(argv)
    print(f"machine: {machine()}")
    print("\none safety step (engine SafetyStepper.step, one Python call) beside numpy [us]")
    print(f"{'scene':<16} {'engine median':>13} {'p90':>7} {'numpy median':>13} {'p90':>7}")
    for sc in SCENES:
        e, n = _step_times(sc)
        (em, ep, _), (nm, np90, _) = stats(e), stats(n)
        print(f"{sc:<16} {em / 1e3:13.1f} {ep / 1e3:7.1f} {nm / 1e3:13.1f} {np90 / 1e3:7.1f}")
    t0 = time.perf_counter()
    rows = compare(args.seeds, args.workers, args.backend)
    if args.iso13855:
        rows += compare(
            args.seeds,
            args.workers,
            args.backend,
            executives=("separation", "full"),
            source="iso13855",
        )
    wall = time.perf_counter() - t0
    n = len({(r["scene"], r["motion"], r["seed"]) for r in rows})
    print(f"\n{n} episodes per executive ({len(rows)} runs, {wall:.0f} s wall)")
    cols = ("done", "time s", "min d", "med d", "contact", "moving", ">ISO", "stops")
    widths = (5, 7, 6, 6, 7, 6, 5, 6)
    print(
        f"{'executive':<11} {'v_h':<9} "
        + " ".join(f"{c:>{w}}" for c, w in zip(cols, widths, strict=True))
    )
    for r in table(rows):
        t = "-" if math.isnan(r["time"]) else f"{r['time']:.1f}"
        print(
            f"{r['executive']:<11} {r['v_h']:<9} {r['completed']:5.0%} {t:>7} "
            f"{r['min_distance']:6.3f} {r['median_min_distance']:6.3f} {r['contact']:7d} "
            f"{r['contact_moving']:6d} {r['contact_above_iso']:5d} {r['stops']:6.1f}"
        )
    return 0
