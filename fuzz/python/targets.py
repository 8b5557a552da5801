"""Fuzz targets of the Python package, as plain functions of the fuzzer's bytes.

`run_atheris.py` hands each to atheris (`make fuzz`); `tests/test_fuzz_corpus.py` replays
`fuzz/corpus-py/<target>/*` through the same functions in `make test`.

A target returns normally when the input is refused with the package's own error (a
`SafeplanError` subclass: SceneError, ModelError, InputError, StudyError); any other exception,
or a crash of the process, is a bug."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

import safeplan as sp
from safeplan.errors import SafeplanError
from safeplan.scene import load_scene
from safeplan.study.ratings import read_ratings
from safeplan.study.settings import StudySettings

#: Issue 16, "Tracebacks: invalid UTF-8 in a scene or CSV file (UnicodeDecodeError); deeply
#: nested TOML (RecursionError)": fixed; FUZZ_SKIP_KNOWN=1 skips them again, to fuzz an older
#: revision past its known crashes (see `_known`).
KNOWN_EXCEPTIONS: tuple[type[BaseException], ...] = (UnicodeDecodeError, RecursionError)
#: Ours: well above any real arm, below the depth at which the URDF merge overflowed the stack.
MANY_JOINTS = 2000

_DIR = Path(tempfile.mkdtemp(prefix="safeplan-fuzz-"))
_JOINT = re.compile(
    r"<joint\b.*?<parent\s+link\s*=\s*[\"']([^\"']*)[\"'].*?"
    r"<child\s+link\s*=\s*[\"']([^\"']*)[\"']",
    re.S,
)


def _known(exc: BaseException) -> bool:
    import os

    return os.environ.get("FUZZ_SKIP_KNOWN") == "1" and isinstance(exc, KNOWN_EXCEPTIONS)


def _refused(fn, *args) -> None:
    try:
        fn(*args)
    except SafeplanError:
        pass
    except KNOWN_EXCEPTIONS as exc:
        if not _known(exc):
            raise


def urdf_is_known_crash(xml: str) -> bool:
    """Issue 16, "a URDF with a cycle of fixed joints segfaults" and "30 000 fixed links hanging
    off the arm also segfault": a cycle among the joints, or thousands of them (a process
    crash cannot be caught, so these inputs are skipped until the fix is merged)."""
    import os

    if os.environ.get("FUZZ_SKIP_KNOWN") != "1":
        return False
    edges = _JOINT.findall(xml)
    if len(edges) > MANY_JOINTS or xml.count("<joint") > MANY_JOINTS:
        return True
    children: dict[str, list[str]] = {}
    for parent, child in edges:
        children.setdefault(parent, []).append(child)
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    for root in list(children):
        stack = [(root, iter(children.get(root, ())))]
        if state.get(root):
            continue
        state[root] = 1
        while stack:
            node, kids = stack[-1]
            kid = next(kids, None)
            if kid is None:
                state[node] = 2
                stack.pop()
            elif state.get(kid) == 1:
                return True
            elif not state.get(kid):
                state[kid] = 1
                stack.append((kid, iter(children.get(kid, ()))))
    # The engine reads a link as a joint's parent or child however the XML spells it; a cycle
    # the pattern above cannot see (odd quoting, entities) would crash: be conservative.
    return xml.count("<joint") != len(edges) and "fixed" in xml


def scene_loader(data: bytes) -> None:
    """A TOML scene file, loaded and built."""
    path = _DIR / "scene.toml"
    path.write_bytes(data)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = ""
    urdf = _DIR / "arm.urdf"  # what `urdf_path` last wrote, if a scene names it
    if "urdf" in text and urdf.is_file() and urdf_is_known_crash(urdf.read_text(errors="replace")):
        return
    _refused(load_scene, path)


def study_csv(data: bytes) -> None:
    """A ratings CSV, read and checked."""
    path = _DIR / "ratings.csv"
    path.write_bytes(data)
    _refused(read_ratings, path, StudySettings(mixed=False))


def urdf_path(data: bytes) -> None:
    """A URDF (first line: base and tip links), through `robots.from_urdf` as text and as a
    file, and through a scene file that names it."""
    text = data.decode("utf-8", errors="replace")
    names, _, xml = text.partition("\n")
    if urdf_is_known_crash(xml):
        return
    base, tip = ([*names.split(), "base_link", "tool0"])[:2]
    # Text that does not start with "<" is taken for a file name; a long or odd one raises
    # OSError or ValueError instead of ModelError (found here; tests/test_fuzz_findings.py).
    if not xml.lstrip().startswith("<"):
        return
    _refused(sp.robots.from_urdf, xml, base, tip)
    urdf = _DIR / "arm.urdf"
    urdf.write_text(xml, errors="replace")
    _refused(sp.robots.from_urdf, urdf, base, tip)
    scene = _DIR / "urdf-scene.toml"
    scene.write_text(f'[robot]\nurdf = "arm.urdf"\nbase = {_toml(base)}\ntip = {_toml(tip)}\n')
    _refused(load_scene, scene)


def _toml(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


TARGETS = {"scene_loader": scene_loader, "study_csv": study_csv, "urdf_path": urdf_path}
