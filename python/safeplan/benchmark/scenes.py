"""The randomized scene generator of ``safeplan bench safety``: hand-over and reach scenes that
no default was tuned to.

Every scene is a function of ``(seed, index)`` alone (``numpy.random.default_rng([seed,
index])``), so any one can be rebuilt and re-run by itself. Scene ``index`` uses robot
``ROBOTS[index % 3]`` (PUMA560, CRS A465, Panda), so the mix is even and a missing robot
(the Panda needs example-robot-data) skips its scenes without renumbering the others.

One scene, step by step (every range is ours; the paper gives none):

1. the robot and its support: the PUMA560's base frame is at its shoulder, 0.66 m above the
   floor (its pedestal); the CRS A465 and the Panda stand on a table top at z = 0 (a slab,
   as in Sec. 6), the floor 0.75 m below. The floor, and the table top under a base, are
   obstacles.
2. one person, seated or standing, ``DISTANCE`` from the base at a uniform bearing, facing
   the base within ``HEADING`` either way, of height ``HEIGHT``.
3. the goal: interactive (half the scenes) at the person's right hand, held out in front of
   the shoulder (``HAND_FORWARD``, ``HAND_DROP``, ``HAND_SIDE``), the hand region left out as
   the target; else a point ``TORSO_FORWARD`` in front of the torso's middle.
4. 0-2 tables (solid boxes from the floor, ``TABLE_*``) or shelves (``SHELF_*``), yawed at
   random, ``OBSTACLE_DISTANCE`` from the base; refused where their bounding box comes within
   ``PERSON_MARGIN`` of the person's or within ``GOAL_MARGIN`` of the goal, or their
   footprint within ``BASE_MARGIN`` of the base.
5. a start: uniform within the joint limits, clear of everything (the target hand included)
   by ``START_MARGIN`` and of itself by ``SELF_MARGIN``, its tool at least ``START_GOAL``
   from the goal.
6. the goal must look reachable: inverse kinematics over the searched (gross) joints, the
   others at their start values, finds a configuration within the arm's limits that collides
   with nothing (the target left out).

A step that fails draws again (steps 2-4 at most ``ATTEMPTS`` times, a start from
``START_CANDIDATES`` at once); so the distances that scenes end up with lean to what each
arm reaches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _core, robots
from ..errors import SafeplanError, SceneError, invalid
from ..human import Human
from ..scene import Box, Scene
from ..shapes import Capsule, Sphere

#: The arms, scene ``index`` using ``ROBOTS[index % len(ROBOTS)]``.
ROBOTS = ("puma560", "crs_a465", "panda")
#: Height of the base frame above the floor [m] (ours): the PUMA560's shoulder on its
#: pedestal (as in examples/scenes/puma_person.toml), the others on a table (Sec. 6's set-up).
MOUNT_HEIGHT = {"puma560": 0.66, "crs_a465": 0.75, "panda": 0.75}
#: Half-side of the table top a table-mounted base stands on [m] (ours).
MOUNT_HALF = 0.4

DISTANCE = (0.8, 1.4)  # person from the base, horizontally [m]
HEADING = math.radians(90.0)  # facing the base within this either way [rad]
HEIGHT = (1.55, 1.90)  # body height [m]
SEAT_HEIGHT = (0.40, 0.50)  # seated persons [m]
SEATED = 0.5  # probability of a seated person
INTERACTIVE = 0.5  # probability of a hand-over goal
HAND_FORWARD = (0.25, 0.45)  # the right hand in front of the right shoulder [m]
HAND_DROP = (0.10, 0.35)  # ... below it [m]
HAND_SIDE = (-0.10, 0.10)  # ... to its left (+) or right (-) [m]
TORSO_FORWARD = (0.30, 0.50)  # a non-interactive goal in front of the torso [m]
OBSTACLES = (0, 2)  # tables and shelves per scene, inclusive
SHELF = 0.35  # probability that an obstacle is a shelf
TABLE_SIDE = (0.4, 0.9)  # [m]
TABLE_HEIGHT = (0.55, 0.80)  # top above the floor [m]
SHELF_DEPTH = (0.25, 0.40)  # [m]
SHELF_WIDTH = (0.5, 1.0)  # [m]
SHELF_HEIGHT = (1.0, 1.8)  # [m]
OBSTACLE_DISTANCE = (0.45, 1.3)  # obstacle centre from the base, horizontally [m]
PERSON_MARGIN = 0.05  # [m]
GOAL_MARGIN = 0.10  # [m]
BASE_MARGIN = 0.20  # [m]
START_MARGIN = 0.05  # clearance of a start from everything [m]
SELF_MARGIN = 0.01  # clearance of a start from itself (non-adjacent links) [m]
START_GOAL = 0.30  # a start's tool at least this far from the goal [m]
ATTEMPTS = 200
START_CANDIDATES = 256
#: Inverse-kinematics starts per reachability check (ours).
IK_STARTS = 100
#: The person's name in every scene.
PERSON = "person"
#: The target region of a hand-over.
TARGET = "right_hand"


@dataclass(frozen=True)
class BenchScene:
    """One generated scene: everything a planner needs, rebuilt from ``(seed, index)``."""

    seed: int
    index: int
    robot_name: str
    scene: Scene
    start: np.ndarray
    #: Tool position goal [m].
    goal: np.ndarray
    interactive: bool
    #: The region left out in an interactive segment, else None.
    target: str | None
    seated: bool
    #: Horizontal distance of the person's hips from the base [m].
    person_distance: float
    obstacles: int
    #: A goal configuration found by the reachability check (for planners that need one).
    goal_configuration: np.ndarray

    def describe(self) -> dict:
        """The scene's parameters, for the per-scene table."""
        return {
            "seed": self.seed,
            "index": self.index,
            "robot": self.robot_name,
            "pose": "seated" if self.seated else "standing",
            "person_distance": round(self.person_distance, 4),
            "interactive": self.interactive,
            "obstacles": self.obstacles,
            "goal": [round(float(v), 5) for v in self.goal],
            "start": [round(float(v), 6) for v in self.start],
        }


