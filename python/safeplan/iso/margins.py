"""The ISO margin along a timed path: per sample and body region, the permissible speed of a
transient contact v_max (``speed.py``) minus the speed at which the robot point nearest the
region approaches it. Moving away counts as zero approach speed: it is not limited.

For each sample (t, q, qd) and each region of each person: the nearest robot point p and the
unit direction u toward the region (``nearest.py``); the approach speed u . (J_v(q, p) qd)
[m/s]; m_R, the robot's effective mass at p along u (``Robot.effective_mass``, the default) or
the standard's M/2 + m_L; v_max = F_T / sqrt(mu k); margin = v_max - max(approach, 0) [m/s].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SceneError, invalid
from .body_model import BodyModel, IsoRegion, load_body_model
from .nearest import nearest_per_sample, robot_balls, world_points
from .speed import ALLOW_HEAD_CONTACT, iso_robot_mass, permissible_speed

#: How m_R is found: the reflected mass at the nearest point along the direction to the
#: region, or the standard's M/2 + m_L (A.3.2).
ROBOT_MASS_MODES = ("effective", "iso")


@dataclass(frozen=True)
class RegionMargin:
    """One body region along the path; arrays are per sample (N,).

    region: "person/right_hand"; iso: the ISO region it is held to. distance: surface
    distance from the nearest robot ball [m]; link: index of the link that carries the nearest
    point (0 = the first moving link); point: that point, world frame [m]; direction: unit,
    robot -> region; approach_speed: u . v of the point [m/s] (< 0: moving away); robot_mass:
    m_R [kg]; v_max [m/s]; margin: v_max - max(approach_speed, 0) [m/s].
    """

    region: str
    iso: IsoRegion
    t: np.ndarray
    distance: np.ndarray
    link: np.ndarray
    point: np.ndarray
    direction: np.ndarray
    approach_speed: np.ndarray
    robot_mass: np.ndarray
    v_max: np.ndarray
    margin: np.ndarray

    @property
    def binds_at(self) -> int:
        """The sample where the margin is smallest."""
        return int(np.argmin(self.margin))

    @property
    def min_margin(self) -> float:
        """The smallest margin along the path [m/s]; < 0 where the ISO limit is exceeded."""
        return float(self.margin[self.binds_at])

    def summary(self) -> dict:
        """Where the limit binds: region, ISO region, time [s], link, approach speed and v_max
        [m/s], margin [m/s], m_R [kg], distance [m]."""
        k = self.binds_at
        return {
            "region": self.region,
            "iso_region": self.iso.name,
            "t": float(self.t[k]),
            "link": int(self.link[k]),
            "approach_speed": float(self.approach_speed[k]),
            "v_max": float(self.v_max[k]),
            "margin": float(self.margin[k]),
            "robot_mass": float(self.robot_mass[k]),
            "distance": float(self.distance[k]),
        }


@dataclass(frozen=True)
class IsoMargins:
    """The ISO margin of a path, per body region (``regions``, by "person/region" label).

    robot_mass: how m_R was found ("effective" or "iso"), payload the m_L of "iso" [kg];
    t: sample times [s]. ``min_margin`` and ``binding`` name the worst region; ``ok`` says
    every margin is >= 0.
    """

    robot_mass: str
    payload: float
    t: np.ndarray
    regions: dict[str, RegionMargin]

    @property
    def binding(self) -> RegionMargin:
        """The region whose margin is smallest."""
        return min(self.regions.values(), key=lambda r: r.min_margin)

    @property
    def min_margin(self) -> float:
        """The smallest margin of any region [m/s]."""
        return self.binding.min_margin

    @property
    def ok(self) -> bool:
        """No region's approach speed exceeds its v_max anywhere on the path."""
        return self.min_margin >= 0.0

    def table(self) -> list[dict]:
        """One ``RegionMargin.summary()`` per region, worst first."""
        return sorted((r.summary() for r in self.regions.values()), key=lambda s: s["margin"])


def _samples(trajectory, dt):
    """(t, q, qd) of a Trajectory sampled every dt, or of Samples as given."""
    s = trajectory.sample(dt) if hasattr(trajectory, "sample") else trajectory
    try:
        t, q, qd = (np.asarray(s.t, float), np.asarray(s.q, float), np.asarray(s.qd, float))
    except AttributeError:
        raise invalid(InputError, "trajectory", type(trajectory).__name__,
               "expected a Trajectory or Samples (t, q, qd)") from None  # fmt: skip
    return t, q, qd


