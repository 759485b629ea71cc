"""What every reader needs of a file: its format by content, a memory check before reading, text
decoding, and errors that name the file.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from tyre_ring.errors import InvalidParameterError

_TEXT_MEMORY_FACTOR = 6.0  # Python-level parsing of text: bytes of memory per byte of file
_BINARY_MEMORY_FACTOR = 2.0


def _available_memory_bytes() -> int | None:
    """Memory available to this process [bytes] (Linux MemAvailable), None if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def _check_memory(path: Path, n_bytes: int, factor: float) -> None:
    avail = _available_memory_bytes()
    need = n_bytes * factor
    if avail is not None and need > avail:
        raise InvalidParameterError(
            f"{path}: too big to read: reading needs about {need / 2**20:.0f} MiB "
            f"({n_bytes / 2**20:.1f} MiB of data), but only {avail / 2**20:.0f} MiB of memory "
            "is available"
        )


def _fail(path: Path, problem: str) -> InvalidParameterError:
    return InvalidParameterError(f"{path}: {problem}")


def _open_uff(p: Path) -> tuple[Any, list[int]]:
    """pyuff's reader of a UFF file and the type of each of its datasets, or an error naming the file."""
    import numpy as np
    import pyuff

    try:
        uff = pyuff.UFF(str(p))
        return uff, [int(t) for t in np.atleast_1d(uff.get_set_types())]
    except Exception as exc:
        raise _fail(p, f"not a readable UFF file: {type(exc).__name__}: {exc}") from exc


def _sniff(head: bytes) -> str:
    if head.startswith(b"PK\x03\x04") or head.startswith(b"PK\x05\x06"):
        return "npz"
    if head.startswith(b"\x93NUMPY"):
        return "npy"
    stripped = head.lstrip(b" \t\r\n")
    first = stripped.split(b"\n", 1)[0].strip()
    if first == b"-1":
        return "uff"
    return "text"


def _decode(p: Path) -> str:
    raw = p.read_bytes()
    if b"\x00" in raw[:65536]:
        raise _fail(p, "not a text file (binary content) and not a known binary format")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        try:
            return raw.decode("latin-1")
        except UnicodeDecodeError as exc:  # pragma: no cover - latin-1 decodes anything
            raise _fail(p, "not a text file") from exc
