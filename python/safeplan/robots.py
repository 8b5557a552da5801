"""Robot models: the built-in arms, and builders from DH tables and URDF.

Built-in models (each documents where its numbers come from, in the engine's
``robot/builtin.rs``):

- ``planar3()``: the paper's 3-link planar arm (Sec. 5); geometry and masses are ours.
- ``puma560()``: Corke/Armstrong PUMA560 of the Robotics Toolbox, as the paper used (Sec. 5).
- ``crs_a465()``: the CRS A460/A465 of the experiments (Sec. 6); mass properties estimated.
- ``panda()``: the Franka Emika Panda from the URDF that ``example-robot-data`` ships.
"""

from __future__ import annotations

import math
import site
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core
from ._core import Robot
from .errors import InputError, ModelError, invalid

__all__ = [
    "RobotOptions",
    "builtin",
    "crs_a465",
    "from_dh",
    "from_urdf",
    "panda",
    "panda_urdf_path",
    "planar3",
    "puma560",
]

#: Names accepted by :func:`builtin` (and by scene files).
BUILTIN_NAMES = ("planar3", "puma560", "crs_a465", "panda")


@dataclass(frozen=True)
class RobotOptions:
    """Model options that are not per link.

    inertia_measure: "sagittal" (eq. 1) or "max_eigenvalue" (Sec. 2.1).
    sagittal_frame / sagittal_axis: the sagittal-plane normal v is ``sagittal_axis`` in frame
    ``sagittal_frame`` (0 = base, i = link i), so it turns with the arm.
    gross_joints: leading joints that move the end effector grossly (Sec. 3).
    tool: 4x4 ``last_link_from_tool`` transform, or None for identity.
    home: home configuration, or None for zeros.
    allow_massless: accept links with zero mass (never implied).
    allow_lumped_inertia: accept link inertias that break the triangle inequality (published
    tables that lump motor inertia into links, such as Corke's PUMA560).
    """

    inertia_measure: str = "max_eigenvalue"
    sagittal_frame: int = 1
    sagittal_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    gross_joints: int = 3
    tool: list[float] | None = None
    home: list[float] | None = None
    allow_massless: bool = False
    allow_lumped_inertia: bool = False
    extra: dict = field(default_factory=dict)


def builtin(name: str) -> Robot:
    """A built-in model by name: one of :data:`BUILTIN_NAMES`."""
    if name == "panda":
        return panda()
    if name not in BUILTIN_NAMES:
        raise invalid(
            ModelError, "robot", name, f"unknown built-in robot; expected one of {BUILTIN_NAMES}"
        )
    return Robot._builtin(name)


def planar3() -> Robot:
    """The paper's 3-link planar arm (Sec. 5), in the base x-y plane; dimensions are ours."""
    return Robot._builtin("planar3")


def puma560() -> Robot:
    """The PUMA560 with Corke's Robotics Toolbox parameters (total 23.45 kg), as in Sec. 5."""
    return Robot._builtin("puma560")


def crs_a465() -> Robot:
    """The CRS A460/A465 of the experiments (Sec. 6); q = 0 is the upright home pose."""
    return Robot._builtin("crs_a465")


_DH_FIELDS = ("a", "alpha", "d")


def _tool_list(tool) -> list[float] | None:
    if tool is None:
        return None
    t = np.asarray(tool, dtype=float)
    if t.shape != (4, 4):
        raise invalid(ModelError, "tool", t.shape, "expected a 4x4 homogeneous transform")
    return [float(v) for v in t.ravel()]


def _options(options: RobotOptions | None, **overrides) -> RobotOptions:
    options = options or RobotOptions()
    if overrides:
        options = RobotOptions(**{**options.__dict__, **overrides})
    tool = _tool_list(options.tool) if options.tool is not None else None
    return RobotOptions(**{**options.__dict__, "tool": tool})


