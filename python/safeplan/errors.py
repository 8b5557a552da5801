"""Exceptions of safeplan. Invalid input raises, naming the field and the value; a search that
finds no path is not an exception but a result with a status.

Every error is raised where it is found, in one line::

    raise invalid(SceneError, "radius", r, "must be finite and > 0")

``invalid`` builds the exception (message ``field = value: reason``, with ``.field`` and
``.value`` set) and returns it; the ``raise`` at the call site is what ends the function, so
readers and type checkers see the exit.
"""

from __future__ import annotations

from typing import TypeVar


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


class CommandError(InputError):
    """A command (``safeplan.interpret``) that cannot be read or carried out: an unknown or
    ambiguous word, or an impossible action. The message is the answer to the person ("no
    object 'cupp'; did you mean 'cup'?"); ``field`` names the word's role (verb, object,
    person, place, command) and ``value`` the words."""


def refused(field: str, value: str, message: str) -> CommandError:
    """The CommandError saying ``message`` about the words ``value`` in the role ``field``;
    the caller raises it."""
    err = CommandError(message)
    err.field, err.value = field, repr(value)
    return err


E = TypeVar("E", bound=SafeplanError)


def invalid(cls: type[E], field: str, value: object, reason: str) -> E:
    """The error ``cls`` saying ``field = value: reason``, with ``.field = field`` and
    ``.value = repr(value)``; the caller raises it: ``raise invalid(InputError, ...)``."""
    err = cls(f"{field} = {value!r}: {reason}")
    err.field, err.value = field, repr(value)
    return err
