"""Errors and warnings raised by the study analysis."""

try:
    from safeplan.errors import SafeplanError
except ImportError:  # the subpackage also runs on its own, before the package exists
    SafeplanError = ValueError

# A StudyError is a ValueError (bad input) and, inside safeplan, a SafeplanError.
_BASES = (SafeplanError,) if issubclass(SafeplanError, ValueError) else (SafeplanError, ValueError)


class StudyError(*_BASES):
    """Bad ratings input or settings; the message names the CSV line and column where known."""


class StudyWarning(UserWarning):
    """Analysis goes on, but with a caveat (an unbalanced design, a mixed model that struggled)."""
