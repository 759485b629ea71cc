"""The Zarr store of a sweep: its skeleton, a chunk written with its checksum, and the store read back
(:func:`open_results`) or checked (:func:`verify_results`, a :class:`StoreCheck`)."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._extras import require
from ..errors import InvalidParameterError
from .config import ANALYSES, BOOLEAN_OUTPUTS, INTEGER_OUTPUTS, UNITS, SweepSpec

#: The store's per-chunk checksums: (chunk, output) int64, 0 where none is recorded.
CHECKSUM = "chunk_checksum"


def _dtype(name: str) -> Any:
    """The stored type of an output variable."""
    return bool if name in BOOLEAN_OUTPUTS else (np.int64 if name in INTEGER_OUTPUTS else np.float64)


def _checksum(values: Any, name: str) -> int:
    """A chunk's values of one output as a non-zero 64-bit number (BLAKE2b of the type, the shape and
    the bytes in C order): what is written, and what is read back must give the same."""
    a = np.ascontiguousarray(np.asarray(values, dtype=_dtype(name)))
    digest = hashlib.blake2b(f"{a.dtype.str}{a.shape}".encode() + a.tobytes(), digest_size=8).digest()
    return int.from_bytes(digest, "little", signed=True) or 1


def _checksum_skeleton(analysis: str, n_chunks: int) -> tuple[Any, dict[str, Any]]:
    import xarray as xr

    outputs = list(ANALYSES[analysis]["outputs"])
    about = "BLAKE2b-64 of each chunk's values of each output (attrs outputs), 0: none recorded"
    array = xr.DataArray(
        np.zeros((n_chunks, len(outputs)), dtype=np.int64),
        dims=("chunk", "output"),
        attrs={"outputs": " ".join(outputs), "about": about},
    )
    return array, {"chunks": [1, len(outputs)]}


def _skeleton(spec: SweepSpec) -> Any:
    import xarray as xr

    coords: dict[str, Any] = {
        name: xr.DataArray(values, dims=(name,), attrs={"units": UNITS[name]})
        for name, values in spec.grid.items()
    }
    dims = list(spec.dims) + (["speed_kmh"] if "speed_kmh" in spec.grid else [])
    shape = [spec.grid[d].size for d in dims]
    data_vars: dict[str, Any] = {}
    encoding: dict[str, Any] = {}
    for name, (unit, extra) in ANALYSES[spec.analysis]["outputs"].items():
        full_dims = dims + list(extra)
        full_shape = shape + ([len(spec.options["orders"])] if extra else [])
        dtype = _dtype(name)
        fill = False if dtype is bool else (-1 if dtype is np.int64 else np.nan)
        data_vars[name] = xr.DataArray(
            np.full(full_shape, fill, dtype=dtype), dims=full_dims, attrs={"units": unit}
        )
        encoding[name] = {
            "chunks": [spec.block if i == 0 and spec.dims else s for i, s in enumerate(full_shape)]
        }
    if "order" in {d for v in data_vars.values() for d in v.dims}:
        coords["order"] = xr.DataArray(np.array(spec.options["orders"]), dims=("order",))
    data_vars["chunk_done"] = xr.DataArray(np.zeros(spec.n_chunks, dtype=bool), dims=("chunk",))
    encoding["chunk_done"] = {"chunks": [1]}
    checksums, encoding[CHECKSUM] = _checksum_skeleton(spec.analysis, spec.n_chunks)
    data_vars[CHECKSUM] = checksums
    ds = xr.Dataset(data_vars, coords=coords)
    ds.attrs.update(
        {
            "analysis": spec.analysis,
            "fingerprint": spec.fingerprint(),
            "chunk_size": spec.chunk_size,
            "rows_per_chunk": spec.block,
            "config": json.dumps(spec.config, default=str),
            "created_by": "tyre-ring sweep",
        }
    )
    return ds, encoding


def _prepare_store(spec: SweepSpec, out: Path) -> tuple[np.ndarray, tuple[int, ...]]:
    """Create the output (or check an existing one); return which chunks are done and intact, and
    the chunks flagged done that are damaged (to recompute). A chunk whose inputs (the grid's
    coordinates) no longer match is refused, naming it."""
    import xarray as xr

    if out.exists():
        try:
            existing = xr.open_zarr(out, consolidated=False)
        except Exception as exc:
            raise InvalidParameterError(
                f"{out}: exists but does not open as a Zarr store, so it is not a tyre-ring sweep store "
                f"(or its metadata is damaged): {exc}"
            ) from exc
        if existing.attrs.get("created_by") != "tyre-ring sweep":
            raise InvalidParameterError(f"{out}: exists but is not a tyre-ring sweep store")
        if existing.attrs.get("analysis") != spec.analysis:
            raise InvalidParameterError(
                f"{out} holds a different sweep (analysis {existing.attrs.get('analysis')!r}, not "
                f"{spec.analysis!r}): choose another output or delete it; results are not mixed"
            )
        missing = {"chunk_done", *ANALYSES[spec.analysis]["outputs"]} - set(existing.data_vars)
        if missing:
            raise InvalidParameterError(
                f"{out}: a tyre-ring sweep store without its variable(s) {', '.join(sorted(missing))} "
                "(deleted?): choose another output or delete it"
            )
        if existing.attrs.get("fingerprint") != spec.fingerprint():
            raise InvalidParameterError(
                f"{out} holds a different sweep (its configuration differs): choose another output or "
                "delete it; results are not mixed"
            )
        rows, size = existing.attrs.get("rows_per_chunk"), existing.attrs.get("chunk_size")
        if rows != spec.block:
            first = spec.dims[0] if spec.dims else "the grid"
            raise InvalidParameterError(
                f"{out} holds this sweep laid out in chunks of {size} runs ({rows} rows of {first} a "
                f"chunk), but sweep.chunk_size = {spec.chunk_size} asks for {spec.block}: the saved chunks "
                f"fix the layout. To resume, set chunk_size = {size}; to re-chunk, choose another output"
            )
        if CHECKSUM not in existing.data_vars:
            # written before chunks had checksums: none is recorded, so every chunk is recomputed
            array, encoding = _checksum_skeleton(spec.analysis, spec.n_chunks)
            # (appending writes the group's attributes: keep the store's)
            xr.Dataset({CHECKSUM: array}, attrs=dict(existing.attrs)).to_zarr(
                out, mode="a", encoding={CHECKSUM: encoding}, consolidated=True
            )
            existing = xr.open_zarr(out, consolidated=False)
        check = _check(out, existing, spec.grid, spec.block)
        if check.changed:
            raise InvalidParameterError(check.summary())
        return np.isin(np.arange(spec.n_chunks), check.intact), tuple(sorted(check.damaged))
    ds, encoding = _skeleton(spec)
    # build the empty store beside the target and rename it: the output exists whole or not at all
    staging = out.with_name(f".{out.name}.creating-{os.getpid()}")
    if staging.exists():
        shutil.rmtree(staging)
    # Zarr format 2 with consolidated metadata: xr.open_zarr opens it without a warning (the metadata
    # is fixed here; chunks only write data), and zarr 2 and 3 both read it (format 3 has no
    # consolidated metadata in its specification yet).
    ds.to_zarr(staging, mode="w-", encoding=encoding, compute=True, consolidated=True, zarr_format=2)
    staging.rename(out)
    return np.zeros(spec.n_chunks, dtype=bool), ()


def _write_chunk(spec: SweepSpec, out: Path, chunk: int, result: Mapping[str, np.ndarray]) -> None:
    import xarray as xr

    start, stop = spec.chunk_bounds(chunk)
    dims = list(spec.dims) + (["speed_kmh"] if "speed_kmh" in spec.grid else [])
    data = {}
    for name, (_, extra) in ANALYSES[spec.analysis]["outputs"].items():
        data[name] = xr.DataArray(result[name], dims=dims + list(extra))
    region = {spec.dims[0]: slice(start, stop)} if spec.dims else {}
    xr.Dataset(data).to_zarr(out, region=region or "auto", mode="r+", consolidated=False)
    # the checksums and the flag last: a chunk counts as done only once its data is on disk
    sums = np.array([[_checksum(result[name], name) for name in data]], dtype=np.int64)
    done = {
        CHECKSUM: xr.DataArray(sums, dims=("chunk", "output")),
        "chunk_done": xr.DataArray(np.array([True]), dims=("chunk",)),
    }
    xr.Dataset(done).to_zarr(out, region={"chunk": slice(chunk, chunk + 1)}, mode="r+", consolidated=False)


def open_results(path: str | Path) -> Any:
    """The results of a sweep as an xarray Dataset (lazy, from Zarr), with ``complete`` in attrs.

    Example:
        >>> import tempfile
        >>> from pathlib import Path
        >>> import tyre_ring as tr
        >>> from tyre_ring.sweep import parse_config, run_sweep
        >>> spec = parse_config({"sweep": {"analysis": "critical_speed"}, "grid": {"pressure_mpa": [0.2]}})
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     _ = run_sweep(spec, Path(folder) / "map.zarr", progress=False)
        ...     ds = open_results(Path(folder) / "map.zarr").load()
        >>> v = ds["critical_speed_kmh"]   # at the preset's own 0.2 MPa: the preset's critical speed
        >>> bool(abs(float(v[0]) - 3.6 * tr.critical_speed(tr.Tyre.preset("pirelli-175-70-r13"))) < 1e-9)
        True
        >>> v.attrs["units"], ds.attrs["complete"]
        ('km/h', True)
    """
    require("sweep", "open_results (reading a sweep store)")
    import xarray as xr

    path = Path(path)
    try:
        ds = xr.open_zarr(path, consolidated=False)
    except Exception as exc:
        raise InvalidParameterError(f"{path}: cannot open the sweep results ({exc})") from exc
    if "chunk_done" not in ds.data_vars or ds.attrs.get("created_by") != "tyre-ring sweep":
        raise InvalidParameterError(f"{path}: not a tyre-ring sweep store")
    flags = _read(ds, "chunk_done", {})  # unreadable flags (a damaged store): not complete
    ds.attrs["complete"] = not isinstance(flags, str) and bool(np.all(flags))
    return ds


@dataclass(frozen=True)
class StoreCheck:
    """What reading back every chunk of a sweep store found (:func:`verify_results`).

    Example:
        >>> check = StoreCheck(Path("map.zarr"), 3, intact=(0, 2), damaged={1: "amplitude_m ..."}, changed={})
        >>> check.ok, check.complete
        (False, False)
        >>> check.summary().startswith("map.zarr: 1 of 3 chunks are damaged: chunk 1: amplitude_m")
        True
    """

    out: Path
    n_chunks: int
    #: the chunks flagged done whose values match their checksums
    intact: tuple[int, ...]
    #: chunk -> what is wrong with a chunk flagged done (damaged, missing, no checksum): recomputable
    damaged: dict[int, str]
    #: chunk -> which input (grid coordinate) differs from the store's configuration: not healable
    changed: dict[int, str]

    @property
    def ok(self) -> bool:
        return not self.damaged and not self.changed

    @property
    def complete(self) -> bool:
        return self.ok and len(self.intact) == self.n_chunks

    def summary(self) -> str:
        """One line: what was checked, or the first few problems and the way out."""
        if self.changed:
            return (
                f"{self.out}: the inputs of {len(self.changed)} chunk(s) differ from the store's "
                f"configuration, so they cannot be recomputed in place: {_first(self.changed)}; choose "
                "another output or delete it"
            )
        if self.damaged:
            return (
                f"{self.out}: {len(self.damaged)} of {self.n_chunks} chunks are damaged: "
                f"{_first(self.damaged)}; run the same sweep (--config, --out) again to recompute them"
            )
        todo = self.n_chunks - len(self.intact)
        state = "complete" if not todo else f"{todo} not computed yet: run the sweep again to finish"
        return f"{self.out}: {len(self.intact)} of {self.n_chunks} chunks verified ({state})"

    def to_dict(self) -> dict[str, Any]:
        return {
            "out": str(self.out),
            "n_chunks": self.n_chunks,
            "intact": list(self.intact),
            "damaged": {str(c): why for c, why in sorted(self.damaged.items())},
            "changed": {str(c): why for c, why in sorted(self.changed.items())},
            "ok": self.ok,
            "complete": self.complete,
        }


def _first(problems: Mapping[int, str], shown: int = 3) -> str:
    """The first few chunks' problems, and how many more."""
    first = sorted(problems)[:shown]
    more = f" (and {len(problems) - len(first)} more)" if len(problems) > len(first) else ""
    return "; ".join(f"chunk {c}: {problems[c]}" for c in first) + more


