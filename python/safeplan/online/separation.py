"""Separation between the robot and a moving person, and the ISO/TS 15066 speed-and-separation
protective distance.

``person_distance``: the robot's link balls (the engine's sphere tree at one level, which
encloses the finer levels, so the distance never exceeds the true one) against a person's
capsules and boxes (``motion.BodyPrimitives``), in numpy: exact for a ball against a capsule
or a box.

Protective separation distance, ISO/TS 15066:2016 clause 5.5.4, eq. (1):

    S_p = S_h + S_r + S_s + C + Z_d + Z_r

S_h = v_h (T_r + T_s): the person's travel while the robot reacts and stops. v_h is, by
``human_speed_source``: "iso13855", the constant 1.6 m/s walking speed of ISO 13855:2010
(6.2.2), the value to use where the person's speed is not measured (or the measured speed
when larger); or "measured" (the default), the speed of the person's fastest tracked point
(capsule ends, not only its component toward the robot: conservative), at least
``min_human_speed`` (0.1 m/s, ours, for tracker noise), as ISO/TS 15066 allows v_h to be
the operator's measured speed toward the robot. With the constant, S_p >= 1.6 m/s x T_r =
0.16 m even at rest, and a path planned 0.25 m from a seated person can only be crept along
(the comparison shows both); S_r = v_r T_r: the robot's travel during
the reaction time; S_s: its travel while it stops (from the path parameter's jerk-limited
stop, see ``follower``); C: intrusion distance (ISO 13855 Table 1 for a detection capability
above 70 mm: 850 mm reaches through arms; a skeleton tracker sees the arms, so ours is 0.0
with the arms as body regions, and ``intrusion`` can be set); Z_d: the person's position
uncertainty (ours: 0.05 m, a skeleton tracker's error); Z_r: the robot's (ours: 0.01 m).
T_r: the reaction time, ours 0.1 s (one 33 ms camera frame, tracking and one control period).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "SeparationSettings",
    "ball_distances",
    "person_distance",
    "protective_distance",
    "sample_distances",
    "standing_distance",
]


@dataclass(frozen=True)
class SeparationSettings:
    """Parameters of S_p (ISO/TS 15066 5.5.4)."""

    #: "measured" or "iso13855" (see the module).
    human_speed_source: str = "measured"
    #: v_h [m/s] of "iso13855": ISO 13855 clause 6.2.2.
    human_speed: float = 1.6
    #: Floor of the measured v_h [m/s] (ours).
    min_human_speed: float = 0.1
    #: T_r [s]: reaction time of sensing + control (ours).
    reaction_time: float = 0.1
    #: C [m]: intrusion distance (ours: 0, the arms are tracked regions).
    intrusion: float = 0.0
    #: Z_d [m]: position uncertainty of the person (ours).
    human_uncertainty: float = 0.05
    #: Z_r [m]: position uncertainty of the robot (ours).
    robot_uncertainty: float = 0.01
    #: v_r: False (default) the fastest link ball's speed in any direction (conservative);
    #: True the nearest ball's speed toward the person, the standard's directed speed (in the
    #: seeded episodes it chattered more: more stops, fewer completions).
    directed_robot_speed: bool = False


def protective_distance(
    settings: SeparationSettings,
    robot_speed: float,
    stop_time: float,
    stop_distance: float,
    human_speed: float = 0.0,
) -> float:
    """S_p [m] for the robot's current speed v_r [m/s], its stopping time T_s [s] and
    distance S_s [m], and the measured speed of the person [m/s] (v_h at least 1.6)."""
    s = settings
    if s.human_speed_source == "iso13855":
        v_h = max(s.human_speed, human_speed)
    else:
        v_h = max(s.min_human_speed, human_speed)
    return (
        v_h * (s.reaction_time + stop_time)
        + robot_speed * s.reaction_time
        + stop_distance
        + s.intrusion
        + s.human_uncertainty
        + s.robot_uncertainty
    )


def standing_distance(settings: SeparationSettings, stop_time: float, human_speed: float) -> float:
    """The part of S_p that does not depend on the robot's motion [m]: S_h + C + Z_d + Z_r
    for a stop that takes ``stop_time`` [s]. The executive adds the robot's own approach,
    S_r + S_s, as the distance its path ahead actually closes (``executive.Lookahead``)."""
    return protective_distance(settings, 0.0, stop_time, 0.0, human_speed)


def ball_distances(centres, radii, capsules, boxes, capsule_mask=None, box_mask=None):
    """``person_distance`` per ball for many robot configurations at once: centres (N, B, 3)
    of the same B balls of radii (B,), against one frame's capsules (C, 7) and boxes
    (K, 15), masked as there. Returns each ball's smallest surface distance, (N, B)."""
    n, b = centres.shape[:2]
    pts = centres.reshape(-1, 3)
    best = np.full(n * b, np.inf)
    if capsule_mask is not None:
        capsules = capsules[np.asarray(capsule_mask, bool)]
    if len(capsules):
        d = _segment_distance_fast(pts, capsules[:, :3], capsules[:, 3:6]) - capsules[None, :, 6]
        best = np.minimum(best, d.min(axis=1))
    if box_mask is not None:
        boxes = boxes[np.asarray(box_mask, bool)]
    if len(boxes):
        rot = boxes[:, 6:].reshape(-1, 3, 3)
        local = np.einsum("nji,bnj->bni", rot, pts[:, None, :] - boxes[None, :, :3])
        half = boxes[None, :, 3:6]
        outside = np.linalg.norm(np.maximum(np.abs(local) - half, 0.0), axis=-1)
        inside = np.minimum(np.max(np.abs(local) - half, axis=-1), 0.0)
        best = np.minimum(best, (outside + inside).min(axis=1))
    return best.reshape(n, b) - np.asarray(radii)[None]


