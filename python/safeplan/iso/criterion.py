"""A quasi-static danger criterion from the ISO/TS 15066 body model (ours; the paper's
eqs. 2-8 stay as they are). For a configuration q and each body region r:

    e_r(q) = mu_r(q) k_r v_ref^2 / F_r^2,   mu_r = (1/m_H,r + 1/m_R,r(q))^-1,
    f_D(D) = 1 for D <= D_min,  c (1/D - 1/D_max)^2 for D_min < D < D_max,  0 beyond,
             with c = (1/D_min - 1/D_max)^-2 (the form of eqs. 6-7, on surface distance),
    DC_ISO(q) = max_r e_r(q) f_D(D_r(q)).

e_r is the kinetic energy of the two-body model at the reference speed v_ref, 0.5 mu v_ref^2,
over the energy the region stores at its quasi-static force limit, F^2 / (2 k): it replaces
the paper's I_s / I_max by the effective mass m_R,r the region meets (at the robot point
nearest it, along the direction to it, ``Robot.effective_mass``) and that region's own
limits. e_r >= 1 means a contact at v_ref would exceed the quasi-static limit. D_r is the
surface distance from the robot's nearest ball to the region. The quasi-static F (not
F_T) is used, so the skull and face, which allow no transient contact, have finite values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SceneError, invalid
from .body_model import BodyModel, load_body_model
from .nearest import nearest_per_sample, robot_balls
from .speed import reduced_mass

#: v_ref: ISO 10218-1's reduced speed of 250 mm/s (ours as the default reference).
REFERENCE_SPEED = 0.25
#: D_min on the surface distance [m] (ours).
MIN_DISTANCE = 0.05
#: D_max on the surface distance [m] (ours).
MAX_DISTANCE = 1.0


@dataclass(frozen=True)
class IsoDanger:
    """DC_ISO per configuration (N,) in ``value``, the region that gives it (``region``), and
    per region label the energy ratio e_r, the distance factor f_D and the distance [m]."""

    value: np.ndarray
    region: list[str]
    energy_ratio: dict[str, np.ndarray]
    distance_factor: dict[str, np.ndarray]
    distance: dict[str, np.ndarray]


def distance_factor(d, min_distance: float = MIN_DISTANCE, max_distance: float = MAX_DISTANCE):
    """f_D(D): 1 up to D_min, c (1/D - 1/D_max)^2 up to D_max, 0 beyond (ours, eqs. 6-7 form)."""
    d = np.asarray(d, dtype=float)
    c = 1.0 / (1.0 / min_distance - 1.0 / max_distance) ** 2
    inner = c * (1.0 / np.maximum(d, min_distance) - 1.0 / max_distance) ** 2
    return np.where(d >= max_distance, 0.0, np.where(d <= min_distance, 1.0, inner))


def _check(scene, reference_speed: float, min_distance: float, max_distance: float) -> None:
    for name, v in (("reference_speed", reference_speed), ("min_distance", min_distance),
                    ("max_distance", max_distance)):  # fmt: skip
        if not np.isfinite(v) or v <= 0:
            raise invalid(InputError, name, v, "must be a finite number > 0")
    if max_distance <= min_distance:
        raise invalid(
            InputError, "max_distance", max_distance, f"must exceed min_distance = {min_distance}"
        )
    if not scene.humans:
        raise invalid(
            SceneError, "humans", [], "the scene has no people: no body region to hold to"
        )


def iso_danger(
    scene,
    q,
    *,
    reference_speed: float = REFERENCE_SPEED,
    min_distance: float = MIN_DISTANCE,
    max_distance: float = MAX_DISTANCE,
    body_model: BodyModel | None = None,
    level: int | None = None,
) -> IsoDanger:
    """DC_ISO (module docstring) for q (dof,) or (N, dof) in ``scene``, over every region of
    every person."""
    _check(scene, reference_speed, min_distance, max_distance)
    qs = np.atleast_2d(np.asarray(q, dtype=float))
    robot, body = scene.robot, body_model or load_body_model()
    if qs.ndim != 2 or qs.shape[1] != robot.dof:
        raise invalid(InputError, "q", np.shape(q), f"expected ({robot.dof},) or (N, {robot.dof})")
    level = scene.core.max_level if level is None else level
    frames = np.asarray(robot.forward_kinematics(qs))
    balls = robot_balls(scene, qs, level, frames)
    ratios, factors, dists = {}, {}, {}
    for human in scene.humans:
        for name, prims in human.regions.items():
            iso = body.region(name)
            link, point, direction, dist = nearest_per_sample(scene, qs, prims, level, balls)
            poses = frames[np.arange(len(qs)), link + 1]
            local = np.einsum("nji,nj->ni", poses[:, :3, :3], point - poses[:, :3, 3])
            m_r = np.asarray(robot.effective_mass(qs, link + 1, local, direction))
            mu = reduced_mass(iso.mass, m_r)
            label = f"{human.name}/{name}"
            ratios[label] = mu * iso.stiffness * reference_speed**2 / iso.force**2
            factors[label] = distance_factor(dist, min_distance, max_distance)
            dists[label] = dist
    labels = list(ratios)
    table = np.stack([ratios[k] * factors[k] for k in labels])
    worst = np.argmax(table, axis=0)
    return IsoDanger(table.max(axis=0), [labels[i] for i in worst], ratios, factors, dists)
