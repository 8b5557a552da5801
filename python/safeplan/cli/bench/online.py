"""``safeplan bench online``: the three executives (open loop, speed-and-separation only, the
full loop of Fig. 1) over seeded episodes (scripted motions x the shipped scenes x seeds), in
parallel processes; and one safety step timed three ways in the same run: inside the engine
(``SafetyStepper.time_steps``, steps in a Rust loop, the issue's target: <= 20 us), as one
Python call (``SafetyStepper.step``), and the distance alone in numpy (the peer).
``--step``: the step table only. ``--report DIR``: the tables also as a report page, written
whole."""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from safeplan import atomic
from safeplan.cli import out_folder, plain
from safeplan.cli.arguments import count, workers
from safeplan.cli.bench import machine
from safeplan.cli.bench.timing import stats
from safeplan.online.compare import SCENES, _plan, compare, table
from safeplan.online.runner import BACKENDS

#: The issue's target for one safety step in the engine [us].
STEP_TARGET_US = 20.0
#: Steps timed per scene in the engine loop and through Python, and numpy steps (ours).
ENGINE_STEPS, NUMPY_STEPS = 20_000, 500
#: What --report writes.
OUTPUTS = ("report.html", "results.json")


def _step_times(scene: str, n: int = 2000) -> tuple[list[float], list[float], list[float]]:
    """Per step [ns]: the engine's own loop, one Python call, numpy's distance."""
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
    loop = safety.stepper.time_steps(np.asarray(qs), ENGINE_STEPS, 0.01)
    safety.stepper.reset()
    engine, numpy_ = [], []
    for i, q in enumerate(qs):
        t0 = time.perf_counter_ns()
        safety.stepper.step(q, i, 0.01)
        engine.append(time.perf_counter_ns() - t0)
    for i, q in enumerate(qs[:NUMPY_STEPS]):
        t0 = time.perf_counter_ns()
        b = safety.balls(np.asarray(q))
        person_distance(b, prims.capsules[i], prims.boxes[i])
        numpy_.append(time.perf_counter_ns() - t0)
    return loop, engine, numpy_


def step_table(scenes=SCENES) -> list[dict]:
    """Per scene: median and p90 [ns] of the three timings."""
    rows = []
    for sc in scenes:
        loop, call, peer = (stats(x)[:2] for x in _step_times(sc))
        rows.append({"scene": sc, "engine": loop, "python call": call, "numpy": peer})
    return rows


def _print_steps(rows: list[dict]) -> None:
    print(f"\none safety step [us] (target: <= {STEP_TARGET_US:g} us in the engine)")
    print(f"{'scene':<16} {'engine loop':>11} {'p90':>6} {'Python call':>11} {'p90':>6} "
          f"{'numpy':>8} {'p90':>6}")  # fmt: skip
    for r in rows:
        (lm, lp), (cm, cp), (nm, np90) = r["engine"], r["python call"], r["numpy"]
        print(f"{r['scene']:<16} {lm / 1e3:11.2f} {lp / 1e3:6.2f} {cm / 1e3:11.2f} "
              f"{cp / 1e3:6.2f} {nm / 1e3:8.1f} {np90 / 1e3:6.1f}")  # fmt: skip


def _step_html(rows: list[dict]) -> str:
    from safeplan.report.page import table as html_table

    shown = [
        {
            "scene": r["scene"],
            "engine loop median [us]": r["engine"][0] / 1e3,
            "p90 ": r["engine"][1] / 1e3,
            "Python call median [us]": r["python call"][0] / 1e3,
            "p90  ": r["python call"][1] / 1e3,
            "numpy median [us]": r["numpy"][0] / 1e3,
            "p90": r["numpy"][1] / 1e3,
        }
        for r in rows
    ]
    return html_table(shown, list(shown[0]) if shown else [], "online-step")


def _write_report(out, head: str, steps: list[dict], compared: list[dict], note: str) -> None:
    from safeplan.report.episode import comparison_section
    from safeplan.report.page import page

    sections = [("machine", f"<p>{head}</p>"), ("one safety step", _step_html(steps))]
    if compared:
        sections.append(("the executives compared", comparison_section(compared, note)))
    with atomic.folder(out, owns=OUTPUTS) as tmp:
        atomic.write_text(tmp / "report.html", page("safeplan bench online", sections))
        atomic.write_json(tmp / "results.json", {"machine": head, "steps": steps,
                                                 "comparison": compared})  # fmt: skip


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="safeplan bench online", description=plain(__doc__))
    p.add_argument(
        "--seeds",
        type=count("the seed count"),
        default=5,
        help="seeds per motion and scene (5: 100 episodes)",
    )
    p.add_argument("--workers", type=workers, default=None, help="processes (default: the cores)")
    p.add_argument("--backend", choices=BACKENDS, default="process", help="serial, process or ray")
    p.add_argument(
        "--iso13855", action="store_true", help="also run with v_h = 1.6 m/s (ISO 13855)"
    )
    p.add_argument("--step", action="store_true", help="only time the safety step")
    p.add_argument("--scenes", nargs="+", choices=SCENES, default=list(SCENES),
                   help="shipped scenes to run (default: all four)")  # fmt: skip
    p.add_argument("--report", type=out_folder, metavar="DIR",
                   help=f"also write {', '.join(OUTPUTS)} here, whole or not at all")  # fmt: skip
    args = p.parse_args(argv)
    head = f"machine: {machine()}"
    print(head)
    steps = step_table(args.scenes)
    _print_steps(steps)
    if args.step:
        if args.report is not None:
            _write_report(args.report, head, steps, [], "")
        return 0
    t0 = time.perf_counter()
    rows = compare(args.seeds, args.workers, args.backend, scenes=args.scenes)
    if args.iso13855:
        rows += compare(
            args.seeds,
            args.workers,
            args.backend,
            scenes=args.scenes,
            executives=("separation", "full"),
            source="iso13855",
        )
    wall = time.perf_counter() - t0
    n = len({(r["scene"], r["motion"], r["seed"]) for r in rows})
    note = f"{n} episodes per executive ({len(rows)} runs, {wall:.0f} s wall)"
    print(f"\n{note}")
    cols = ("done", "time s", "min d", "med d", "contact", "moving", ">ISO", "PFL", ">ISO", "stops")
    widths = (5, 7, 6, 6, 7, 6, 5, 4, 5, 6)
    print(
        f"{'executive':<11} {'v_h':<9} "
        + " ".join(f"{c:>{w}}" for c, w in zip(cols, widths, strict=True))
    )
    compared = table(rows)
    for r in compared:
        t = "-" if math.isnan(r["time"]) else f"{r['time']:.1f}"
        print(
            f"{r['executive']:<11} {r['v_h']:<9} {r['completed']:5.0%} {t:>7} "
            f"{r['min_distance']:6.3f} {r['median_min_distance']:6.3f} {r['contact']:7d} "
            f"{r['contact_moving']:6d} {r['contact_above_iso']:5d} {r['contact_pfl']:4d} "
            f"{r['contact_pfl_above_iso']:5d} {r['stops']:6.1f}"
        )
    if args.report is not None:
        _write_report(args.report, head, steps, compared, note)
    return 0
