"""Harm-aware timing, ``speed_limit="iso_ts_15066"``: a path timed so that every robot
point's approach speed toward every body region stays at most that region's v_max
(``margins.py``); moving away is not limited. The trajectory stays jerk-limited.

How (ours): the path is first timed as without the limit; when no region binds, that is the
result, unchanged. Otherwise its segments are split into steps of at most ``MAX_STEP`` per
joint, each step gets a speed factor c in (0, 1] (the engine's ``time_path_scaled``: that
step is timed under the joint limits scaled as eq. 14 scales them, c, c^2, c^3, and blended
with its neighbours within the joint limits), and, in rounds, every step whose samples
exceed a limit has its factor multiplied by (1 - HEADROOM) / ratio, ratio being the largest
approach speed over v_max of its samples, rounded down to a power of ``LEVEL`` (so that
neighbouring steps that need about the same share one factor and a straight run of them
stays one chord). Along one step alone the speeds scale exactly by c; the rounds end when the
sampled approach speeds are all within v_max. Factors only fall, so the rounds end. Steps
where no region binds keep c = 1: minimum time there, up to the blending with a slowed
neighbour; a slowed step is slowed as a whole (conservative: within 5% plus the headroom of
the limit at its worst sample, more elsewhere in the step).

The limit holds on the samples checked (every ``check_period`` [s]); between them the
headroom covers the change of the approach speed (tests check it on samples 10x denser).
The skull and face, where ISO/TS 15066 allows no transient contact (v_max = 0), are held to
their quasi-static force by default, as everywhere (``speed.ALLOW_HEAD_CONTACT``, ours): with
v_max = 0 no path that moves toward the head at all could be timed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SceneError, invalid
from .body_model import BodyModel
from .margins import IsoMargins, margins
from .speed import ALLOW_HEAD_CONTACT

#: The speed limits ``Trajectory.from_path`` knows (None: only the joint limits).
SPEED_LIMITS = ("iso_ts_15066",)
#: Longest step per joint a binding path is split into [rad] (ours: the planner's 0.1 rad grid).
MAX_STEP = 0.1
#: A slowed step aims this far below the limit (ours: covers the change of the approach speed
#: between samples and the blending with neighbours).
HEADROOM = 0.03
#: Approach speeds up to v_max times (1 + LIMIT_TOLERANCE) count as within (ours).
LIMIT_TOLERANCE = 1e-6
#: Most rounds (ours: the demo's paths settle in about 10).
MAX_ROUNDS = 25
#: Speed factors are powers of this (ours: 5% apart).
LEVEL = 0.95
#: Smallest speed factor of a step (ours: below it the limit is treated as unreachable).
MIN_FACTOR = 1e-3
#: The margin options of ISO timing (and of ``Trajectory.metrics(scene=...)`` on a trajectory
#: timed without the limit, so the two compare): m_R the effective mass, no payload, the skull
#: and face held to their quasi-static force (ours, module docstring).
DEFAULT_OPTIONS = {
    "robot_mass": "effective",
    "payload": 0.0,
    "allow_head_contact": ALLOW_HEAD_CONTACT,
}
#: Time between the samples checked [s] (ours: 5 ms, twice the default 100 Hz control rate).
CHECK_PERIOD = 0.005


@dataclass(frozen=True)
class IsoTiming:
    """How a trajectory was timed under the ISO limit.

    bound: False when no region bound (the trajectory is the unlimited one). rounds: rounds
    of slowing. factors: the speed factor of each step (None when not bound); path: the
    path as split into steps. margins: the ISO margins on the checked samples. options: the
    margin options used (robot_mass, payload, allow_head_contact). check_period [s].
    """

    bound: bool
    rounds: int
    factors: np.ndarray | None
    path: np.ndarray
    margins: IsoMargins
    options: dict
    check_period: float

    @property
    def slowed(self) -> float:
        """Share of the steps that were slowed (factor < 1)."""
        return 0.0 if self.factors is None else float(np.mean(self.factors < 1.0))


def check_speed_limit(speed_limit) -> str | None:
    """``speed_limit`` as given: None or one of SPEED_LIMITS; anything else is an InputError."""
    if speed_limit is None or (isinstance(speed_limit, str) and speed_limit in SPEED_LIMITS):
        return speed_limit
    raise invalid(InputError, "speed_limit", speed_limit, f"expected None or one of {SPEED_LIMITS}")


def check_scene(scene, robot) -> None:
    """The scene the ISO limit needs: given, with people, its robot the one timed, with
    inertials (the effective mass needs link masses)."""
    if scene is None:
        raise invalid(InputError, "scene", None,
               "speed_limit='iso_ts_15066' needs the scene (its people)")  # fmt: skip
    if not getattr(scene, "humans", None):
        raise invalid(SceneError, "humans", [],
               "the scene has no people: speed_limit='iso_ts_15066' has nothing to limit "
               "(time without it)")  # fmt: skip
    if robot is not None and (robot.dof != scene.robot.dof or robot.name != scene.robot.name):
        raise invalid(InputError, "scene", f"robot {scene.robot.name!r}",
               f"is not the robot timed ({robot.name!r})")  # fmt: skip
    masses = np.asarray(scene.robot.link_masses, dtype=float)
    if not (masses > 0).any():
        raise invalid(InputError, "robot.link_masses", masses.tolist(),
               "the robot has no inertials: the effective mass at a contact point needs link "
               "masses")  # fmt: skip


def split(path: np.ndarray, max_step: float = MAX_STEP) -> np.ndarray:
    """The path with each segment split into equal steps of at most ``max_step`` per joint."""
    rows = [path[:1]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, int(np.ceil(np.abs(b - a).max() / max_step - 1e-9)))
        s = np.arange(1, n + 1)[:, None] / n
        rows.append(a + s * (b - a))
    return np.vstack(rows)


def _segment_of(q: np.ndarray, path: np.ndarray) -> np.ndarray:
    """For each sample (N, dof), the path segment (0 .. P-2) nearest it in joint space."""
    a, ab = path[:-1], np.diff(path, axis=0)
    length2 = np.maximum((ab * ab).sum(axis=1), 1e-300)
    out = np.zeros(len(q), dtype=np.int64)
    for start in range(0, len(q), 512):  # a bounded (512, P, dof) block at a time
        x = q[start : start + 512, None, :]
        s = np.clip(((x - a) * ab).sum(axis=2) / length2, 0.0, 1.0)
        d = ((a + s[..., None] * ab - x) ** 2).sum(axis=2)
        out[start : start + 512] = np.argmin(d, axis=1)
    return out


def _ratio(m: IsoMargins) -> np.ndarray:
    """Per sample, the largest approach speed over v_max of any region (inf where v_max = 0
    and the point approaches)."""
    out = np.zeros(len(m.t))
    for r in m.regions.values():
        approach = np.maximum(r.approach_speed, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(approach > 0, approach / r.v_max, 0.0)
        out = np.maximum(out, ratio)
    return out


def iso_time(
    path: np.ndarray,
    scene,
    time_fn: Callable[[np.ndarray, list[float] | None], object],
    *,
    robot_mass: str = "effective",
    payload: float = 0.0,
    allow_head_contact: bool = ALLOW_HEAD_CONTACT,
    body_model: BodyModel | None = None,
    check_period: float = CHECK_PERIOD,
):
    """Times ``path`` under the ISO/TS 15066 limit (module docstring). ``time_fn(path,
    factors)`` times a path with a speed factor per segment (None: all 1) and returns a
    Trajectory. Returns the trajectory and its IsoTiming."""
    opts = {"robot_mass": robot_mass, "payload": payload, "allow_head_contact": allow_head_contact}

    def check(traj):
        dt = min(check_period, traj.duration / 50) if traj.duration > 0 else check_period
        samples = traj.sample(dt)
        m = margins(scene, samples, body_model=body_model, **opts)
        return samples.q, m, _ratio(m)

    traj = time_fn(path, None)
    _, m, ratio = check(traj)
    if ratio.max(initial=0.0) <= 1 + LIMIT_TOLERANCE:
        return traj, IsoTiming(False, 0, None, path, m, opts, check_period)
    fine = split(path)
    factors = np.ones(len(fine) - 1)
    best = None
    for rounds in range(1, MAX_ROUNDS + 1):
        traj = time_fn(fine, factors.tolist())
        q, m, ratio = check(traj)
        feasible = ratio.max(initial=0.0) <= 1 + LIMIT_TOLERANCE
        if feasible and (best is None or traj.duration < best[0].duration):
            best = (traj, IsoTiming(True, rounds, factors.copy(), fine, m, opts, check_period))
        if not np.isfinite(ratio).all():
            worst = m.binding
            raise invalid(InputError, "allow_head_contact", allow_head_contact,
                   f"{worst.region} ({worst.iso.label}) allows no transient contact (v_max = 0) "
                   "and the path moves toward it: no timing can meet the limit")  # fmt: skip
        worst = np.zeros(len(factors))
        np.maximum.at(worst, _segment_of(q, fine), ratio)
        over = worst > 1 + LIMIT_TOLERANCE
        if feasible or not over.any():
            break
        # A violated step slows by its whole excess, to the factor level below: steps that need
        # about the same share one level, so collinear runs of them stay one chord.
        wanted = factors[over] * (1 - HEADROOM) / worst[over]
        new = factors.copy()
        new[over] = LEVEL ** np.ceil(np.log(wanted) / np.log(LEVEL))
        if new.min() < MIN_FACTOR:
            raise invalid(InputError, "speed_limit", "iso_ts_15066",
                   f"needs a step slower than {MIN_FACTOR} of the joint limits near "
                   f"{m.binding.region}: not reached (ours)")  # fmt: skip
        factors = new
    if best is not None:
        return best
    raise invalid(InputError, "speed_limit", "iso_ts_15066",
           f"still exceeded by {ratio.max():.3g}x after {MAX_ROUNDS} rounds (ours)")  # fmt: skip