def _read(ds: Any, name: str, index: dict[str, slice]) -> np.ndarray | str:
    """The values of ``ds[name][index]``, or why they cannot be read."""
    try:
        return np.asarray(ds[name].isel(index).values)
    except Exception as exc:  # a damaged chunk fails in the codec (blosc, zlib, ...) or in zarr
        return f"{name} cannot be read ({type(exc).__name__}: {' '.join(str(exc).split())[:120]})"


_METADATA = {".zarray", ".zattrs", ".zgroup", ".zmetadata", "zarr.json"}


def _stored_chunks(out: Path, name: str) -> set[int] | None:
    """The first chunk indices of the chunk files of variable ``name`` on disk (Zarr 2 writes
    ``<name>/3.0``, Zarr 3 ``<name>/c/3/0``), or None where the layout is not one of those. A deleted
    chunk reads back as the fill value, which a checksum of an all-fill chunk cannot tell apart."""
    folder = out / name
    if not folder.is_dir():
        return None
    found: set[int] = set()
    for f in folder.rglob("*"):
        if not f.is_file() or f.name in _METADATA:
            continue
        parts = f.relative_to(folder).parts
        key = parts[1] if parts[0] == "c" and len(parts) > 1 else parts[0].split(".")[0]
        if not key.isdigit():
            return None
        found.add(int(key))
    return found


