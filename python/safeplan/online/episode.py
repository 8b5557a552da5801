"""The episode simulator: a scene file's global plan executed next to a moving person, one
10 ms control step at a time (ours), on simulated time, deterministic per seed.

:func:`global_plan` plans the scene's task once (``plan_task``). :func:`run_episode` runs one
executive against one motion and returns an :class:`Episode` (per-step log and summary);
:func:`run` is ``sp.run``: the same from a scene file path, optionally writing
``log.csv``, ``summary.json``, ``motion.csv`` and one ``trajectory_N.json``
(trajectory_msgs/JointTrajectory) per replanned segment into a folder, all at once
(``safeplan.atomic.folder``: never a partial log).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import atomic
from ..errors import InputError, invalid
from ..scene import load_scene
from ..task import plan_task, planner_for, segments_for, with_departures
from ..trajectory_files import Samples, joint_trajectory
from .approval import ApprovalModel
from .executive import EXECUTIVES, Executive, StepInput
from .follower import NOMINAL_SPEED, PathFollower
from .motion import KeypointStream, read_motion, scripted_motion
from .replan import LOCKSTEP_MAX_TIME, Replanner, plan_function
from .safety import SafetyModule, SafetySettings

__all__ = ["CONTROL_PERIOD", "Episode", "GlobalPlan", "global_plan", "run", "run_episode"]

#: Control period [s] (ours: 100 Hz, as ``TrajectorySettings.control_period``).
CONTROL_PERIOD = 0.01
#: An episode gives up after 3 x the plan's nominal duration + this [s] (ours).
SLACK = 10.0
#: A robot slower than this touching a person counts as "stopped" [m/s] (ours).
STOPPED_SPEED = 0.01


@dataclass
class GlobalPlan:
    """A scene file's task, planned once: one path per segment and its excluded regions."""

    scene_file: object
    paths: list[np.ndarray]
    excluded: list[list[str]]
    interactive: list[bool]
    nominal_duration: float


def global_plan(sf) -> GlobalPlan:
    segs = with_departures(segments_for(sf))
    plan = plan_task(planner_for(sf), sf.scene, sf.start, segments_for(sf))
    results = plan.results()
    if not all(r.solved for r in results):
        bad = [i for i, r in enumerate(results) if not r.solved]
        raise invalid(InputError, "task", bad, "segments not solved: nothing to execute")
    paths = [np.asarray(r.path, float) for r in results]
    excluded = []
    for seg in segs:
        tgt = seg.target if seg.interactive else None
        tgt = [tgt] if tgt is not None and not isinstance(tgt, list) else (tgt or [])
        excluded.append([t[1] if isinstance(t, tuple) else t for t in tgt])
    robot = sf.scene.robot
    dur = sum(PathFollower.along(p, robot).trajectory.duration for p in paths)
    return GlobalPlan(sf, paths, excluded, [s.interactive for s in segs], dur)


@dataclass
class Episode:
    """One run: ``log`` (column name -> (steps,) or (steps, dof) array), ``actions`` (one per
    step), ``summary`` (min distance, contacts, stops, completion, time ...), and the
    replanned segments as ``Samples``; ``plan`` and ``stream``, what ``run`` ran it on (None
    from ``run_episode``), so that the commands can draw it."""

    log: dict
    actions: list[str]
    summary: dict
    replanned: list = field(default_factory=list)
    plan: GlobalPlan | None = field(default=None, repr=False, compare=False)
    stream: KeypointStream | None = field(default=None, repr=False, compare=False)

    def csv_text(self, joint_names) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        dof = len(joint_names)
        head = ["t"] + [f"q_{n}" for n in joint_names] + [f"qd_{n}" for n in joint_names]
        scalars = [k for k in self.log if k not in ("t", "q", "qd")]
        w.writerow(head + scalars + ["action"])
        for i in range(len(self.actions)):
            row = [f"{self.log['t'][i]:.3f}"] + [f"{x:.6g}" for x in self.log["q"][i][:dof]]
            row += [f"{x:.6g}" for x in self.log["qd"][i][:dof]]
            row += [f"{self.log[k][i]:.6g}" for k in scalars] + [self.actions[i]]
            w.writerow(row)
        return buf.getvalue()


