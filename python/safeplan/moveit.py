"""MoveIt planning scenes and motion plan requests, in and out, as YAML (PyYAML).

``read_scene`` reads a ``moveit_msgs/PlanningScene``: ``world.collision_objects`` (box,
sphere and cylinder primitives, each at its ``primitive_poses`` entry within the object's
optional ``pose``; quaternions ``[x, y, z, w]`` or ``{x, y, z, w}``) and the
``allowed_collision_matrix``, with its default entries. The matrix is read as MoveIt reads
it (``MoveItScene.allows``): a pair's own entry decides (both orders, where both are given,
must allow); a pair without one takes its names' default entries (``default_entry_names`` /
``default_entry_values``: a name whose default is true may touch everything it has no entry
against), false when both have a default and either is false, not allowed when neither has
one. Of what it allows, the pairs of robot links (``MoveItScene.link_pairs``) are applied as an
SRDF's ``<disable_collisions>`` are (``robots.from_urdf(allowed_pairs=...)``: never checked for
self-collision), and the (collision object, link) pairs (``MoveItScene.contacts``, e.g. a
gripper and the object it grasps) as ``Scene(allowed_contacts=...)``: the distance query never
measures that link against that object (a URDF link merged into a moving link stands for its
whole geometry). A
cylinder's ``dimensions`` are ``[height, radius]`` along its local z axis and it becomes an
exact :class:`~safeplan.shapes.Cylinder`. Meshes, planes and
cones are refused with an error naming the file and the object. ``read_request`` reads a
``moveit_msgs/MotionPlanRequest``: ``start_state.joint_state``, the joint
``goal_constraints`` and ``group_name``, mapped onto a robot's joints by name. ``write_scene``
and ``write_request`` write the same YAML (a capsule, which MoveIt lacks, is written as a
cylinder and two end spheres: the same points), the matrix and its default entries included.
Every frame is the robot's base frame.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from .atomic import write_text
from .errors import SceneError, invalid
from .robots import Robot
from .shapes import Box, Capsule, Cylinder, Sphere

__all__ = [
    "MoveItRequest",
    "Obstacle",
    "MoveItScene",
    "read_request",
    "read_scene",
    "write_request",
    "write_scene",
]


@dataclass(frozen=True)
class Obstacle:
    """A named obstacle made of primitives (as :class:`safeplan.scene.Obstacle`, which
    ``Scene`` takes as it takes this one: ``(name, shapes)``)."""

    name: str
    shapes: tuple


@dataclass
class MoveItScene:
    """A planning scene's obstacles (one per collision object, named by its ``id``) and its
    allowed collision matrix: ``allowed[(a, b)]`` for each pair of entry names (both orders)
    and ``defaults[name]``, its default entries. The matrix is kept and written back;
    ``link_pairs`` and ``contacts`` are what of it the engine applies."""

    obstacles: list[Obstacle]
    allowed: dict[tuple[str, str], bool] = field(default_factory=dict)
    name: str = ""
    #: Every collision object id of the file (removed ones included).
    object_ids: tuple[str, ...] = ()
    #: The default entries: a name whose value is true may touch what it has no entry against.
    defaults: dict[str, bool] = field(default_factory=dict)

    def allows(self, a: str, b: str) -> bool:
        """Whether ``a`` and ``b`` may touch, as MoveIt's ``getAllowedCollision`` reads the
        matrix: their entry (every order given must allow), else their default entries."""
        given = [self.allowed[k] for k in ((a, b), (b, a)) if k in self.allowed]
        if given:
            return all(given)
        found = [self.defaults[n] for n in (a, b) if n in self.defaults]
        return bool(found) and all(found)

    def _objects(self) -> set[str]:
        return set(self.object_ids) | {o.name for o in self.obstacles}

    def _names(self) -> set[str]:
        return {n for pair in self.allowed for n in pair} | set(self.defaults)

    @property
    def link_pairs(self) -> list[tuple[str, str]]:
        """The pairs of distinct names of the matrix (entries and default entries) that are no
        collision object and that it allows (``allows``): robot links, to be checked by
        ``robots.from_urdf``; each once, sorted."""
        links = sorted(self._names() - self._objects())
        return [(a, b) for i, a in enumerate(links) for b in links[i + 1 :] if self.allows(a, b)]

    def contacts(self, links: Iterable[str] = ()) -> list[tuple[str, str]]:
        """The (obstacle, link) pairs the matrix allows (``allows``), for ``Scene``'s
        ``allowed_contacts``: every obstacle of the scene against every name of the matrix that
        is no collision object and every name of ``links`` (the robot's links, which a default
        entry of an object reaches though the matrix does not name them: for a robot from a
        URDF, ``robot.urdf_link_names``, as each link name stands for the geometry that link
        gave), sorted."""
        names = sorted((self._names() | set(links)) - self._objects())
        return [
            (o.name, link)
            for o in sorted(self.obstacles, key=lambda o: o.name)
            for link in names
            if self.allows(o.name, link)
        ]


@dataclass
class MoveItRequest:
    """A motion plan request mapped onto a robot: ``start`` and ``goal`` [rad], one value per
    robot joint in the robot's order, and the planning ``group``."""

    start: np.ndarray
    goal: np.ndarray
    group: str = ""


