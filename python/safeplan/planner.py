"""The planners: the safe planner of Kulić & Croft (two-stage best-first with the danger
criterion, Secs. 2-3) and its baselines on the same scenes and cost code: best-first without
danger, and Khatib's potential-field planner (Sec. 6.1.1).

Values the paper gives cite their table or equation; every other default is ours.
"""

from __future__ import annotations

import numpy as np

from . import _core
from ._arrays import real_array
from ._core import CostSettings, PlannerSettings, PotentialFieldSettings, SamplingSettings, Stages
from .errors import InputError, invalid
from .result import PlanResult, Status

__all__ = [
    "BestFirstPlanner",
    "CostSettings",
    "PlanResult",
    "PlannerSettings",
    "PotentialFieldPlanner",
    "PotentialFieldSettings",
    "RRTConnectPlanner",
    "SafePlanner",
    "SamplingSettings",
    "Stages",
    "Status",
]

# The settings classes are the engine's structs, bound field for field
# (crates/safeplan-py/src/settings.rs): their defaults and field docs are the engine's
# (crates/safeplan/src/planning/settings.rs, potential_field.rs, cost/settings.rs), and every
# other layer (scene files, the CLI, the docs) reads them from there.


_MAX_INERTIA: dict[int, tuple[object, float]] = {}


def _max_inertia(robot) -> float:
    """I_max of eq. 5 for ``robot``: its largest inertia over seeded samples, computed once per
    robot object (robots are immutable)."""
    key = id(robot)
    hit = _MAX_INERTIA.get(key)
    if hit is None or hit[0] is not robot:
        hit = (robot, _core.robot_max_inertia(robot))
        _MAX_INERTIA[key] = hit
    return hit[1]


def _goal(goal) -> tuple[str, list[float]]:
    """("position", p) [m] or ("configuration", q) [rad], as the engine takes them."""
    if isinstance(goal, dict):
        if "position" in goal:
            return _goal(goal["position"])
        if "configuration" in goal:
            return "configuration", real_array(goal["configuration"], "goal.configuration").tolist()
    g = real_array(goal, "goal")
    if g.shape == (3,):
        return "position", [float(v) for v in g]
    raise invalid(InputError, "goal", goal, "expected a position (3,) or {'configuration': q}")


def _typed(value, cls, name: str):
    """``value`` if it is a ``cls``, else an InputError naming the argument."""
    if not isinstance(value, cls):
        raise invalid(
            InputError, name, value, f"expected a safeplan.{cls.__name__}, e.g. {cls.__name__}()"
        )
    return value


def _rotation(orientation) -> list[list[float]] | None:
    if orientation is None:
        return None
    rot = np.asarray(orientation, dtype=float)
    if rot.shape != (3, 3) or not np.allclose(rot @ rot.T, np.eye(3), atol=1e-6):
        raise invalid(InputError, "orientation", rot.tolist(), "expected a 3x3 rotation matrix")
    return rot.tolist()


