"""The Python fuzz targets' seeded corpus (`fuzz/corpus-py/<target>/*`) replayed through the
same functions that `make fuzz` hands to atheris: each input is loaded or refused with the
package's own error."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

FUZZ = Path(__file__).resolve().parents[1] / "fuzz"
sys.path.insert(0, str(FUZZ / "python"))
import targets  # noqa: E402

CASES = [
    pytest.param(name, path, id=f"{name}/{path.name}")
    for name in sorted(targets.TARGETS)
    for path in sorted((FUZZ / "corpus-py" / name).iterdir())
]


@pytest.mark.parametrize(("name", "path"), CASES)
def test_every_python_fuzz_target_passes_its_seeded_corpus(name, path):
    targets.TARGETS[name](path.read_bytes())


def test_every_python_fuzz_target_has_a_seeded_corpus():
    assert {name for name, _ in (c.values[:2] for c in CASES)} == set(targets.TARGETS)
