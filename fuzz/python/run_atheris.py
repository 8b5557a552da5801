"""Runs one Python fuzz target under atheris (libFuzzer for Python):
`python fuzz/python/run_atheris.py TARGET CORPUS_DIR... -max_total_time=60`. The safeplan
package is instrumented for coverage; its dependencies are imported first, uninstrumented."""

import sys
from pathlib import Path

import atheris

# Dependencies first, so that only safeplan's own code is instrumented.
import numpy  # noqa: F401
import pandas  # noqa: F401
import pydantic  # noqa: F401
import scipy  # noqa: F401

sys.path.insert(0, str(Path(__file__).parent))
with atheris.instrument_imports(include=["safeplan", "targets"]):
    import targets


def main() -> None:
    name = sys.argv.pop(1)
    target = targets.TARGETS[name]
    atheris.Setup(sys.argv, target)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
