"""The ``safeplan`` command line.

safeplan check SCENE            validate a scene file and print a summary
safeplan show SCENE --out PNG   draw a scene as the planner sees it
safeplan plan SCENE --out DIR   plan the scene's task; write paths and metrics
safeplan demo --out DIR         the paper's simulations and experiment trajectories
safeplan study ...              the user-study analysis (Sec. 6.2)
safeplan bench WHAT             benchmarks printed beside a peer

Errors are one line on standard error, "safeplan COMMAND: error: ...", never a traceback.
Exit status:
  0  done
  1  bad input: a scene file, a setting or a ratings CSV that is not valid (check: a scene
     that is not valid)
  2  bad usage: an unknown command or option (argparse)
  3  an output (or another file) could not be written or read
  4  plan: a segment was not solved (its paths are written all the same)
  130 interrupted (Ctrl-C)
A folder an output goes to (plan, demo, study --out) is written whole: a run writes a
temporary folder beside it and renames it into place, so a killed run leaves the old one.
"""

from __future__ import annotations

import functools
import importlib
import sys
from collections.abc import Callable

from .errors import SafeplanError

EXIT_OK = 0
EXIT_BAD_INPUT = 1
EXIT_USAGE = 2
EXIT_OUTPUT = 3
EXIT_NOT_SOLVED = 4
EXIT_INTERRUPTED = 130

#: Each subcommand lives in its own module, which exposes ``main(argv) -> int``.
COMMANDS = {
    "check": "safeplan.scene_cli:check_main",
    "show": "safeplan.scene_cli:show_main",
    "plan": "safeplan.plan_cli:main",
    "demo": "safeplan.demo:main",
    "study": "safeplan.study.cli:main",
    "bench": "safeplan.bench:main",
}


def error(command: str, message: str) -> None:
    """Prints ``safeplan COMMAND: error: MESSAGE`` on standard error, on one line."""
    line = " ".join(str(message).split())
    print(f"safeplan {command}: error: {line}", file=sys.stderr)


def os_message(err: OSError) -> str:
    """An OSError as "PATH: reason" (no errno, no traceback)."""
    reason = err.strerror or str(err)
    return f"{err.filename}: {reason}" if err.filename else reason


def command(name: str) -> Callable:
    """Wraps a subcommand's ``main(argv)``: SafeplanError exits 1, OSError 3, Ctrl-C 130,
    each with one line on standard error."""

    def wrap(main: Callable[..., int | None]) -> Callable[..., int]:
        @functools.wraps(main)
        def run(*args, **kwargs) -> int:
            try:
                return int(main(*args, **kwargs) or 0)
            except SafeplanError as e:
                error(name, str(e))
                return EXIT_BAD_INPUT
            except OSError as e:
                error(name, os_message(e))
                return EXIT_OUTPUT
            except KeyboardInterrupt:
                error(name, "interrupted")
                return EXIT_INTERRUPTED

        return run

    return wrap


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return EXIT_OK if argv else EXIT_USAGE
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f"safeplan: unknown command {name!r}; expected one of {sorted(COMMANDS)}")
        return EXIT_USAGE
    module, func = COMMANDS[name].split(":")
    return command(name)(getattr(importlib.import_module(module), func))(rest)
