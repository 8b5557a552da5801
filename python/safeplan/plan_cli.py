"""``safeplan plan SCENE --out DIR``: plans the scene file's task, segment by segment, and
writes one path per segment (CSV and JSON) plus the joined task path, with a summary."""

from __future__ import annotations

import argparse
import json

import numpy as np

from .atomic import write_text
from .planner import PlannerSettings, PotentialFieldPlanner, SafePlanner, Stages
from .scene import load_scene
from .task import Segment, plan_task


def planner_from(model, planner: str):
    """The planner a scene file's ``[planner]`` table describes."""
    settings = PlannerSettings(resolution=model.resolution, max_expansions=model.budget)
    if planner == "potential_field":
        return PotentialFieldPlanner(settings=settings)
    stages = Stages(tuple(model.stage1), tuple(model.stage2), model.threshold)
    return SafePlanner(danger=model.danger, stages=stages, settings=settings)


def segments_from(sf) -> list[Segment]:
    """The task's segments with their goals resolved by the scene file."""
    out = []
    for k, g in enumerate(sf.goals):
        goal = g["position"] if "position" in g else {"configuration": list(g["configuration"])}
        target = [(sf.scene.humans[i].name, region) for i, region in g["excluded"]] or None
        out.append(
            Segment(
                goal=goal,
                interactive=g["interactive"],
                target=target,
                action=g["action"],
                name=f"segment{k + 1}",
            )
        )
    return out


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="safeplan plan", description=__doc__)
    parser.add_argument("scene", help="scene file (TOML)")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--planner", choices=["safe", "potential_field"], default="safe")
    args = parser.parse_args(argv)
    sf = load_scene(args.scene)
    if sf.task is None:
        print(f"{args.scene}: the scene has no [task]; nothing to plan")
        return 2
    planner = planner_from(sf.planner, args.planner)
    plan = plan_task(planner, sf.scene, sf.start, segments_from(sf))
    summaries = []
    head = ("segment", "status", "waypoints", "expansions", "ms", "max DC", "min D_O")
    print("{:<10} {:<17} {:>9} {:>10} {:>8} {:>8} {:>8}".format(*head))
    for k, res in enumerate(plan):
        res.write(args.out, f"segment{k + 1}")
        s = res.summary()
        summaries.append(s)
        print(
            f"segment{k + 1:<3} {res.status:<17} {len(res.path):>9} {res.expansions:>10} "
            f"{s['planning_ms']:>8.1f} {s['max_danger']:>8.4f} {s['min_obstacle_distance']:>8.3f}"
        )
    joined = plan.joined_path()
    rows = [",".join(f"q{i + 1}" for i in range(joined.shape[1]))]
    rows += [",".join(f"{v:.9g}" for v in q) for q in joined]
    write_text(_out(args.out) / "task.csv", "\n".join(rows) + "\n")
    doc = {
        "scene": str(args.scene),
        "solved": plan.solved,
        "segments": summaries,
        "path": np.asarray(joined).tolist(),
    }
    write_text(_out(args.out) / "task.json", json.dumps(doc, indent=1))
    print(f"wrote {len(summaries)} segments and the joined task path to {args.out}")
    return 0 if plan.solved else 1


def _out(path):
    from pathlib import Path

    p = Path(path)
    p.mkdir(parents=True, exist_ok=True)
    return p