def parameters() -> dict:
    """The generator's parameters by name, as ``safeplan bench safety`` prints them."""
    names = (
        "ROBOTS MOUNT_HEIGHT MOUNT_HALF DISTANCE HEIGHT SEAT_HEIGHT SEATED INTERACTIVE "
        "HAND_FORWARD HAND_DROP HAND_SIDE TORSO_FORWARD OBSTACLES SHELF TABLE_SIDE TABLE_HEIGHT "
        "SHELF_DEPTH SHELF_WIDTH SHELF_HEIGHT OBSTACLE_DISTANCE PERSON_MARGIN GOAL_MARGIN "
        "BASE_MARGIN START_MARGIN SELF_MARGIN START_GOAL"
    ).split()
    out = {n.lower(): globals()[n] for n in names}
    out["heading"] = round(math.degrees(HEADING), 3)
    return out


_ROBOT_CACHE: dict[str, object] = {}


def robot(name: str):
    """The built-in robot ``name`` (the Panda from example-robot-data), built once per process;
    a ModelError (with the reason) when it is not available."""
    if name not in _ROBOT_CACHE:
        _ROBOT_CACHE[name] = robots.panda() if name == "panda" else robots.builtin(name)
    return _ROBOT_CACHE[name]


def available_robots() -> tuple[dict[str, str], list[str]]:
    """({robot: why not} for those that cannot be built, [robots that can])."""
    missing, ok = {}, []
    for name in ROBOTS:
        try:
            robot(name)
            ok.append(name)
        except (SafeplanError, ImportError, OSError) as e:
            missing[name] = str(e)
    return missing, ok


def robot_of(index: int) -> str:
    """The robot of scene ``index``."""
    return ROBOTS[index % len(ROBOTS)]


# ----- geometry helpers ----------------------------------------------------------------------


def _u(rng: np.random.Generator, lo_hi) -> float:
    return float(rng.uniform(*lo_hi))