def _masks(plan: GlobalPlan, prims):
    regions_c, regions_b = prims.capsule_regions, prims.box_regions

    def masks(segment: int):
        ex = plan.excluded[min(segment, len(plan.excluded) - 1)]
        return (
            np.array([r not in ex for r in regions_c]),
            np.array([r not in ex for r in regions_b]),
        )

    return masks


def run_episode(
    plan: GlobalPlan,
    stream: KeypointStream,
    executive: str = "full",
    *,
    approval=None,
    settings: SafetySettings | None = None,
    replanner=None,
    max_time: float | None = None,
) -> Episode:
    """Runs ``executive`` (one of ``EXECUTIVES``) on ``plan`` next to ``stream``."""
    if executive not in EXECUTIVES:
        raise invalid(InputError, "executive", executive, f"expected one of {list(EXECUTIVES)}")
    sf, dt = plan.scene_file, CONTROL_PERIOD
    robot = sf.scene.robot
    safety = SafetyModule(sf.scene, sf.cost, settings)
    approval = approval or ApprovalModel()
    t_end = (
        max_time
        if max_time is not None
        else 3 * plan.nominal_duration / NOMINAL_SPEED * NOMINAL_SPEED + SLACK
    )
    steps = int(round(t_end / dt))
    times = np.arange(steps) * dt
    prims, stale = stream.at(times)
    if replanner is None and executive == "full":
        fn = plan_function(plan, stream, safety.settings.separation, max_time=LOCKSTEP_MAX_TIME)
        replanner = Replanner(fn)
    safety.set_motion(prims)
    safety.stepper.reset()
    ex = Executive(
        executive,
        plan.paths,
        robot,
        safety,
        _masks(plan, prims),
        replanner,
        dt,
        interactive=plan.interactive,
    )
    cols = {
        k: []
        for k in (
            "t",
            "q",
            "qd",
            "speed_factor",
            "target",
            "distance",
            "danger",
            "protective_distance",
            "iso_margin",
            "robot_speed",
            "approval",
            "stale",
            "segment",
            "pfl",
        )
    }
    actions, done_at = [], None
    try:
        for i, t in enumerate(times):
            frame = prims.frame(i)
            q_now = ex.follower.state()[0]
            head = frame.capsules[0, 0, :3]
            a_val = approval(t, head=head, tool=robot.tool_position(q_now))
            out = ex.step(StepInput(float(t), i, frame, bool(stale[i]), a_val))
            a = out.assessment
            for k, v in (
                ("t", t),
                ("q", out.q),
                ("qd", out.qd),
                ("speed_factor", out.rate),
                ("target", out.target),
                ("distance", a.distance),
                ("danger", a.danger),
                ("protective_distance", a.protective),
                ("iso_margin", a.iso_margin),
                ("robot_speed", a.robot_speed),
                ("approval", a_val),
                ("stale", float(stale[i])),
                ("segment", float(ex.segment)),
                ("pfl", float(ex.in_pfl)),
            ):
                cols[k].append(v)
            actions.append(out.action)
            if ex.done:
                done_at = float(t)
                break
    finally:
        if replanner is not None:
            replanner.close()
    log = {k: np.asarray(v, float) for k, v in cols.items()}
    summary = _summary(log, ex, done_at, executive, stream.name)
    names = robot.joint_names or [f"joint{i + 1}" for i in range(robot.dof)]
    return Episode(log, actions, summary, [samples_of(f, names) for f in ex.replanned])


def _events(mask: np.ndarray) -> int:
    """Rising edges of a bool series."""
    m = np.asarray(mask, bool)
    return int(m[0]) + int(np.sum(m[1:] & ~m[:-1])) if len(m) else 0


