"""The annotations' shared names: the array aliases defined once (tyre_ring._typing)."""

from __future__ import annotations

import ast
from pathlib import Path

import tyre_ring as tr

PACKAGE = Path(tr.__file__).parent
ALIASES = {"FloatArray", "ComplexArray"}

# Modules that still define an alias of their own; each leaves this list when it imports from _typing.
NOT_YET = {"bench.py", "identify.py", "rotating.py", "stepper.py", "live/session.py"}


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
        if rel in NOT_YET:
            continue
        for name in _assigned(ast.parse(path.read_text(encoding="utf-8"))) & ALIASES:
            found.append(f"{rel}: {name}")
    assert sorted(found) == ["_typing.py: ComplexArray", "_typing.py: FloatArray"]
