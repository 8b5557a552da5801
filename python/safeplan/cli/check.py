"""safeplan check SCENE...: validates scene files and prints a summary of each."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import SafeplanError
from . import EXIT_BAD_INPUT, command, error


def _fmt(v) -> str:
    return "[" + ", ".join(f"{x:.3f}" for x in np.asarray(v, dtype=float).ravel()) + "]"


def _value(v) -> str:
    if isinstance(v, tuple):
        return "[" + ", ".join(f"{x:g}" for x in v) + "]"
    if isinstance(v, bool):
        return str(v).lower()
    return f"{v:g}" if isinstance(v, float) else str(v)


def _unset(sf, name: str) -> str:
    """What a setting left at None means for this scene."""
    meanings = {
        "active_joints": f"none: the robot's {sf.scene.robot.gross_joints} gross joints",
        "single_stage": "none: the stage-1 weights",
        "max_inertia": "none: the robot's largest",
        "danger_scale": f"none: {sf.cost.effective_danger_scale:g} for {sf.cost.criterion}",
    }
    return meanings.get(name, "none")


def _settings(sf) -> list[str]:
    """Every setting the planners use, by table, marked "file" or "default" (the engine's)."""
    lines = ["  settings   (file: given in the scene file; default: the engine's default)"]
    for table, name, value, given in sf.effective_settings():
        shown = _unset(sf, name) if value is None else _value(value)
        lines.append(f"    {table + '.' + name:<34} {shown:<34} {'file' if given else 'default'}")
    return lines


def _goal(g) -> str:
    if "configuration" in g:
        return f"configuration {_fmt(g['configuration'])}"
    point = f" ({g['person']}.{g['point']})" if "point" in g else ""
    return f"position {_fmt(g['position'])}{point}"


def _segments(sf) -> list[str]:
    """One line per task segment, numbered from 0 as ``task.segments[k]``: the goal, what is
    left out of the obstacles and why, the tool orientation, the action."""
    from ..task import segments_for, with_departures

    names = [h.name for h in sf.scene.humans]
    planned = with_departures(segments_for(sf))
    lines = []
    for k, (g, seg) in enumerate(zip(sf.goals, planned, strict=True)):
        kind = "interactive" if g["interactive"] else "non-interactive"
        left_out = ", ".join(f"{names[i]}/{r}" for i, r in g["excluded"])
        text = f"  segment {k}  {_goal(g)}, {kind}"
        if left_out:
            text += f" (not obstacles: {left_out})"
        elif seg.departure:
            regions = ", ".join(f"{p}/{r}" for p, r in seg.target or [])
            text += (
                f" (departure: {regions} not obstacles, as the robot leaves "
                f"segment {k - 1}'s hand-over)"
            )
        if g.get("orientation") is not None:
            rpy = sf.model.task.segments[k].orientation
            text += f", tool orientation rpy {_fmt(rpy)} rad held"
        lines.append(text + f", then {g['action']}")
    return lines


def _objects(sf) -> list[str]:
    """One line per named object (commands, ``safeplan do``): where it is gripped, what holds
    it, where things are put on it."""
    from ..things import support_spot, support_top

    shapes = {o.name: o.shapes for o in sf.scene.obstacles}
    lines = []
    for t in sf.scene.objects:
        parts = []
        if t.position is not None:
            parts.append(f"grip at {_fmt(t.position)} m" + (f" on {t.on}" if t.on else ""))
        if t.held_by is not None:
            parts.append(f"held by {t.held_by}")
        if t.support is not None:
            sh = shapes.get(t.obstacle, ())
            top, spot = support_top(t, sh), support_spot(t, sh)
            parts.append(f"support, things put at {_fmt(spot)} m, top z = {top:.3f} m")
        if not t.graspable:
            parts.append("not graspable")
        lines.append(f"  object     {t.label}: {', '.join(parts)}")
    return lines


def summary(sf) -> str:
    """A readable summary of a loaded scene file."""
    scene, robot = sf.scene, sf.scene.robot
    n_robot, n_env = scene.core.leaf_counts
    lines = [
        f"scene {sf.path}" + (f": {sf.model.name}" if sf.model.name else ""),
        f"  robot      {robot.name}, {robot.dof} joints, {robot.total_mass:.2f} kg, "
        f"{sf.model.robot.levels} levels, {n_robot} finest robot balls",
        f"  start      {_fmt(sf.start)} rad",
    ]
    for h in scene.humans:
        lines.append(
            f"  person     {h.name}: {h.height:.2f} m, {h.mass:.1f} kg, "
            f"CoM {_fmt(h.com)} m, {len(h.regions)} regions"
        )
    for o in scene.obstacles:
        kinds = ", ".join(type(s).__name__.lower() for s in o.shapes)
        lines.append(f"  obstacle   {o.name}: {kinds}")
    lines += _objects(sf)
    if scene.floor is None:
        lines.append("  floor      none")
    else:
        height, link = scene.core.floor_distance(sf.start.tolist())
        lines.append(
            f"  floor      z = {scene.floor:g} m, a plane (start {height:.3f} m above it, "
            f"{robot.link_names[link]})"
            if scene.core.floor_links
            else f"  floor      z = {scene.floor:g} m, a plane; no link changes height"
        )
    lines.append(f"  balls      {n_env} finest balls in the environment")
    d = sf.distance()
    lines.append(
        f"  at start   distance {float(d.distance):.3f} m ({d.closest}), level {int(d.level)}"
    )
    lines += _segments(sf)
    lines += _settings(sf)
    return "\n".join(lines)


@command("check")
def main(argv: list[str]) -> int:
    """Validates scene files and prints a summary of each; 1 when any is invalid. A scene is
    valid when it loads and the planner that ``plan`` builds accepts its settings and goals."""
    from ..scene import load_scene
    from .plan import check_plannable

    ap = argparse.ArgumentParser(
        prog="safeplan check", description="validate scene files and summarise them"
    )
    ap.add_argument("scenes", nargs="*", help="scene files (TOML)")
    ap.add_argument("--schema", action="store_true", help="print the JSON Schema of scene files")
    args = ap.parse_args(argv)
    if args.schema:
        import json

        from ..scene import scene_schema

        print(json.dumps(scene_schema(), indent=2))
        return 0
    if not args.scenes:
        ap.error("give at least one scene file")
    status = 0
    for path in args.scenes:
        try:
            sf = load_scene(path)
            check_plannable(sf)
            print(summary(sf))
        except SafeplanError as e:
            error("check", str(e))  # the others are still checked
            status = EXIT_BAD_INPUT
    return status
