"""The annotations' shared names: the array aliases defined once (tyre_ring._typing), and the extension's
stub typed, with no bare dict[str, Any] but in its pickling helpers, and its TypedDicts what the
extension returns."""

from __future__ import annotations

import ast
from collections.abc import Mapping
from pathlib import Path

import numpy as np

import tyre_ring as tr
from tyre_ring.rotating import RotatingTyre

PACKAGE = Path(tr.__file__).parent
ALIASES = {"FloatArray", "ComplexArray"}


def _assigned(tree: ast.Module) -> set[str]:
    names = set()
    for node in tree.body:
        if isinstance(node, ast.Assign):
            names |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names


def test_the_array_aliases_are_defined_once() -> None:
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        for name in _assigned(ast.parse(path.read_text(encoding="utf-8"))) & ALIASES:
            found.append(f"{rel}: {name}")
    assert sorted(found) == ["_typing.py: ComplexArray", "_typing.py: FloatArray"]


def test_the_stub_returns_no_bare_dict() -> None:
    tree = ast.parse(PACKAGE.joinpath("_core.pyi").read_text(encoding="utf-8"))
    loose = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name not in {"__reduce__", "_restore"}:
            if node.returns is not None and "dict[" in ast.unparse(node.returns):
                loose.append(node.name)
    assert loose == [], f"typed dicts, not dict[...], from {loose}"


def _typed_dicts() -> dict[str, dict[str, str]]:
    """The stub's TypedDicts: class name -> {key: annotation as written}."""
    tree = ast.parse(PACKAGE.joinpath("_core.pyi").read_text(encoding="utf-8"))
    return {
        node.name: {
            item.target.id: ast.unparse(item.annotation)
            for item in node.body
            if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name)
        }
        for node in tree.body
        if isinstance(node, ast.ClassDef) and any(ast.unparse(b) == "TypedDict" for b in node.bases)
    }


def _matches(value: object, annotation: str) -> bool:
    if annotation == "_Floats":
        return isinstance(value, np.ndarray) and value.dtype == np.float64
    if annotation.startswith("list["):
        item = {"list[int]": int, "list[bool]": bool}[annotation]
        return isinstance(value, list) and all(type(v) is item for v in value)
    return type(value) is {"int": int, "float": float}[annotation]


def test_the_stubs_typed_dicts_are_what_the_extension_returns() -> None:
    rotating = RotatingTyre()
    ring, k = rotating.ring, rotating.max_order + 1
    start, none = np.zeros(4 * k), np.zeros(0)
    start[8] = 1e-3  # order 2's W
    returned: dict[str, Mapping[str, object]] = {
        "_Modes": tr.Tyre.preset("pirelli-175-70-r13").ring.modes(),
        "_Waves": ring.waves([2, 3], 10.0),
        "_SteadyResponse": ring.steady_response(10.0, np.ones(k), np.zeros(k)),
        "_RotatingRun": ring.simulate(
            10.0, 1e-4, 1e-5, "exact", 1, 8, start, np.zeros(4 * k), none, none, 0.0
        ),
        "_BranchSplit": ring.split_branches(10.0, start, np.zeros(4 * k)),
    }
    stub = _typed_dicts()
    assert set(stub) == set(returned)
    for name, raw in returned.items():
        assert set(raw) == set(stub[name]), name
        for key, annotation in stub[name].items():
            assert _matches(raw[key], annotation), (
                f"{name}[{key!r}]: {annotation}, got {type(raw[key]).__name__}"
            )
