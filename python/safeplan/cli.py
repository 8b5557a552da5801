"""The ``safeplan`` command line: check, show, plan, demo, study, bench."""

from __future__ import annotations

import argparse
import sys


def _bench(args: argparse.Namespace) -> int:
    from .bench import run

    return run(args.what, args)


def _study(argv: list[str]) -> int:
    from .study.cli import main as study_main

    return study_main(argv)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="safeplan", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    bench = sub.add_parser("bench", help="benchmarks printed beside a peer")
    bench.add_argument("what", choices=["kinematics", "distance", "planner", "trajectory"])
    bench.add_argument("--quick", action="store_true", help="fewer repetitions")
    bench.set_defaults(func=_bench)
    sub.add_parser("study", help="user-study analysis (see 'safeplan study --help')", add_help=False)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "study":
        return _study(argv[1:])
    args = build_parser().parse_args(argv)
    return args.func(args)
