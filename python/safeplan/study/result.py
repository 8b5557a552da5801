"""The whole study analysis: per response, ANOVA with elimination, Levene, mixed model."""

import csv
import io
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .anova import TOTAL_MEANING, AnovaTable, anova_type2_design
from .design import Design, Levels, all_terms, build_design
from .elimination import EliminationStep, eliminate
from .errors import StudyError
from .files import write_json, write_text_atomic
from .levene import LeveneResult, levene_test
from .mixed import MixedResult, mixed_analysis
from .ratings import cell_counts, cell_grid, check_ratings, read_ratings
from .settings import StudySettings


@dataclass(frozen=True)
class CellMean:
    """Mean rating of one factor-level cell, for the plots of Figs. 15 and 16."""

    levels: tuple[str, ...]  # one level per factor, in the settings' factor order
    n: int
    mean: float
    se: float  # standard error of the mean, sd / sqrt(n) (sd with n - 1)


@dataclass(frozen=True)
class ResponseAnalysis:
    """Everything computed for one response column."""

    response: str
    full: AnovaTable  # the full-factorial model, before elimination
    table: AnovaTable  # the significant terms only, as in Tables 3 and 4
    steps: tuple[EliminationStep, ...]  # removed terms, in order
    levene: LeveneResult
    means: tuple[CellMean, ...]
    mixed: MixedResult | None  # None when not asked for or not fittable
    comparison: str  # how the mixed model's conclusions differ from the fixed-effects ones

    def to_markdown(self, settings: StudySettings) -> str:
        """Tables, elimination steps, Levene and the mixed-model comparison."""
        parts = [self.table.to_markdown()]
        removed = ", ".join(f"{s.term} (p = {s.p:.4g})" for s in self.steps) or "none"
        parts.append(f"Removed, in order: {removed}.\n")
        parts.append(self.levene.sentence(settings.levene_alpha) + "\n")
        if self.mixed is not None:
            parts.append(self.mixed.to_markdown())
        parts.append(self.comparison + "\n")
        return "\n".join(parts)

    def to_dict(self) -> dict:
        """Plain data for JSON."""
        return {
            "response": self.response,
            "full": self.full.to_dict(),
            "table": self.table.to_dict(),
            "steps": [step.to_dict() for step in self.steps],
            "levene": self.levene.to_dict(),
            "means": [vars(cell) | {"levels": list(cell.levels)} for cell in self.means],
            "mixed": None if self.mixed is None else self.mixed.to_dict(),
            "comparison": self.comparison,
        }


