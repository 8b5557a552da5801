"""Dense re-measure of a returned path, independent of what the planner reports.

The path is cut so that no step moves any joint more than ``STEP`` (max-norm), and every
sample is measured in a few batched engine calls (no Python loop over samples):

- the arm's CoM and composite inertia about the base, I_b (``Robot.center_of_mass``,
  ``Robot.base_inertia``; tests/test_bench_safety.py checks them against Pinocchio); I_s from
  them by eq. 1 (v^T I_b v, v the normal of the sagittal plane: the z axis of link 1's frame
  for the built-in arms) or as I_b's largest eigenvalue (arms without one sagittal plane);
- D_CM, the distance from the arm's CoM to the person's CoM;
- the danger recomputed from eqs. 5-8 (product criterion) with the planner's D_min, D_max
  and I_max;
- clearance to everything (the target region left out in a hand-over), by the engine's
  branch-and-bound query (checked by brute force at the sample of least clearance), and
  self-clearance between non-adjacent links;
- collision flags, joint-limit violations, the joint-space length.

The measure at the waypoints is also compared with the planner's own reported danger
(``danger_waypoint_error``): where the samples coincide the two must agree.

Beside the product criterion, the quasi-static ISO/TS 15066 criterion (``safeplan.iso``,
``iso_danger``: the effective mass toward each body region with that region's limits and the
distance to it; issue 14) is computed at ``ISO_SAMPLES`` evenly spaced samples and at the
sample of the highest product danger: its maximum, mean, and its correlation with the product
criterion along the path, so a run compares the two criteria on every planner's paths.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .. import _core
from ..iso import iso_danger
from ..planner import CostSettings

#: Largest joint step between measured samples [rad] (max-norm across joints).
STEP = 0.01
#: Frame (in ``Robot.forward_kinematics``) whose z axis is the sagittal plane's normal.
SAGITTAL_FRAME = 1

#: Most samples of a path the ISO criterion is computed at (ours: it costs ~0.2 ms per
#: configuration, the product criterion ~1 us).
ISO_SAMPLES = 100

#: A joint this far past its limit is outside it [rad] (rounding in the planners' steps).
LIMIT_SLACK = 1e-9

_MAX_INERTIA: dict[str, float] = {}


def max_inertia(robot) -> float:
    """I_max of eq. 5 for ``robot``, as the planners use it (``_core.robot_max_inertia``)."""
    if robot.name not in _MAX_INERTIA:
        _MAX_INERTIA[robot.name] = float(_core.robot_max_inertia(robot))
    return _MAX_INERTIA[robot.name]


def densify(path: np.ndarray, step: float = STEP) -> tuple[np.ndarray, np.ndarray]:
    """(samples, index of each waypoint among them): straight joint-space lines between the
    waypoints, cut into equal steps of at most ``step`` [rad] (max-norm)."""
    path = np.asarray(path, dtype=float)
    if len(path) < 2:
        return path.copy(), np.arange(len(path))
    gaps = np.abs(np.diff(path, axis=0)).max(axis=1)
    cuts = np.maximum(1, np.ceil(gaps / step - 1e-9).astype(int))
    pieces = [path[:1]]
    for a, b, n in zip(path[:-1], path[1:], cuts, strict=True):
        t = (np.arange(1, n + 1) / n)[:, None]
        pieces.append(a + (b - a) * t)
    where = np.concatenate([[0], np.cumsum(cuts)])
    return np.concatenate(pieces), where


def sagittal_normals(robot, qs: np.ndarray) -> np.ndarray:
    """(N, 3) unit normals of the sagittal plane: the z axis of link 1's frame."""
    return robot.forward_kinematics(qs)[:, SAGITTAL_FRAME, :3, 2]


def inertia(robot, qs: np.ndarray) -> np.ndarray:
    """I_s [kg m^2] at each configuration: eq. 1, or I_b's largest eigenvalue."""
    ib = robot.base_inertia(qs).reshape(-1, 3, 3)
    if robot.inertia_measure == "sagittal":
        v = sagittal_normals(robot, qs)
        return np.einsum("ni,nij,nj->n", v, ib, v)
    return np.linalg.eigvalsh(ib)[:, -1]


def danger_product(
    inertia_s: np.ndarray, com_distance: np.ndarray, i_max: float, cost: CostSettings
) -> np.ndarray:
    """DC_prod (eq. 8) = I_s / I_max (eq. 5) * f_CM (eq. 6, k of eq. 7)."""
    d_min, d_max = cost.min_distance, cost.max_distance
    k = (d_min * d_max / (d_min - d_max)) ** 2
    d = np.asarray(com_distance, dtype=float)
    with np.errstate(divide="ignore"):
        f_cm = np.where(d > d_max, 0.0, k * (1.0 / d - 1.0 / d_max) ** 2)
    return inertia_s / i_max * f_cm


