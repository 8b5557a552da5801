"""Hashes of what the safe planner returns, for checking that a speed-up changes no result.

Plans the PUMA hand-over of ``bench planner`` from both starts, every segment of the example
scene files and the first ``--scenes`` scenes of a ``bench safety`` seed (its budget: no time
limit, so searches end on ``max_expansions`` alone), each with ``SafePlanner()`` and
``SafePlanner.paper()``, and prints one line per plan: the SHA-256 of its status, path,
waypoint metrics, stage switch, expansions, dense metrics (``along_path``) and improvement
report, bit for bit, and its wall time. The last line hashes all of them. Run it before and
after a change and compare (``diff``): the times differ, the hashes must not.

    PYTHONPATH=python python scripts/plan_hashes.py > before.txt
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

import numpy as np

import safeplan as sp
from safeplan.benchmark import planners, scenes
from safeplan.scene import load_scene
from safeplan.task import plan_task, planner_for, segments_for

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ("crs_pp", "crs_rr", "planar_handover", "puma_person")


def _feed(h, value) -> None:
    """Every bit of `value` into `h`, with its structure (keys, lengths, types)."""
    if isinstance(value, dict):
        h.update(b"{")
        for k in sorted(value):
            h.update(repr(k).encode())
            _feed(h, value[k])
        h.update(b"}")
    elif isinstance(value, list | tuple):
        h.update(f"[{len(value)}".encode())
        for v in value:
            _feed(h, v)
        h.update(b"]")
    elif isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        h.update(f"a{a.dtype}{a.shape}".encode())
        h.update(a.tobytes())
    elif isinstance(value, float | np.floating):
        h.update(b"f" + np.float64(value).tobytes())
    else:
        h.update(repr(value).encode())


def digest(res) -> str:
    """The SHA-256 of what a plan returned (not its time nor its evaluation count)."""
    h = hashlib.sha256()
    for part in (
        str(res.status),
        res.path,
        res.metrics,
        res.stage2_index,
        res.expansions,
        res.along_path,
        res.improvement,
        res.backwards,
    ):
        _feed(h, part)
    return h.hexdigest()


def _planners():
    return [("safe", sp.SafePlanner), ("paper", sp.SafePlanner.paper)]


def _handover():
    from safeplan.cli.bench.planner import REVERSED, START, TARGET, _scene

    scene = _scene()
    hand = scene.humans[0].hand_position("right")
    for name, start in (("start", START), ("reversed", REVERSED)):
        for label, make in _planners():
            res = make().plan(scene, start, hand, interactive=True, target=TARGET)
            yield f"handover/{name}/{label}", res


def _examples():
    for stem in EXAMPLES:
        sf = load_scene(ROOT / "examples" / "scenes" / f"{stem}.toml")
        for label in ("safe", "paper"):
            planner = planner_for(sf)
            if label == "paper":
                planner = sp.SafePlanner.paper(None, sf.stages, planner.settings, sf.cost)
            plan = plan_task(planner, sf.scene, sf.start, segments_for(sf))
            for k, res in enumerate(plan.results()):
                yield f"example/{stem}/segment{k}/{label}", res


def _bench(seed: int, n: int):
    for k in range(n):
        b = scenes.generate(seed, k)
        for label, make in _planners():
            p = make()
            p.settings = p.settings.replace(max_time=planners.UNBOUNDED_TIME)
            res = p.plan(b.scene, b.start, b.goal, interactive=b.interactive, target=b.target)
            yield f"bench/{seed}/{k}/{b.robot_name}/{label}", res


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=5, help="bench safety seed (default 5)")
    ap.add_argument("--scenes", type=int, default=10, help="bench safety scenes (default 10)")
    ap.add_argument("--only", choices=("handover", "examples", "bench"), help="one group alone")
    args = ap.parse_args(argv)
    groups = {
        "handover": _handover,
        "examples": _examples,
        "bench": lambda: _bench(args.seed, args.scenes),
    }
    total = hashlib.sha256()
    for name, group in groups.items():
        if args.only and name != args.only:
            continue
        for key, res in group():
            d = digest(res)
            total.update(f"{key} {d}\n".encode())
            print(f"{key:<44} {d[:16]} {res.nanoseconds * 1e-6:9.1f} ms", flush=True)
    print(f"{'all':<44} {total.hexdigest()[:16]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