@dataclass(frozen=True)
class StudyResult:
    """The analysis of every response of one ratings table."""

    settings: StudySettings
    responses: tuple[ResponseAnalysis, ...]
    ratings: int  # number of rows
    subjects: int
    balanced: bool  # every cell holds the same number of ratings
    notes: tuple[str, ...] = ()

    def response(self, name: str) -> ResponseAnalysis:
        """The analysis of response column `name`."""
        for analysis in self.responses:
            if analysis.response == name:
                return analysis
        raise KeyError(name)

    def to_markdown(self) -> str:
        """The report: one section per response."""
        s = self.settings
        head = [
            "# Subjective ratings: ANOVA (Sec. 6.2)",
            "",
            f"{self.ratings} ratings from {self.subjects} subjects; factors "
            f"{', '.join(s.factors)}; type II sums of squares; terms removed highest order "
            f"first until all have p < {s.alpha:g}. Error: residual of the final model. "
            f"{TOTAL_MEANING}",
        ]
        head += [f"Note: {note}" for note in self.notes]
        sections = [f"## {a.response}\n\n{a.to_markdown(s)}" for a in self.responses]
        return "\n".join(head) + "\n\n" + "\n".join(sections)

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """Every final table, stacked, with a leading response column; written whole."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        for index, analysis in enumerate(self.responses):
            header, *rows = csv.reader(io.StringIO(analysis.table.to_csv()))
            if index == 0:
                writer.writerow(["response", *header])
            writer.writerows([analysis.response, *row] for row in rows)
        text = buffer.getvalue()
        if path is not None:
            write_text_atomic(path, text)
        return text

    def to_dict(self) -> dict:
        """Plain data for JSON."""
        s = self.settings
        return {
            "settings": {
                "subject": s.subject,
                "factors": list(s.factors),
                "responses": list(s.responses),
                "alpha": s.alpha,
                "scale": list(s.scale),
                "levene_alpha": s.levene_alpha,
                "levels": {factor: list(order) for factor, order in s.levels.items()},
                "mixed": s.mixed,
            },
            "ratings": self.ratings,
            "subjects": self.subjects,
            "balanced": self.balanced,
            "notes": list(self.notes),
            "total_meaning": TOTAL_MEANING,
            "responses": [analysis.to_dict() for analysis in self.responses],
        }

    def write(self, out_dir: str | os.PathLike, plots: bool = True) -> list[Path]:
        """Write report.md, result.json, anova.csv and one PNG per response; each file whole.
        result.json is strict JSON: a NaN (an F or p that cannot be computed) is null."""
        out = Path(out_dir)
        written = [
            write_text_atomic(out / "report.md", self.to_markdown()),
            write_json(out / "result.json", self.to_dict(), indent=2),
        ]
        self.to_csv(out / "anova.csv")
        written.append(out / "anova.csv")
        if plots:
            from .plots import write_plot  # matplotlib only when plotting

            written += [write_plot(a, self.settings, out / f"{a.response}.png") for a in self]
        return written

    def __iter__(self):
        return iter(self.responses)


def analyze_csv(path: str | os.PathLike, settings: StudySettings) -> StudyResult:
    """Read, check and analyse a ratings CSV."""
    return _analyze_checked(read_ratings(path, settings), settings)


def analyze_ratings(frame: pd.DataFrame, settings: StudySettings) -> StudyResult:
    """Check and analyse a ratings table already in memory (row i is reported as line i + 2)."""
    return _analyze_checked(check_ratings(frame, settings), settings)


def _analyze_checked(frame: pd.DataFrame, settings: StudySettings) -> StudyResult:
    design = build_design(frame, settings.factors, settings.levels)
    counts = cell_counts(frame, design.levels)["n"]
    balanced = counts.nunique() == 1
    notes = () if balanced else (f"unbalanced design: {counts.min()} to {counts.max()} per cell",)
    analyses = tuple(
        analyze_response(frame, design, response, settings) for response in settings.responses
    )
    return StudyResult(
        settings=settings,
        responses=analyses,
        ratings=len(frame),
        subjects=int(frame[settings.subject].nunique()),
        balanced=bool(balanced),
        notes=notes,
    )


def analyze_response(
    frame: pd.DataFrame, design: Design, response: str, settings: StudySettings
) -> ResponseAnalysis:
    """Step 1: full model; step 2: eliminate; step 3: Levene; step 4: mixed model."""
    y = frame[response].to_numpy(dtype=float)
    title = f"ANOVA for {response[:1].upper() + response[1:]}"
    full_terms = all_terms(settings.factors)
    full = anova_type2_design(design, y, full_terms, title)

    def p_values(terms):
        return {row.factors: row.p for row in anova_type2_design(design, y, terms, title).terms}

    elimination = eliminate(full_terms, p_values, settings.alpha)
    table = anova_type2_design(design, y, elimination.terms, title)
    mixed, comparison = _mixed(frame, design, y, response, settings, table)
    return ResponseAnalysis(
        response=response,
        full=full,
        table=table,
        steps=elimination.steps,
        levene=levene_test(frame, response, settings.factors),
        means=cell_means(frame, response, design.levels),
        mixed=mixed,
        comparison=comparison,
    )


def _mixed(frame, design, y, response, settings, table) -> tuple[MixedResult | None, str]:
    if not settings.mixed:
        return None, "Mixed model not fitted (switched off)."
    try:
        mixed = mixed_analysis(
            design,
            y,
            frame[settings.subject],
            all_terms(settings.factors),
            settings.alpha,
            response,
        )
    except StudyError as err:
        return None, f"Mixed model not fitted: {err}."
    return mixed, compare_models(table, mixed)


def compare_models(table: AnovaTable, mixed: MixedResult) -> str:
    """One sentence: which terms the random-intercept model keeps, and how its p-values move."""
    fixed_p = {row.term: row.p for row in table.terms}
    mixed_p = {term.term: term.p for term in mixed.terms}
    kept = _names(list(mixed_p)) or "no terms"
    if set(fixed_p) == set(mixed_p):
        verdict = f"keeps the same terms as the fixed-effects analysis ({kept})"
    else:
        added = _names([t for t in mixed_p if t not in fixed_p])
        dropped = _names([t for t in fixed_p if t not in mixed_p])
        changes = [f"also keeps {added}" if added else "", f"drops {dropped}" if dropped else ""]
        verdict = f"keeps {kept}: it " + " and ".join(c for c in changes if c)
    common = [t for t in fixed_p if t in mixed_p]
    shifts = ", ".join(f"{t} {fixed_p[t]:.2g} -> {mixed_p[t]:.2g}" for t in common)
    direction = _direction([mixed_p[t] < fixed_p[t] for t in common])
    why = ", because between-subject variance no longer counts as error" * (direction == "smaller")
    tail = f"; its p-values are {direction} ({shifts}){why}" if common else ""
    return (
        f"With the subject as a random intercept (ICC {mixed.icc:.2f}), the mixed model "
        f"{verdict}{tail}."
    )


def _names(terms: list[str]) -> str:
    return ", ".join(terms)


def _direction(smaller: list[bool]) -> str:
    if smaller and all(smaller):
        return "smaller"
    if not any(smaller):
        return "larger or equal"
    return "mixed: some smaller, some larger"


def cell_means(frame: pd.DataFrame, response: str, levels: Levels) -> tuple[CellMean, ...]:
    """Mean and standard error of `response` in every cell, in the order of `cell_grid`."""
    grouped = frame.groupby(list(levels), sort=False)[response]
    summary = grouped.agg(["size", "mean", "std"]).reindex(cell_grid(levels))
    cells = []
    for key, row in summary.iterrows():
        key = key if isinstance(key, tuple) else (key,)
        se = row["std"] / np.sqrt(row["size"]) if row["size"] > 1 else float("nan")
        cells.append(CellMean(tuple(map(str, key)), int(row["size"]), row["mean"], se))
    return tuple(cells)