def _horizontal(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle), 0.0])


def _aabb(prim) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounding box (low, high) of a primitive [m]."""
    if isinstance(prim, Sphere):
        return prim.center - prim.radius, prim.center + prim.radius
    if isinstance(prim, Capsule):
        lo, hi = np.minimum(prim.a, prim.b), np.maximum(prim.a, prim.b)
        return lo - prim.radius, hi + prim.radius
    half = np.abs(prim.rotation) @ (0.5 * prim.size)
    return prim.center - half, prim.center + half


def _person_boxes(person: Human) -> list[tuple[np.ndarray, np.ndarray]]:
    return [_aabb(p) for prims in person.regions.values() for p in prims]


def _overlaps(a, b, margin: float) -> bool:
    return bool(np.all(a[0] - margin < b[1]) and np.all(b[0] - margin < a[1]))


def _point_near_box(point: np.ndarray, box, margin: float) -> bool:
    lo, hi = _aabb(box)
    return bool(np.all(lo - margin < point) and np.all(point < hi + margin))


def _footprint_holds(box: Box, xy: np.ndarray, margin: float) -> bool:
    """Whether the box's footprint, grown by ``margin``, holds the horizontal point ``xy``."""
    local = box.rotation.T @ (np.array([xy[0], xy[1], box.center[2]]) - box.center)
    return bool(np.all(np.abs(local[:2]) < 0.5 * box.size[:2] + margin))


# ----- the steps -----------------------------------------------------------------------------


def _supports(name: str) -> list[tuple[str, Box]]:
    """Step 1: the floor, and the table top under a table-mounted base."""
    floor_z = -MOUNT_HEIGHT[name]
    out = [("floor", Box(center=[0.0, 0.0, floor_z - 0.025], size=[6.0, 6.0, 0.05]))]
    if name != "puma560":
        side = 2 * MOUNT_HALF
        out.append(("mount", Box(center=[0.0, 0.0, -0.02], size=[side, side, 0.04])))
    return out


def _person(rng, name: str, interactive: bool) -> tuple[Human, np.ndarray, float, bool]:
    """Step 2 and the goal of step 3: (person, goal, distance, seated)."""
    floor_z = -MOUNT_HEIGHT[name]
    distance, bearing = _u(rng, DISTANCE), float(rng.uniform(-math.pi, math.pi))
    heading = bearing + math.pi + float(rng.uniform(-HEADING, HEADING))
    seated = bool(rng.random() < SEATED)
    height, seat = _u(rng, HEIGHT), _u(rng, SEAT_HEIGHT)
    position = distance * _horizontal(bearing) + np.array([0.0, 0.0, floor_z])
    facing = _horizontal(heading)

    def build(**hands) -> Human:
        if seated:
            return Human.seated(position, facing, height, seat_height=seat, name=PERSON, **hands)
        return Human.standing(position, facing, height, name=PERSON, **hands)

    person = build()
    forward, drop, side = _u(rng, HAND_FORWARD), _u(rng, HAND_DROP), _u(rng, HAND_SIDE)
    torso = _u(rng, TORSO_FORWARD)
    if interactive:
        left = np.array([-facing[1], facing[0], 0.0])
        shoulder = person.point("right_shoulder")
        hand = shoulder + forward * facing - np.array([0, 0, drop]) + side * left
        person = build(right_hand=hand)  # within the arm's reach by HAND_* (raises if not)
        goal = person.hand_position("right")
    else:
        middle = 0.5 * (person.point("neck") + person.point("pelvis"))
        goal = middle + torso * facing
    return person, goal, distance, seated


def _obstacle(rng, name: str) -> Box:
    floor_z = -MOUNT_HEIGHT[name]
    yaw = float(rng.uniform(0.0, math.pi))
    where = _u(rng, OBSTACLE_DISTANCE) * _horizontal(float(rng.uniform(-math.pi, math.pi)))
    if rng.random() < SHELF:
        size = np.array([_u(rng, SHELF_DEPTH), _u(rng, SHELF_WIDTH), _u(rng, SHELF_HEIGHT)])
    else:
        size = np.array([_u(rng, TABLE_SIDE), _u(rng, TABLE_SIDE), _u(rng, TABLE_HEIGHT)])
    center = where + np.array([0.0, 0.0, floor_z + size[2] / 2])
    return Box.from_rpy(center, size, (0.0, 0.0, yaw))


