"""What every ``tyre-ring`` command shares: the exit statuses and the usage error, reading a tyre and
lists from flags, checking output files, printing results (JSON, tables) and notes, and the flags
several commands take. :mod:`tyre_ring.cli` builds the commands from these.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeAlias

from ._display import Cell, Table
from .errors import InvalidParameterError
from .model import Tyre, presets
from .paper import DEFAULT_PRESET

__all__ = [
    "ANIMATION_SUFFIXES",
    "EXIT_FAILED",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_USAGE",
    "PLOT_SUFFIXES",
    "Subparsers",
    "UsageError",
    "add_depth",
    "add_dt",
    "add_integrator",
    "add_json",
    "add_output",
    "add_tyre",
    "float_list",
    "int_list",
    "load_tyre",
    "note",
    "output_file",
    "print_json",
    "print_table",
    "subcommand",
    "visual_modules",
    "wrote",
]


#: The sub-parsers of ``tyre-ring``: each command adds its own (``subcommand``).
Subparsers: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"

#: Exit statuses (documented in the epilog of ``tyre-ring --help``).
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class UsageError(InvalidParameterError):
    """A command line that cannot run as given (a malformed or contradictory flag): exit status 2."""


def load_tyre(spec: str) -> Tyre:
    path = Path(spec)
    if path.suffix in (".toml", ".json") or path.exists():
        return Tyre.load(path)
    return Tyre.preset(spec)


def int_list(text: str, what: str) -> list[int]:
    """'0,18,36' or '1-9' or '1-3,7' as a list of integers."""
    out: list[int] = []
    try:
        for part in text.split(","):
            part = part.strip()
            if "-" in part[1:]:
                lo, hi = part.split("-", 1)
                out.extend(range(int(lo), int(hi) + 1))
            else:
                out.append(int(part))
    except ValueError:
        raise UsageError(f"{what} must be integers like '0,18,36' or '1-9', got {text!r}") from None
    if not out:
        raise UsageError(f"{what} is empty")
    return out


def float_list(text: str, what: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"{what} must be numbers like '82,114,136', got {text!r}") from None
    if not values:
        raise UsageError(f"{what} is empty")
    return values


def print_json(data: Any) -> None:
    print(json.dumps(data, indent=2, allow_nan=False))


def print_table(
    headers: Sequence[str],
    rows: Sequence[Sequence[Cell]],
    formats: Sequence[str],
    *,
    align: str | None = None,
    widths: Sequence[int] | None = None,
) -> None:
    """A command's table: every row, "-" where a value is missing (JSON's null)."""
    table = Table(headers, rows, formats, align=align, widths=widths, missing="-", max_rows=None)
    print(table.text())


#: Figure formats ``--plot`` writes (by the suffix) and animation formats of ``--animate``.
PLOT_SUFFIXES = (".png", ".pdf", ".svg")
ANIMATION_SUFFIXES = (".gif", ".mp4")


def output_file(path: Path | None, suffixes: Sequence[str], flag: str) -> Path | None:
    """Check an output file's suffix before any work is done; create its folder."""
    if path is None:
        return None
    if path.suffix.lower() not in suffixes:
        raise UsageError(
            f"{flag} {path}: the name must end in {', '.join(suffixes)} (the suffix picks the format)"
        )
    if path.exists() and path.is_dir():
        raise UsageError(f"{flag} {path}: is a folder, give a file name")
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def visual_modules() -> tuple[Any, Any]:
    """tyre_ring.plot and tyre_ring.animate, or a clear error without the plot extra."""
    try:
        from . import animate, plot
    except ImportError as exc:
        raise InvalidParameterError(
            f"figures and animations need matplotlib and pillow ({exc.name} is missing): "
            "pip install 'tyre-ring[plot]'"
        ) from None
    return plot, animate


def note(line: str) -> None:
    """Progress or a note: on stderr, so that stdout holds the results only."""
    print(line, file=sys.stderr, flush=True)


def wrote(path: Path, what: str, to_stderr: bool) -> None:
    """Say where a file went: on stdout, or on stderr when stdout carries JSON."""
    print(f"wrote {what}: {path}", file=sys.stderr if to_stderr else sys.stdout)


def add_tyre(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--tyre",
        default=DEFAULT_PRESET,
        metavar="PRESET|FILE",
        help=f"a preset name ({', '.join(presets())}) or a .toml/.json tyre file (default: %(default)s)",
    )


def add_json(p: argparse.ArgumentParser, instead_of: str = "a table") -> None:
    p.add_argument("--json", action="store_true", help=f"print JSON instead of {instead_of}")


def add_output(p: argparse.ArgumentParser, flag: str, help: str) -> None:
    """A file to write (a figure or an animation), by its suffix: see :func:`output_file`."""
    p.add_argument(flag, type=Path, default=None, metavar="PATH", help=help)


def add_integrator(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--integrator",
        default="symplectic_euler",
        choices=["euler", "symplectic_euler", "exact"],
        help="time integrator (default: %(default)s)",
    )


def add_dt(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dt-s", type=float, default=None, help="time step, s (default: a safe step)")


def add_depth(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--depth-m", type=float, default=None, help="static deflection of the load, m (default 0.005)"
    )


def subcommand(
    sub: Subparsers,
    name: str,
    run: Callable[[argparse.Namespace], int],
    **options: Any,
) -> argparse.ArgumentParser:
    """The subcommand ``name`` that calls ``run``; run's docstring (one paragraph) is its description."""
    about = None if run.__doc__ is None else " ".join(run.__doc__.split())
    p = sub.add_parser(name, description=about, **options)
    p.set_defaults(func=run)
    return p