class _BestFirstBase:
    name = "best_first"
    method = "best_first"
    backwards = False

    def __init__(self, cost: CostSettings, stages: Stages, settings: PlannerSettings):
        self.cost = _typed(cost, CostSettings, "cost")
        self.stages = _typed(stages, Stages, "stages")
        self.settings = _typed(settings, PlannerSettings, "settings")

    def _robot_max_inertia(self, scene) -> float | None:
        if self.cost.criterion == "product" and self.cost.max_inertia is None:
            return _max_inertia(scene.robot)
        return None

    def _potential_field(self) -> PotentialFieldSettings | None:
        return None

    def _sampling(self) -> SamplingSettings | None:
        return None

    def settings_dict(self) -> dict:
        """Every setting this planner plans with, by table: what ``PlanResult.settings``
        records and ``safeplan check`` prints."""
        out = {
            "planner": self.settings.to_dict(),
            "stages": self.stages.to_dict(),
            "cost": self.cost.to_dict(),
        }
        pf = self._potential_field()
        if pf is not None:
            out["potential_field"] = pf.to_dict()
        sampling = self._sampling()
        if sampling is not None:
            out["sampling"] = sampling.to_dict()
        return out

    def plan(
        self,
        scene,
        start,
        goal,
        interactive: bool = False,
        target=None,
        posture=None,
        backwards=None,
        orientation=None,
    ) -> PlanResult:
        """Plans one segment from ``start`` to ``goal`` (a tool position [m] or
        ``{"configuration": q}``). In an interactive segment the person's ``target`` region
        (e.g. ``"right_hand"`` or ``(person_index, "right_hand")``) is not an obstacle.

        backwards: use the combined backwards-forwards search of Sec. 4 (Fig. 4), which itself
        searches backwards only when the goal lies within the obstacles' influence distance.
        None = the planner's default (the safe planner: yes, for position goals).

        orientation: a 3x3 tool rotation (base_from_tool) that the joints outside the search
        hold along the path, solved per waypoint after the search (Sec. 3); without it they
        keep their start values. ``result.orientation_held`` says where it was held."""
        method = self.method
        use_back = self.backwards if backwards is None else backwards
        if use_back and method == "best_first" and not isinstance(goal, dict):
            method = "backwards"
        excluded = scene.excluded(target) if interactive and target is not None else []
        raw = _core.plan(
            scene.core,
            method,
            real_array(start, "start").tolist(),
            _goal(goal),
            excluded,
            self.settings,
            self.stages,
            self.cost,
            potential_field=self._potential_field(),
            posture=None if posture is None else [float(v) for v in posture],
            orientation=_rotation(orientation),
            robot_max_inertia=self._robot_max_inertia(scene),
            sampling=self._sampling(),
        )
        return PlanResult(
            status=raw["status"],
            path=raw["path"],
            metrics=raw["metrics"],
            stage2_index=raw["stage2_index"],
            expansions=raw["expansions"],
            evaluations=raw["evaluations"],
            nanoseconds=raw["nanoseconds"],
            planner=self.name,
            settings=self.settings_dict(),
            backwards=raw.get("backwards"),
            orientation_held=raw.get("orientation_held"),
            along_path=raw["along_path"],
            improvement=raw.get("improvement"),
            searches=raw.get("searches"),
        )

    def evaluate(
        self, scene, q, goal, interactive: bool = False, target=None
    ) -> dict[str, np.ndarray]:
        """Every cost term and measure at each configuration of q (N, dof), for plots."""
        excluded = scene.excluded(target) if interactive and target is not None else []
        qs = np.asarray(q, dtype=float).reshape(-1, scene.robot.dof)
        return _core.evaluate_terms(
            scene.core,
            _goal(goal),
            excluded,
            self.settings,
            self.cost,
            qs.tolist(),
            robot_max_inertia=self._robot_max_inertia(scene),
        )["metrics"]


class SafePlanner(_BestFirstBase):
    """The safe planner: two-stage best-first search with the danger criterion (Secs. 2-3),
    with the backwards search of Sec. 4 for goals among obstacles, then (ours) a portfolio of
    candidate paths (``planning/portfolio.rs``): the searched one, the danger-blind search's
    (``BestFirstPlanner`` with the same settings), the two-stage search with the paper's
    threshold alone, free straight legs, and, for a position goal, the danger-blind and the
    two-stage search to the goal posture of least danger, each through the anytime
    improvement (``settings.improve_iterations``: danger-aware shortcuts, gradient and
    coordinate descent that never raise the peak danger, uncertify an edge or move the start).
    The plan returned never has a higher dense peak danger than the danger-blind plan's (where
    that search solved: it runs first, and ``settings.max_time`` bounds the whole call, the
    later searches and the improvement running while it lasts; ``PlanResult.searches``), is at
    most ``settings.length_bound`` times as long as the shortest candidate, and has the least
    peak x mean x integral of danger among those (P * M^2 * L: a longer path must lower the
    danger enough to pay for its length; within 1 %, the lowest mean). ``SafePlanner.paper()``
    is the paper's algorithm exactly as published (no portfolio, no improvement).

    criterion: "product" (eqs. 5-8) or "sum" (eqs. 2-4); None = ``cost.criterion`` (the
    engine's default, product). stages: the stage weights and threshold (default Table 2)."""

    name = "safe"
    backwards = True

    def __init__(
        self,
        criterion: str | None = None,
        stages: Stages | None = None,
        settings: PlannerSettings | None = None,
        cost: CostSettings | None = None,
    ):
        cost = _typed(cost, CostSettings, "cost") if cost is not None else CostSettings()
        if criterion is not None:
            cost = CostSettings(**{**cost.to_dict(), "criterion": criterion})
        super().__init__(cost, stages or Stages(), settings or PlannerSettings())

    @classmethod
    def paper(
        cls,
        criterion: str | None = None,
        stages: Stages | None = None,
        settings: PlannerSettings | None = None,
        cost: CostSettings | None = None,
    ) -> SafePlanner:
        """The paper's algorithm exactly as published (Secs. 2-4): ``settings`` (default
        the defaults) with what ``PlannerSettings.paper()`` turns off turned off: the
        improvement, the relative stage-1 threshold, the self-collision check and the
        progress rule of stage 2."""
        base = _typed(settings, PlannerSettings, "settings") if settings else PlannerSettings()
        paper = PlannerSettings.paper()
        base = base.replace(
            improve_iterations=paper.improve_iterations,
            relative_threshold=paper.relative_threshold,
            self_collision=paper.self_collision,
            progress_rule=paper.progress_rule,
        )
        return cls(criterion, stages, base, cost)


