"""``safeplan bench WHAT``: benchmarks that print tables beside a peer in the same run.

Each benchmark is a module of this package exposing ``main(argv) -> int``.
"""

from __future__ import annotations

import importlib
import platform
import sys

from .. import EXIT_USAGE, error

BENCHMARKS = (
    "kinematics",
    "distance",
    "planner",
    "trajectory",
    "dynamics",
    "calls",
    "safety",
    "online",
    "mbm",
)


def machine() -> str:
    """One line naming the machine the numbers come from."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    import os

    return f"{cpu}, {os.cpu_count()} logical cores, Python {platform.python_version()}"


USAGE = f"usage: safeplan bench {{{','.join(BENCHMARKS)}}} [--help | options]"


def main(argv: list[str]) -> int:
    """``safeplan bench WHAT [options]``: runs the benchmark module WHAT."""
    if argv and argv[0] in ("-h", "--help"):
        print(USAGE + "\n\nsafeplan bench WHAT --help describes each benchmark's options.")
        return 0
    if not argv or argv[0] not in BENCHMARKS:
        error("bench", f"expected a benchmark, one of {', '.join(BENCHMARKS)}")
        print(USAGE, file=sys.stderr)
        return EXIT_USAGE
    return int(importlib.import_module(f"{__name__}.{argv[0]}").main(argv[1:]) or 0)