def _summary(log, ex, done_at, executive, motion) -> dict:
    contact = log["distance"] <= 0.0
    moving = contact & (log["robot_speed"] > STOPPED_SPEED)
    pfl = log["pfl"] > 0
    return {
        "executive": executive,
        "motion": motion,
        "completed": done_at is not None,
        "time": done_at,
        "steps": len(log["t"]),
        "min_distance": float(np.min(log["distance"])) if len(log["t"]) else None,
        "contacts": _events(contact),
        "contacts_moving": _events(moving),
        "contacts_above_iso": _events(moving & (log["iso_margin"] < 0)),
        # of those, the contacts power and force limiting let in (``Executive.in_pfl``)
        "contacts_pfl": _events(moving & pfl),
        "contacts_pfl_above_iso": _events(moving & pfl & (log["iso_margin"] < 0)),
        "pfl_steps": int(pfl.sum()),
        "protective_stops": ex.stops,
        "aborted": ex.aborted,
        "deviations": ex.deviations,
        "replans": ex.replanner.requests if ex.replanner is not None else 0,
        "switches": ex.switches,
        "max_speed_factor_jump": float(np.max(np.abs(np.diff(log["speed_factor"]))))
        if len(log["t"]) > 1
        else 0.0,
    }


def run(
    scene,
    motion=None,
    *,
    executive: str = "full",
    seed: int = 0,
    out=None,
    approval=None,
    plan: GlobalPlan | None = None,
) -> Episode:
    """``sp.run``: one episode for a scene file (path or loaded). motion: a keypoint file
    (.csv/.json), a ``KeypointStream``, or the name of a scripted motion (``MOTIONS``,
    seeded by ``seed``; default "reach"). approval: a callable (t, head=, tool=) -> [0, 1]
    such as ``ApprovalSignal.read(path)``; default ``ApprovalModel()``. out: a folder
    written whole (see the module)."""
    sf = load_scene(scene) if isinstance(scene, str | Path) else scene
    plan = plan or global_plan(sf)
    stream = _stream(sf, plan, motion, seed)
    ep = run_episode(plan, stream, executive, approval=approval)
    ep.plan, ep.stream = plan, stream
    if out is not None:
        write_episode(ep, plan, stream, out)
    return ep


def _stream(sf, plan, motion, seed) -> KeypointStream:
    if isinstance(motion, KeypointStream):
        return motion
    if motion is None or (isinstance(motion, str) and not Path(motion).suffix):
        if not sf.scene.humans:
            raise invalid(InputError, "motion", motion, "the scene has no person to move")
        duration = 3 * plan.nominal_duration + SLACK + 1.0
        return scripted_motion(motion or "reach", sf.scene.humans[0], seed, duration)
    return read_motion(motion)


#: What an episode folder holds (a re-run into it replaces these, and only these).
OUTPUTS = ("log.csv", "summary.json", "motion.csv", "trajectory_*.json")


def write_episode(ep: Episode, plan: GlobalPlan, stream: KeypointStream, out) -> Path:
    """Writes the folder ``out`` whole (``OUTPUTS``): the log, summary, motion, trajectories."""
    with atomic.folder(out, owns=OUTPUTS) as tmp:
        write_episode_files(ep, plan, stream, tmp)
    return Path(out)


def write_episode_files(ep: Episode, plan: GlobalPlan, stream: KeypointStream, folder) -> None:
    """Writes ``OUTPUTS`` into ``folder``, a folder being written whole (``atomic.folder``), so
    that a command can add its own files to the same folder before it is put in place."""
    tmp = Path(folder)
    names = plan.scene_file.scene.robot.joint_names or [
        f"joint{i + 1}" for i in range(plan.scene_file.scene.robot.dof)
    ]
    (tmp / "log.csv").write_text(ep.csv_text(names))
    atomic.write_json(tmp / "summary.json", ep.summary)
    (tmp / "motion.csv").write_text(stream.to_csv_text())
    for k, s in enumerate(ep.replanned):
        atomic.write_json(tmp / f"trajectory_{k}.json", joint_trajectory(s))


def samples_of(follower: PathFollower, names) -> Samples:
    """A path follower's nominal trajectory as ROS-shaped samples."""
    s = follower.trajectory.sample()
    return Samples(s.t, s.q, s.qd, s.qdd, joint_names=list(names))
