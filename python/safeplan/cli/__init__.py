"""The ``safeplan`` command line: the face of the library, one module per command.

Each command is a module of this package exposing ``main(argv: list[str]) -> int`` wrapped in
``@command(NAME)`` (which turns errors into one line on standard error and an exit status).
To add a command, write ``safeplan/cli/NAME.py`` so, and add one line to ``COMMANDS``: the
dispatcher and ``safeplan --help`` read that table and nothing else.

Errors are one line on standard error, "safeplan COMMAND: error: ...", never a traceback.
Exit statuses: see ``EXIT_STATUSES``. A folder an output goes to (plan, demo, study --out) is
written whole: a run writes a temporary folder beside it and renames it into place, so a
killed run leaves the old one.
"""

from __future__ import annotations

import argparse
import functools
import importlib
import os
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..errors import SafeplanError

EXIT_OK = 0
EXIT_BAD_INPUT = 1
EXIT_USAGE = 2
EXIT_OUTPUT = 3
EXIT_NOT_SOLVED = 4
EXIT_INTERRUPTED = 130
#: 128 + SIGPIPE, what a shell reports for a process its reader stopped (``... | head``).
EXIT_BROKEN_PIPE = 141

#: What each exit status means, as ``safeplan --help`` prints it.
EXIT_STATUSES = (
    (EXIT_OK, "done"),
    (
        EXIT_BAD_INPUT,
        "bad input: a scene file, a setting, a ratings CSV or a command (do) that is not "
        "valid (check: a scene that is not valid)",
    ),
    (EXIT_USAGE, "bad usage: an unknown command or option"),
    (EXIT_OUTPUT, "an output (or another file) could not be written or read"),
    (
        EXIT_NOT_SOLVED,
        "plan, do: a segment was not solved: no_path, no_safe_path, budget_exhausted, "
        "local_minimum or unreachable (its paths are written all the same)",
    ),
    (EXIT_INTERRUPTED, "interrupted (Ctrl-C)"),
    (EXIT_BROKEN_PIPE, "the reader of standard output stopped (... | head); nothing printed"),
)


@dataclass(frozen=True)
class Command:
    """One ``safeplan`` subcommand: the module that runs it and one line of help."""

    #: Module exposing ``main(argv: list[str]) -> int``, e.g. ``"safeplan.cli.plan"``.
    module: str
    #: Usage, as ``safeplan --help`` shows it (``NAME ARGS``).
    usage: str
    #: What the command does, in one line.
    summary: str


#: Every subcommand, by name, in the order ``safeplan --help`` lists them.
COMMANDS: dict[str, Command] = {
    "check": Command("safeplan.cli.check", "check SCENE...", "validate scene files, summarise"),
    "show": Command("safeplan.cli.show", "show SCENE --out PNG", "draw a scene as planned"),
    "plan": Command("safeplan.cli.plan", "plan SCENE --out DIR", "plan the scene's task"),
    "do": Command("safeplan.cli.do", 'do SCENE "COMMAND" --out DIR', "plan a spoken command"),
    "demo": Command("safeplan.cli.demo", "demo --out DIR", "the paper's simulations"),
    "study": Command("safeplan.cli.study", "study ...", "the user-study analysis (Sec. 6.2)"),
    "bench": Command("safeplan.cli.bench", "bench WHAT", "benchmarks printed beside a peer"),
    "view": Command("safeplan.cli.view", "view SCENE --out HTML", "a 3-D viewer page of its plans"),
    "run": Command(
        "safeplan.cli.run", "run SCENE --motion M --out DIR", "execute next to a moving person"
    ),
}


def error(command: str, message: str) -> None:
    """Prints ``safeplan COMMAND: error: MESSAGE`` on standard error, on one line (``safeplan:
    error: ...`` when ``command`` is empty)."""
    line = " ".join(str(message).split())
    prog = f"safeplan {command}" if command else "safeplan"
    print(f"{prog}: error: {line}", file=sys.stderr)