def sample_distances(centres, radii, capsules, boxes, capsule_mask=None, box_mask=None):
    """The smallest of ``ball_distances`` per configuration, (N,)."""
    return ball_distances(centres, radii, capsules, boxes, capsule_mask, box_mask).min(axis=1)


def _segment_distance(p, a, b):
    """|p - nearest point of segment ab| for points p (B, 3) and segments (S, 3): (B, S)."""
    ab = b - a
    denom = np.maximum(np.einsum("sk,sk->s", ab, ab), 1e-18)
    ap = p[:, None, :] - a[None]
    u = np.clip(np.einsum("bsk,sk->bs", ap, ab) / denom, 0.0, 1.0)
    return np.linalg.norm(ap - u[..., None] * ab[None], axis=-1)


def _segment_distance_fast(p, a, b):
    """``_segment_distance`` through dot products (3x faster on many points; equal to
    ~1e-12 m, checked in the tests)."""
    ab = b - a
    denom = np.maximum((ab * ab).sum(1), 1e-18)
    pab = p @ ab.T - (a * ab).sum(1)
    u = np.clip(pab / denom, 0.0, 1.0)
    d2 = (p * p).sum(1)[:, None] + (a * a).sum(1)[None] - 2 * p @ a.T - 2 * u * pab
    return np.sqrt(np.maximum(d2 + u * u * denom, 0.0))


def person_distance(
    balls: np.ndarray, capsules: np.ndarray, boxes: np.ndarray, capsule_mask=None, box_mask=None
) -> tuple[float, int, int]:
    """Smallest surface distance [m] (negative inside) between balls (B, 4) and one frame's
    capsules (C, 7) and boxes (2, 15); masks (bool per primitive) leave out excluded regions.
    Returns (distance, ball index, primitive index: capsules first, then boxes)."""
    best, bi, pi = np.inf, -1, -1
    centres, radii = balls[:, :3], balls[:, 3]
    if capsule_mask is not None:
        capsules = np.where(capsule_mask[:, None], capsules, np.nan)
    d = (
        _segment_distance(centres, capsules[:, :3], capsules[:, 3:6])
        - radii[:, None]
        - capsules[None, :, 6]
    )
    d = np.where(np.isnan(d), np.inf, d)
    k = int(np.argmin(d))
    best, bi, pi = float(d.flat[k]), k // d.shape[1], k % d.shape[1]
    rot = boxes[:, 6:].reshape(-1, 3, 3)
    local = np.einsum("nji,bnj->bni", rot, centres[:, None, :] - boxes[None, :, :3])
    half = boxes[None, :, 3:6]
    outside = np.linalg.norm(np.maximum(np.abs(local) - half, 0.0), axis=-1)
    inside = np.minimum(np.max(np.abs(local) - half, axis=-1), 0.0)
    db = outside + inside - radii[:, None]
    if box_mask is not None:
        db = np.where(box_mask[None], db, np.inf)
    k = int(np.argmin(db))
    if db.flat[k] < best:
        best, bi, pi = float(db.flat[k]), k // db.shape[1], capsules.shape[0] + k % db.shape[1]
    return best, bi, pi
