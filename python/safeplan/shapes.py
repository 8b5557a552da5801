"""Shapes: the primitives a scene is made of (:class:`Sphere`, :class:`Capsule`, :class:`Box`,
:class:`Cylinder`),
validated on construction. Units: metres, radians. Below scenes and humans: imports neither."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ._core import MAX_COORDINATE, MAX_OBJECT_SIZE
from .errors import SceneError, invalid

__all__ = ["Box", "Capsule", "Cylinder", "Primitive", "Sphere", "rpy_matrix"]


def _vec3(v, field_name: str) -> np.ndarray:
    """A finite 3-vector [m] within MAX_COORDINATE."""
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        a = np.full(1, np.nan)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise invalid(
            SceneError, field_name, np.asarray(v).tolist(), "expected a finite 3-vector [m]"
        )
    if np.abs(a).max() > MAX_COORDINATE:
        raise invalid(
            SceneError, field_name, a.tolist(), f"|coordinate| must be <= {MAX_COORDINATE:g} m"
        )
    return a


def _positive(v, field_name: str) -> float:
    """A finite size [m] in (0, MAX_OBJECT_SIZE]."""
    ok = isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)
    if not (ok and math.isfinite(v) and v > 0):
        raise invalid(SceneError, field_name, v, "must be finite and > 0")
    if v > MAX_OBJECT_SIZE:
        raise invalid(
            SceneError, field_name, v, f"must be <= {MAX_OBJECT_SIZE:g} m (MAX_OBJECT_SIZE)"
        )
    return float(v)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), angles [rad] (as URDF defines roll-pitch-yaw)."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _rotation(rotation) -> np.ndarray:
    """A 3x3 rotation matrix (identity for None)."""
    r = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    if (
        r.shape != (3, 3)
        or not np.isfinite(r).all()
        or not np.allclose(r @ r.T, np.eye(3), atol=1e-6)
        or np.linalg.det(r) < 0
    ):
        raise invalid(SceneError, "rotation", r.tolist(), "expected a 3x3 rotation matrix")
    return r


@dataclass(frozen=True, init=False)
class Sphere:
    """A ball: ``center`` [m], ``radius`` [m] > 0."""

    center: np.ndarray
    radius: float

    def __init__(self, center: Sequence[float], radius: float):
        object.__setattr__(self, "center", _vec3(center, "center"))
        object.__setattr__(self, "radius", _positive(radius, "radius"))

    def _core(self):
        return ("sphere", [*map(float, self.center), self.radius])


@dataclass(frozen=True, init=False)
class Capsule:
    """The points within ``radius`` [m] of the segment ``a``-``b`` [m] (a cylinder's envelope)."""

    a: np.ndarray
    b: np.ndarray
    radius: float

    def __init__(self, a: Sequence[float], b: Sequence[float], radius: float):
        object.__setattr__(self, "a", _vec3(a, "a"))
        object.__setattr__(self, "b", _vec3(b, "b"))
        object.__setattr__(self, "radius", _positive(radius, "radius"))
        length = float(np.linalg.norm(self.b - self.a))
        if length > MAX_OBJECT_SIZE:
            reason = f"the axis |b - a| = {length:g} m is longer than {MAX_OBJECT_SIZE:g} m"
            raise invalid(SceneError, "b", self.b.tolist(), reason + " (MAX_OBJECT_SIZE)")

    def _core(self):
        return ("capsule", [*map(float, self.a), *map(float, self.b), self.radius])


@dataclass(frozen=True, init=False)
class Box:
    """A box: ``center`` [m], full side lengths ``size`` [m] > 0 along the columns of
    ``rotation`` (3x3, world from box; identity by default; see ``Box.from_rpy``)."""

    center: np.ndarray
    size: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __init__(self, center: Sequence[float], size: Sequence[float], rotation=None):
        object.__setattr__(self, "center", _vec3(center, "center"))
        s = _vec3(size, "size")
        for axis, v in zip("xyz", s, strict=True):
            _positive(float(v), f"size.{axis}")
        object.__setattr__(self, "size", s)
        object.__setattr__(self, "rotation", _rotation(rotation))

    @classmethod
    def from_rpy(cls, center, size, rpy=(0.0, 0.0, 0.0)) -> Box:
        """A box turned by roll-pitch-yaw [rad]."""
        return cls(center, size, rpy_matrix(*rpy))

    def _core(self):
        half = [0.5 * float(v) for v in self.size]
        return ("box", [*map(float, self.center), *half, *map(float, self.rotation.ravel())])


@dataclass(frozen=True, init=False)
class Cylinder:
    """A solid cylinder with flat ends: ``center`` [m], ``radius`` [m] and full ``length`` [m]
    along the third column of ``rotation`` (3x3, world from cylinder; identity: along z). An
    exact primitive in the engine (covered by balls as a box is), not a capsule."""

    center: np.ndarray
    radius: float
    length: float
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __init__(self, center: Sequence[float], radius: float, length: float, rotation=None):
        object.__setattr__(self, "center", _vec3(center, "center"))
        object.__setattr__(self, "radius", _positive(radius, "radius"))
        object.__setattr__(self, "length", _positive(length, "length"))
        object.__setattr__(self, "rotation", _rotation(rotation))

    def _core(self):
        values = [*map(float, self.center), self.radius, 0.5 * self.length]
        return ("cylinder", [*values, *map(float, self.rotation.ravel())])


Primitive = Sphere | Capsule | Box | Cylinder