class BestFirstPlanner(_BestFirstBase):
    """Baseline: best-first search without the danger term (W_D = 0), one stage with the
    stage-2 goal and obstacle weights (Sec. 5, Fig. 9)."""

    name = "best_first_no_danger"

    def __init__(
        self,
        weights=(0.7, 0.2, 0.0),
        settings: PlannerSettings | None = None,
        cost: CostSettings | None = None,
    ):
        settings = _typed(settings, PlannerSettings, "settings") if settings else PlannerSettings()
        # The baseline is the search alone: no danger, so no danger improvement either.
        settings = settings.replace(
            two_stage=False, single_stage=tuple(weights), improve_iterations=0
        )
        super().__init__(cost or CostSettings(), Stages(), settings)


class PotentialFieldPlanner(_BestFirstBase):
    """Baseline: Khatib's potential-field planner (Khatib 1986), as in the experiments.

    potential_field: its settings (gains, steps, its own iteration budget
    ``max_iterations``; the search budget ``settings.max_expansions`` does not apply to it).
    attractive_gain, repulsive_gain, max_step, stall_iterations: shortcuts that replace those
    fields. smooth: shortcut the descent like the grid paths (the experiments' baseline is not
    smoothed: off by default; it replaces ``settings.smoothing``). goal_tolerance: replaces
    ``settings.goal_tolerance`` when given.
    """

    name = "potential_field"
    method = "potential_field"

    def __init__(
        self,
        settings: PlannerSettings | None = None,
        cost: CostSettings | None = None,
        *,
        potential_field: PotentialFieldSettings | None = None,
        attractive_gain: float | None = None,
        repulsive_gain: float | None = None,
        max_step: float | None = None,
        stall_iterations: int | None = None,
        smooth: bool = False,
        goal_tolerance: float | None = None,
    ):
        settings = _typed(settings, PlannerSettings, "settings") if settings else PlannerSettings()
        changes = {"smoothing": smooth}
        if goal_tolerance is not None:
            changes["goal_tolerance"] = goal_tolerance
        super().__init__(cost or CostSettings(), Stages(), settings.replace(**changes))
        pf = potential_field or PotentialFieldSettings()
        pf = _typed(pf, PotentialFieldSettings, "potential_field")
        given = {
            "attractive_gain": attractive_gain,
            "repulsive_gain": repulsive_gain,
            "max_step": max_step,
            "stall_iterations": stall_iterations,
        }
        self.potential_field = PotentialFieldSettings(
            **{**pf.to_dict(), **{k: v for k, v in given.items() if v is not None}}
        )

    def _potential_field(self) -> PotentialFieldSettings:
        return self.potential_field


class RRTConnectPlanner(_BestFirstBase):
    """RRT-Connect over all joints, in the engine (``planning/rrt_connect.rs``): seeded and
    deterministic per seed, every edge certified free, then shortcuts that never raise the peak
    danger. Goals: ``{"configuration": q}`` over all joints. ``sampling``: its settings (seed,
    expansion and time budget, step, shortcuts, optimisation); ``seed`` and ``max_time`` replace
    those fields when given. The result has the same statuses and metrics as the other planners."""

    name = "rrt_connect"
    method = "rrt_connect"

    def __init__(
        self,
        settings: PlannerSettings | None = None,
        cost: CostSettings | None = None,
        *,
        sampling: SamplingSettings | None = None,
        seed: int | None = None,
        max_time: float | None = None,
    ):
        settings = _typed(settings, PlannerSettings, "settings") if settings else PlannerSettings()
        super().__init__(cost or CostSettings(), Stages(), settings)
        sampling = _typed(sampling or SamplingSettings(), SamplingSettings, "sampling")
        given = {"seed": seed, "max_time": max_time}
        self.sampling = SamplingSettings(
            **{**sampling.to_dict(), **{k: v for k, v in given.items() if v is not None}}
        )

    def _sampling(self) -> SamplingSettings:
        return self.sampling