def plain(doc: str | None) -> str:
    """A docstring as plain text for ``--help``: ````x````, ```x``` and ``:role:`x``` read x."""
    text = re.sub(r":\w+:`~?([^`]+)`", r"\1", doc or "")
    return re.sub(r"``?([^`]+)``?", r"\1", text).strip()


#: Suffixes of files; an output folder (``--out DIR``) with one of these is refused.
FILE_SUFFIXES = frozenset(
    ".csv .gif .htm .html .json .md .pdf .png .svg .toml .txt .yaml .yml".split()
)


def out_folder(value: str) -> str:
    """argparse ``type`` of an ``--out DIR``: refuses a name with a file's suffix (``plan
    --out x.json`` is a folder named x.json, most likely a mistake)."""
    suffix = Path(value).suffix.lower()
    if suffix in FILE_SUFFIXES:
        raise argparse.ArgumentTypeError(
            f"{value!r} ends in {suffix}: --out names a folder, which gets several files"
        )
    return value


def out_file(*suffixes: str) -> Callable[[str], str]:
    """argparse ``type`` of an ``--out FILE`` whose suffix picks the format: one of
    ``suffixes``, else refused."""

    def check(value: str) -> str:
        if Path(value).suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(
                f"{value!r}: the suffix picks the format; expected one of {', '.join(suffixes)}"
            )
        return value

    return check


def os_message(err: OSError) -> str:
    """An OSError as "PATH: reason" (no errno, no traceback)."""
    reason = err.strerror or str(err)
    return f"{err.filename}: {reason}" if err.filename else reason


def _silence_stdout() -> None:
    """Points standard output at the null device, so that the interpreter's last flush does
    not fail again on the closed pipe (the recipe of Python's ``signal`` documentation)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # not a real file (a test's capture)
        pass


def command(name: str) -> Callable:
    """Wraps a subcommand's ``main(argv)``: SafeplanError exits 1, OSError 3, Ctrl-C 130,
    each with one line on standard error; a closed standard output (``| head``) exits 141
    quietly."""

    def wrap(main: Callable[..., int | None]) -> Callable[..., int]:
        @functools.wraps(main)
        def run(*args, **kwargs) -> int:
            try:
                status = int(main(*args, **kwargs) or 0)
                sys.stdout.flush()  # a closed pipe shows here, not at exit
                return status
            except BrokenPipeError:
                _silence_stdout()
                return EXIT_BROKEN_PIPE
            except SafeplanError as e:
                error(name, str(e))
                return EXIT_BAD_INPUT
            except OSError as e:
                error(name, os_message(e))
                return EXIT_OUTPUT
            except KeyboardInterrupt:
                error(name, "interrupted")
                return EXIT_INTERRUPTED

        return run

    return wrap


def _top(argv: list[str]) -> int:
    """``safeplan``, ``safeplan --help``, ``safeplan --version``."""
    if argv and argv[0] in ("-V", "--version"):
        print(version())
        return EXIT_OK
    print(usage(), file=sys.stdout if argv else sys.stderr)
    return EXIT_OK if argv else EXIT_USAGE


def usage() -> str:
    """The text of ``safeplan --help``: commands, then exit statuses (plain text)."""
    width = max(len(c.usage) for c in COMMANDS.values())
    lines = ["usage: safeplan [--help | --version] COMMAND [ARGS...]", "", "commands:"]
    lines += [f"  safeplan {c.usage:<{width}}  {c.summary}" for c in COMMANDS.values()]
    lines += ["", "exit statuses:"]
    lines += [f"  {code:>3}  {meaning}" for code, meaning in EXIT_STATUSES]
    lines += ["", "safeplan COMMAND --help describes each command."]
    return "\n".join(lines)


def version() -> str:
    """``safeplan X.Y.Z``: the version of the package and its engine (one build)."""
    from .. import __version__

    return f"safeplan {__version__}"


def main(argv: list[str] | None = None) -> int:
    """Runs ``safeplan ARGV``; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "-V", "--version"):
        return command("")(_top)(argv)
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        error("", f"unknown command {name!r}; expected one of {', '.join(COMMANDS)}")
        return EXIT_USAGE
    run = importlib.import_module(COMMANDS[name].module).main
    return command(name)(run)(rest)
