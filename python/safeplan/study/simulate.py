"""Seeded synthetic ratings in the paper's design, for demos and tests (Sec. 6.1).

Mean anxiety (and surprise) of a trajectory with speed step s = 0, 1, 2 (slow, medium, fast),
plan sign p = +1 for PF and -1 for S, task sign t = +1 for RR and -1 for PP:

    mu = mid + speed (s - 1) + p (plan + plan_speed (s - 1)) / 2 + t task / 2

with mid the middle of the rating scale; calm mirrors it, low + high - mu. Each rating adds a
subject intercept ~ N(0, subject_sd^2) (one per subject and response) and noise
~ N(0, noise_sd^2), and is then rounded and clipped to the scale.
"""

import numpy as np
import pandas as pd

from .settings import PLANS, RESPONSES, SPEEDS, TASKS, SimulationSettings

MIRRORED = ("calm",)  # responses that fall as anxiety rises (Sec. 6.2)


def simulate_ratings(settings: SimulationSettings, seed: int) -> pd.DataFrame:
    """One row per subject and trajectory (subjects x 12), trials in random order per subject."""
    rng = np.random.default_rng(seed)
    design = _design(settings.subjects, rng)
    mu = _mean(design, settings)
    low, high = settings.scale
    for response in RESPONSES:
        intercepts = rng.normal(0.0, settings.subject_sd, settings.subjects)
        centre = low + high - mu if response in MIRRORED else mu
        latent = (
            centre
            + intercepts[design["subject"] - 1]
            + rng.normal(0.0, settings.noise_sd, len(design))
        )
        design[response] = np.clip(np.rint(latent), low, high).astype(int)
    return design


def _design(subjects: int, rng: np.random.Generator) -> pd.DataFrame:
    trajectories = [(p, t, s) for p in PLANS for t in TASKS for s in SPEEDS]
    rows = []
    for subject in range(1, subjects + 1):
        order = rng.permutation(len(trajectories))
        rows += [(subject, trial + 1, *trajectories[k]) for trial, k in enumerate(order)]
    return pd.DataFrame(rows, columns=["subject", "trial", "plan", "task", "speed"])


def _mean(design: pd.DataFrame, settings: SimulationSettings) -> np.ndarray:
    step = design["speed"].map({speed: i for i, speed in enumerate(SPEEDS)}).to_numpy() - 1.0
    plan = np.where(design["plan"] == PLANS[0], 1.0, -1.0)
    task = np.where(design["task"] == TASKS[1], 1.0, -1.0)
    mid = sum(settings.scale) / 2.0
    return (
        mid
        + settings.speed * step
        + plan * (settings.plan + settings.plan_speed * step) / 2.0
        + task * settings.task / 2.0
    )
