"""What the viewer page shows, as one JSON-ready dict: the robot's geometry in its link frames,
the objects, and per plan the link poses sampled along its timed trajectory with the danger and
the clearance at each sample. The page's script only applies these poses: every number is
computed here, by the library.

Lengths are rounded to 0.1 mm and quaternions to 1e-5 (ours: far below what a screen shows),
which keeps a PUMA hand-over page under 1 MB besides three.js.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..scene import Scene
from ..shapes import Box, Capsule, Sphere
from ..trajectory import Trajectory
from .meshes import column_major

#: Decimals kept for lengths [m] (ours: 0.1 mm) and for unit quaternions (ours).
LENGTH_DIGITS, QUATERNION_DIGITS = 4, 5
#: Samples per second of trajectory the page gets (ours: smooth to the eye at any speed).
SAMPLE_RATE = 25.0
#: Most samples per plan (ours: bounds the page's size for long, slow trajectories).
MAX_SAMPLES = 400
#: Most balls of one hierarchy level embedded (ours); a level past it is left out, with a note.
MAX_LEVEL_BALLS = 50_000


@dataclass(frozen=True)
class ViewPlan:
    """A plan to show: ``path`` (N, dof) [rad], its ``name`` and ``status``, and ``excluded``,
    the (person index, region) pairs that are not obstacles along it (an interactive segment's
    target region; the clearance is measured without them and they are drawn apart)."""

    name: str
    path: np.ndarray
    status: str = "solved"
    excluded: Sequence[tuple[int, str]] = field(default_factory=tuple)


def _error(field_name: str, value, reason: str) -> InputError:
    err = InputError(f"{field_name} = {value!r}: {reason}")
    err.field, err.value = field_name, repr(value)
    return err


def _round(values, digits: int = LENGTH_DIGITS) -> list:
    """A nested list of rounded floats; a non-finite value becomes None (strict JSON)."""
    a = np.round(np.asarray(values, dtype=float), digits) + 0.0
    out = a.tolist()
    if np.isfinite(a).all():
        return out
    return _finite(out)


def _finite(value):
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value if math.isfinite(value) else None


def _shape(s) -> dict:
    if isinstance(s, Sphere):
        return {"type": "sphere", "c": _round(s.center), "r": _round(s.radius)}
    if isinstance(s, Capsule):
        return {"type": "capsule", "a": _round(s.a), "b": _round(s.b), "r": _round(s.radius)}
    if isinstance(s, Box):
        return {
            "type": "box",
            "c": _round(s.center),
            "size": _round(s.size),
            "rot": _round(s.rotation.ravel(), 6),
        }
    raise _error("shape", type(s).__name__, "expected a Sphere, Capsule or Box")


def objects(scene: Scene) -> list[dict]:
    """The obstacles and every person's body regions with their primitives, labelled as the
    engine labels their balls ("table", "person/right_hand")."""
    out = [
        {"name": o.name, "kind": "obstacle", "shapes": [_shape(s) for s in o.shapes]}
        for o in scene.obstacles
    ]
    for h in scene.humans:
        for region, prims in h.regions.items():
            out.append(
                {
                    "name": f"{h.name}/{region}",
                    "kind": "person",
                    "shapes": [_shape(s) for s in prims],
                }
            )
    return out


def _robot_balls(scene: Scene, level: int, frames: np.ndarray) -> list:
    """Balls of the robot at ``level`` in their link frames: rows [frame, x, y, z, r]."""
    q = np.asarray(scene.robot.q_home, dtype=float)
    balls, links = scene.core.link_spheres(q, level)
    rows = []
    for b, link in zip(np.asarray(balls), links, strict=True):
        world_from_link = frames[link + 1]
        local = np.linalg.solve(world_from_link, [*b[:3], 1.0])[:3]
        rows.append([link + 1, *_round(local), _round(b[3])])
    return rows


def _object_balls(scene: Scene, level: int, names: list[str]) -> list:
    """Balls of the objects at ``level``: rows [object index, x, y, z, r]."""
    balls, labels = scene.core.object_spheres(level)
    index = {n: i for i, n in enumerate(names)}
    return [
        [index.get(lab, -1), *_round(b[:3]), _round(b[3])]
        for b, lab in zip(np.asarray(balls), labels, strict=True)
    ]


def link_capsules(robot_balls_finest: list, robot_balls_root: list) -> list:
    """Per link, the capsule the engine bounds it with before descending (``LinkCapsule``,
    link_capsule.rs): the axis joins the leaf centres farthest apart (from the root centre,
    then from that), clipped to the leaves' extent along it; the radius reaches every leaf;
    the root ball where that is not thinner. Rows [frame, ax, ay, az, bx, by, bz, r]."""
    out = []
    for root in robot_balls_root:
        frame, rc, rr = root[0], np.array(root[1:4]), root[4]
        leaves = np.array([b[1:5] for b in robot_balls_finest if b[0] == frame]).reshape(-1, 4)
        if len(leaves) == 0:
            continue
        c = leaves[:, :3]
        a = c[np.argmax(np.linalg.norm(c - rc, axis=1))]
        b = c[np.argmax(np.linalg.norm(c - a, axis=1))]
        length = float(np.linalg.norm(b - a))
        axis = (b - a) / length if length > 0 else np.zeros(3)
        t = (c - a) @ axis
        a, b = a + t.min() * axis, a + t.max() * axis
        radius = float(
            max(_segment_distance(p, a, b) + r for p, r in zip(c, leaves[:, 3], strict=True))
        )
        if radius >= rr:
            a, b, radius = rc, rc, rr
        out.append([frame, *_round(a), *_round(b), _round(radius)])
    return out


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0 else min(max(float((p - a) @ ab) / denom, 0.0), 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def quaternions(rotations: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w), three.js's order, of rotation matrices (..., 3, 3)."""
    from scipy.spatial.transform import Rotation

    shape = rotations.shape[:-2]
    quat = Rotation.from_matrix(rotations.reshape(-1, 3, 3)).as_quat()
    return quat.reshape(*shape, 4)


