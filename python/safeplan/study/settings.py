"""Settings of the study analysis and of the synthetic-ratings generator."""

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from .errors import StudyError

# Sec. 6.2: "The statistically significant factors at p < 0.05".
PAPER_ALPHA = 0.05
# Sec. 6.1.2: "The Likert scale (from 1 to 5) was used to characterize the response".
PAPER_SCALE = (1.0, 5.0)
# Sec. 6.1: 36 subjects; Sec. 6.1.1: 2 tasks x 2 planners x 3 speeds = 12 trajectories.
PAPER_SUBJECTS = 36
PLANS = ("PF", "S")
TASKS = ("PP", "RR")
SPEEDS = ("slow", "medium", "fast")
RESPONSES = ("anxiety", "calm", "surprise")


@dataclass(frozen=True)
class StudySettings:
    """How to read and analyse a long-format ratings table (one row per subject and trial)."""

    subject: str = "subject"  # column naming the subject (random effect in the mixed model)
    factors: tuple[str, ...] = ("plan", "task", "speed")  # fixed factors, full factorial
    responses: tuple[str, ...] = RESPONSES  # one ANOVA per rating column
    alpha: float = PAPER_ALPHA  # a term stays in the model only if p < alpha (Sec. 6.2)
    scale: tuple[float, float] = PAPER_SCALE  # lowest and highest allowed rating (Sec. 6.1.2)
    # Sec. 6.2 reports homogeneity "at a significance level of 0.01%"; not the paper's alpha,
    # so the default is the conventional 0.05 and the paper's value is one option away.
    levene_alpha: float = 0.05
    # factor -> level order for tables and plots; default: the paper's (slow, medium, fast),
    # else sorted
    levels: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    mixed: bool = True  # also fit the subject-random-intercept model (slower: many ML fits)

    def __post_init__(self) -> None:
        _check_names(self)
        if not 0.0 < self.alpha < 1.0:
            raise StudyError(f"alpha must lie in (0, 1), got {self.alpha}")
        if not 0.0 < self.levene_alpha < 1.0:
            raise StudyError(f"levene_alpha must lie in (0, 1), got {self.levene_alpha}")
        unknown = sorted(set(self.levels) - set(self.factors))
        if unknown:
            raise StudyError(f"level orders given for non-factors: {', '.join(unknown)}")
        low, high = self.scale
        if not low < high:
            raise StudyError(f"rating scale must be (low, high) with low < high, got {self.scale}")

    @property
    def columns(self) -> tuple[str, ...]:
        """Every column the ratings table must have, in the order they are checked."""
        return (self.subject, *self.factors, *self.responses)


def _check_names(settings: StudySettings) -> None:
    if not settings.factors:
        raise StudyError("at least one factor is needed")
    if not settings.responses:
        raise StudyError("at least one response is needed")
    names = settings.columns
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise StudyError(f"column names used twice in the settings: {', '.join(repeated)}")
    if any(not name for name in names):
        raise StudyError("column names must not be empty")


#: Most subjects a simulation may have (ours: 12 ratings each, 120 000 rows at most).
MAX_SUBJECTS = 10_000


@dataclass(frozen=True)
class SimulationSettings:
    """Effects of the synthetic ratings, in rating points (see `simulate.simulate_ratings`).

    The design is the paper's: plan {PF, S} x task {PP, RR} x speed {slow, medium, fast}.
    Anxiety and surprise follow the mean below; calm mirrors it about the scale's midpoint
    (Sec. 6.2: calm falls with speed). Defaults resemble Table 3 (Speed SS ~300, Plan SS ~9,
    error mean square ~0.9 over 432 ratings); they are chosen here, not given by the paper.
    """

    subjects: int = PAPER_SUBJECTS  # number of subjects, each rating all 12 trajectories
    plan: float = 0.3  # mean rating PF minus S, averaged over speeds
    speed: float = 1.0  # rise in mean rating per speed step (slow -> medium -> fast)
    plan_speed: float = 0.3  # change of the PF - S gap per speed step (the interaction)
    task: float = 0.0  # mean rating RR minus PP
    subject_sd: float = 0.5  # standard deviation of the subject random intercept
    noise_sd: float = 0.8  # standard deviation of the per-rating noise, before rounding
    scale: tuple[float, float] = PAPER_SCALE  # ratings are rounded and clipped to this

    def __post_init__(self) -> None:
        if not 2 <= self.subjects <= MAX_SUBJECTS:
            raise StudyError(f"need 2 to {MAX_SUBJECTS} subjects (ours), got {self.subjects}")
        effects = (self.plan, self.speed, self.plan_speed, self.task)
        if not all(math.isfinite(v) for v in (*effects, *self.scale)):
            raise StudyError("effects and the rating scale must be finite numbers")
        if not (0.0 <= self.subject_sd < math.inf and 0.0 <= self.noise_sd < math.inf):
            raise StudyError(
                f"standard deviations must be finite and non-negative, got subject_sd = "
                f"{self.subject_sd}, noise_sd = {self.noise_sd}"
            )
        if not self.scale[0] < self.scale[1]:
            raise StudyError(f"rating scale must be (low, high) with low < high, got {self.scale}")
