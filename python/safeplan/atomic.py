"""Whole-or-nothing writes, used for every output safeplan writes.

A file is written to a temporary file beside its target, then renamed over it; a folder is
written into a temporary sibling folder, which then takes the old folder's place in one rename,
so readers see the old file or folder or the whole new one, never a mix.

Temporary names are ``.NAME.safeplan-tmp-PID-TOKEN[SUFFIX]`` (and ``.NAME.safeplan-old-...`` for
an old folder on its way out). A write removes its temporary files when it fails; one that was
killed leaves them, and the next write into the same folder removes those whose process ``PID``
has ended. Files and folders get the modes the umask gives (0666 and 0777 less the umask), as
``open`` and ``mkdir`` would. JSON is written strictly: non-finite floats become ``null``.
"""

from __future__ import annotations

import ctypes
import errno
import json
import math
import os
import re
import secrets
import shutil
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["clean_stale", "finite_json", "folder", "write_bytes", "write_json", "write_text"]

_TEMP = re.compile(r"^\.(?P<name>.+)\.safeplan-(?P<kind>tmp|old)-(?P<pid>\d+)-[0-9a-f]{8}")


def _temp_path(target: Path, kind: str = "tmp", suffix: str = "") -> Path:
    name = f".{target.name}.safeplan-{kind}-{os.getpid()}-{secrets.token_hex(4)}{suffix}"
    return target.with_name(name)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def clean_stale(where: str | os.PathLike) -> list[Path]:
    """Removes the temporary files and folders of ours in folder ``where`` whose writer has
    ended (a killed run); an old folder whose replacement never arrived is put back. Returns
    what it removed or put back."""
    done = []
    try:
        entries = list(Path(where).iterdir())
    except OSError:
        return done
    for entry in entries:
        m = _TEMP.match(entry.name)
        if m is None or _alive(int(m["pid"])):
            continue
        home = entry.with_name(m["name"])
        try:
            if m["kind"] == "old" and entry.is_dir() and not home.exists():
                os.rename(entry, home)
            else:
                _remove(entry)
        except OSError:
            continue  # another cleaner got there first
        done.append(entry)
    return done


def _create(path: Path) -> None:
    # O_EXCL on a fresh name; 0o666 so that the umask decides the mode, as for open().
    os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))


def write_with(path: str | os.PathLike, write: Callable[[str], object]) -> Path:
    """Calls ``write(tmp_path)`` (e.g. ``fig.savefig``) and moves the result to ``path``;
    on any error the temporary file is removed and ``path`` is left as it was."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(target.parent)
    # The temporary file keeps the target's suffix: writers such as imageio pick the format
    # from it.
    tmp = _temp_path(target, suffix=target.suffix)
    try:
        _create(tmp)
        write(str(tmp))
        os.replace(tmp, target)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise _about(e, target) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target


def _about(e: OSError, target: Path) -> OSError:
    """``e`` naming ``target`` instead of our temporary file."""
    if e.filename is None or ".safeplan-" in os.fspath(e.filename):
        return OSError(e.errno, e.strerror or str(e), str(target))
    return e


def write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Writes ``data`` to ``path``, whole or not at all (flushed to disk before the rename)."""

    def write(tmp: str) -> None:
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())

    return write_with(path, write)


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Writes UTF-8 ``text`` to ``path``, whole or not at all (no newline translation)."""
    return write_bytes(path, text.encode("utf-8"))


def finite_json(value):
    """``value`` with every non-finite float (NaN, +-inf) replaced by None, so that it is
    valid JSON (RFC 8259 has no NaN or Infinity); dicts, lists and tuples are walked."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_json(v) for v in value]
    return value


def write_json(path: str | os.PathLike, value, indent: int = 1) -> Path:
    """Writes ``value`` as strict JSON (non-finite floats as ``null``), whole or not at all."""
    text = json.dumps(finite_json(value), indent=indent, allow_nan=False)
    return write_text(path, text + "\n")


def _check_replaceable(target: Path, owns: tuple[str, ...]) -> None:
    if not target.exists():
        return
    if not target.is_dir():
        raise FileExistsError(errno.EEXIST, "exists and is not a folder", str(target))
    if Path.cwd().resolve().is_relative_to(target.resolve()):
        raise FileExistsError(errno.EBUSY, "is the current folder or holds it", str(target))
    foreign = sorted(e.name for e in target.iterdir() if not any(e.match(g) for g in owns))
    if foreign:
        raise FileExistsError(
            errno.ENOTEMPTY,
            f"holds {foreign[0]!r}, which this command does not write; not replacing the "
            "folder (remove it or pick another)",
            str(target),
        )


def _exchange(a: Path, b: Path) -> bool:
    """Swaps two paths in one step (Linux renameat2 RENAME_EXCHANGE); False when the system
    or the file system cannot."""
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), str(b))


def _swap_in(tmp: Path, target: Path, owns: tuple[str, ...]) -> None:
    """Puts the finished folder ``tmp`` at ``target`` and removes the old one (best effort:
    what a failed removal leaves, the next run's ``clean_stale`` removes)."""
    if not target.exists():
        os.rename(tmp, target)
        return
    _check_replaceable(target, owns)  # again: it may have appeared while we wrote
    if _exchange(tmp, target):
        shutil.rmtree(tmp, ignore_errors=True)  # now the old folder
        return
    old = _temp_path(target, kind="old")
    os.rename(target, old)
    try:
        os.rename(tmp, target)
    except BaseException:
        os.rename(old, target)
        raise
    shutil.rmtree(old, ignore_errors=True)


@contextmanager
def folder(path: str | os.PathLike, owns: Iterable[str] = ()) -> Iterator[Path]:
    """Writes a whole output folder: yields a fresh temporary sibling of ``path`` to write
    into and, when the block ends without error, puts it at ``path`` in one rename; the old
    folder is then deleted. On an error, or a kill, ``path`` keeps its old content.

    owns: glob patterns of the entries the command writes (``"segment*.csv"``). An existing
    ``path`` is replaced only if every entry in it matches one, so that no one's own files are
    deleted; otherwise FileExistsError, as for the current folder or a file at ``path``."""
    target = Path(path)
    if target.is_symlink():
        target = target.resolve()
    owns = tuple(owns)
    _check_replaceable(target, owns)
    target.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(target.parent)
    tmp = _temp_path(target)
    try:
        os.mkdir(tmp, 0o777)
    except OSError as e:
        raise _about(e, target) from None
    try:
        yield tmp
        _swap_in(tmp, target, owns)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
