"""Whole-or-nothing file writes (the package's ``safeplan.atomic``, under the names the study
code uses)."""

from safeplan.atomic import write_bytes as write_bytes_atomic
from safeplan.atomic import write_text as write_text_atomic

__all__ = ["write_bytes_atomic", "write_text_atomic"]
