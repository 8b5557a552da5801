"""A person beside a MotionBenchMaker problem, for ``safeplan bench mbm --person``.

The problems (MoveIt scenes for the Panda: tables, boxes, shelves) have no people. Here a
seated or standing :class:`~safeplan.human.Human` is placed near the goal: drawn from
``numpy.random.default_rng([seed, family, problem])`` alone, so any problem's person can be
rebuilt by itself. Every range is ours (neither MotionBenchMaker nor the paper gives one):

1. the floor the person stands on: the lowest point of the scene's objects (the tables'
   feet), or the base's plane z = 0 where every object lies higher (``FLOOR_TOP``);
2. the hips ``NEAR`` from the goal's tool position horizontally, at a uniform bearing,
   facing the tool within ``HEADING`` either way; seated with probability ``SEATED``
   (seat ``SEAT_HEIGHT``), body height ``HEIGHT``;
3. refused, and drawn again (at most ``ATTEMPTS`` times), unless every body primitive's
   bounding box stays ``OBJECT_MARGIN`` from every object primitive's, both boxes along
   that primitive's axes (a yawed table bounds tightly), the hips stay ``BASE_MARGIN``
   from the base's vertical axis, and the robot at the start and at the goal configuration
   keeps ``CLEARANCE`` from the person (the engine's distance query).

The mass properties are those of example-robot-data's Panda (``robots.panda``), whose link
frames the spherized Panda shares: the spherized URDF's inertials are placeholders, so
``panda_with_mass`` puts example-robot-data's ``<inertial>`` into each link of the same name
(and drops the placeholder of ``panda_grasptarget``, which example-robot-data lacks).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import robots
from ..human import Human
from ..scene import Scene
from ..shapes import Capsule, Cylinder, Sphere

NEAR = (0.40, 1.20)  # hips from the goal's tool position, horizontally [m]
HEADING = math.radians(45.0)  # facing the tool within this either way [rad]
SEATED = 0.5  # probability of a seated person
HEIGHT = (1.55, 1.90)  # body height [m]
SEAT_HEIGHT = (0.40, 0.50)  # [m]
FLOOR_TOP = 0.0  # the floor is at most this high (the base's plane) [m]
OBJECT_MARGIN = 0.05  # body boxes from the objects' boxes [m]
BASE_MARGIN = 0.35  # hips from the base's vertical axis [m]
CLEARANCE = 0.10  # the robot at start and goal from the person [m]
ATTEMPTS = 200
#: The person's name.
PERSON = "person"
#: Gross-motion joints and home of the Panda, as ``robots.panda`` has them.
PANDA_HOME = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)


def parameters() -> dict:
    """The placement's ranges by name (all ours), as the benchmark prints them."""
    names = (
        "NEAR SEATED HEIGHT SEAT_HEIGHT FLOOR_TOP OBJECT_MARGIN BASE_MARGIN CLEARANCE ATTEMPTS"
    ).split()
    out = {n.lower(): globals()[n] for n in names}
    out["heading_deg"] = round(math.degrees(HEADING), 3)
    return out


def panda_with_mass(spherized: Path, tip: str, allowed_pairs=()) -> robots.Robot:
    """The spherized Panda (its collision spheres) with example-robot-data's inertials, the
    max-eigenvalue inertia measure and 4 gross joints as ``robots.panda``; ``allowed_pairs``
    as ``robots.from_urdf`` takes them."""
    return robots.from_urdf(
        _urdf_with_mass(str(spherized), str(robots.panda_urdf_path())),
        "panda_link0",
        tip,
        allowed_pairs=allowed_pairs,
        inertia_measure="max_eigenvalue",
        gross_joints=4,
        home=list(PANDA_HOME),
        allow_massless=True,
    )


_URDF_TEXT: dict[tuple[str, str], str] = {}


def _urdf_with_mass(geometry: str, masses: str) -> str:
    """``geometry``'s URDF with each link's ``<inertial>`` taken from ``masses`` (same name;
    none where ``masses`` has no such link)."""
    key = (geometry, masses)
    if key not in _URDF_TEXT:
        tree = ET.parse(geometry)
        source = {link.get("name"): link.find("inertial") for link in ET.parse(masses).iter("link")}
        for link in tree.getroot().iter("link"):
            for old in link.findall("inertial"):
                link.remove(old)
            inertial = source.get(link.get("name"))
            if inertial is not None:
                link.append(inertial)
        _URDF_TEXT[key] = ET.tostring(tree.getroot(), encoding="unicode")
    return _URDF_TEXT[key]