def _chunk_file_missing(out: Path, ds: Any, name: str, c: int, rows: int, first: str | None) -> bool:
    """Variable ``name``'s chunk of sweep chunk ``c`` is not on disk (when its layout tells)."""
    var = ds[name]
    along = var.dims[0] if var.dims else None
    size = (var.encoding.get("chunks") or (None,))[0]
    if along == "chunk" and size == 1:
        index = c
    elif along is not None and along == first and size == rows:
        index = c
    else:
        return False
    stored = _stored_chunks(out, name)
    return stored is not None and index not in stored


def _check(out: Path, ds: Any, grid: Mapping[str, Any], rows: int) -> StoreCheck:
    """Read back every chunk of the open store ``ds`` against its checksum and its coordinates
    against ``grid`` (the configuration's)."""
    outputs = str(ds[CHECKSUM].attrs.get("outputs", "")).split()
    n_chunks = int(ds.sizes["chunk"])
    dims = [d for d in grid if d != "speed_kmh"]
    first = dims[0] if dims else None
    flags = _read(ds, "chunk_done", {})
    sums = _read(ds, CHECKSUM, {})
    intact: list[int] = []
    damaged: dict[int, str] = {}
    changed: dict[int, str] = {}
    whole = {}  # the coordinates every chunk depends on (not the first dimension's)
    for name, values in grid.items():
        if name == first:
            continue
        got = _read(ds, name, {})
        if isinstance(got, str) or not np.array_equal(got, np.asarray(values)):
            whole[name] = got if isinstance(got, str) else f"{name} holds {got.tolist()}, not {list(values)}"
    for c in range(n_chunks):
        at = {"chunk": slice(c, c + 1)}
        flag = _read(ds, "chunk_done", at) if isinstance(flags, str) else flags[c : c + 1]
        if (
            isinstance(flag, str)
            or not bool(flag[0])
            or _chunk_file_missing(out, ds, "chunk_done", c, rows, first)
        ):
            continue  # not done (or its flag is unreadable or gone): computed when the sweep runs
        region = {first: slice(c * rows, min((c + 1) * rows, len(grid[first])))} if first else {}
        reasons = list(whole.values())
        if first is not None:
            got = _read(ds, first, region)
            want = np.asarray(grid[first])[region[first]]
            if isinstance(got, str):
                reasons.append(got)
            elif not np.array_equal(got, want):
                reasons.append(f"{first} holds {got.tolist()}, not {want.tolist()}")
        if reasons:
            changed[c] = "; ".join(reasons)
            continue
        row = _read(ds, CHECKSUM, at) if isinstance(sums, str) else sums[c : c + 1]
        if isinstance(row, str):
            damaged[c] = row
            continue
        if _chunk_file_missing(out, ds, CHECKSUM, c, rows, first):
            damaged[c] = f"{CHECKSUM} of this chunk is missing on disk"
            continue
        problems = []
        for i, name in enumerate(outputs):
            values = _read(ds, name, region)
            if _chunk_file_missing(out, ds, name, c, rows, first):
                problems.append(f"{name} is missing on disk")
            elif isinstance(values, str):
                problems.append(values)
            elif int(row[0, i]) == 0:
                problems.append(f"{name} has no checksum recorded")
            elif _checksum(values, name) != int(row[0, i]):
                problems.append(f"{name} does not match its checksum (missing or changed on disk)")
        if problems:
            damaged[c] = "; ".join(problems)
        else:
            intact.append(c)
    return StoreCheck(out=out, n_chunks=n_chunks, intact=tuple(intact), damaged=damaged, changed=changed)


