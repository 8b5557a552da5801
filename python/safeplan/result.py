"""What a planner returns: a :class:`PlanResult` whose :class:`Status` says how the search
ended. Failure is data, never an exception (the engine's ``planning/result.rs``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np

from .atomic import write_json, write_text
from .errors import InputError, invalid

__all__ = ["PlanResult", "Status"]


class Status(StrEnum):
    """How a search ended. A ``str`` enum: ``Status.SOLVED == "solved"``, it prints and is
    written to JSON as its value, so code comparing statuses as strings keeps working."""

    #: The goal was reached.
    SOLVED = "solved"
    #: The reachable free space was exhausted without reaching the goal.
    NO_PATH = "no_path"
    #: Stage 1 could not bring the danger below the threshold (Sec. 3): "the user should be
    #: notified that a safe path cannot be found".
    NO_SAFE_PATH = "no_safe_path"
    #: The node or time budget ran out (``PlannerSettings.max_expansions``, ``max_time``).
    BUDGET_EXHAUSTED = "budget_exhausted"
    #: The potential-field planner stopped in a local minimum away from the goal.
    LOCAL_MINIMUM = "local_minimum"
    #: The goal position is beyond the arm's reach: a bound on the tool's distance from the
    #: first joint (``planning/reach.rs``), checked before any IK or search.
    UNREACHABLE = "unreachable"
    #: A task segment after one that was not solved: never searched (``plan_task``).
    NOT_PLANNED = "not_planned"


@dataclass
class PlanResult:
    """A planned segment: the path, its metrics per waypoint, and how the search ended.

    Failure is data: a search that does not reach the goal returns a result whose ``status``
    says why, with the best path it had (``solved`` is False)."""

    #: How the search ended.
    status: Status
    #: The path, (N, dof) configurations [rad or m], start first; N >= 1.
    path: np.ndarray
    #: Per waypoint, arrays of length N: ``cost`` (J, eq. 11), the terms ``goal``,
    #: ``obstacle``, ``danger``, ``posture``; the measures ``inertia`` [kg m^2] (eq. 1),
    #: ``com_distance``, ``obstacle_distance``, ``goal_distance`` [m]; ``level`` (hierarchy
    #: level the distance was resolved at) and ``collision`` (1.0 in contact); and ``tool``,
    #: (N, 3) tool positions [m].
    metrics: dict[str, np.ndarray]
    #: Index of the first waypoint of stage 2 (Sec. 3), None when there was no stage 2.
    stage2_index: int | None
    #: Nodes the search expanded.
    expansions: int
    #: Cost evaluations (nodes scored).
    evaluations: int
    #: Wall time of the search [ns].
    nanoseconds: int
    #: Which planner made it: "safe", "best_first_no_danger", "potential_field" ("none":
    #: not planned).
    planner: str = ""
    #: The settings it ran with: ``{"cost": ..., "stages": ..., "planner": ...}`` as dicts.
    settings: dict = field(default_factory=dict)
    #: The backwards search's report (Sec. 4), None when it did not run: ``used``,
    #: ``reason``, the ``candidates`` goal configurations and their ``candidate_danger``,
    #: ``candidate_clearance`` [m] and ``candidate_collision``.
    backwards: dict | None = None
    #: Per waypoint, whether the tool orientation asked for was held; None when none was.
    orientation_held: list[bool] | None = None
    #: The whole path measured densely, every edge resampled at most ``step`` [rad] apart
    #: (max-norm; ``planning/path_metrics.rs``): ``max_danger``, ``mean_danger`` (over the
    #: samples), ``min_clearance`` [m],
    #: ``collision`` (any sample in contact), ``samples``, ``step``. Empty when not measured.
    along_path: dict = field(default_factory=dict)
    #: What the safe planner's portfolio of improved candidates did
    #: (``PlannerSettings.improve_iterations``, ``planning/portfolio.rs``), None when it did
    #: not run: ``iterations`` (trial moves, all candidates), ``accepted``,
    #: ``objective_before`` and ``objective_after`` (the chosen candidate's danger integral
    #: with its length term, ``planning/improve.rs``), ``candidates`` (each a dict: ``origin``
    #: "searched", "danger_blind", "paper_stages", "straight" or "goal_posture", ``improved``,
    #: ``length_weight``, ``max_danger``, ``mean_danger``, ``length`` [rad]), ``chosen`` (its
    #: index) and ``origin`` (the chosen one's).
    improvement: dict | None = None
    #: The searches the safe planner ran, in the order it ran them (``planning/safe.rs``),
    #: None for the other planners: each a dict of ``origin`` (as in ``improvement``'s
    #: candidates), ``two_stage``, ``status``, ``expansions`` and ``nanoseconds``. Under a
    #: tight ``max_time`` the later ones are missing; the peak danger is bounded by the
    #: danger-blind plan's only where the "danger_blind" search solved.
    searches: list[dict] | None = None

    def __post_init__(self):
        self.status = Status(self.status)

    @property
    def solved(self) -> bool:
        """Whether the goal was reached (``status is Status.SOLVED``)."""
        return self.status is Status.SOLVED

    @property
    def max_danger(self) -> float:
        """The largest danger along the whole densely resampled path (``along_path``); the
        waypoints' largest where the path was not measured."""
        return float(self.along_path.get("max_danger", np.max(self.metrics["danger"])))

    @property
    def min_clearance(self) -> float:
        """The smallest obstacle distance along the whole densely resampled path [m]
        (``along_path``); the waypoints' smallest where the path was not measured."""
        return float(
            self.along_path.get("min_clearance", np.min(self.metrics["obstacle_distance"]))
        )

    @property
    def seconds(self) -> float:
        """The search's wall time [s]."""
        return self.nanoseconds * 1e-9

    def summary(self) -> dict:
        """The numbers a table shows: status, waypoints, path length [rad], ``max_danger``
        and ``min_clearance`` [m] along the whole path (densely resampled), the waypoints'
        mean danger and closest CoM and obstacle distances [m], expansions, planning time
        [ms]."""
        m = self.metrics
        return {
            "planner": self.planner,
            "status": self.status,
            "waypoints": len(self.path),
            "path_length_rad": float(np.abs(np.diff(self.path, axis=0)).sum())
            if len(self.path) > 1
            else 0.0,
            "max_danger": self.max_danger,
            "min_clearance": self.min_clearance,
            "mean_danger": float(np.mean(m["danger"])),
            "min_com_distance": float(np.min(m["com_distance"])),
            "min_obstacle_distance": float(np.min(m["obstacle_distance"])),
            "expansions": self.expansions,
            "planning_ms": self.nanoseconds * 1e-6,
            "stage2_index": self.stage2_index,
        }

    def write(
        self, out: str | Path, name: str = "path", joint_names: list[str] | None = None
    ) -> list[Path]:
        """Writes ``NAME.csv`` (q and metrics per waypoint) and ``NAME.json``, each whole or
        not at all. The CSV's joint columns are ``joint_names`` (the robot's, as
        ``robot.joint_names``; default ``q1``, ``q2``, ...). The JSON is strict: a non-finite
        number (an infinite distance when there is nothing to measure) is written as null."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        dof = self.path.shape[1]
        cols = list(joint_names) if joint_names is not None else [f"q{i + 1}" for i in range(dof)]
        if len(cols) != dof:
            raise invalid(InputError, "joint_names", cols, f"expected {dof} names, one per joint")
        scalar = [k for k, v in self.metrics.items() if v.ndim == 1]
        rows = [",".join(cols + scalar + ["tool_x", "tool_y", "tool_z"])]
        for i in range(len(self.path)):
            vals = [*self.path[i], *(self.metrics[k][i] for k in scalar), *self.metrics["tool"][i]]
            rows.append(",".join(f"{v:.9g}" for v in vals))
        csv_path = write_text(out / f"{name}.csv", "\n".join(rows) + "\n")
        doc = {
            **self.summary(),
            "evaluations": self.evaluations,
            "nanoseconds": self.nanoseconds,
            "settings": self.settings,
            "along_path": self.along_path,
            "path": self.path.tolist(),
            "metrics": {k: v.tolist() for k, v in self.metrics.items()},
        }
        json_path = write_json(out / f"{name}.json", doc)
        return [csv_path, json_path]
