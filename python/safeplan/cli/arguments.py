"""argparse ``type`` s for the commands' numbers: a value out of range is refused by argparse
with a one-line usage error naming the option and the value (exit status 2), never a traceback
from deep inside a run.

The upper bounds are ours: they catch a mistyped order of magnitude, not a real limit.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

#: Largest seed (numpy's SeedSequence takes any non-negative integer; ours: 64 bits).
MAX_SEED = 2**64 - 1
#: Largest repetition or sample count of a benchmark (ours).
MAX_COUNT = 100_000_000
#: Largest local process pool (ours).
MAX_WORKERS = 1024


def whole(lo: int, hi: int, what: str) -> Callable[[str], int]:
    """A whole number in [lo, hi]; ``what`` says what it counts (in the error)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number ({what})") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{value} is out of range: {what} in [{lo}, {hi}]")
        return value

    return parse


def count(what: str, lo: int = 1) -> Callable[[str], int]:
    """A count of at least ``lo`` (1 unless said) and at most ``MAX_COUNT``."""
    return whole(lo, MAX_COUNT, what)


#: A seed: any whole number in [0, MAX_SEED].
seed = whole(0, MAX_SEED, "the seed")

#: A local process count in [1, MAX_WORKERS].
workers = whole(1, MAX_WORKERS, "the worker count")


def positive(what: str) -> Callable[[str], float]:
    """A finite number > 0; ``what`` says what it is (in the error)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number ({what})") from None
        if not (value > 0 and math.isfinite(value)):
            raise argparse.ArgumentTypeError(f"{value} must be finite and > 0 ({what})")
        return value

    return parse
