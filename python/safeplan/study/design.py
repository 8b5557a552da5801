"""Sum-to-zero coded design matrices and least-squares fits of factorial models.

A term is a tuple of factor names: ("plan",) is a main effect, ("plan", "speed") the
two-way interaction. Type II sums of squares compare hierarchical models, whose column
spaces do not depend on the coding, so any full-rank coding gives the same tables.
"""

import itertools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

Term = tuple[str, ...]
Levels = Mapping[str, tuple[str, ...]]  # factor -> its levels, in the order they are shown

# The paper's level orders (Sec. 6.1.1); used when a factor has exactly these levels.
KNOWN_ORDERS = (("slow", "medium", "fast"), ("PF", "S"), ("PP", "RR"))


def level_order(values: Iterable[str], given: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Levels of one factor: `given` if set, else a known order (slow, medium, fast), else
    sorted (numbers by value). Levels missing from `given` are appended, sorted."""
    observed = list(dict.fromkeys(values))
    known = next((order for order in KNOWN_ORDERS if set(order) == set(observed)), ())
    first = [level for level in (given or known) if level in observed]
    rest = sorted((level for level in observed if level not in first), key=_natural)
    return (*first, *rest)


def _natural(level: str) -> tuple:
    try:
        return (0, float(level), level)
    except ValueError:
        return (1, 0.0, level)


def factor_levels(
    frame: pd.DataFrame, factors: tuple[str, ...], given: Levels | None = None
) -> dict[str, tuple[str, ...]]:
    """`level_order` of every factor column; `given` overrides the order of some factors."""
    given = given or {}
    return {factor: level_order(frame[factor], tuple(given.get(factor, ()))) for factor in factors}


def all_terms(factors: tuple[str, ...]) -> tuple[Term, ...]:
    """Every term of the full-factorial model: main effects first, then by order."""
    return tuple(
        term
        for order in range(1, len(factors) + 1)
        for term in itertools.combinations(factors, order)
    )


def term_name(term: Term) -> str:
    """Display name as in Tables 3 and 4: ("plan", "speed") -> "Plan*Speed"."""
    return "*".join(factor[:1].upper() + factor[1:] for factor in term)


def contains(outer: Term, inner: Term) -> bool:
    """True when `outer` is a higher-order term built on `inner` (a strict superset)."""
    return set(inner) < set(outer)


def marginal_to(terms: tuple[Term, ...], term: Term) -> tuple[Term, ...]:
    """The terms that neither are nor contain `term`: the type II reference model."""
    return tuple(other for other in terms if not set(term) <= set(other))


@dataclass(frozen=True)
class Design:
    """Coded columns of every term of one ratings table, built once and sliced per model."""

    blocks: dict[Term, np.ndarray]  # term -> (n, prod(levels - 1)) coded columns
    levels: Levels  # factor -> levels, see `level_order`
    n: int  # number of ratings

    def matrix(self, terms: tuple[Term, ...]) -> np.ndarray:
        """Model matrix: intercept column, then each term's block in the given order."""
        return np.column_stack([np.ones(self.n), *(self.blocks[term] for term in terms)])


def build_design(
    frame: pd.DataFrame, factors: tuple[str, ...], levels: Levels | None = None
) -> Design:
    """Sum-to-zero code every factor and form all interaction blocks as row-wise products."""
    levels = factor_levels(frame, factors, levels)
    mains = {factor: _sum_coding(frame[factor], levels[factor]) for factor in factors}
    blocks = {}
    for term in all_terms(factors):
        block = mains[term[0]]
        for factor in term[1:]:
            block = _row_products(block, mains[factor])
        blocks[term] = block
    return Design(blocks=blocks, levels=levels, n=len(frame))


def _sum_coding(column: pd.Series, levels: tuple[str, ...]) -> np.ndarray:
    # Level j < L-1 gets a one in column j; the last level gets -1 in every column.
    codes = pd.Categorical(column, categories=levels).codes
    coded = np.zeros((len(column), len(levels) - 1))
    rows = np.arange(len(column))
    last = codes == len(levels) - 1
    coded[rows[~last], codes[~last]] = 1.0
    coded[last, :] = -1.0
    return coded


def _row_products(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    return (left[:, :, None] * right[:, None, :]).reshape(len(left), -1)


@dataclass(frozen=True)
class LeastSquares:
    """Ordinary least-squares fit of one model."""

    rss: float  # residual sum of squares
    rank: int  # rank of the model matrix = model degrees of freedom incl. intercept


def least_squares(x: np.ndarray, y: np.ndarray) -> LeastSquares:
    """Fit y ~ x; the residual is recomputed so that rank-deficient fits are handled too."""
    coef, _, rank, _ = np.linalg.lstsq(x, y, rcond=None)
    residual = y - x @ coef
    return LeastSquares(rss=float(residual @ residual), rank=int(rank))