def _row(i: int, row: dict) -> dict:
    if not isinstance(row, dict):
        raise invalid(ModelError, f"rows[{i}]", row, "each DH row must be a mapping")
    for key in _DH_FIELDS:
        if key not in row:
            raise invalid(ModelError, f"rows[{i}].{key}", None, "missing DH field")
    known = {
        *_DH_FIELDS,
        "theta",
        "offset",
        "prismatic",
        "mass",
        "com",
        "inertia",
        "qlim",
        "max_velocity",
        "max_acceleration",
        "max_jerk",
    }
    unknown = set(row) - known
    if unknown:
        raise invalid(
            ModelError, f"rows[{i}]", sorted(unknown), f"unknown keys; known: {sorted(known)}"
        )
    if "mass" not in row:
        raise invalid(ModelError, f"rows[{i}].mass", None, "missing: every link needs a mass [kg]")
    inertia = np.asarray(row.get("inertia", np.zeros((3, 3))), dtype=float)
    if inertia.shape == (3,):
        inertia = np.diag(inertia)
    elif inertia.shape == (6,):  # Ixx Iyy Izz Ixy Iyz Ixz, as in the Robotics Toolbox
        xx, yy, zz, xy, yz, xz = inertia
        inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    if inertia.shape != (3, 3):
        raise invalid(
            ModelError, f"rows[{i}].inertia", inertia.tolist(), "expected 3, 6 or 3x3 values"
        )
    lower, upper = row.get("qlim", (-math.pi, math.pi))
    return {
        "a": float(row["a"]),
        "alpha": float(row["alpha"]),
        "d": float(row["d"]),
        "theta": float(row.get("theta", row.get("offset", 0.0))),
        "prismatic": bool(row.get("prismatic", False)),
        "mass": float(row["mass"]),
        "com": [float(v) for v in row.get("com", (0.0, 0.0, 0.0))],
        "inertia": [float(v) for v in inertia.ravel()],
        "limits": [
            float(lower),
            float(upper),
            float(row.get("max_velocity", 1.0)),
            float(row.get("max_acceleration", 5.0)),
            float(row.get("max_jerk", 50.0)),
        ],
    }


class _Row:
    def __init__(self, values: dict):
        self.__dict__.update(values)


def from_dh(
    rows: list[dict],
    *,
    convention: str = "standard",
    name: str = "dh_robot",
    options: RobotOptions | None = None,
    **option_overrides,
) -> Robot:
    """A robot from a DH table.

    Each row is a mapping with ``a`` [m], ``alpha`` [rad], ``d`` [m], optional ``theta`` (or
    ``offset``) [rad], ``prismatic`` (bool), ``mass`` [kg], ``com`` (3,) [m] in the link frame,
    ``inertia`` about the CoM [kg m^2] as 3 (diagonal), 6 (Ixx Iyy Izz Ixy Iyz Ixz) or 3x3
    values, ``qlim`` (lower, upper), ``max_velocity``, ``max_acceleration``, ``max_jerk``.
    Velocity, acceleration and jerk limits default to 1.0, 5.0 and 50.0 (ours).
    """
    if not rows:
        raise invalid(ModelError, "rows", rows, "a DH table needs at least one row")
    parsed = [_Row(_row(i, r)) for i, r in enumerate(rows)]
    return Robot._from_dh(name, convention, parsed, _options(options, **option_overrides))


def _read_utf8(path: Path, field: str = "urdf") -> str:
    """A URDF (or SRDF) file's text; a byte that is not UTF-8 is a ModelError naming its line."""
    try:
        data = path.read_bytes()
    except OSError as err:
        raise invalid(ModelError, field, str(path), f"cannot be read ({err.strerror})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        reason = f"line {line}: not UTF-8 ({err.reason})"
        raise invalid(ModelError, field, str(path), reason) from None


def from_urdf(
    source: str | Path,
    base: str,
    tip: str,
    *,
    options: RobotOptions | None = None,
    max_acceleration: float = 5.0,
    max_jerk: float = 50.0,
    max_velocity: float = 1.0,
    srdf: str | Path | None = None,
    allowed_pairs: Iterable[tuple[str, str]] = (),
    **option_overrides,
) -> Robot:
    """A robot from a URDF file (or URDF text): the chain from link ``base`` to link ``tip``.

    Fixed joints are merged into their parent link with mass properties combined; the base
    and links fixed to it are static and left out. A moving link without ``<inertial>`` is an
    error unless ``allow_massless=True``. URDF has no acceleration or jerk limits: those given
    here (ours: 5 rad/s^2, 50 rad/s^3) apply to every joint; ``max_velocity`` only where the
    URDF gives none.

    srdf: an SRDF file (or SRDF text) whose ``<disable_collisions link1 link2>`` pairs may
    touch (self-collision is not checked between them); a name of a link merged into a
    moving link stands for it, pairs with the static base are dropped, a name that is no
    link of the URDF is refused. Without it the pairs come from the model alone (adjacent,
    in contact at home or in nearly every sample: ``RobotGeometry::self_pairs``).
    allowed_pairs: more (link1, link2) URDF link names allowed to touch, read as an SRDF's
    pairs are (e.g. a MoveIt allowed collision matrix's, ``MoveItScene.link_pairs``); a name
    that is no link of the URDF is a ModelError on field ``allowed_pairs``.
    """
    text = _xml_text(source, "urdf")
    srdf_text = None if srdf is None else _xml_text(srdf, "srdf")
    return Robot._from_urdf(
        text,
        base,
        tip,
        _options(options, **option_overrides),
        max_acceleration,
        max_jerk,
        max_velocity,
        srdf_text,
        [(str(a), str(b)) for a, b in allowed_pairs],
    )


def _xml_text(source: str | Path, field: str) -> str:
    """``source`` itself when it is XML text (starts with '<'), else the file it names."""
    text = str(source)
    if text.lstrip().startswith("<"):
        return text
    path = Path(text)
    try:
        is_file = path.is_file()
    except (OSError, ValueError):  # a name too long, or with a NUL: no file of ours
        is_file = False
    if not is_file:
        raise invalid(ModelError, field, text[:200], "no such file, and not XML text (no '<')")
    return _read_utf8(path, field)


def panda_urdf_path() -> Path:
    """Path of the Franka Panda URDF shipped by the ``example-robot-data`` package."""
    rel = Path("cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf")
    roots = [*site.getsitepackages(), site.getusersitepackages(), *sys.path]
    for root in roots:
        candidate = Path(root) / rel
        if candidate.is_file():
            return candidate
    reason = "needs the 'example-robot-data' package: pip install 'safeplan[panda]'"
    raise invalid(ModelError, "robot", "panda", reason)


#: Franka Emika's documented acceleration [rad/s^2] and jerk [rad/s^3] limits of the Panda
#: (Franka Control Interface documentation, "Limits for Panda"); URDF carries neither.
PANDA_MAX_ACCELERATION = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)
PANDA_MAX_JERK = (7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0)


