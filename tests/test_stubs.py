"""The type stubs of the compiled core name what the core really has."""

from __future__ import annotations

import ast
from pathlib import Path

from safeplan import _core

STUB = Path(__file__).resolve().parents[1] / "python" / "safeplan" / "_core.pyi"


def _stubbed() -> dict[str, set[str]]:
    tree = ast.parse(STUB.read_text())
    out: dict[str, set[str]] = {"": set()}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            out[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef) and n.name != "__init__"
            }
            out[""].add(node.name)
        elif isinstance(node, ast.FunctionDef):
            out[""].add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[""].add(node.target.id)
    return out


def test_every_stubbed_name_exists_in_the_core():
    for owner, names in _stubbed().items():
        target = _core if owner == "" else getattr(_core, owner)
        for name in names:
            assert hasattr(target, name), f"{owner or '_core'}.{name} is stubbed but missing"


def test_every_public_core_name_is_stubbed():
    stubbed = _stubbed()
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert public <= stubbed[""], public - stubbed[""]
    for cls in ("Robot", "CoreScene", "Trajectory"):
        members = {n for n in dir(getattr(_core, cls)) if not n.startswith("__")}
        assert members <= stubbed[cls] | {"__init__"}, members - stubbed[cls]