@dataclass(frozen=True)
class Dense:
    """The measures of one path along its dense samples (per-sample arrays not kept)."""

    samples: int
    max_danger: float
    mean_danger: float
    #: Danger integrated over the joint-space arc length [rad].
    danger_integral: float
    max_inertia: float
    min_com_distance: float
    min_clearance: float
    min_self_clearance: float
    collision: bool
    self_collision: bool
    outside_limits: bool
    length: float
    #: Largest |recomputed - reported| danger at the waypoints (None: nothing reported).
    danger_waypoint_error: float | None
    #: |branch-and-bound - brute-force| clearance at the sample of least clearance [m].
    clearance_check_error: float
    #: The quasi-static ISO criterion (``iso_danger``) at the ISO samples: maximum, mean.
    iso_max_danger: float
    iso_mean_danger: float
    #: Pearson's r of the ISO and product criteria over the ISO samples (None: either is
    #: constant there).
    iso_product_correlation: float | None

    def as_dict(self) -> dict:
        return asdict(self)


def iso_along(bench, qs: np.ndarray, danger: np.ndarray) -> tuple[float, float, float | None]:
    """(max, mean, correlation with ``danger``) of the ISO criterion at up to ``ISO_SAMPLES``
    evenly spaced rows of ``qs`` and at the row of the highest ``danger``."""
    spread = np.linspace(0, len(qs) - 1, min(len(qs), ISO_SAMPLES)).round().astype(int)
    rows = np.unique(np.append(spread, int(np.argmax(danger))))
    value = np.asarray(iso_danger(bench.scene, qs[rows]).value, dtype=float)
    product = danger[rows]
    r = None
    if len(rows) > 1 and np.ptp(value) > 0 and np.ptp(product) > 0:
        r = float(np.corrcoef(value, product)[0, 1])
    return float(value.max()), float(value.mean()), r


def dense_measure(
    bench, path: np.ndarray, cost: CostSettings | None = None, reported=None
) -> Dense:
    """Measures ``path`` (M, dof) through scene ``bench`` (a ``BenchScene``) densely.
    reported: the planner's waypoint danger (M,), compared with the recomputed one."""
    cost = cost or CostSettings()
    scene, robot = bench.scene, bench.scene.robot
    qs, where = densify(path)
    qs = np.ascontiguousarray(qs)
    i_s = inertia(robot, qs)
    com = robot.center_of_mass(qs).reshape(-1, 3)
    d_cm = np.linalg.norm(com - scene.humans[0].com, axis=1)
    danger = danger_product(i_s, d_cm, max_inertia(robot), cost)
    env = scene.distance(qs, bench.target)
    nearest = int(np.argmin(env.distance))
    brute = float(scene.distance_brute_force(qs[nearest], bench.target).distance)
    own = scene.self_distance(qs)
    lo, hi = np.asarray(robot.limits["lower"]), np.asarray(robot.limits["upper"])
    outside = np.any((qs < lo - LIMIT_SLACK) | (qs > hi + LIMIT_SLACK))
    steps = np.linalg.norm(np.diff(qs, axis=0), axis=1)
    mid = 0.5 * (danger[1:] + danger[:-1])
    iso_max, iso_mean, iso_r = iso_along(bench, qs, danger)
    error = None
    if reported is not None and len(reported) == len(where):
        error = float(np.max(np.abs(danger[where] - np.asarray(reported, dtype=float))))
    return Dense(
        samples=len(qs),
        max_danger=float(danger.max()),
        mean_danger=float(danger.mean()),
        danger_integral=float(np.sum(mid * steps)),
        max_inertia=float(i_s.max()),
        min_com_distance=float(d_cm.min()),
        min_clearance=float(np.min(env.distance)),
        min_self_clearance=float(np.min(own.distance)) if own.count else float("inf"),
        collision=bool(np.any(env.collision)),
        self_collision=bool(np.any(own.collision)),
        outside_limits=bool(outside),
        length=float(np.sum(np.linalg.norm(np.diff(np.asarray(path, float), axis=0), axis=1))),
        danger_waypoint_error=error,
        clearance_check_error=abs(brute - float(env.distance[nearest])),
        iso_max_danger=iso_max,
        iso_mean_danger=iso_mean,
        iso_product_correlation=iso_r,
    )
