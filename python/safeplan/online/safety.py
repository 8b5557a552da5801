"""The safety control module (Fig. 1): evaluated at every control step.

Per step (:meth:`SafetyModule.assess`, one engine call, ``_core.SafetyStepper.step``): the
distance between the robot's link balls and the moving person (``separation.person_distance``
is the numpy reference; the target region of an interactive segment left out, as the planner
leaves it out, Sec. 2.1.3), the product danger criterion DC = f_I(I_s) f_CM(D_CM) (eqs. 5-8,
the engine's ``cost::danger``, with the scene's D_min, D_max and the robot's I_max; the
product form is used online whatever the planner's criterion, since its scale [0, 1 = unsafe]
is the one a threshold can read), the ISO/TS 15066 protective distance S_p (v_r there is the
fastest ball's speed, or with ``directed_robot_speed`` the nearest ball's speed toward the
person, from the engine), and the ISO margin v_max - v of the nearest body region
(ISO/TS 15066 Annex A.3.2; ours: v is the fastest ball's speed in any direction).

m_R of the margin (``SafetySettings.robot_mass``): "effective" (the default, as
``iso.margins``) is the engine's effective mass at the nearest ball's centre along the
direction to the person's nearest point (``dynamics::effective_mass``); where it is not
defined (a robot without inertials, an M(q) that does not factor, no body region counted)
the standard's M/2 + m_L (A.3.2) stands for it, and a robot with no mass at all has no margin
(NaN). "iso" uses M/2 + m_L throughout. The skull and face follow ``iso.ALLOW_HEAD_CONTACT``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import iso
from .._core import SafetyStepper
from ..errors import InputError, invalid
from ..planner import _max_inertia
from .separation import SeparationSettings, protective_distance

__all__ = ["PFL_MODES", "Assessment", "SafetyModule", "SafetySettings"]

#: Where the full loop limits power and force inside S_p instead of stopping (``pfl``).
PFL_MODES = ("interactive", "always", "off")


@dataclass(frozen=True)
class SafetySettings:
    """Thresholds of the safety module (all ours)."""

    #: Width of the zone outside S_p where the speed is scaled down linearly [m], to
    #: ``zone_floor`` at S_p (the stop at S_p is the guard; the zone only smooths).
    warning_width: float = 0.1
    zone_floor: float = 0.2
    #: Danger below which the speed is not scaled (product criterion, eq. 8).
    danger_low: float = 0.5
    #: Danger at which a protective stop is made (eq. 8: 1 is unsafe).
    danger_high: float = 1.0
    #: Clear again: S_p + this [m], held for ``clear_time`` [s], before resuming.
    hysteresis: float = 0.05
    clear_time: float = 0.3
    #: A person slower than this keeps still [m/s]: outside S_p, resuming is then allowed
    #: without the hysteresis (a path planned close to a person would deadlock otherwise).
    still_speed: float = 0.2
    #: Stopped and still threatened this long [s] -> deviate to a lower-danger configuration.
    deviate_after: float = 0.3
    #: Link-ball level of the engine's sphere trees (coarser levels enclose finer ones).
    level: int = 2
    #: m_R of the ISO margin: "effective" or "iso" (module docstring; ``iso.ROBOT_MASS_MODES``).
    robot_mass: str = "effective"
    #: Effective payload m_L [kg] added to the standard's M/2 (A.3.2) where that is used.
    payload: float = 0.0
    #: The skull and face held to their quasi-static force (``iso.ALLOW_HEAD_CONTACT``).
    allow_head_contact: bool = iso.ALLOW_HEAD_CONTACT
    #: Power and force limiting inside S_p in the full loop (``executive``'s module docstring):
    #: "interactive" (the default: in interactive segments only), "always", or "off" (pure
    #: speed and separation monitoring, as the ``separation`` executive always is). Ours.
    pfl: str = "interactive"
    separation: SeparationSettings = field(default_factory=SeparationSettings)


@dataclass
class Assessment:
    """One step's view: distance [m], danger, S_p [m], ISO margin [m/s], robot and person
    speeds [m/s], the nearest region, the speed factor the zone allows, and the nearest
    region's permissible transient-contact speed v_max [m/s] (A.3.2; inf: none named)."""

    distance: float
    danger: float
    protective: float
    iso_margin: float
    robot_speed: float
    human_speed: float
    region: str
    zone_speed: float
    danger_speed: float
    v_max: float = math.inf