def _obstacles(rng, name: str, person: Human, goal: np.ndarray) -> list[Box] | None:
    """Step 4, or None when a drawn obstacle is refused."""
    count = int(rng.integers(OBSTACLES[0], OBSTACLES[1] + 1))
    boxes = _person_boxes(person)
    out = []
    for _ in range(count):
        box = _obstacle(rng, name)
        bad = (
            any(_overlaps(_aabb(box), b, PERSON_MARGIN) for b in boxes)
            or _point_near_box(goal, box, GOAL_MARGIN)
            or _footprint_holds(box, np.zeros(2), BASE_MARGIN)
        )
        if bad:
            return None
        out.append(box)
    return out


def _start(rng, scene: Scene, goal: np.ndarray) -> np.ndarray | None:
    """Step 5: the first of ``START_CANDIDATES`` uniform configurations that qualifies."""
    lim = scene.robot.limits
    lo, hi = np.asarray(lim["lower"]), np.asarray(lim["upper"])
    qs = lo + (hi - lo) * rng.random((START_CANDIDATES, scene.robot.dof))
    clear = np.asarray(scene.distance(qs).distance) >= START_MARGIN
    self_clear = np.asarray(scene.self_distance(qs).distance) >= SELF_MARGIN
    tools = scene.robot.tool_position(qs).reshape(-1, 3)
    far = np.linalg.norm(tools - goal, axis=1) >= START_GOAL
    ok = np.flatnonzero(clear & self_clear & far)
    return qs[ok[0]] if ok.size else None


def _reachable(scene: Scene, start, goal, target, seed: int) -> np.ndarray | None:
    """Step 6: a collision-free goal configuration over the searched joints, or None."""
    r = scene.robot
    goal, start = [float(v) for v in goal], [float(v) for v in start]
    sols = _core.ik_solutions(r, goal, start, r.gross_joints, None, IK_STARTS, seed)
    if not sols:
        return None
    qs = np.asarray(sols, dtype=float)
    lo, hi = np.asarray(r.limits["lower"]), np.asarray(r.limits["upper"])
    inside = np.all((qs >= lo) & (qs <= hi), axis=1)
    free = ~np.asarray(scene.distance(qs, target).collision, dtype=bool)
    self_free = np.asarray(scene.self_distance(qs).distance) > 0.0
    ok = np.flatnonzero(inside & free & self_free)
    return qs[ok[0]] if ok.size else None


def generate(seed: int, index: int) -> BenchScene:
    """Scene ``index`` of the set drawn with ``seed`` (see the module's documentation)."""
    name = robot_of(index)
    arm = robot(name)
    rng = np.random.default_rng([seed, index])
    for _ in range(ATTEMPTS):
        interactive = bool(rng.random() < INTERACTIVE)
        try:
            person, goal, distance, seated = _person(rng, name, interactive)
        except SceneError:  # the hand drawn beyond the person's reach
            continue
        boxes = _obstacles(rng, name, person, goal)
        if boxes is None:
            continue
        named = _supports(name) + [(f"obstacle{i}", b) for i, b in enumerate(boxes)]
        scene = Scene(arm, humans=[person], obstacles=named)
        start = _start(rng, scene, goal)
        if start is None:
            continue
        target = TARGET if interactive else None
        goal_q = _reachable(scene, start, goal, target, int(rng.integers(2**31)))
        if goal_q is None:
            continue
        return BenchScene(
            seed, index, name, scene, start, goal, interactive, target, seated, distance,
            len(boxes), goal_q,
        )  # fmt: skip
    raise invalid(SceneError, "index", index, f"no valid scene in {ATTEMPTS} draws (seed {seed})")
