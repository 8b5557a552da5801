"""Exceptions of safeplan. Invalid input raises, naming the field and the value; a search that
finds no path is not an exception but a result with a status."""

from __future__ import annotations


class SafeplanError(Exception):
    """Base of every safeplan error. ``field`` and ``value`` name what was rejected, when known."""

    field: str | None = None
    value: str | None = None


class ModelError(SafeplanError, ValueError):
    """A robot model (DH table, URDF, mass properties, limits) that is not valid."""


class InputError(SafeplanError, ValueError):
    """An argument of a call (a configuration, a limit, a setting) that is out of range."""


class SceneError(SafeplanError, ValueError):
    """A scene (file, obstacles, people, task) that is not valid."""


def _raise(cls: type[SafeplanError], field: str, value: object, reason: str) -> None:
    err = cls(f"{field} = {value!r}: {reason}")
    err.field, err.value = field, repr(value)
    raise err
