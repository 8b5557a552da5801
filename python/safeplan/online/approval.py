"""The monitored user's approval of the robot's actions (Sec. 1.2, Fig. 1), in [0, 1], and the
local planner's speed factor from it.

Sources: a file (:meth:`ApprovalSignal.read`: CSV ``t,approval``, linear between rows, the
last value held), or :class:`ApprovalModel` (ours), a stand-in for the study's ratings
(Sec. 6: anxiety and surprise rise as the robot comes close and moves fast): approval falls
linearly from 1 at ``far`` (1.2 m) to 0 at ``near`` (0.4 m) of the person's head from the
robot's tool.

Speed factor (ours): ``k = k_min + (1 - k_min) * approval`` with ``k_min = 0.25``: full speed
at full approval, a quarter at none (a stop is the safety module's decision, not the
approval's).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, invalid

__all__ = ["ApprovalModel", "ApprovalSignal", "speed_from_approval"]

#: Speed factor at zero approval (ours).
MIN_SPEED = 0.25


def speed_from_approval(approval: float, k_min: float = MIN_SPEED) -> float:
    """The approval's speed factor in [k_min, 1] (documented above)."""
    a = min(max(float(approval), 0.0), 1.0)
    return k_min + (1.0 - k_min) * a


class ApprovalSignal:
    """Approval over time from samples ``t`` (strictly increasing) and ``value`` in [0, 1]."""

    def __init__(self, t, value, name: str = "approval"):
        t, v = np.asarray(t, float), np.asarray(value, float)
        if t.ndim != 1 or len(t) == 0 or v.shape != t.shape:
            raise invalid(InputError, name, t.shape, "expected matching t and approval columns")
        if not (np.isfinite(t).all() and np.isfinite(v).all()):
            raise invalid(InputError, name, "NaN", "t and approval must be finite")
        if (np.diff(t) <= 0).any():
            k = int(np.argmax(np.diff(t) <= 0)) + 1
            raise invalid(InputError, f"{name}.t[{k}]", float(t[k]), "timestamps must increase")
        if ((v < 0) | (v > 1)).any():
            bad = float(v[(v < 0) | (v > 1)][0])
            raise invalid(InputError, f"{name}.approval", bad, "must be in [0, 1]")
        self.t, self.value = t, v

    @classmethod
    def read(cls, path) -> ApprovalSignal:
        rows = list(csv.DictReader(io.StringIO(Path(path).read_text())))
        if not rows or not {"t", "approval"} <= set(rows[0]):
            raise invalid(InputError, str(path), "header", "expected columns t, approval")
        try:
            t = [float(r["t"]) for r in rows]
            v = [float(r["approval"]) for r in rows]
        except ValueError as e:
            raise invalid(InputError, str(path), str(e), "expected numbers") from None
        return cls(t, v, name=str(path))

    def __call__(self, t: float, **_) -> float:
        return float(np.interp(t, self.t, self.value))


@dataclass(frozen=True)
class ApprovalModel:
    """Approval from the head's distance to the robot's tool (ours, see the module)."""

    near: float = 0.4
    far: float = 1.2

    def __call__(self, t: float, *, head=None, tool=None) -> float:
        if head is None or tool is None:
            return 1.0
        d = float(np.linalg.norm(np.asarray(head) - np.asarray(tool)))
        return min(max((d - self.near) / (self.far - self.near), 0.0), 1.0)
