"""safeplan run SCENE --motion MOTION --out DIR: executes the scene file's plan next to a
person who moves, one 10 ms control step at a time on simulated time, and writes DIR whole
(``atomic.folder``): ``log.csv`` (per step: t, q, qd, speed factor, distance, danger,
protective distance S_p, ISO margin, action ...), ``summary.json`` and ``motion.csv``.

MOTION: a keypoint file (.csv or .json, COCO-17 with timestamps and confidences, see
``safeplan.online.motion``) or a scripted motion (reach, lean_in, walk_past, stand_up,
withdraw) drawn with ``--seed``. ``--executive``: open_loop, separation or full (default).
``--approval FILE``: a CSV ``t,approval`` (default: the documented distance model)."""

from __future__ import annotations

import argparse
import json

from ..online import EXECUTIVES, MOTIONS, ApprovalSignal, run
from . import command, out_folder, plain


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
    p.add_argument("--seed", type=int, default=0, help="seed of a scripted motion (default 0)")
    p.add_argument("--approval", default=None, help="CSV with columns t, approval")
    p.add_argument(
        "--out",
        type=out_folder,
        required=True,
        help="folder written whole: log.csv, summary.json, motion.csv",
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
        out=args.out,
        approval=approval,
    )
    print(json.dumps(ep.summary, indent=1))
    return 0
