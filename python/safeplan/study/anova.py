"""Type II fixed-effects ANOVA tables in the layout of Tables 3 and 4 (Sec. 6.2).

Sum of squares of a term T (type II): RSS(R) - RSS(R + T), where R holds every term that
neither is nor contains T. F = (SS_T / df_T) / (RSS_model / df_error) with the residual of
the model the table describes. Error is that residual; Total is the corrected total sum of
squares, sum (y - mean y)^2 on N - 1 d.f. With balanced data the type II SS of the terms and
the Error add up to Total; with unbalanced data they need not.
"""

import csv
import io
import math
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
from scipy import stats

from .design import (
    Design,
    LeastSquares,
    Term,
    all_terms,
    build_design,
    least_squares,
    marginal_to,
    term_name,
)
from .errors import StudyError
from .files import write_text_atomic

COLUMNS = ("Significant Factor", "Sum Sq.", "d.f.", "Mean Sq.", "F", "Prob>F")
TOTAL_MEANING = "Total: corrected total sum of squares, sum (y - mean)^2, on N - 1 d.f."


@dataclass(frozen=True)
class AnovaRow:
    """One line of an ANOVA table; Error has no F and p, Total has no mean square either."""

    term: str  # display name: "Plan*Speed", "Error", "Total"
    sum_sq: float  # sum of squares [rating^2]
    df: int  # degrees of freedom
    mean_sq: float | None = None  # sum_sq / df [rating^2]
    f: float | None = None  # mean_sq / error mean square
    p: float | None = None  # upper tail of F(df, error df) at f
    factors: Term = ()  # the factors the term is made of; empty for Error, Total, published rows

    def cells(self) -> tuple[str, ...]:
        """The row as printed: numbers in the paper's precision, blanks where not defined."""
        return (
            self.term,
            f"{self.sum_sq:.4f}",
            str(self.df),
            _blank(self.mean_sq, "{:.4f}"),
            _blank(self.f, "{:.4f}"),
            _format_p(self.p),
        )


