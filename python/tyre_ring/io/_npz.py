"""NPZ (the package's own layout, or any arrays) and NPY records: reading and writing."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray
from ._files import _BINARY_MEMORY_FACTOR, _check_memory, _fail
from ._records import Record, Records

_NPZ_FORMAT = "tyre-ring records 1"
_MAX_NPY_HEADER_BYTES = 65_536  # NumPy writes a few hundred; its reader refuses more than 10 000


def _check_npy_header(p: Path, fh: IO[bytes], n_bytes: int, what: str = "the array") -> None:
    """Refuse an NPY header that declares more data than the ``n_bytes`` that hold it (before
    NumPy allocates the declared array: a forged shape must not cost gigabytes)."""
    start = fh.tell()
    version = np.lib.format.read_magic(fh)
    # the header's own length first: NumPy reads (allocates) what it declares, up to 4 GiB
    length_field = fh.read(2 if version == (1, 0) else 4)
    header_bytes = int.from_bytes(length_field, "little")
    if header_bytes > min(n_bytes, _MAX_NPY_HEADER_BYTES):
        raise _fail(p, f"{what} has a header of {header_bytes} bytes declared: not an NPY array")
    fh.seek(-len(length_field), 1)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
    else:
        shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
    declared = math.prod(shape) * dtype.itemsize
    held = n_bytes - (fh.tell() - start)
    if declared > held:
        raise _fail(
            p,
            f"{what} declares shape {shape} of {dtype} ({declared} bytes) but the file holds "
            f"{max(held, 0)} bytes of data",
        )


def _read_npy(p: Path, fs_hz: float | None) -> Records:
    with open(p, "rb") as fh:
        _check_npy_header(p, fh, p.stat().st_size)
    arr = np.load(p, allow_pickle=False)
    return _array_records(p, arr, fs_hz, None, "channel")


def _array_records(
    p: Path, arr: NDArray[Any], fs_hz: float | None, t: NDArray[Any] | None, base: str
) -> Records:
    if arr.dtype.kind not in "iuf":
        raise _fail(p, f"array of dtype {arr.dtype} is not real numbers")
    a = np.asarray(arr, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, np.newaxis]
    if a.ndim != 2 or a.size == 0:
        raise _fail(p, f"expected an array (n_times,) or (n_times, n_channels), got {arr.shape}")
    abscissa: FloatArray
    if t is not None:
        abscissa, unit = np.asarray(t, dtype=np.float64), "s"
    elif fs_hz is not None:
        abscissa, unit = np.arange(a.shape[0]) / float(fs_hz), "s"
    else:
        abscissa, unit = np.arange(a.shape[0], dtype=np.float64), "sample"
    names = [base] if a.shape[1] == 1 and base != "channel" else [f"{base} {j}" for j in range(a.shape[1])]
    return Records(
        [Record(names[j], abscissa, a[:, j], abscissa_unit=unit) for j in range(a.shape[1])],
        str(p),
    )


def _read_npz(p: Path, size: int, fs_hz: float | None) -> Records:
    try:
        with zipfile.ZipFile(p) as zf:
            total = sum(info.file_size for info in zf.infolist())
            _check_memory(p, max(total, size), _BINARY_MEMORY_FACTOR)
            for info in zf.infolist():
                if info.filename.endswith(".npy"):
                    with zf.open(info) as fh:
                        _check_npy_header(p, fh, info.file_size, f"array {info.filename[:-4]!r}")
    except zipfile.BadZipFile as exc:
        raise _fail(p, f"not a valid NPZ (zip) file: {exc}") from exc
    with np.load(p, allow_pickle=False) as z:
        keys = list(z.keys())
        if not keys:
            raise _fail(p, "the NPZ file holds no arrays")
        if "format" in keys and str(z["format"]) == _NPZ_FORMAT:
            names = [str(s) for s in z["names"]]
            kinds = [str(s) for s in z["kinds"]]
            units = [str(s) for s in z["units"]]
            ab_units = [str(s) for s in z["abscissa_units"]]
            refs = [str(s) for s in z["references"]]
            nodes = [int(v) for v in z["nodes"]]
            n = len(names)
            if not all(len(lst) == n for lst in (kinds, units, ab_units, refs, nodes)):
                raise _fail(p, "inconsistent record metadata (names, kinds, units, ... differ)")
            recs = []
            for i in range(n):
                if f"values_{i}" not in keys or f"abscissa_{i}" not in keys:
                    raise _fail(p, f"record {i} ({names[i]!r}) has no data arrays")
                recs.append(
                    Record(
                        names[i],
                        z[f"abscissa_{i}"],
                        z[f"values_{i}"],
                        kind=kinds[i],
                        unit=units[i],
                        abscissa_unit=ab_units[i],
                        node=None if nodes[i] < 0 else nodes[i],
                        reference=refs[i],
                    )
                )
            source = str(z["source"]) if "source" in keys else str(p)
            return Records(recs, source or str(p))
        tkey = next((k for k in ("t", "time") if k in keys), None)
        t = np.asarray(z[tkey]) if tkey is not None else None
        out: list[Record] = []
        for k in keys:
            if k == tkey:
                continue
            arr = np.asarray(z[k])
            if arr.ndim == 0 or arr.dtype.kind not in "iuf":
                continue
            if t is not None and arr.shape[0] != t.size:
                continue
            out.extend(_array_records(p, arr, fs_hz, t, k))
        if not out:
            raise _fail(p, "the NPZ file holds no numeric arrays usable as records")
        return Records(out, str(p))


def _write_npz(p: Path, recs: Records) -> None:
    arrays: dict[str, NDArray[Any]] = {
        "format": np.array(_NPZ_FORMAT),
        "source": np.array(recs.source),
        "names": np.array(list(recs.names), dtype=str),
        "kinds": np.array(list(recs.kinds), dtype=str),
        "units": np.array(list(recs.units), dtype=str),
        "abscissa_units": np.array([r.abscissa_unit for r in recs], dtype=str),
        "references": np.array([r.reference for r in recs], dtype=str),
        "nodes": np.array([-1 if r.node is None else r.node for r in recs], dtype=np.int64),
    }
    for i, r in enumerate(recs):
        arrays[f"abscissa_{i}"] = np.asarray(r.abscissa)
        arrays[f"values_{i}"] = np.asarray(r.values)
    with open(p, "wb") as fh:
        np.savez_compressed(fh, **arrays)  # type: ignore[arg-type]