def _fail(path, key: str, value, reason: str) -> SceneError:
    return invalid(SceneError, f"{Path(path).name}: {key}", value, reason)


def _load(path) -> dict:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise _fail(path, "file", str(path), f"cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise _fail(path, "file", str(path), "not UTF-8 text") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise _fail(path, "file", str(path), f"malformed YAML{where}") from None
    if not isinstance(data, dict):
        raise _fail(path, "file", type(data).__name__, "expected a YAML mapping at the top")
    return data


def _numbers(path, key: str, v, n: int | None = None, names: str = "") -> list[float]:
    if isinstance(v, dict) and names:
        v = [v.get(k) for k in names]
    ok = isinstance(v, list) and (n is None or len(v) == n)
    ok = ok and all(
        isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x) for x in v
    )
    if not ok:
        want = f"{n} finite numbers" if n else "a list of finite numbers"
        raise _fail(path, key, v, f"expected {want}")
    return [float(x) for x in v]


def _rotation(q: Sequence[float]) -> np.ndarray:
    """The rotation of the unit quaternion ``[x, y, z, w]`` (normalised)."""
    x, y, z, w = np.asarray(q) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _quaternion(r: np.ndarray) -> list[float]:
    """``[x, y, z, w]`` of a rotation matrix (w >= 0)."""
    m = np.asarray(r, dtype=float)
    t = np.trace(m)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0] * 4
        q[i], q[j], q[k] = s / 4, (m[j, i] + m[i, j]) / s, (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    q = np.asarray(q) * (1.0 if q[3] >= 0 else -1.0)
    return [float(v) for v in q / np.linalg.norm(q)]


def _pose(path, key: str, p) -> tuple[np.ndarray, np.ndarray]:
    """(rotation, position) of a geometry_msgs/Pose; identity when absent."""
    if p is None:
        return np.eye(3), np.zeros(3)
    if not isinstance(p, dict):
        raise _fail(path, key, p, "expected a pose {position, orientation}")
    pos = _numbers(path, f"{key}.position", p.get("position", [0, 0, 0]), 3, "xyz")
    quat = _numbers(path, f"{key}.orientation", p.get("orientation", [0, 0, 0, 1]), 4, "xyzw")
    if not 1e-6 < float(np.linalg.norm(quat)) < 1e6:
        raise _fail(path, f"{key}.orientation", quat, "expected a unit quaternion [x, y, z, w]")
    return _rotation(quat), np.asarray(pos)


def _primitive(path, key: str, oid: str, prim, rotation, center):
    if not isinstance(prim, dict):
        raise _fail(path, key, prim, f"object '{oid}': expected a primitive {{type, dimensions}}")
    kind = prim.get("type")
    kind = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone"}.get(kind, kind)
    kind = kind.lower() if isinstance(kind, str) else kind
    if kind == "box":
        d = _numbers(path, f"{key}.dimensions", prim.get("dimensions"), 3)
        make = lambda: Box(center, d, rotation)  # noqa: E731
    elif kind == "sphere":
        d = _numbers(path, f"{key}.dimensions", prim.get("dimensions"), 1)
        make = lambda: Sphere(center, d[0])  # noqa: E731
    elif kind == "cylinder":
        d = _numbers(path, f"{key}.dimensions", prim.get("dimensions"), 2)
        make = lambda: Cylinder(center, d[1], d[0], rotation)  # noqa: E731
    else:
        raise _fail(
            path,
            f"{key}.type",
            kind,
            f"object '{oid}': only box, sphere and cylinder primitives are supported "
            "(no cone; convert meshes to primitives first)",
        )
    try:
        return make()
    except SceneError as e:
        raise _fail(path, f"{key}.{e.field}", e.value, f"object '{oid}': {e}") from None


def read_scene(path: str | Path) -> MoveItScene:
    """The obstacles and allowed collision matrix of a ``moveit_msgs/PlanningScene`` YAML file.
    Bad input raises :class:`SceneError` naming the file, the key and the object."""
    data = _load(path)
    world = data.get("world") or {}
    objects = world.get("collision_objects") or [] if isinstance(world, dict) else None
    if not isinstance(objects, list):
        raise _fail(path, "world.collision_objects", objects, "expected a list")
    obstacles, seen = [], set()
    for i, o in enumerate(objects):
        key = f"world.collision_objects[{i}]"
        if not isinstance(o, dict):
            raise _fail(path, key, o, "expected a collision object mapping")
        oid = str(o.get("id", f"object{i}"))
        if oid in seen:
            raise _fail(path, f"{key}.id", oid, "collision object ids must be unique")
        seen.add(oid)
        for unsupported in ("meshes", "planes"):
            if o.get(unsupported):
                raise _fail(
                    path,
                    f"{key}.{unsupported}",
                    oid,
                    f"object '{oid}': {unsupported} are not supported; only box, sphere and "
                    "cylinder primitives (convert meshes to primitives first)",
                )
        if str(o.get("operation", "add")).lower() in ("1", "remove"):
            continue
        header = o.get("header")
        frame = header.get("frame_id", "") if isinstance(header, dict) else ""
        if frame:
            # No transform tree is read: every pose is taken in the robot's base frame.
            warnings.warn(
                f"{Path(path).name}: {key}.header.frame_id = {frame!r}: object '{oid}' is read "
                "in the robot's base frame (frame transforms are not applied)",
                stacklevel=2,
            )
        r0, p0 = _pose(path, f"{key}.pose", o.get("pose"))
        prims, poses = o.get("primitives") or [], o.get("primitive_poses") or []
        if not isinstance(prims, list) or not isinstance(poses, list) or len(prims) != len(poses):
            raise _fail(
                path,
                f"{key}.primitive_poses",
                oid,
                f"object '{oid}': expected one pose per primitive",
            )
        shapes = []
        for k, (prim, pose) in enumerate(zip(prims, poses, strict=True)):
            r, p = _pose(path, f"{key}.primitive_poses[{k}]", pose)
            shapes.append(
                _primitive(path, f"{key}.primitives[{k}]", oid, prim, r0 @ r, p0 + r0 @ p)
            )
        if shapes:
            obstacles.append(Obstacle(oid, tuple(shapes)))
    acm = data.get("allowed_collision_matrix")
    allowed, defaults = _matrix(path, acm), _defaults(path, acm)
    return MoveItScene(obstacles, allowed, _name(data), tuple(sorted(seen)), defaults)


def _defaults(path, acm) -> dict[str, bool]:
    """The matrix's default entries, ``{name: allowed}``."""
    if not acm:
        return {}
    key = "allowed_collision_matrix.default_entry"
    names, values = acm.get("default_entry_names") or [], acm.get("default_entry_values") or []
    if not isinstance(names, list) or not isinstance(values, list) or len(values) != len(names):
        raise _fail(path, f"{key}_values", values, f"expected {len(names)} booleans")
    for j, v in enumerate(values):
        if not isinstance(v, bool):
            raise _fail(path, f"{key}_values[{j}]", v, "expected true or false")
    return {str(n): v for n, v in zip(names, values, strict=True)}


def _name(data: dict) -> str:
    name = data.get("name", "")
    return name if isinstance(name, str) else str(name)


def _matrix(path, acm) -> dict[tuple[str, str], bool]:
    if not acm:
        return {}
    key = "allowed_collision_matrix"
    if not isinstance(acm, dict):
        raise _fail(path, key, acm, "expected a mapping {entry_names, entry_values}")
    names, rows = acm.get("entry_names") or [], acm.get("entry_values") or []
    if not isinstance(names, list) or not isinstance(rows, list) or len(rows) != len(names):
        raise _fail(path, f"{key}.entry_values", len(rows), f"expected {len(names)} rows")
    out = {}
    for i, row in enumerate(rows):
        values = row.get("enabled") if isinstance(row, dict) else row
        if not isinstance(values, list) or len(values) != len(names):
            raise _fail(path, f"{key}.entry_values[{i}]", row, f"expected {len(names)} booleans")
        for j, v in enumerate(values):
            if not isinstance(v, bool):
                raise _fail(path, f"{key}.entry_values[{i}][{j}]", v, "expected true or false")
            out[(str(names[i]), str(names[j]))] = v
    return out


def read_request(path: str | Path, robot: Robot, ignore: Iterable[str] = ()) -> MoveItRequest:
    """The start and joint goal of a ``moveit_msgs/MotionPlanRequest`` YAML file, mapped onto
    ``robot``'s joints by name. A joint the robot lacks is an error naming the file and the
    joint, unless it is in ``ignore`` (e.g. joints the robot model fixes, such as fingers);
    every robot joint must have a start value and a goal constraint."""
    data = _load(path)
    ignore = set(ignore)
    joints = list(robot.joint_names)
    state = (data.get("start_state") or {}).get("joint_state") or {}
    names, values = state.get("name") or [], state.get("position") or []
    key = "start_state.joint_state"
    if not isinstance(names, list) or not isinstance(values, list) or len(names) != len(values):
        raise _fail(path, f"{key}.position", values, "expected one position per name")
    values = _numbers(path, f"{key}.position", values)
    start = _assign(path, f"{key}.name", zip(names, values, strict=True), joints, ignore)
    goals = data.get("goal_constraints") or []
    if not isinstance(goals, list) or len(goals) != 1:
        raise _fail(path, "goal_constraints", goals, "expected exactly one goal constraint set")
    constraints = goals[0].get("joint_constraints") if isinstance(goals[0], dict) else None
    if not isinstance(constraints, list) or not constraints:
        raise _fail(path, "goal_constraints[0].joint_constraints", constraints, "expected a list")
    pairs = []
    for k, c in enumerate(constraints):
        ck = f"goal_constraints[0].joint_constraints[{k}]"
        if not isinstance(c, dict):
            raise _fail(path, ck, c, "expected {joint_name, position}")
        pairs.append(
            (c.get("joint_name"), _numbers(path, f"{ck}.position", [c.get("position")])[0])
        )
    goal = _assign(path, "goal_constraints[0].joint_constraints.joint_name", pairs, joints, ignore)
    group = data.get("group_name", "")
    return MoveItRequest(start, goal, group if isinstance(group, str) else str(group))


def _assign(path, key: str, pairs, joints: list[str], ignore: set[str]) -> np.ndarray:
    q = np.full(len(joints), np.nan)
    for name, v in pairs:
        if name in ignore:
            continue
        if name not in joints:
            raise _fail(path, key, name, f"no such joint in the robot; known: {joints}")
        q[joints.index(name)] = v
    missing = [j for j, v in zip(joints, q, strict=True) if np.isnan(v)]
    if missing:
        raise _fail(path, key, missing, "no value for these robot joints")
    return q


def _pose_yaml(rotation, center) -> dict:
    return {
        "position": [float(v) for v in center],
        "orientation": _quaternion(rotation),
    }


def _primitives(shape) -> list[tuple[dict, dict]]:
    if isinstance(shape, Box):
        return [({"type": "box", "dimensions": [float(v) for v in shape.size]},
                 _pose_yaml(shape.rotation, shape.center))]  # fmt: skip
    if isinstance(shape, Sphere):
        return [({"type": "sphere", "dimensions": [shape.radius]},
                 _pose_yaml(np.eye(3), shape.center))]  # fmt: skip
    if isinstance(shape, Cylinder):
        return [({"type": "cylinder", "dimensions": [shape.length, shape.radius]},
                 _pose_yaml(shape.rotation, shape.center))]  # fmt: skip
    if isinstance(shape, Capsule):
        axis = shape.b - shape.a
        length = float(np.linalg.norm(axis))
        out = [_primitives(Sphere(shape.a, shape.radius))[0]]
        out.append(_primitives(Sphere(shape.b, shape.radius))[0])
        if length > 0:
            z = axis / length
            helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
            x = np.cross(helper, z)
            x /= np.linalg.norm(x)
            r = np.column_stack([x, np.cross(z, x), z])
            mid = 0.5 * (shape.a + shape.b)
            out.insert(0, _primitives(Cylinder(mid, shape.radius, length, r))[0])
        return out
    raise invalid(SceneError, "shape", shape, "expected a Sphere, Box, Capsule or Cylinder")


def _matrix_yaml(allowed, defaults) -> dict:
    """The ``allowed_collision_matrix`` of ``allowed`` (a ``{(a, b): bool}`` matrix, or pairs
    allowed in both orders) and ``defaults`` (``{name: bool}``)."""
    if allowed and not isinstance(allowed, dict):
        allowed = {k: True for a, b in allowed for k in ((a, b), (b, a))}
    allowed = allowed or {}
    out: dict = {}
    if allowed:
        names = sorted({a for a, _ in allowed} | {b for _, b in allowed})
        out["entry_names"] = names
        out["entry_values"] = [[bool(allowed.get((a, b), False)) for b in names] for a in names]
    if defaults:
        out["default_entry_names"] = list(defaults)
        out["default_entry_values"] = [bool(v) for v in defaults.values()]
    return out


def scene_yaml(obstacles: Sequence, allowed=None, name: str = "", defaults=None) -> str:
    """The ``moveit_msgs/PlanningScene`` YAML text of ``obstacles`` (each with a ``name`` and
    ``shapes``, written as an object whose ``id`` is its name), an allowed collision matrix
    (``MoveItScene.allowed``, or name pairs allowed in both orders, such as a ``Scene``'s
    ``allowed_contacts``) and its default entries (``MoveItScene.defaults``)."""
    objects = []
    for o in obstacles:
        pairs = [p for s in o.shapes for p in _primitives(s)]
        objects.append(
            {
                "id": o.name,
                "primitives": [p for p, _ in pairs],
                "primitive_poses": [q for _, q in pairs],
            }
        )
    data: dict = {"name": name, "world": {"collision_objects": objects}}
    matrix = _matrix_yaml(allowed, defaults)
    if matrix:
        data["allowed_collision_matrix"] = matrix
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


def write_scene(path: str | Path, obstacles: Sequence, allowed=None, name="", defaults=None):
    """Writes ``scene_yaml(obstacles, allowed, name, defaults)`` to ``path`` atomically."""
    write_text(Path(path), scene_yaml(obstacles, allowed, name, defaults))


def write_request(path: str | Path, robot: Robot, start, goal, group: str = "") -> None:
    """Writes a ``moveit_msgs/MotionPlanRequest`` YAML file: the start joint state and one
    joint constraint per joint of ``robot`` at ``goal``."""
    names = list(robot.joint_names)
    data = {
        "group_name": group,
        "start_state": {
            "joint_state": {"name": names, "position": [float(v) for v in start]},
        },
        "goal_constraints": [
            {
                "joint_constraints": [
                    {
                        "joint_name": n,
                        "position": float(v),
                        "tolerance_above": 0.0,
                        "tolerance_below": 0.0,
                        "weight": 1.0,
                    }  # fmt: skip
                    for n, v in zip(names, goal, strict=True)
                ]
            }
        ],
    }
    write_text(Path(path), yaml.safe_dump(data, sort_keys=False, default_flow_style=None))
