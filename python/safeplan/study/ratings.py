"""Read and check long-format ratings: one row per subject and trial, one column per response."""

import csv
import io
import math
import os
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from .design import Levels, factor_levels
from .errors import StudyError, StudyWarning
from .settings import StudySettings

HEADER_LINE = 1  # CSV line of the column names; data starts on line 2


def read_ratings(path: str | os.PathLike, settings: StudySettings) -> pd.DataFrame:
    """Read a ratings CSV and check it; errors name the 1-based CSV line and the column."""
    source = Path(path)
    text = _read_text(source)
    try:
        frame, lines = _parse(csv.reader(io.StringIO(text, newline="")), source.name)
    except csv.Error as err:
        raise StudyError(f"{source.name}: malformed CSV: {err}") from err
    return check_ratings(frame, settings, lines=lines, source=source.name)


def _read_text(source: Path) -> str:
    """The file as UTF-8 text (a byte-order mark is skipped); bad bytes name their line."""
    try:
        data = source.read_bytes()
    except OSError as err:
        raise StudyError(f"cannot read ratings {source}: {err.strerror}") from err
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        bad = data[err.start : err.start + 1]
        raise StudyError(f"{source.name} line {line}: not UTF-8 text (byte {bad!r})") from None


def _parse(reader, name: str) -> tuple[pd.DataFrame, list[int]]:
    header = next(reader, None)
    if header is None:
        raise StudyError(f"{name}: the file is empty; expected a header line")
    header = [column.strip() for column in header]
    records, lines = [], []
    for record in reader:
        if not any(field.strip() for field in record):
            continue  # blank line
        if len(record) > len(header):
            raise StudyError(
                f"{name} line {reader.line_num}: {len(record)} fields, header has {len(header)}"
            )
        records.append(record + [""] * (len(header) - len(record)))
        lines.append(reader.line_num)
    return pd.DataFrame(records, columns=header, dtype=object), lines


def check_ratings(
    frame: pd.DataFrame,
    settings: StudySettings,
    lines: list[int] | None = None,
    source: str = "ratings",
) -> pd.DataFrame:
    """Return the columns the analysis needs, factors as text and responses as floats.

    `lines` gives the CSV line of each row; without it, row i is taken to be on line i + 2.
    Raises `StudyError` on a missing column, an empty field, a non-numeric rating, a rating
    off the scale, a factor with one level, or a factor-level combination with no ratings;
    warns (`StudyWarning`) when cells hold different numbers of ratings.
    """
    if lines is None:
        lines = [index + HEADER_LINE + 1 for index in range(len(frame))]
    _check_columns(frame, settings, source)
    if frame.empty:
        raise StudyError(f"{source}: no ratings after the header line")
    out = pd.DataFrame(index=pd.RangeIndex(len(frame)))
    for column in (settings.subject, *settings.factors):
        out[column] = _labels(frame[column].to_numpy(), column, lines, source)
    for column in settings.responses:
        out[column] = _ratings(frame[column].to_numpy(), column, settings.scale, lines, source)
    _check_design(out, settings, source)
    return out


def _check_columns(frame: pd.DataFrame, settings: StudySettings, source: str) -> None:
    missing = [column for column in settings.columns if column not in frame.columns]
    if missing:
        found = ", ".join(map(str, frame.columns)) or "none"
        raise StudyError(
            f"{source} line {HEADER_LINE}: missing column(s) {', '.join(missing)}; found: {found}"
        )


def _is_empty(value) -> bool:
    if value is None:
        return True
    if isinstance(value, float) and math.isnan(value):
        return True
    return isinstance(value, str) and not value.strip()


def _where(source: str, line: int, column: str) -> str:
    return f"{source} line {line}, column {column!r}"


def _labels(values: np.ndarray, column: str, lines: list[int], source: str) -> np.ndarray:
    for value, line in zip(values, lines, strict=True):
        if _is_empty(value):
            raise StudyError(f"{_where(source, line, column)}: empty value")
    return np.array([str(value).strip() for value in values], dtype=object)


def _ratings(values, column, scale, lines, source) -> np.ndarray:
    low, high = scale
    out = np.empty(len(values))
    for i, (value, line) in enumerate(zip(values, lines, strict=True)):
        if _is_empty(value):
            raise StudyError(f"{_where(source, line, column)}: empty rating")
        rating = _number(value)
        if rating is None:
            raise StudyError(f"{_where(source, line, column)}: {value!r} is not a number")
        if not low <= rating <= high:
            raise StudyError(
                f"{_where(source, line, column)}: rating {value} is outside the scale "
                f"{low:g}..{high:g}"
            )
        out[i] = rating
    return out


def _number(value) -> float | None:
    try:
        rating = float(str(value).strip()) if isinstance(value, str) else float(value)
    except (TypeError, ValueError):
        return None
    return rating if math.isfinite(rating) else None


def _check_design(frame: pd.DataFrame, settings: StudySettings, source: str) -> None:
    for factor in settings.factors:
        levels = pd.unique(frame[factor])
        if len(levels) < 2:
            raise StudyError(
                f"{source}: factor {factor!r} has one level ({levels[0]}); ANOVA needs two or more"
            )
    counts = cell_counts(frame, factor_levels(frame, settings.factors, settings.levels))
    empty = counts[counts["n"] == 0]
    if not empty.empty:
        cell = ", ".join(f"{f}={empty.iloc[0][f]}" for f in settings.factors)
        raise StudyError(
            f"{source}: no ratings for the cell {cell} ({len(empty)} empty cell(s) in all); "
            "the full-factorial model needs every combination of factor levels"
        )
    if counts["n"].nunique() > 1:
        warnings.warn(
            f"{source}: unbalanced design, {counts['n'].min()} to {counts['n'].max()} ratings "
            "per cell; using type II sums of squares, which then do not add up to the total",
            StudyWarning,
            stacklevel=3,
        )


def cell_grid(levels: Levels) -> pd.MultiIndex:
    """Every combination of factor levels, first factor slowest."""
    return pd.MultiIndex.from_product(list(levels.values()), names=list(levels))


def cell_counts(frame: pd.DataFrame, levels: Levels) -> pd.DataFrame:
    """Number of rows in every combination of factor levels."""
    grid = cell_grid(levels)
    counts = frame.groupby(list(levels), sort=False).size().reindex(grid, fill_value=0)
    return counts.rename("n").reset_index()
