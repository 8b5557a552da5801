"""Harm the way ISO/TS 15066 counts it: the body model (``body_model``), the permissible
speed of a transient contact (``speed``), the ISO margin of a timed path (``margins``), and a
quasi-static danger criterion from the body model (``criterion``, ours), and the timing of
a path under the permissible speeds (``timing``, ``speed_limit="iso_ts_15066"``).

>>> from safeplan import iso
>>> chest = iso.load_body_model().region("torso")
>>> round(float(iso.permissible_speed(chest, 20.0)), 3)  # v_max [m/s] against m_R = 20 kg
0.485
"""

from __future__ import annotations

from .body_model import BodyModel, IsoRegion, load_body_model
from .criterion import IsoDanger, distance_factor, iso_danger
from .margins import ROBOT_MASS_MODES, IsoMargins, RegionMargin, margins
from .nearest import Nearest, nearest_ball, nearest_per_sample
from .speed import (
    ALLOW_HEAD_CONTACT,
    iso_robot_mass,
    permissible_speed,
    reduced_mass,
    transient_force,
)
from .timing import SPEED_LIMITS, IsoTiming, iso_time

__all__ = [
    "ALLOW_HEAD_CONTACT",
    "ROBOT_MASS_MODES",
    "SPEED_LIMITS",
    "BodyModel",
    "IsoDanger",
    "IsoMargins",
    "IsoRegion",
    "IsoTiming",
    "Nearest",
    "RegionMargin",
    "distance_factor",
    "iso_danger",
    "iso_robot_mass",
    "iso_time",
    "load_body_model",
    "margins",
    "nearest_ball",
    "nearest_per_sample",
    "permissible_speed",
    "reduced_mass",
    "transient_force",
]