class SafetyModule:
    """Per-step safety checks for ``scene`` (a ``Scene``; its people are not used: the moving
    person comes in each step), with the scene file's D_min and D_max."""

    def __init__(self, scene, cost, settings: SafetySettings | None = None):
        self.settings = settings or SafetySettings()
        self.robot = scene.robot
        self.static = scene.with_humans([])
        self.level = min(self.settings.level, self.static.core.max_level)
        self.d_min, self.d_max = cost.min_distance, cost.max_distance
        self.i_max = cost.max_inertia or _max_inertia(scene.robot)
        s = self.settings
        if s.pfl not in PFL_MODES:
            raise invalid(InputError, "pfl", s.pfl, f"expected one of {list(PFL_MODES)}")
        if s.robot_mass not in iso.ROBOT_MASS_MODES:
            raise invalid(InputError, "robot_mass", s.robot_mass,
                          f"expected one of {list(iso.ROBOT_MASS_MODES)}")  # fmt: skip
        mass = scene.robot.total_mass
        self._fallback_mass = iso.iso_robot_mass(mass, s.payload) if mass > 0 else float("nan")
        self._contact = _contact_constants(scene, s.allow_head_contact)
        self.stepper = SafetyStepper(self.static.core, self.level)
        self.stepper.set_danger(self.d_min, self.d_max, self.i_max)

    def balls(self, q) -> np.ndarray:
        return self.static.core.link_spheres(q, self.level)[0]

    def danger(self, q, human_com) -> float:
        """Product criterion DC (eq. 8) at q for a person whose CoM is ``human_com`` (the
        engine's, as each step's)."""
        c = human_com
        return self.stepper.danger_at(list(map(float, q)), [float(c[0]), float(c[1]), float(c[2])])

    def v_max(self, region: str, robot_mass: float | None) -> float:
        """The permissible speed of a transient contact of ``region`` [m/s] (A.3.2) against
        m_R = ``robot_mass`` [kg] (None: not defined, the fallback of the module docstring);
        inf for a region the body model does not name."""
        constants = self._contact.get(region)
        if constants is None:
            return float("inf")
        if robot_mass is None or self.settings.robot_mass == "iso":
            robot_mass = self._fallback_mass
        force, human_mass, stiffness = constants
        mu = 1.0 / (1.0 / human_mass + 1.0 / robot_mass)  # robot_mass = inf: mu = m_H
        return force / math.sqrt(mu * stiffness)

    def clearance(self, q) -> float:
        """Distance to the static obstacles [m] (inf without any)."""
        return float(self.static.distance(q).distance) if self.static.obstacles else float("inf")

    def set_motion(self, prims) -> None:
        """Hands the person's frames (``BodyPrimitives``, one per control step) to the engine
        once; each step then reads frame i. The person's speed per frame [m/s]: the fastest
        capsule end between frames (0 for the first)."""
        self.prims = prims
        self.stepper.set_motion(prims.capsules, prims.boxes, prims.com)
        self.regions = prims.capsule_regions + prims.box_regions
        self._counted = None
        ends = prims.capsules[:, :, :6].reshape(len(prims.com), -1, 3)
        moved = (
            np.linalg.norm(np.diff(ends, axis=0), axis=-1).max(axis=1)
            if len(ends) > 1
            else np.zeros(0)
        )
        self.human_speeds = np.concatenate([[0.0], moved])

    def count(self, masks) -> None:
        """Which primitives count: (capsule flags, box flags), or None for all of them."""
        if masks is None:
            masks = (
                np.ones(len(self.prims.capsule_regions), bool),
                np.ones(len(self.prims.box_regions), bool),
            )
            self._all = getattr(self, "_all", masks)
            masks = self._all
        key = id(masks)
        if key != self._counted:
            self.stepper.set_counted(list(map(bool, masks[0])), list(map(bool, masks[1])))
            self._counted = key

    def assess(self, q, i: int, dt: float, stop_time: float, stop_fraction: float) -> Assessment:
        """The measures of step ``i`` (frame i of ``set_motion``) at ``q``: one engine call."""
        s = self.settings
        d, _, p, v_r, v_approach, _, _, danger, m_r = self.stepper.step(q.tolist(), i, dt)
        v_h = float(self.human_speeds[i]) / dt
        # ISO/TS 15066's v_r is the robot's speed toward the person; by default the fastest
        # ball's speed in any direction stands for it (conservative, see SeparationSettings)
        v_dir = max(v_approach, 0.0) if s.separation.directed_robot_speed else v_r
        s_p = protective_distance(
            s.separation, v_dir, stop_time, v_dir * stop_time * stop_fraction, v_h
        )
        region = self.regions[p] if p >= 0 else ""
        zone = min(max((d - s_p) / s.warning_width, s.zone_floor), 1.0)
        dz = min(max(1 - (danger - s.danger_low) / (s.danger_high - s.danger_low), 0.0), 1.0)
        v_max = self.v_max(region, m_r) if region else float("inf")
        return Assessment(d, danger, s_p, v_max - v_r, v_r, v_h, region, zone, dz, v_max)


def _contact_constants(scene, allow_head_contact: bool) -> dict:
    """Per body region of the scene's person: (F_T [N], m_H [kg], k [N/m]) of A.3.2, so that a
    step's v_max is three multiplications and a square root."""
    body = iso.load_body_model()
    out = {}
    for name in list(scene.humans[0].regions) if scene.humans else []:
        try:
            region = body.region(name)
        except InputError:  # a region the body model does not name: no limit
            continue
        force = iso.transient_force(region, allow_head_contact)
        out[name] = (force, region.mass, region.stiffness)
    return out
