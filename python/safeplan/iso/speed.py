"""The permissible relative speed of a transient contact, ISO/TS 15066 Annex A.3.2 and A.3.3:
the robot's kinetic energy in the two-body model, 0.5 mu v^2, may not exceed the energy the
body region stores at the force limit, F_T^2 / (2 k), so

    v_max = F_T / sqrt(mu k),  mu = (1/m_H + 1/m_R)^-1,  F_T = transient_factor * F,

with k in [N/m]. m_R is the robot's effective mass: the standard's estimate M/2 + m_L
(``iso_robot_mass``), or the reflected mass at the contact point along the direction of
contact (``Robot.effective_mass``), which ``safeplan.iso.margins`` uses by default.

The skull and face: ISO/TS 15066 allows them no transient contact (v_max = 0). One rule holds
for every default in safeplan (``ALLOW_HEAD_CONTACT``, ours): they are held to their
quasi-static force F instead, here, in ``margins``, in the ISO timing and in the online safety
module, so that the margin a path is timed to is the margin it is measured and monitored with
(with v_max = 0 no path that moves toward the head at all could be timed). Pass
``allow_head_contact=False`` for the standard's literal reading.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, invalid
from .body_model import IsoRegion

#: The default of every ``allow_head_contact`` (module docstring; ours).
ALLOW_HEAD_CONTACT = True


def reduced_mass(human_mass: float, robot_mass):
    """mu = (1/m_H + 1/m_R)^-1 [kg]; m_R = inf gives m_H. Arrays broadcast."""
    m_r = np.asarray(robot_mass, dtype=float)
    if np.any(~(m_r > 0)):
        raise invalid(InputError, "robot_mass", robot_mass, "must be > 0 [kg]")
    return 1.0 / (1.0 / human_mass + 1.0 / m_r)


def iso_robot_mass(total_mass: float, payload: float = 0.0) -> float:
    """The standard's robot effective mass m_R = M/2 + m_L [kg] (A.3.2): M the mass of the
    moving parts of the robot, m_L the effective payload (tool and workpiece)."""
    if not (math.isfinite(total_mass) and total_mass > 0):
        raise invalid(InputError, "total_mass", total_mass, "must be a finite number > 0 [kg]")
    if not (math.isfinite(payload) and payload >= 0):
        raise invalid(InputError, "payload", payload, "must be a finite number >= 0 [kg]")
    return 0.5 * total_mass + payload


def transient_force(region: IsoRegion, allow_head_contact: bool = ALLOW_HEAD_CONTACT) -> float:
    """F_T [N]: transient_factor * F; 0 for a region where the standard allows no transient
    contact (skull/forehead, face) when ``allow_head_contact`` is False; with it (the default,
    ``ALLOW_HEAD_CONTACT``) the quasi-static F there (ours, not the standard's)."""
    if region.transient_contact:
        return region.transient_factor * region.force
    return region.force if allow_head_contact else 0.0


def permissible_speed(region: IsoRegion, robot_mass, allow_head_contact: bool = ALLOW_HEAD_CONTACT):
    """v_max = F_T / sqrt(mu k) [m/s] for a transient contact of ``region`` with a robot of
    effective mass ``robot_mass`` [kg] (a number or an array; inf for an immovable point)."""
    mu = reduced_mass(region.mass, robot_mass)
    return transient_force(region, allow_head_contact) / np.sqrt(mu * region.stiffness)