def _check(scene, q: np.ndarray, robot_mass: str, payload: float) -> None:
    if robot_mass not in ROBOT_MASS_MODES:
        raise invalid(InputError, "robot_mass", robot_mass, f"expected one of {ROBOT_MASS_MODES}")
    if not np.isfinite(payload) or payload < 0:
        raise invalid(InputError, "payload", payload, "must be a finite number >= 0 [kg]")
    if not scene.humans:
        raise invalid(
            SceneError, "humans", [], "the scene has no people: no body region to hold to"
        )
    if q.ndim != 2 or q.shape[1] != scene.robot.dof:
        raise invalid(InputError, "trajectory", q.shape, f"expected samples (N, {scene.robot.dof})")


#: Step of the central difference that gives a point's velocity, relative to the joint
#: speed [s] (ours: its error, of order h^2, is below 1e-10 m/s).
VELOCITY_STEP = 1e-6


def _shifted_frames(robot, qs, qds):
    """Forward kinematics a small step h ahead of and behind each sample along qd, and h."""
    scale = np.maximum(np.abs(qds).max(axis=1, initial=0.0), 1.0)
    h = (VELOCITY_STEP / scale)[:, None]
    ahead = np.asarray(robot.forward_kinematics(qs + h * qds))
    behind = np.asarray(robot.forward_kinematics(qs - h * qds))
    return ahead, behind, h


def _approach(frames, shifted, link, point, direction):
    """The speed of each point toward its region, u . (J_v qd) [m/s], and the points in their
    link frames (for the effective mass); all samples at once. The point's velocity J_v qd is
    the central difference of its position along qd (exact up to ~1e-10 m/s)."""
    poses = frames[np.arange(len(frames)), link + 1]
    local = np.einsum("nji,nj->ni", poses[:, :3, :3], point - poses[:, :3, 3])
    ahead, behind, h = shifted
    velocity = (world_points(ahead, link, local) - world_points(behind, link, local)) / (2 * h)
    return np.einsum("ni,ni->n", direction, velocity), local


def margins(
    scene,
    trajectory,
    *,
    dt: float | None = None,
    robot_mass: str = "effective",
    payload: float = 0.0,
    allow_head_contact: bool = ALLOW_HEAD_CONTACT,
    body_model: BodyModel | None = None,
    level: int | None = None,
) -> IsoMargins:
    """The ISO/TS 15066 margin of ``trajectory`` (a Trajectory, sampled every ``dt`` [s], its
    control period when None; or Samples) in ``scene``, per body region of every person.

    robot_mass: "effective" (m_R the reflected mass at the nearest point along the direction
    to the region, the default) or "iso" (the standard's M/2 + m_L, m_L = ``payload`` [kg]).
    allow_head_contact: hold the skull and face, where the standard allows no transient
    contact (v_max = 0), to their quasi-static force instead (ours; the default,
    ``speed.ALLOW_HEAD_CONTACT``; False: the standard's v_max = 0). body_model: the shipped
    ISO/TS 15066 table when None. level: robot hierarchy level (the finest when None).
    """
    t, qs, qds = _samples(trajectory, dt)
    _check(scene, qs, robot_mass, payload)
    body = body_model or load_body_model()
    robot = scene.robot
    level = scene.core.max_level if level is None else level
    frames = np.asarray(robot.forward_kinematics(qs))
    balls = robot_balls(scene, qs, level, frames)
    shifted = _shifted_frames(robot, qs, qds)
    fixed = iso_robot_mass(robot.total_mass, payload) if robot_mass == "iso" else None
    out = {}
    for human in scene.humans:
        for name, prims in human.regions.items():
            iso = body.region(name)
            link, point, direction, dist = nearest_per_sample(scene, qs, prims, level, balls)
            speed, local = _approach(frames, shifted, link, point, direction)
            if fixed is None:
                m_r = np.asarray(robot.effective_mass(qs, link + 1, local, direction))
            else:
                m_r = np.full(len(t), fixed)
            v_max = np.asarray(permissible_speed(iso, m_r, allow_head_contact), dtype=float)
            margin = v_max - np.maximum(speed, 0.0)
            label = f"{human.name}/{name}"
            out[label] = RegionMargin(label, iso, t, dist, link, point, direction, speed, m_r,
                                      v_max, margin)  # fmt: skip
    return IsoMargins(robot_mass, float(payload), t, out)
