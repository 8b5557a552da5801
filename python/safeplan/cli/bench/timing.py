"""Timing helpers the benchmarks share: one call per input timed alone, and the statistics the
tables print."""

from __future__ import annotations

import time

import numpy as np


def time_each(fn, inputs) -> list[float]:
    """The time [ns] of ``fn(x)`` for each ``x`` of ``inputs``, one call at a time."""
    out = []
    for x in inputs:
        t0 = time.perf_counter_ns()
        fn(x)
        out.append(time.perf_counter_ns() - t0)
    return out


def stats(samples_ns) -> tuple[float, float, float]:
    """Median, p90 and best: on a shared machine the best is the closest to the cost alone."""
    a = np.asarray(samples_ns, dtype=float)
    return float(np.median(a)), float(np.percentile(a, 90)), float(a.min())
