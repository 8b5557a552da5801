"""The robot point nearest each body region, and the direction from it to the region: the
robot's finest balls (``CoreScene.link_spheres``) against the region's own primitives
(spheres, capsules, boxes of ``safeplan.human``), exactly for each ball-primitive pair.

The engine's distance query returns the nearest link and object but no witness points, so
they are found here. The robot point is on the surface of the nearest ball, toward the
region; the direction is the unit vector from the ball centre to the nearest point of the
primitive's core (its centre, axis segment or box volume). A ball centre inside a primitive's
core has no such direction: the direction toward the primitive's centre is used (ours).

``nearest_per_sample`` is batched: the balls' centres in their link frames are read once, every
configuration's balls come from one batched forward kinematics, and the nearest ball is found
for all configurations at once (about 10 us per configuration and region for the PUMA560).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene import Box, Capsule, Primitive, Sphere

#: Below this length [m] a vector has no direction (ours).
DIRECTION_EPS = 1e-12


@dataclass(frozen=True)
class Nearest:
    """The nearest robot ball to one region: ``ball`` (row of the balls), ``distance``
    (surface to surface, < 0 when overlapping) [m], ``direction`` (unit, robot -> region),
    ``point`` on the ball's surface toward the region [m], world frame."""

    ball: int
    distance: float
    direction: np.ndarray
    point: np.ndarray


def _core_points(prim: Primitive, x: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """For ball centres x (..., 3): the nearest points of the primitive's core (..., 3), the
    primitive's radius over its core [m], and its centre."""
    if isinstance(prim, Sphere):
        return np.broadcast_to(prim.center, x.shape), prim.radius, prim.center
    if isinstance(prim, Capsule):
        ab = prim.b - prim.a
        length2 = float(ab @ ab)
        s = np.zeros(x.shape[:-1]) if length2 == 0 else np.clip((x - prim.a) @ ab / length2, 0, 1)
        return prim.a + s[..., None] * ab, prim.radius, 0.5 * (prim.a + prim.b)
    if isinstance(prim, Box):
        local = (x - prim.center) @ prim.rotation
        clamped = np.clip(local, -0.5 * prim.size, 0.5 * prim.size)
        return prim.center + clamped @ prim.rotation.T, 0.0, prim.center
    raise TypeError(f"not a primitive: {prim!r}")


def nearest_ball(balls: np.ndarray, primitives: list[Primitive]) -> Nearest:
    """The robot ball of ``balls`` (M, 4) [x y z r] nearest any of ``primitives``."""
    x, r = balls[:, :3], balls[:, 3]
    best: tuple[float, int, np.ndarray] | None = None
    for prim in primitives:
        core, radius, centre = _core_points(prim, x)
        d = core - x
        length = np.linalg.norm(d, axis=1)
        gap = length - radius - r
        k = int(np.argmin(gap))
        if best is None or gap[k] < best[0]:
            if length[k] > DIRECTION_EPS:
                u = d[k] / length[k]
            else:
                toward = centre - x[k]
                n = float(np.linalg.norm(toward))
                u = toward / n if n > DIRECTION_EPS else np.array([0.0, 0.0, -1.0])
            best = (float(gap[k]), k, u)
    if best is None:
        raise ValueError("a region needs at least one primitive")
    gap, k, u = best
    return Nearest(k, gap, u, x[k] + r[k] * u)


def link_balls(scene, level: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The robot's balls at ``level`` as the engine places them: per ball its link (0 = the
    first moving link), its centre in that link's frame (M, 3) [m] and its radius (M,) [m]."""
    robot = scene.robot
    q0 = np.zeros(robot.dof)
    balls, links = scene.core.link_spheres(q0, level)
    balls, links = np.asarray(balls, dtype=float), np.asarray(links, dtype=np.int64)
    poses = np.asarray(robot.forward_kinematics(q0))[links + 1]
    local = np.einsum("mji,mj->mi", poses[:, :3, :3], balls[:, :3] - poses[:, :3, 3])
    return links, local, balls[:, 3]


def world_points(frames: np.ndarray, link: np.ndarray, local: np.ndarray) -> np.ndarray:
    """One point per configuration, given in a link frame, in the world (N, 3): frames
    (N, links, 4, 4) of forward kinematics, link (N,) (0 = first moving link), local (N, 3)."""
    poses = frames[np.arange(len(frames)), link + 1]
    return np.einsum("nij,nj->ni", poses[:, :3, :3], local) + poses[:, :3, 3]


def robot_balls(scene, qs: np.ndarray, level: int, frames=None):
    """The robot's balls at ``level`` for every configuration of qs (N, dof): per ball its
    link (M,) (0 = first moving link), the centres in the world (N, M, 3) [m], the radii (M,)."""
    links, local, radius = link_balls(scene, level)
    if frames is None:
        frames = np.asarray(scene.robot.forward_kinematics(np.asarray(qs, dtype=float)))
    poses = frames[:, links + 1]
    centres = (poses[..., :3, :3] @ local[:, :, None])[..., 0] + poses[..., :3, 3]
    return links, centres, radius


def nearest_per_sample(scene, qs: np.ndarray, prims: list, level: int, balls=None):
    """Per configuration of qs (N, dof): the link (0 = first moving link) of the robot ball
    nearest the primitives, the point and direction (world), the surface distance [m]; all
    configurations at once. ``balls``: ``robot_balls(scene, qs, level)``, computed when not
    given (pass it when asking for several regions)."""
    qs = np.asarray(qs, dtype=float)
    links, x, radius = balls if balls is not None else robot_balls(scene, qs, level)
    n, rows = len(qs), np.arange(len(qs))
    gap_best = np.full(n, np.inf)
    ball = np.zeros(n, dtype=np.int64)
    direction = np.zeros((n, 3))
    if not prims:
        raise ValueError("a region needs at least one primitive")
    for prim in prims:
        core, r_prim, centre = _core_points(prim, x)
        d = core - x
        length = np.linalg.norm(d, axis=2)
        gap = length - r_prim - radius
        k = np.argmin(gap, axis=1)
        g = gap[rows, k]
        better = g < gap_best
        if not better.any():
            continue
        dk, lk = d[rows, k], length[rows, k]
        toward = centre - x[rows, k]
        tn = np.linalg.norm(toward, axis=1)
        fallback = np.where(
            (tn > DIRECTION_EPS)[:, None],
            toward / np.maximum(tn, DIRECTION_EPS)[:, None],
            np.array([0.0, 0.0, -1.0]),
        )
        u = np.where((lk > DIRECTION_EPS)[:, None], dk / np.maximum(lk, DIRECTION_EPS)[:, None],
                     fallback)  # fmt: skip
        gap_best = np.where(better, g, gap_best)
        ball = np.where(better, k, ball)
        direction = np.where(better[:, None], u, direction)
    point = x[rows, ball] + radius[ball][:, None] * direction
    return links[ball], point, direction, gap_best
