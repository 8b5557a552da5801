"""safeplan plan SCENE --out DIR: plans the scene file's task, segment by segment, and
writes one path per segment (CSV and JSON) plus the joined task path, with a summary.
Segments are numbered from 0, as the file's ``task.segments[k]``: ``segment0.csv``, ...
Then it times every solved segment at each ``--speed`` factor k (eqs. 13-14) and writes the
timed trajectories, with the robot's joint names, in each ``--format``: ``segmentK_k<k>.csv``
(t, q_<joint>..., qd_<joint>..., qdd_<joint>...), and ``.json`` / ``.yaml`` in the layout of
ROS trajectory_msgs/JointTrajectory; ``task_k<k>.*`` plays the segments one after another
(each at rest at its ends) when every segment was solved.

DIR is written whole (``atomic.folder``): a run that fails or is killed leaves the old DIR.
Exit status 4 when a segment is not solved (its paths are written all the same)."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .. import atomic
from ..errors import SafeplanError, SceneError
from ..scene import SceneFile, load_scene
from ..task import _resolve, plan_task, planner_for, segments_for, with_departures
from ..trajectory_export import FORMATS, export_timed, moves, parse_formats, parse_speeds
from ..trajectory_files import QUANTITIES
from . import EXIT_NOT_SOLVED, command, out_folder, plain


def _segment_error(
    sf: SceneFile, k: int, e: SafeplanError, base: str = "task.segments"
) -> SceneError:
    """An engine error about segment ``k`` of ``base`` (the file's ``task.segments``, or
    ``do``'s ``command.segments``), as a scene-file error naming the file and segment."""
    key = f"{base}[{k}]" + (f".{e.field}" if e.field else "")
    err = SceneError(f"{sf.path}: {base}[{k}]: {e}")
    err.field, err.value, err.file = key, e.value, str(sf.path)
    return err


def check_plannable(sf: SceneFile, planner: str = "safe") -> None:
    """Hands each segment to the planner that ``plan`` builds, with a budget of one expansion,
    so that whatever the engine would refuse (a setting, a goal) raises here as it would
    there: a SceneError naming the file and the segment."""
    p = planner_for(sf, planner)
    p.settings = p.settings.replace(max_expansions=1)
    if planner == "potential_field":
        p.potential_field = p.potential_field.replace(max_iterations=1)
    if planner == "rrt_connect":
        p.sampling = p.sampling.replace(max_expansions=1, shortcut_attempts=0)
    for k, seg in enumerate(with_departures(segments_for(sf))):
        try:
            goal, target = _resolve(sf.scene, seg)
            p.plan(
                sf.scene,
                sf.start,
                goal,
                interactive=seg.interactive,
                target=target,
                orientation=seg.orientation,
            )
        except SafeplanError as e:
            raise _segment_error(sf, k, e) from None


def _task_csv(joined: np.ndarray, joint_names: list[str]) -> str:
    rows = [",".join(joint_names)]
    rows += [",".join(f"{v:.9g}" for v in q) for q in joined]
    return "\n".join(rows) + "\n"


#: What ``plan`` writes into its folder (a rerun may replace a folder holding only these).
OUTPUTS = (
    "segment*.csv",
    "segment*.json",
    "segment*_k*.yaml",
    "task.csv",
    "task.json",
    "task_k*.csv",
    "task_k*.json",
    "task_k*.yaml",
)
#: "max DC" and "min D_O" hold along the whole path (every edge resampled, PlanResult.along_path).
HEAD = ("segment", "status", "waypoints", "expansions", "ms", "max DC", "min D_O")


def _row(k: int, res, s: dict) -> str:
    return (
        f"segment{k:<3} {res.status:<17} {len(res.path):>9} {res.expansions:>10} "
        f"{s['planning_ms']:>8.1f} {s['max_danger']:>8.4f} {s['min_clearance']:>8.3f}"
    )


def _write(out: Path, scene_path: str, sf: SceneFile, plan, extra: dict, base: str) -> list[dict]:
    """Writes every segment, the joined path and task.json into ``out``; prints a table."""
    summaries = []
    print("{:<10} {:<17} {:>9} {:>10} {:>8} {:>8} {:>8}".format(*HEAD))
    for k in range(len(plan.futures)):
        try:
            res = plan.segment(k)
        except SafeplanError as e:
            raise _segment_error(sf, k, e, base) from None
        res.write(out, f"segment{k}", sf.scene.robot.joint_names)
        summaries.append(res.summary())
        print(_row(k, res, summaries[-1]))
    joined = plan.joined_path()
    atomic.write_text(out / "task.csv", _task_csv(joined, sf.scene.robot.joint_names))
    doc = {
        "scene": scene_path,
        **extra,
        "solved": plan.solved,
        "segments": summaries,
        "path": np.asarray(joined).tolist(),
    }
    atomic.write_json(out / "task.json", doc)
    return summaries


def _write_timed(out: Path, sf: SceneFile, plan, args) -> list:
    """Times each solved segment, and the whole task when every one was, at each speed."""
    robot, files = sf.scene.robot, []
    paths = [res.path for res in plan.results()]
    options = {
        "speeds": args.speed,
        "formats": args.format,
        "quantities": args.quantities,
    }
    for k, (path, res) in enumerate(zip(paths, plan.results(), strict=True)):
        if res.solved and moves(path):
            files += export_timed([path], robot, out, f"segment{k}", **options)
    if plan.solved and any(moves(p) for p in paths):
        task = export_timed(paths, robot, out, "task", **options)
        for f in task:
            if f.format == args.format[0]:
                print(f"task timed at k = {f.speed:g}: {f.duration:.3f} s ({f.path.name})")
        files += task
    return files


def _csv_list(parse):
    """An argparse type from a parser of comma-separated lists (errors as argparse's own)."""

    def read(text: str):
        try:
            return parse(text)
        except SafeplanError as e:
            raise argparse.ArgumentTypeError(str(e)) from None

    return read


def _quantities(text: str) -> tuple[str, ...]:
    items = tuple(t.strip() for t in text.split(",") if t.strip())
    if not items or items[0] != "q" or any(t not in QUANTITIES for t in items):
        raise argparse.ArgumentTypeError(f"expected 'q' first, then any of {QUANTITIES}: {text!r}")
    return items


def add_output_options(parser: argparse.ArgumentParser, out_required: bool = True) -> None:
    """The options of ``plan`` that ``do`` shares: --out, --planner, --speed, --format,
    --quantities."""
    parser.add_argument(
        "--out",
        required=out_required,
        type=out_folder,
        metavar="DIR",
        help="output folder, written whole (a name ending in .json, .csv, ... is refused)",
    )
    parser.add_argument(
        "--planner",
        choices=["safe", "potential_field", "rrt_connect"],
        default="safe",
        help="safe: the [planner] and [cost] tables; potential_field: the [potential_field] "
        "table, with its own iteration budget max_iterations; rrt_connect: RRT-Connect over all "
        "joints with the [sampling] table, for configuration goals (default: safe)",
    )
    parser.add_argument(
        "--speed",
        type=_csv_list(parse_speeds),
        default=(0.5,),
        help="speed factors k in (0, 1] or slow/medium/fast, comma-separated (default 0.5)",
    )
    parser.add_argument(
        "--format",
        type=_csv_list(parse_formats),
        default=("csv",),
        help=f"timed trajectory formats, comma-separated, of {', '.join(FORMATS)} (default csv)",
    )
    parser.add_argument(
        "--quantities",
        type=_quantities,
        default=QUANTITIES,
        help="sampled columns: q, then optionally qd, qdd (default q,qd,qdd)",
    )


def plan_and_write(
    sf: SceneFile, segments: list, args, extra: dict | None = None, base: str = "task.segments"
) -> int:
    """Plans ``segments`` from the file's start, pipelined (``plan_task``), and writes what
    ``plan`` writes into ``args.out`` (``extra`` goes into task.json; an engine error names
    segment k as ``base[k]``); the exit status."""
    planner = planner_for(sf, args.planner)
    with atomic.folder(args.out, owns=OUTPUTS) as out:
        plan = plan_task(planner, sf.scene, sf.start, segments)
        summaries = _write(out, str(args.scene), sf, plan, extra or {}, base)
        timed = _write_timed(out, sf, plan, args)
    print(
        f"wrote {len(summaries)} segments, the joined task path and {len(timed)} timed "
        f"trajectories to {args.out}"
    )
    return 0 if plan.solved else EXIT_NOT_SOLVED


@command("plan")
def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="safeplan plan", description=plain(__doc__))
    parser.add_argument("scene", help="scene file (TOML)")
    add_output_options(parser)
    args = parser.parse_args(argv)
    sf = load_scene(args.scene)
    if sf.task is None:
        err = SceneError(f"{args.scene}: the scene has no [task]; nothing to plan")
        err.field, err.file = "task", str(args.scene)
        raise err
    return plan_and_write(sf, segments_for(sf), args)
