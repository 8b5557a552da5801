"""The comparison of the executives (open loop, speed-and-separation only, the full loop)
over seeded episodes: scripted motions x scenes x seeds, in parallel (``runner.map_jobs``).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from ..data import scene_path
from ..scene import load_scene
from .episode import global_plan, run_episode
from .executive import EXECUTIVES
from .motion import MOTIONS
from .runner import map_jobs
from .safety import SafetySettings
from .separation import SeparationSettings

__all__ = ["SCENES", "compare", "episode_job", "jobs_for", "table"]

#: The shipped scenes with a person (``safeplan.data.scene_path``).
SCENES = ("planar_handover", "puma_person", "crs_pp", "crs_rr")


@cache
def _plan(scene: str):
    return global_plan(load_scene(scene_path(scene)))


def episode_job(job: tuple) -> dict:
    """One episode: (scene, motion, seed, executive, human_speed_source) -> its summary."""
    from .episode import SLACK
    from .motion import scripted_motion

    scene, motion, seed, executive, source = job
    plan = _plan(scene)
    person = plan.scene_file.scene.humans[0]
    stream = scripted_motion(motion, person, seed, 3 * plan.nominal_duration + SLACK + 1.0)
    settings = SafetySettings(separation=SeparationSettings(human_speed_source=source))
    s = run_episode(plan, stream, executive, settings=settings).summary
    return {**s, "scene": scene, "seed": seed, "source": source}


def jobs_for(seeds: int, scenes=SCENES, motions=MOTIONS, executives=EXECUTIVES, source="measured"):
    return [
        (sc, m, seed, ex, source)
        for sc in scenes
        for m in motions
        for seed in range(seeds)
        for ex in executives
    ]


def compare(seeds: int = 5, workers=None, backend="process", **kw) -> list[dict]:
    """Summaries of every episode (scenes x motions x seeds per executive)."""
    return map_jobs(episode_job, jobs_for(seeds, **kw), workers, backend)


def table(rows: list[dict]) -> list[dict]:
    """Per executive (and v_h source): episodes, completion rate, mean completion time of
    the completed, min and median of the episodes' minimum distance, episodes with a contact
    (any; with the robot moving; moving above the ISO/TS 15066 permissible speed; of the
    moving ones, those power and force limiting admitted, and of those above the ISO limit),
    mean protective stops, episodes aborted (``ExecutiveSettings.abort_after``)."""
    out = []
    keys = sorted(
        {(r["executive"], r["source"]) for r in rows}, key=lambda k: (EXECUTIVES.index(k[0]), k[1])
    )
    for ex, src in keys:
        rs = [r for r in rows if r["executive"] == ex and r["source"] == src]
        done = [r["time"] for r in rs if r["completed"]]
        mind = np.array([r["min_distance"] for r in rs])
        out.append(
            {
                "executive": ex,
                "v_h": src,
                "episodes": len(rs),
                "completed": len(done) / len(rs),
                "time": float(np.mean(done)) if done else float("nan"),
                "min_distance": float(mind.min()),
                "median_min_distance": float(np.median(mind)),
                "contact": sum(r["contacts"] > 0 for r in rs),
                "contact_moving": sum(r["contacts_moving"] > 0 for r in rs),
                "contact_above_iso": sum(r["contacts_above_iso"] > 0 for r in rs),
                "contact_pfl": sum(r.get("contacts_pfl", 0) > 0 for r in rs),
                "contact_pfl_above_iso": sum(r.get("contacts_pfl_above_iso", 0) > 0 for r in rs),
                "stops": float(np.mean([r["protective_stops"] for r in rs])),
                "aborted": sum(bool(r.get("aborted")) for r in rs),
            }
        )
    return out
