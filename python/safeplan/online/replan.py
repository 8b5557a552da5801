"""Replanning in the background (Fig. 1's recovery evaluator): a segment planned again from
the robot's current, resting configuration to the segment's end configuration, with the
person where the tracker sees them now, within a bounded planner budget.

The control loop never waits: :meth:`Replanner.poll` answers at once. In simulation the
planner's answer is taken to arrive ``latency`` seconds (simulated) after the request
(``lockstep=True``: the simulator then waits for the thread if it is late, which pauses the
simulated world, not the executive: episodes stay deterministic per seed). With
``lockstep=False`` (a real driver) the answer is taken as soon as the thread has it.
"""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

__all__ = ["Replanner", "ReplanRequest"]

#: The planner's budget for a replan (ours): expansions and seconds.
MAX_EXPANSIONS = 20_000
MAX_TIME = 0.5


@dataclass
class ReplanRequest:
    t: float
    start: np.ndarray
    future: Future


class Replanner:
    """Runs ``plan_fn(start) -> path or None`` in one background thread."""

    def __init__(self, plan_fn, latency: float = MAX_TIME, lockstep: bool = True):
        self.plan_fn, self.latency, self.lockstep = plan_fn, float(latency), lockstep
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="safeplan-replan")
        self.pending: ReplanRequest | None = None
        self.requests = 0

    def request(self, t: float, start, context=None) -> None:
        if self.pending is not None:
            return
        start = np.array(start, dtype=float)
        self.requests += 1
        self.pending = ReplanRequest(t, start, self._pool.submit(self.plan_fn, start, context))

    def poll(self, t: float):
        """The new path (N, dof) starting at the request's start, None while none is due, or
        False when the planner found none. Never waits unless ``lockstep`` and due."""
        p = self.pending
        if p is None:
            return None
        if self.lockstep:
            if t < p.t + self.latency:
                return None
        elif not p.future.done():
            return None
        self.pending = None
        try:
            path = p.future.result()
        except Exception:  # a planner error is a failed replan, never a crash of the loop
            return False
        return False if path is None else np.asarray(path, float)

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
