"""A task in words, as ``safeplan do`` prints it before planning:

segment0: move to red cup (grip)
segment1: move to Anna's right hand (interactive, release)
segment2: home (leaving Anna's right hand)
"""

from __future__ import annotations

from .resolve import Step

__all__ = ["describe_step", "describe_steps"]


def describe_step(step: Step, before: Step | None = None) -> str:
    """One segment in words: where it goes, then (interactive, grip/release; leaving ...)."""
    seg = step.segment
    if step.kind in ("home", "start"):
        words = step.where if step.kind == "home" else "back to the start"
    elif step.kind == "retract":
        words = f"retract to {step.where}"
    else:
        words = f"move to {step.where}"
    notes = ["interactive"] if seg.interactive else []
    notes += [seg.action] if seg.action != "none" else []
    if before is not None and before.segment.interactive and not seg.interactive:
        notes.append(f"leaving {before.where}")
    return words + (f" ({', '.join(notes)})" if notes else "")


def describe_steps(steps: list[Step]) -> str:
    """Every segment, one line each, numbered from 0 as ``safeplan plan`` numbers them."""
    lines = [
        f"{s.segment.name}: {describe_step(s, steps[k - 1] if k else None)}"
        for k, s in enumerate(steps)
    ]
    return "\n".join(lines)