def _times(duration: float) -> np.ndarray:
    n = int(min(MAX_SAMPLES, max(2, math.ceil(duration * SAMPLE_RATE) + 1)))
    return np.linspace(0.0, duration, n)


def timed(path: np.ndarray, robot, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (M,) [s] and configurations (M, dof) [rad] sampled along ``path`` timed at speed
    factor ``speed`` (eq. 14); a path that does not move is one sample at t = 0."""
    path = np.asarray(path, dtype=float)
    if len(path) < 2 or np.allclose(path, path[0]):
        return np.zeros(1), path[:1]
    traj = Trajectory.from_path(path, robot, speed=speed)
    # Rounded as the page stores them (1 ms), so that each pose is the one at its time.
    t = np.minimum(np.round(_times(traj.duration), 3), traj.duration)
    return t, traj.evaluate(t)[0]


def _poses(robot, q: np.ndarray) -> list:
    """Per sample, the moving frames 1..dof as [x, y, z, qx, qy, qz, qw] one after another."""
    fk = np.asarray(robot.forward_kinematics(q)).reshape(len(q), -1, 4, 4)[:, 1 : robot.dof + 1]
    pos = np.round(fk[:, :, :3, 3], LENGTH_DIGITS)
    quat = np.round(quaternions(fk[:, :, :3, :3]), QUATERNION_DIGITS)
    return (np.concatenate([pos, quat], axis=2).reshape(len(q), -1) + 0.0).tolist()


def plan_entry(scene: Scene, plan: ViewPlan, planner, speed: float) -> dict:
    """One plan's samples: times, link poses, danger (the planner's criterion) and clearance
    [m] (the robot-environment distance without the plan's excluded regions, the support
    plane included when the scene has one)."""
    robot = scene.robot
    path = np.asarray(plan.path, dtype=float)
    if path.ndim != 2 or path.shape[1] != robot.dof or len(path) == 0:
        raise _error(f"plans[{plan.name!r}].path", path.shape, f"expected (N, {robot.dof})")
    t, q = timed(path, robot, speed)
    excluded = [(int(i), str(r)) for i, r in plan.excluded]
    clearance = np.asarray(scene.core.distance(q, excluded).distance, dtype=float)
    if scene.floor is not None:
        floor = [max(scene.core.floor_distance(row.tolist())[0], 0.0) for row in q]
        clearance = np.minimum(clearance, floor)
    danger = planner.evaluate(scene, q, {"configuration": path[-1].tolist()})["danger"]
    names = [h.name for h in scene.humans]
    return {
        "name": plan.name,
        "status": plan.status,
        "speed": float(speed),
        "duration": float(t[-1]),
        "t": t.tolist(),
        "poses": _poses(robot, q),
        "danger": _round(danger, 5),
        "clearance": _round(clearance),
        "excluded": [f"{names[i]}/{r}" for i, r in excluded if 0 <= i < len(names)],
    }


def document(
    scene: Scene,
    plans: Sequence[ViewPlan],
    *,
    planner,
    speed: float,
    level: int | None = None,
    title: str = "",
    meshes=None,
    goals: Sequence[Sequence[float]] = (),
) -> dict:
    """The whole page's data (see the module's docstring); ``meshes`` is a
    :class:`~safeplan.viewer.meshes.Meshes` or None."""
    core = scene.core
    top = core.max_level
    if level is None:
        level = top
    if isinstance(level, bool) or not isinstance(level, int | np.integer) or not 0 <= level <= top:
        raise _error("level", level, f"must be an integer in 0..={top}")
    frames = np.asarray(scene.robot.forward_kinematics(np.asarray(scene.robot.q_home, float)))
    objs = objects(scene)
    names = [o["name"] for o in objs]
    robot_levels, object_levels, notes = [], [], []
    for lv in range(top + 1):
        robot_levels.append(_robot_balls(scene, lv, frames))
        balls = _object_balls(scene, lv, names)
        if len(balls) > MAX_LEVEL_BALLS:
            notes.append(f"object balls of level {lv} left out ({len(balls)} > {MAX_LEVEL_BALLS})")
            balls = []
        object_levels.append(balls)
    doc = {
        "title": title or repr(scene),
        "robot": {
            "name": scene.robot.name,
            "links": list(scene.robot.link_names),
            "joints": list(scene.robot.joint_names),
            "base": column_major(frames[0]),
        },
        "level": int(level),
        "robotBalls": robot_levels,
        "capsules": link_capsules(robot_levels[top], robot_levels[0]),
        "objects": objs,
        "objectBalls": object_levels,
        "goals": [_round(g) for g in goals],
        "meshes": [],
        "meshData": {},
        "notes": notes,
        "plans": [plan_entry(scene, p, planner, speed) for p in plans],
    }
    if meshes is not None:
        doc["meshes"] = [
            {
                "link": m.link,
                "frame": m.frame,
                "matrix": column_major(m.matrix),
                "key": m.key,
                "format": m.format,
            }
            for m in meshes.meshes
        ]
        doc["meshData"] = meshes.data
        doc["notes"] += meshes.notes
    return doc
