"""A small mutation tester for the Python layer (not run in CI: it takes minutes).

Applies classic mutations one at a time with ``ast`` (flip a comparison, swap + and - or * and /,
swap ``and``/``or``, replace a numeric constant c by c + 1) to the named functions of one module, and
runs the given pytest selection against each mutant in a scratch copy of ``python/``. A mutant is
"caught" when the tests fail, "missed" when they pass, "timeout" past the time limit.

Usage (from the repository root, with the project's venv):
    python scripts/mutate_py.py python/tyre_ring/identify/peaks.py --functions _fit,_screen,identify \
        --sample 30 --seed 1 -- tests/test_identify.py
    python scripts/mutate_py.py FILE --only 3,17 -- TESTS...   # re-run chosen mutants
"""

from __future__ import annotations

import argparse
import ast
import copy
import os
import random
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CMP_SWAP: dict[type, type] = {
    ast.Lt: ast.LtE,
    ast.LtE: ast.Lt,
    ast.Gt: ast.GtE,
    ast.GtE: ast.Gt,
    ast.Eq: ast.NotEq,
    ast.NotEq: ast.Eq,
}
BIN_SWAP: dict[type, type] = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult}


def _sites(tree: ast.Module, functions: set[str]) -> list[tuple[int, str]]:
    """(node index in ast.walk order, description) of every mutable node inside the functions."""
    inside: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and (not functions or node.name in functions):
            inside.update(id(n) for n in ast.walk(node))
    out = []
    for i, node in enumerate(ast.walk(tree)):
        if id(node) not in inside:
            continue
        line = getattr(node, "lineno", 0)
        if isinstance(node, ast.Compare) and type(node.ops[0]) in CMP_SWAP:
            new = CMP_SWAP[type(node.ops[0])].__name__
            out.append((i, f"L{line}: {type(node.ops[0]).__name__} -> {new}"))
        elif isinstance(node, ast.BinOp) and type(node.op) in BIN_SWAP:
            new = BIN_SWAP[type(node.op)].__name__
            out.append((i, f"L{line}: {type(node.op).__name__} -> {new}"))
        elif isinstance(node, ast.BoolOp):
            out.append((i, f"L{line}: {type(node.op).__name__} -> swapped"))
        elif (
            isinstance(node, ast.Constant)
            and isinstance(node.value, int | float)
            and not isinstance(node.value, bool)
        ):
            out.append((i, f"L{line}: constant {node.value!r} -> {node.value!r} + 1"))
    return out


def _mutate(tree: ast.Module, index: int) -> ast.Module:
    tree = copy.deepcopy(tree)
    node = list(ast.walk(tree))[index]
    if isinstance(node, ast.Compare):
        node.ops[0] = CMP_SWAP[type(node.ops[0])]()
    elif isinstance(node, ast.BinOp):
        node.op = BIN_SWAP[type(node.op)]()
    elif isinstance(node, ast.BoolOp):
        node.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
    elif isinstance(node, ast.Constant):
        node.value = node.value + 1
    return tree


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("module", type=Path, help="e.g. python/tyre_ring/identify/peaks.py")
    ap.add_argument("--functions", default="", help="comma-separated function names (default: all)")
    ap.add_argument("--sample", type=int, default=0, help="test this many random mutants (0: all)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", default="", help="comma-separated mutant numbers to run")
    ap.add_argument("--timeout", type=float, default=120.0, help="per mutant, s")
    ap.add_argument("tests", nargs="+", help="pytest arguments (after --)")
    args = ap.parse_args()

    root = Path.cwd()
    tree = ast.parse(args.module.read_text())
    sites = _sites(tree, set(filter(None, args.functions.split(","))))
    chosen = list(range(len(sites)))
    if args.only:
        chosen = [int(s) for s in args.only.split(",")]
    elif args.sample and args.sample < len(sites):
        chosen = sorted(random.Random(args.seed).sample(chosen, args.sample))
    print(f"{len(sites)} mutants in {args.module}; running {len(chosen)}", flush=True)
    scratch = Path(tempfile.mkdtemp(prefix="mutpy-"))
    shutil.copytree(root / "python", scratch / "python")
    target = scratch / args.module
    counts = {"caught": 0, "missed": 0, "timeout": 0}
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *args.tests]
    env = {**os.environ, "PYTHONPATH": str(scratch / "python")}
    try:
        # the unmutated module, as ast.unparse writes it, must pass (and be the one imported)
        target.write_text(ast.unparse(tree))
        probe = [sys.executable, "-c", "import tyre_ring; print(tyre_ring.__file__)"]
        where = subprocess.run(probe, env=env, capture_output=True, text=True, check=True).stdout
        if not where.startswith(str(scratch)):
            raise SystemExit(f"tyre_ring is imported from {where.strip()}, not the scratch copy")
        if subprocess.run(cmd, env=env, capture_output=True, check=False).returncode != 0:
            raise SystemExit("the tests fail on the unmutated module")
        for k in chosen:
            index, what = sites[k]
            target.write_text(ast.unparse(_mutate(tree, index)))
            try:
                proc = subprocess.run(cmd, env=env, capture_output=True, timeout=args.timeout, check=False)
                status = "caught" if proc.returncode != 0 else "missed"
            except subprocess.TimeoutExpired:
                status = "timeout"
            counts[status] += 1
            print(f"#{k:3d} {status:7s} {what}", flush=True)
    finally:
        shutil.rmtree(scratch)
    done = counts["caught"] + counts["missed"]
    score = counts["caught"] / done if done else float("nan")
    print(
        f"caught {counts['caught']} missed {counts['missed']} timeout {counts['timeout']} score {score:.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