def verify_results(path: str | Path) -> StoreCheck:
    """Read back every chunk of a sweep store and check it against the checksum recorded when it was
    written, and its coordinates against the store's configuration (``tyre-ring sweep --verify``).

    Example:
        >>> import tempfile
        >>> from pathlib import Path
        >>> from tyre_ring.sweep import parse_config, run_sweep
        >>> spec = parse_config({"sweep": {"analysis": "critical_speed"}, "grid": {"pressure_mpa": [0.2]}})
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     _ = run_sweep(spec, Path(folder) / "map.zarr", progress=False)
        ...     check = verify_results(Path(folder) / "map.zarr")
        >>> check.ok, check.complete, check.summary().endswith("1 of 1 chunks verified (complete)")
        (True, True, True)
    """
    require("sweep", "verify_results (tyre-ring sweep --verify)")
    path = Path(path)
    ds = open_results(path)
    if CHECKSUM not in ds.data_vars:
        raise InvalidParameterError(
            f"{path}: written before sweep stores had checksums: its chunks cannot be verified (running "
            "the sweep again recomputes them)"
        )
    try:
        config = json.loads(ds.attrs["config"])
        grid = {name: np.asarray(values, dtype=np.float64) for name, values in config["grid"].items()}
        rows = int(ds.attrs["rows_per_chunk"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{path}: the store's configuration cannot be read ({exc})") from None
    return _check(path, ds, grid, rows)