def panda() -> Robot:
    """The Franka Emika Panda, from ``panda_link0`` to ``panda_hand_tcp``.

    Inertials are the URDF's (example-robot-data). The fingers sit behind prismatic joints
    off the chain and are left out (0.03 kg). The arm is redundant with no single sagittal
    plane, so the inertia measure is the largest eigenvalue of I_b (Sec. 2.1); the first 4
    joints are the gross-motion joints (ours).
    """
    robot = from_urdf(
        panda_urdf_path(),
        "panda_link0",
        "panda_hand_tcp",
        inertia_measure="max_eigenvalue",
        gross_joints=4,
        home=[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
        allow_massless=True,
    )
    lim = robot.limits
    return robot.with_limits(
        lim["lower"],
        lim["upper"],
        lim["max_velocity"],
        list(PANDA_MAX_ACCELERATION),
        list(PANDA_MAX_JERK),
    )


# ----- dynamics: methods of Robot (engine: crates/safeplan/src/dynamics/) --------------------


def _mass_matrix(self: Robot, q) -> np.ndarray:
    """M(q), the joint-space inertia by the composite-rigid-body algorithm: (dof, dof) for one
    configuration, (N, dof, dof) for a batch. Entries are [kg m^2] between revolute joints
    ([kg m], [kg] with prismatic ones), so that 0.5 qd^T M qd is the kinetic energy [J]. A robot
    whose links carry no mass is a ModelError."""
    return _core.mass_matrix(self, q)


def _link_list(link, n: int | None) -> list[int]:
    """``link`` as 1 or N non-negative ints (an int, or an (N,) integer array)."""
    arr = np.asarray(link)
    if arr.dtype.kind not in "iu" or arr.ndim > 1:
        raise invalid(InputError, "link", link, "expected an int or an (N,) array of ints")
    values = [int(v) for v in np.atleast_1d(arr)]
    bad = [v for v in values if v < 0]
    if bad:
        raise invalid(InputError, "link", bad[0], "frame indices are 0 (base) .. dof + 1 (tool)")
    if arr.ndim == 1 and n is not None and len(values) != n:
        raise invalid(InputError, "link", len(values), f"expected one link per configuration ({n})")
    return values


def _effective_mass(self: Robot, q, link, point, direction):
    """The effective (reflected) mass m_u = 1 / (u^T J_v M^-1 J_v^T u) [kg] at ``point`` [m]
    of frame ``link`` (0 = base, i = link i, dof + 1 = tool) along ``direction`` (base axes,
    normalised), solved with a Cholesky factor of M(q).

    q is (dof,) -> () or (N, dof) -> (N,); ``link`` an int or (N,) ints; ``point`` and
    ``direction`` (3,) or (N, 3). inf where no joint moves the point along u (the base).
    A singular M(q) (a joint that moves no inertia) is a ModelError naming the joint.
    """
    n = None if np.ndim(q) == 1 else int(np.shape(q)[0])
    links = _link_list(link, n)
    return _core.effective_mass(self, q, links, point, direction)


Robot.mass_matrix = _mass_matrix  # type: ignore[attr-defined]
Robot.effective_mass = _effective_mass  # type: ignore[attr-defined]