@dataclass(frozen=True)
class Placement:
    """A person placed by ``place_person`` and what drew it."""

    person: Human
    seated: bool
    #: Hips from the goal's tool position, horizontally [m].
    near: float
    floor: float
    #: Draws it took (1 = the first).
    draws: int

    def describe(self) -> dict:
        hips = self.person.point("pelvis")
        return {
            "pose": "seated" if self.seated else "standing",
            "near": round(self.near, 4),
            "floor": round(float(self.floor), 4),
            "height": round(self.person.height, 4),
            "hips": [round(float(v), 4) for v in hips],
            "draws": self.draws,
        }


def _frame_of(shape) -> np.ndarray:
    """The rotation whose axes bound ``shape`` tightly: its own (boxes, cylinders)."""
    return np.eye(3) if isinstance(shape, Sphere | Capsule) else np.asarray(shape.rotation)


def _bounds_in(shape, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box (low, high) of a primitive along the axes of rotation ``r`` [m]."""
    if isinstance(shape, Sphere):
        c = r.T @ shape.center
        return c - shape.radius, c + shape.radius
    if isinstance(shape, Capsule):
        a, b = r.T @ shape.a, r.T @ shape.b
        return np.minimum(a, b) - shape.radius, np.maximum(a, b) + shape.radius
    local = r.T @ np.asarray(shape.rotation)
    if isinstance(shape, Cylinder):
        axis = local[:, 2]
        half = 0.5 * shape.length * np.abs(axis) + shape.radius * np.sqrt(
            np.clip(1.0 - axis**2, 0.0, 1.0)
        )
    else:
        half = np.abs(local) @ (0.5 * np.asarray(shape.size))
    c = r.T @ shape.center
    return c - half, c + half


def _apart(body, shape, margin: float) -> bool:
    """Whether the body primitives' boxes stay ``margin`` from ``shape``'s, both along
    ``shape``'s own axes (a separating axis among them; tight for a yawed table)."""
    r = _frame_of(shape)
    lo, hi = _bounds_in(shape, r)
    for prim in body:
        a, b = _bounds_in(prim, r)
        if np.all(a - margin < hi) and np.all(lo - margin < b):
            return False
    return True


def floor_height(obstacles) -> float:
    """Step 1: the lowest point of the objects, at most ``FLOOR_TOP`` [m]."""
    lows = [float(_bounds_in(s, np.eye(3))[0][2]) for o in obstacles for s in o.shapes]
    return min([FLOOR_TOP, *lows])


def _draw(rng, tool: np.ndarray, floor: float) -> tuple[Human, bool, float]:
    """Step 2: one person near ``tool``."""
    near, bearing = float(rng.uniform(*NEAR)), float(rng.uniform(-math.pi, math.pi))
    seated = bool(rng.random() < SEATED)
    height, seat = float(rng.uniform(*HEIGHT)), float(rng.uniform(*SEAT_HEIGHT))
    turn = float(rng.uniform(-HEADING, HEADING))
    position = np.array([tool[0], tool[1], floor])
    position[:2] += near * np.array([math.cos(bearing), math.sin(bearing)])
    heading = bearing + math.pi + turn
    facing = [math.cos(heading), math.sin(heading), 0.0]
    if seated:
        person = Human.seated(position, facing, height, seat_height=seat, name=PERSON)
    else:
        person = Human.standing(position, facing, height, name=PERSON)
    return person, seated, near


def _clear(person: Human, robot, obstacles, start, goal) -> bool:
    """Step 3: away from the objects, the base and the robot at its start and goal."""
    body = [p for prims in person.regions.values() for p in prims]
    if not all(_apart(body, s, OBJECT_MARGIN) for o in obstacles for s in o.shapes):
        return False
    if float(np.hypot(*person.point("pelvis")[:2])) < BASE_MARGIN:
        return False
    alone = Scene(robot, humans=[person], levels=3)
    d = np.asarray(alone.distance(np.stack([start, goal])).distance)
    return bool(np.all(d >= CLEARANCE))


def place_person(
    seed: int, family: int, problem: int, robot, obstacles, start, goal
) -> Placement | None:
    """The person of problem ``problem`` of family number ``family`` (see the module's
    documentation), or None when ``ATTEMPTS`` draws are all refused."""
    rng = np.random.default_rng([seed, family, problem])
    tool = np.asarray(robot.tool_position(goal), dtype=float).reshape(3)
    floor = floor_height(obstacles)
    for k in range(1, ATTEMPTS + 1):
        person, seated, near = _draw(rng, tool, floor)
        if _clear(person, robot, obstacles, start, goal):
            return Placement(person, seated, near, floor, k)
    return None


def person_obstacle(person: Human):
    """The person's primitives as one plain obstacle ``(name, shapes)``: what a danger-blind
    planner avoids (no danger, only collision)."""
    return (person.name, tuple(p for prims in person.regions.values() for p in prims))


@dataclass(frozen=True)
class PersonScene:
    """What ``benchmark.measure.dense_measure`` reads: the scene with the person, no target."""

    scene: Scene
    target: str | None = None
