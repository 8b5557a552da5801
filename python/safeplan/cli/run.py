"""safeplan run SCENE --motion MOTION --out DIR: executes the scene file's plan next to a
person who moves, one 10 ms control step at a time on simulated time, and writes DIR whole
(``atomic.folder``): ``log.csv`` (per step: t, q, qd, speed factor, distance, danger,
protective distance S_p, ISO margin, action ...), ``summary.json``, ``motion.csv``, one
``trajectory_N.json`` per replanned segment, and the report: ``animation.html`` (the robot and
the moving person over time, one self-contained page), ``episode.png`` (the per-step plots)
and ``report.html`` (the summary, the actions, the plots and the animation).

MOTION: a keypoint file (.csv or .json, COCO-17 with timestamps and confidences, see
``safeplan.online.motion``) or a scripted motion (reach, lean_in, walk_past, stand_up,
withdraw) drawn with ``--seed``. ``--executive``: open_loop, separation or full (default).
``--approval FILE``: a CSV ``t,approval`` (default: the documented distance model)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .. import atomic
from ..online import EXECUTIVES, MOTIONS, ApprovalSignal, run
from ..online.episode import OUTPUTS as LOG_OUTPUTS
from ..online.episode import write_episode_files
from ..report.episode import REPORT_OUTPUTS, write_episode_report
from . import command, out_folder, plain
from .arguments import seed

#: What ``--out`` holds (a re-run into it replaces these, and only these).
OUTPUTS = LOG_OUTPUTS + REPORT_OUTPUTS


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="safeplan run", description=plain(__doc__))
    p.add_argument("scene", help="a scene file (.toml) with a person")
    p.add_argument(
        "--motion", default="reach", help=f"a .csv/.json file or one of {', '.join(MOTIONS)}"
    )
    p.add_argument(
        "--executive",
        choices=EXECUTIVES,
        default="full",
        help="open_loop, separation or full (default)",
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of a scripted motion (default 0)")
    p.add_argument("--approval", default=None, help="CSV with columns t, approval")
    p.add_argument(
        "--out",
        type=out_folder,
        required=True,
        help="folder written whole: log.csv, summary.json, motion.csv, report.html, ...",
    )
    return p


@command("run")
def main(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    approval = ApprovalSignal.read(args.approval) if args.approval else None
    ep = run(
        args.scene,
        args.motion,
        executive=args.executive,
        seed=args.seed,
        approval=approval,
    )
    title = f"safeplan run {Path(args.scene).name}: {args.executive}, motion {args.motion}"
    with atomic.folder(args.out, owns=OUTPUTS) as tmp:
        write_episode_files(ep, ep.plan, ep.stream, tmp)
        write_episode_report(tmp, ep, title=title)
    print(json.dumps(ep.summary, indent=1))
    return 0
