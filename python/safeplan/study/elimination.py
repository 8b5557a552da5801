"""Backward elimination of insignificant terms, highest order first (Sec. 6.2, after Hicks 1993).

"Statistically insignificant factors were removed and the data re-analyzed until only
statistically significant factors remained." Each step refits the model, looks only at terms
that no remaining term contains (so the model stays hierarchical), and among those that are
not significant (p >= alpha) removes the one of highest order, the largest p breaking ties.
"""

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from .design import Term, contains, term_name

PValues = Callable[[tuple[Term, ...]], Mapping[Term, float]]


@dataclass(frozen=True)
class EliminationStep:
    """One removed term and its p-value in the model it was removed from."""

    term: str  # display name, e.g. "Plan*Task*Speed"
    p: float  # p-value at removal (>= alpha)
    factors: Term = ()

    def to_dict(self) -> dict:
        """Plain data for JSON."""
        return {"term": self.term, "p": self.p, "factors": list(self.factors)}


@dataclass(frozen=True)
class Elimination:
    """Terms that survived and the steps that removed the others, in order."""

    terms: tuple[Term, ...]
    steps: tuple[EliminationStep, ...]


def eliminate(terms: tuple[Term, ...], p_values: PValues, alpha: float) -> Elimination:
    """Remove terms one at a time until every remaining term has p < alpha."""
    current = list(terms)
    steps = []
    while current:
        candidate = _next_removal(tuple(current), p_values(tuple(current)), alpha)
        if candidate is None:
            break
        term, p = candidate
        steps.append(EliminationStep(term_name(term), p, term))
        current.remove(term)
    return Elimination(tuple(current), tuple(steps))


def _next_removal(terms, p, alpha) -> tuple[Term, float] | None:
    removable = [t for t in terms if not any(contains(other, t) for other in terms)]
    # `not p < alpha` also removes a term whose p is NaN (no information about it).
    insignificant = [t for t in removable if not p[t] < alpha]
    if not insignificant:
        return None
    worst = max(insignificant, key=lambda t: (len(t), _nan_high(p[t])))
    return worst, p[worst]


def _nan_high(p: float) -> float:
    return 2.0 if p != p else p
