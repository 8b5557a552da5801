"""The ``safeplan`` command line.

safeplan check SCENE            validate a scene file and print a summary
safeplan show SCENE --out PNG   draw a scene as the planner sees it
safeplan plan SCENE --out DIR   plan the scene's task; write paths and metrics
safeplan demo --out DIR         the paper's simulations and experiment trajectories
safeplan study ...              the user-study analysis (Sec. 6.2)
safeplan bench WHAT             benchmarks printed beside a peer
"""

from __future__ import annotations

import importlib
import sys

#: Each subcommand lives in its own module, which exposes ``main(argv) -> int``.
COMMANDS = {
    "check": "safeplan.scene_cli:check_main",
    "show": "safeplan.scene_cli:show_main",
    "plan": "safeplan.plan_cli:main",
    "demo": "safeplan.demo:main",
    "study": "safeplan.study.cli:main",
    "bench": "safeplan.bench:main",
}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        print(f"safeplan: unknown command {command!r}; expected one of {sorted(COMMANDS)}")
        return 2
    module, func = COMMANDS[command].split(":")
    return int(getattr(importlib.import_module(module), func)(rest) or 0)