@dataclass(frozen=True)
class AnovaTable:
    """Terms, then Error (residual of this model) and Total (corrected, N - 1 d.f.)."""

    title: str
    terms: tuple[AnovaRow, ...]
    error: AnovaRow
    total: AnovaRow

    @property
    def rows(self) -> tuple[AnovaRow, ...]:
        """Every row in printed order."""
        return (*self.terms, self.error, self.total)

    def row(self, term: str) -> AnovaRow:
        """The row with display name `term` ("Plan", "Error", ...)."""
        for row in self.rows:
            if row.term == term:
                return row
        raise KeyError(term)

    def to_markdown(self) -> str:
        """The table as in the paper, with a title line."""
        lines = [f"**{self.title}**", "", _md_row(COLUMNS), _md_row(["---"] * len(COLUMNS))]
        lines += [_md_row(row.cells()) for row in self.rows]
        return "\n".join(lines) + "\n"

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """CSV text at full precision; written whole (temp file + rename) when `path` is given."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(COLUMNS)
        for row in self.rows:
            writer.writerow([row.term, repr(row.sum_sq), row.df] + _raw(row))
        text = buffer.getvalue()
        if path is not None:
            write_text_atomic(path, text)
        return text

    def to_dict(self) -> dict:
        """Plain data for JSON."""
        return {
            "title": self.title,
            "terms": [_row_dict(row) for row in self.terms],
            "error": _row_dict(self.error),
            "total": _row_dict(self.total),
        }


def _row_dict(row: AnovaRow) -> dict:
    data = asdict(row)
    data["factors"] = list(row.factors)
    return data


def _raw(row: AnovaRow) -> list[str]:
    return ["" if value is None else repr(value) for value in (row.mean_sq, row.f, row.p)]


def _blank(value: float | None, pattern: str) -> str:
    return "" if value is None else pattern.format(value)


def _format_p(p: float | None) -> str:
    if p is None:
        return ""
    return f"{p:.6f}" if p >= 1e-6 or p == 0.0 else f"{p:.2e}"


def _md_row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def table_from_sums(
    terms: Sequence[tuple[str, float, int]],
    error: tuple[float, int],
    total: tuple[float, int] | None = None,
    title: str = "ANOVA",
) -> AnovaTable:
    """Recompute mean squares, F and p from published (name, SS, df) rows and Error (SS, df).

    `total` defaults to the sum of all rows, which is what a balanced design gives.
    Example, Table 3 Plan: table_from_sums([("Plan", 9.0422, 1)], (391.9132, 426)) gives
    F = 9.8287, p = 0.001837.
    """
    error_ss, error_df = error
    if error_df <= 0:
        raise StudyError(f"error degrees of freedom must be positive, got {error_df}")
    error_ms = error_ss / error_df
    rows = tuple(_term_row(name, ss, df, error_ms, error_df) for name, ss, df in terms)
    if total is None:
        total = (sum(row.sum_sq for row in rows) + error_ss, sum(r.df for r in rows) + error_df)
    return AnovaTable(
        title=title,
        terms=rows,
        error=AnovaRow("Error", float(error_ss), int(error_df), mean_sq=error_ms),
        total=AnovaRow("Total", float(total[0]), int(total[1])),
    )


def _term_row(name, ss, df, error_ms, error_df, factors: Term = ()) -> AnovaRow:
    if df <= 0:
        raise StudyError(f"term {name!r} has {df} degrees of freedom; need at least one")
    mean_sq = ss / df
    with np.errstate(divide="ignore", invalid="ignore"):
        f = float(np.divide(mean_sq, error_ms))
    p = float(stats.f.sf(f, df, error_df)) if not math.isnan(f) else math.nan
    return AnovaRow(name, float(ss), int(df), mean_sq, f, p, factors)


def anova_type2(
    frame: pd.DataFrame,
    response: str,
    terms: Sequence[Term] | None = None,
    factors: Sequence[str] | None = None,
) -> AnovaTable:
    """Type II ANOVA of `response` on `terms` (default: the full factorial of `factors`)."""
    if terms is None:
        if factors is None:
            raise StudyError("give the terms or the factors of the model")
        terms = all_terms(tuple(factors))
    if factors is None:
        factors = tuple(dict.fromkeys(factor for term in terms for factor in term))
    design = build_design(frame, tuple(factors))
    y = frame[response].to_numpy(dtype=float)
    return anova_type2_design(design, y, tuple(terms), title=f"ANOVA for {response}")


def anova_type2_design(
    design: Design, y: np.ndarray, terms: tuple[Term, ...], title: str
) -> AnovaTable:
    """Type II ANOVA on a prebuilt design (the elimination refits many models on one design)."""
    fits = _Fits(design, y)
    model = fits(terms)
    error_df = design.n - model.rank
    if error_df <= 0:
        raise StudyError(
            f"{title}: no residual degrees of freedom ({design.n} ratings, {model.rank} "
            "parameters); the model needs more than one rating per cell"
        )
    error_ms = model.rss / error_df
    rows = tuple(_type2_row(fits, terms, term, error_ms, error_df) for term in terms)
    total_ss = float(np.sum((y - y.mean()) ** 2))
    return AnovaTable(
        title=title,
        terms=rows,
        error=AnovaRow("Error", model.rss, error_df, mean_sq=error_ms),
        total=AnovaRow("Total", total_ss, design.n - 1),
    )


def _type2_row(fits, terms, term, error_ms, error_df) -> AnovaRow:
    reference = marginal_to(terms, term)
    without, with_term = fits(reference), fits((*reference, term))
    ss = max(without.rss - with_term.rss, 0.0)  # clip round-off below zero
    df = with_term.rank - without.rank
    return _term_row(term_name(term), ss, df, error_ms, error_df, factors=term)


class _Fits:
    """Least-squares fits of sub-models of one design, cached by their set of terms."""

    def __init__(self, design: Design, y: np.ndarray):
        self._design, self._y, self._cache = design, y, {}

    def __call__(self, terms: tuple[Term, ...]) -> LeastSquares:
        key = frozenset(terms)
        if key not in self._cache:
            self._cache[key] = least_squares(self._design.matrix(terms), self._y)
        return self._cache[key]
