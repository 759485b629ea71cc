"""Measured and simulated records: read and write CSV, NPZ, NPY, UFF dataset 58 (ASCII and binary
58b)
and the complex-FRF text files of hammer tests.

A :class:`Record` is one function record as a modal analyser stores it: its abscissa (time [s] or
frequency [Hz]), its values (real or complex), its kind (``"time"``, ``"frf"``, ``"psd"``,
``"spectrum"``, ... from the UFF function type), its unit and its name. :class:`Records` is a
sequence of them (``len()`` is the number of function records); time records of one length and step
stack to an array (n_times, n_channels) with :meth:`Records.stack`.

Formats (:func:`read_records` chooses by the file's content, not only its name):

* **CSV** (``.csv``; also whitespace-, tab- or semicolon-separated text). Optional comment lines
  starting with ``#``; ``# kind: frf`` sets the kind of frequency records (default ``spectrum``),
  ``# reference: NAME`` their reference channel. Then a header line with one name per column, each
  with its unit in brackets, ``time [s],element 0 [m/s^2],hammer force [N]``. The first column is
  the abscissa when it is named ``time``/``t`` (kind ``time``) or ``frequency``/``freq``/``f`` (a
  frequency record); otherwise every column is a channel and the abscissa is the sample index
  (give ``fs_hz``). Complex values take two columns, ``NAME [UNIT] (re)`` and ``NAME [UNIT] (im)``.
  Without a header line, every column is a time channel sampled at ``fs_hz``. Every row must have
  every column, every cell a finite number.
* **NPZ** (``.npz``) written by :func:`write_records`: arrays ``abscissa_<i>``, ``values_<i>`` and
  string arrays ``names, kinds, units, abscissa_units, references``, int array ``nodes`` (-1: none),
  ``format = "tyre-ring records 1"``; no pickles. Any other ``.npz`` is read as time records if it
  has an array ``t`` or ``time`` (each other array of that length, 1-D or (n_times, n_channels), is
  a channel, named after the key), else as channels sampled at ``fs_hz``.
* **NPY**: one (n_times,) or (n_times, n_channels) array of time channels sampled at ``fs_hz``.
* **UFF dataset 58 / 58b** (``.uff``, ``.unv``) through pyuff: every dataset 58 is one record; other
  datasets (geometry, units, ...) are ignored; a file without any dataset 58 is refused.
* **FRF text** (as the pyuff sample ``meas_point_*.txt``): one complex number per line in Python
  syntax ``(a+bj)``: one FRF record at ``f0_hz + k * df_hz`` (default 0, 1, 2, ... Hz), see
  :func:`read_frf_text`. :func:`read_records` recognises it by content.

Every failure to read raises :class:`~tyre_ring.errors.InvalidParameterError` naming the file and
the problem (empty, ragged, non-numeric, no function records, not a known format, too big for the
available memory: the size is checked before reading).
"""

from __future__ import annotations

import csv
import io as _stdio
import math
import os
import re
import zipfile
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeAlias, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tyre_ring.errors import InvalidParameterError

__all__ = [
    "KINDS",
    "Record",
    "Records",
    "read_frf_text",
    "read_records",
    "records_from_run",
    "write_records",
]

FloatArray: TypeAlias = NDArray[np.float64]
PathLike: TypeAlias = "str | os.PathLike[str]"

#: UFF function type → record kind (UFF dataset 58, record 6, field 1).
UFF_FUNCTION_KINDS: dict[int, str] = {
    0: "general",
    1: "time",
    2: "auto_spectrum",
    3: "cross_spectrum",
    4: "frf",
    5: "transmissibility",
    6: "coherence",
    7: "auto_correlation",
    8: "cross_correlation",
    9: "psd",
    10: "esd",
    11: "probability_density",
    12: "spectrum",
    13: "cumulative_distribution",
    14: "peaks_valley",
    15: "stress_cycles",
    16: "strain_cycles",
    17: "orbit",
    18: "mode_indicator",
    19: "force_pattern",
    20: "partial_power",
    21: "partial_coherence",
    22: "eigenvalue",
    23: "eigenvector",
    24: "shock_response_spectrum",
    25: "fir_filter",
    26: "multiple_coherence",
    27: "order_function",
    28: "phase_compensation",
}
#: Every record kind.
KINDS: frozenset[str] = frozenset(UFF_FUNCTION_KINDS.values())
_KIND_TO_UFF = {v: k for k, v in UFF_FUNCTION_KINDS.items()}
_PYUFF_WRITABLE = {0, 1, 2, 3, 4, 6, 9}
_TIME_UNITS = {"s", "sec", "second", "seconds"}
_NPZ_FORMAT = "tyre-ring records 1"
_UFF_MARK = "tyre-ring kind="
#: unit label → UFF specific data type (ordinate or abscissa), for files other programs read well.
_UFF_DATA_TYPES = {"m": 8, "m/s": 11, "m/s^2": 12, "N": 13, "Pa": 15, "s": 17, "Hz": 18}
_TEXT_MEMORY_FACTOR = 6.0  # Python-level parsing of text: bytes of memory per byte of file
_BINARY_MEMORY_FACTOR = 2.0


# --------------------------------------------------------------------------------------------------
# Record and Records
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Record:
    """One function record.

    Attributes:
        name: channel name, e.g. ``"element 18"``.
        abscissa: (n,) increasing abscissa: time [s] for time records, frequency [Hz] otherwise
            (or the sample index when the sample rate is unknown: ``abscissa_unit == "sample"``).
        values: (n,) float64 or complex128 values.
        kind: one of :data:`KINDS` (``"time"``, ``"frf"``, ``"psd"``, ``"spectrum"``, ...).
        unit: unit of the values, e.g. ``"m/s^2"``, ``"N"``, ``"(m/s^2)/N"`` (free text).
        abscissa_unit: ``"s"``, ``"Hz"`` or ``"sample"``.
        node: measurement point (UFF response node; the ring element for simulated records).
        reference: name of the reference (input) channel of an FRF or cross function.

    The arrays are read-only copies.

    Example:
        >>> r = Record("element 0", np.arange(4) / 100.0, np.ones(4), unit="m/s^2")
        >>> r.fs_hz, len(r)
        (100.0, 4)
    """

    name: str
    abscissa: FloatArray
    values: NDArray[Any]
    kind: str = "time"
    unit: str = ""
    abscissa_unit: str = "s"
    node: int | None = None
    reference: str = ""
    _step: float | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        try:
            x = np.array(self.abscissa, dtype=np.float64)
            v_in = np.asarray(self.values)
            v = (
                np.array(v_in, dtype=np.complex128)
                if np.iscomplexobj(v_in)
                else np.array(v_in, dtype=np.float64)
            )
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError(f"record {self.name!r}: not numeric: {exc}") from exc
        if x.ndim != 1 or v.ndim != 1:
            raise InvalidParameterError(
                f"record {self.name!r}: abscissa and values must be 1-D, got shapes {x.shape} and {v.shape}"
            )
        if x.size != v.size:
            raise InvalidParameterError(
                f"record {self.name!r}: abscissa has {x.size} points but values has {v.size}"
            )
        if x.size == 0:
            raise InvalidParameterError(f"record {self.name!r} is empty")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
            raise InvalidParameterError(f"record {self.name!r} contains NaN or infinite values")
        if x.size > 1 and np.any(np.diff(x) <= 0.0):
            raise InvalidParameterError(f"record {self.name!r}: abscissa is not increasing")
        if self.kind not in KINDS:
            raise InvalidParameterError(
                f"record {self.name!r}: unknown kind {self.kind!r}; known: {sorted(KINDS)}"
            )
        x.setflags(write=False)
        v.setflags(write=False)
        object.__setattr__(self, "abscissa", x)
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "name", str(self.name))
        object.__setattr__(self, "unit", str(self.unit))
        step: float | None = None
        if x.size > 1:
            d = np.diff(x)
            mean = float(d.mean())
            if float(np.max(np.abs(d - mean))) <= 1e-6 * mean + 1e-12 * float(np.max(np.abs(x))):
                step = (float(x[-1]) - float(x[0])) / (x.size - 1)
        object.__setattr__(self, "_step", step)

    def __len__(self) -> int:
        return int(self.values.size)

    @property
    def is_complex(self) -> bool:
        """True when the values are complex."""
        return bool(np.iscomplexobj(self.values))

    @property
    def step(self) -> float | None:
        """Uniform abscissa step (s or Hz), None if the spacing is not uniform."""
        return self._step

    @property
    def fs_hz(self) -> float | None:
        """Sample rate [Hz] of a uniformly sampled time record in seconds, else None."""
        if self.kind != "time" or self.abscissa_unit != "s" or self._step is None:
            return None
        return 1.0 / self._step


class Records(Sequence[Record]):
    """An ordered collection of :class:`Record` (a file's function records).

    ``len(records)`` is the number of function records; index by position or by name.

    Example:
        >>> recs = Records.from_array(np.zeros((100, 2)), 1000.0, names=["a", "b"], unit="m/s^2")
        >>> len(recs), recs.names, recs.stack().shape, recs.fs_hz
        (2, ('a', 'b'), (100, 2), 1000.0)
    """

    def __init__(self, records: Iterable[Record], source: str = "") -> None:
        self._records: tuple[Record, ...] = tuple(records)
        for r in self._records:
            if not isinstance(r, Record):
                raise InvalidParameterError(f"Records holds Record objects, got {type(r).__name__}")
        self.source = str(source)

    @classmethod
    def from_array(
        cls,
        values: ArrayLike,
        fs_hz: float,
        *,
        names: Sequence[str] | None = None,
        unit: str | Sequence[str] = "",
        t0: float = 0.0,
        source: str = "",
    ) -> Records:
        """Time records from an array (n_times,) or (n_times, n_channels) sampled at ``fs_hz`` [Hz],
        first sample at ``t0`` [s]. Names default to ``"channel 0"``, ``"channel 1"``, ...

        Example:
            >>> float(Records.from_array(np.zeros(8), 8.0)[0].abscissa[-1])
            0.875
        """
        arr = np.asarray(values, dtype=np.float64)
        if arr.ndim == 1:
            arr = arr[:, np.newaxis]
        if arr.ndim != 2:
            raise InvalidParameterError(f"values must be 1-D or 2-D, got shape {arr.shape}")
        try:
            fs = float(fs_hz)
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError(f"fs_hz must be a number, got {fs_hz!r}") from exc
        if not math.isfinite(fs) or fs <= 0.0:
            raise InvalidParameterError(f"fs_hz must be positive and finite, got {fs_hz!r}")
        n, n_ch = arr.shape
        names = [f"channel {i}" for i in range(n_ch)] if names is None else list(names)
        units = [unit] * n_ch if isinstance(unit, str) else list(unit)
        if len(names) != n_ch or len(units) != n_ch:
            raise InvalidParameterError(f"{n_ch} channels but {len(names)} names and {len(units)} units")
        t = float(t0) + np.arange(n) / fs
        return cls(
            (
                Record(nm, t, arr[:, i], kind="time", unit=u)
                for i, (nm, u) in enumerate(zip(names, units, strict=True))
            ),
            source=source,
        )

    def __len__(self) -> int:
        return len(self._records)

    @overload
    def __getitem__(self, key: int | str) -> Record: ...

    @overload
    def __getitem__(self, key: slice) -> Records: ...

    def __getitem__(self, key: int | str | slice) -> Record | Records:
        if isinstance(key, slice):
            return Records(self._records[key], self.source)
        if isinstance(key, str):
            for r in self._records:
                if r.name == key:
                    return r
            raise KeyError(f"no record named {key!r}; names: {list(self.names)}")
        return self._records[key]

    def __iter__(self) -> Iterator[Record]:
        return iter(self._records)

    def __repr__(self) -> str:
        return f"Records({len(self)} records: {', '.join(self.names)}; source={self.source!r})"

    @property
    def names(self) -> tuple[str, ...]:
        """Record names."""
        return tuple(r.name for r in self._records)

    @property
    def kinds(self) -> tuple[str, ...]:
        """Record kinds."""
        return tuple(r.kind for r in self._records)

    @property
    def units(self) -> tuple[str, ...]:
        """Record units."""
        return tuple(r.unit for r in self._records)

    def select(
        self,
        *,
        names: Sequence[str] | None = None,
        kind: str | None = None,
        unit: str | None = None,
    ) -> Records:
        """The records with the given names (in that order), kind and/or unit.

        Example:
            >>> recs = Records.from_array(np.zeros((4, 2)), 1.0, unit=["N", "m/s^2"])
            >>> recs.select(unit="N").names
            ('channel 0',)
        """
        recs = list(self._records)
        if names is not None:
            recs = [self[nm] for nm in names]
        if kind is not None:
            recs = [r for r in recs if r.kind == kind]
        if unit is not None:
            recs = [r for r in recs if r.unit == unit]
        return Records(recs, self.source)

    def can_stack(self) -> bool:
        """True when the records share one abscissa (so :meth:`stack` works)."""
        try:
            self._check_stack()
        except InvalidParameterError:
            return False
        return True

    def _check_stack(self) -> None:
        if not self._records:
            raise InvalidParameterError("no records to stack")
        first = self._records[0]
        for r in self._records[1:]:
            if r.kind != first.kind:
                raise InvalidParameterError(
                    f"records of different kinds ({first.kind!r}, {r.kind!r}) do not stack"
                )
            if len(r) != len(first):
                raise InvalidParameterError(
                    f"records of different lengths ({first.name!r}: {len(first)}, "
                    f"{r.name!r}: {len(r)}) do not stack"
                )
            tol = 1e-9 * max(1.0, float(np.max(np.abs(first.abscissa))))
            if not np.allclose(r.abscissa, first.abscissa, rtol=1e-9, atol=tol):
                raise InvalidParameterError(
                    f"records {first.name!r} and {r.name!r} have different abscissae "
                    "(start or step) and do not stack"
                )

    def stack(self) -> NDArray[Any]:
        """The values as one array (n_points, n_records): float64, or complex128 if any is complex.

        Raises InvalidParameterError when the records differ in kind, length, start or step.
        """
        self._check_stack()
        return np.stack([r.values for r in self._records], axis=1)

    @property
    def abscissa(self) -> FloatArray:
        """The common abscissa of stackable records (time [s] for time records)."""
        self._check_stack()
        return self._records[0].abscissa

    def fs_hz_or_none(self) -> float | None:
        """Common sample rate [Hz] of uniformly sampled time records, None if there is none."""
        if not self._records or not self.can_stack():
            return None
        return self._records[0].fs_hz

    @property
    def fs_hz(self) -> float:
        """Common sample rate [Hz]; raises InvalidParameterError if the records have none."""
        fs = self.fs_hz_or_none()
        if fs is None:
            raise InvalidParameterError(
                "these records have no common sample rate (not uniformly sampled time records of "
                "one length and step, or the abscissa is in samples)"
            )
        return fs


# --------------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------------------------------
def read_records(path: PathLike, *, fs_hz: float | None = None) -> Records:
    """Read the function records of a file (CSV, NPZ, NPY, UFF 58/58b or FRF text; by content).

    Args:
        path: the file.
        fs_hz: sample rate [Hz] for files whose time records carry no time abscissa (a bare NPY
            array, a CSV without a time column); ignored when the file has one.

    Returns:
        :class:`Records` with ``source`` = the path.

    Raises:
        InvalidParameterError: the file is missing, empty, too big for the available memory, not a
            known format, ragged, non-numeric, or holds no function records (e.g. a UFF file with
            geometry only); the message names the file and the problem.

    Example:
        >>> import tempfile, os
        >>> p = os.path.join(tempfile.mkdtemp(), "r.csv")
        >>> write_records(p, Records.from_array(np.arange(3.0), 10.0, names=["x"], unit="m"))
        >>> read_records(p)[0].values.tolist()
        [0.0, 1.0, 2.0]
    """
    p = Path(path)
    if fs_hz is not None:
        try:
            fs_ok = math.isfinite(float(fs_hz)) and float(fs_hz) > 0.0
        except (TypeError, ValueError):
            fs_ok = False
        if not fs_ok:
            raise InvalidParameterError(f"fs_hz must be positive and finite, got {fs_hz!r}")
    try:
        if not p.exists():
            raise _fail(p, "no such file")
        if not p.is_file():
            raise _fail(p, "not a regular file")
        size = p.stat().st_size
        if size == 0:
            raise _fail(p, "the file is empty")
        with open(p, "rb") as fh:
            head = fh.read(4096)
    except OSError as exc:
        raise _fail(p, f"cannot open: {exc.strerror or exc}") from exc
    fmt = _sniff(head)
    try:
        if fmt == "npz":
            recs = _read_npz(p, size, fs_hz)
        elif fmt == "npy":
            _check_memory(p, size, _BINARY_MEMORY_FACTOR)
            recs = _read_npy(p, fs_hz)
        elif fmt == "uff":
            _check_memory(p, size, _TEXT_MEMORY_FACTOR)
            recs = _read_uff(p)
        else:
            _check_memory(p, size, _TEXT_MEMORY_FACTOR)
            text = _decode(p)
            recs = (
                _read_frf_lines(p, text, 0.0, 1.0, "")
                if _looks_like_frf_text(text)
                else (_read_csv(p, text, fs_hz))
            )
    except InvalidParameterError:
        raise
    except MemoryError as exc:
        raise _fail(p, "not enough memory to read this file") from exc
    except Exception as exc:  # every other failure of a reader is a bad file
        raise _fail(p, f"cannot read as {fmt}: {type(exc).__name__}: {exc}") from exc
    if len(recs) == 0:
        raise _fail(p, "the file holds no function records")
    return recs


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


_COMPLEX_LINE = re.compile(r"^\(?\s*[-+0-9.eEinfa]+\s*[-+]\s*[0-9.eEinfa]*j\s*\)?$|^\(?[-+0-9.eE]+j\)?$")


def _looks_like_frf_text(text: str) -> bool:
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if not lines:
        return False
    return all(_COMPLEX_LINE.match(ln) for ln in lines[:20]) and "j" in lines[0]


def read_frf_text(path: PathLike, *, f0_hz: float = 0.0, df_hz: float = 1.0, unit: str = "") -> Records:
    """Read an FRF stored as one complex number per line (Python syntax, ``(a+bj)``).

    This is the format of the pyuff sample hammer-test FRFs ``meas_point_*.txt`` (accelerance,
    0..1000 Hz in 1 Hz steps). The file holds no abscissa and no unit: line k is at
    ``f0_hz + k * df_hz``.

    Args:
        path: the file.
        f0_hz: frequency of the first line [Hz].
        df_hz: frequency step [Hz].
        unit: unit of the values (e.g. ``"(m/s^2)/N"``).

    Returns:
        :class:`Records` with one record of kind ``"frf"`` named after the file's stem.

    Example:
        >>> import tempfile, pathlib
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "h.txt"
        >>> _ = p.write_text("(1+2j)\\n(3-4j)\\n")
        >>> r = read_frf_text(p)[0]; r.kind, r.values.tolist(), r.abscissa.tolist()
        ('frf', [(1+2j), (3-4j)], [0.0, 1.0])
    """
    p = Path(path)
    for v, nm in ((f0_hz, "f0_hz"), (df_hz, "df_hz")):
        if not math.isfinite(float(v)):
            raise InvalidParameterError(f"{nm} must be finite, got {v!r}")
    if float(df_hz) <= 0.0:
        raise InvalidParameterError(f"df_hz must be positive, got {df_hz!r}")
    try:
        if not p.is_file():
            raise _fail(p, "no such file")
        size = p.stat().st_size
    except OSError as exc:
        raise _fail(p, f"cannot open: {exc}") from exc
    if size == 0:
        raise _fail(p, "the file is empty")
    _check_memory(p, size, _TEXT_MEMORY_FACTOR)
    return _read_frf_lines(p, _decode(p), float(f0_hz), float(df_hz), unit)


def _read_frf_lines(p: Path, text: str, f0: float, df: float, unit: str) -> Records:
    vals: list[complex] = []
    for i, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        try:
            vals.append(complex(s.replace(" ", "")))
        except ValueError as exc:
            raise _fail(p, f"line {i}: {s[:40]!r} is not a complex number") from exc
    if not vals:
        raise _fail(p, "the file holds no numbers")
    v = np.asarray(vals, dtype=np.complex128)
    if not np.all(np.isfinite(v)):
        raise _fail(p, "the file contains NaN or infinite values")
    f = np.asarray(f0 + df * np.arange(v.size), dtype=np.float64)
    return Records([Record(p.stem, f, v, kind="frf", unit=unit, abscissa_unit="Hz")], str(p))


_HEADER_CELL = re.compile(r"^\s*(?P<name>.*?)\s*(?:\[(?P<unit>[^\]]*)\])?\s*(?:\((?P<part>re|im)\))?\s*$")
_TIME_NAMES = {"time", "t"}
_FREQ_NAMES = {"frequency", "freq", "f"}


def _split_rows(text: str) -> tuple[list[str], list[tuple[int, list[str]]]]:
    comments: list[str] = []
    lines: list[tuple[int, str]] = []
    for i, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            comments.append(s[1:].strip())
            continue
        lines.append((i, s))
    if not lines:
        return comments, []
    first = lines[0][1]
    delim: str | None = None
    for d in (",", ";", "\t"):
        if d in first:
            delim = d
            break
    rows: list[tuple[int, list[str]]] = []
    if delim is None:
        rows = [(i, s.split()) for i, s in lines]
    else:
        reader = csv.reader(_stdio.StringIO("\n".join(s for _, s in lines)), delimiter=delim)
        rows = [(i, [c.strip() for c in cells]) for (i, _), cells in zip(lines, reader, strict=True)]
    return comments, rows


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _read_csv(p: Path, text: str, fs_hz: float | None) -> Records:
    comments, rows = _split_rows(text)
    if not rows:
        raise _fail(p, "the file holds no data rows (only comments or blank lines)")
    meta: dict[str, str] = {}
    for comment in comments:
        if ":" in comment:
            key, _, val = comment.partition(":")
            meta[key.strip().lower()] = val.strip()
    header = rows[0][1]
    has_header = not all(_is_number(c) for c in header)
    data_rows = rows[1:] if has_header else rows
    if not data_rows:
        raise _fail(p, "the file has a header but no data rows")
    n_cols = len(header)
    values = np.empty((len(data_rows), n_cols))
    for r, (line_no, cells) in enumerate(data_rows):
        if len(cells) != n_cols:
            raise _fail(p, f"ragged: line {line_no} has {len(cells)} fields, expected {n_cols}")
        for c, cell in enumerate(cells):
            try:
                v = float(cell)
            except ValueError as exc:
                raise _fail(p, f"line {line_no}, column {c + 1}: {cell[:30]!r} is not a number") from exc
            if not math.isfinite(v):
                raise _fail(p, f"line {line_no}, column {c + 1}: non-finite value {cell!r}")
            values[r, c] = v

    if has_header:
        parsed = []
        for cell in header:
            m = _HEADER_CELL.match(cell)
            assert m is not None  # the pattern matches any string
            parsed.append((m.group("name") or "", m.group("unit") or "", m.group("part")))
    else:
        parsed = [(f"channel {i}", "", None) for i in range(n_cols)]

    first_name = parsed[0][0].strip().lower()
    abscissa_unit = "sample"
    if has_header and first_name in _TIME_NAMES | _FREQ_NAMES:
        abscissa = values[:, 0]
        unit0 = parsed[0][1].strip()
        if first_name in _TIME_NAMES:
            kind = "time"
            abscissa_unit = unit0 or "s"
            if abscissa_unit not in _TIME_UNITS:
                raise _fail(p, f"time column in {unit0!r}: give the time in seconds [s]")
            abscissa_unit = "s"
        else:
            kind = meta.get("kind", "spectrum")
            if kind not in KINDS or kind == "time":
                raise _fail(p, f"unknown kind {kind!r} in the '# kind:' comment")
            abscissa_unit = unit0 or "Hz"
        cols = list(range(1, n_cols))
    else:
        kind = "time"
        if fs_hz is not None:
            abscissa = np.arange(values.shape[0]) / float(fs_hz)
            abscissa_unit = "s"
        else:
            abscissa = np.arange(values.shape[0], dtype=np.float64)
        cols = list(range(n_cols))
    if not cols:
        raise _fail(p, "the file has an abscissa column but no data columns")
    if values.shape[0] > 1 and np.any(np.diff(abscissa) <= 0.0):
        raise _fail(p, "the abscissa (first column) is not increasing")

    reference = meta.get("reference", "")
    records: list[Record] = []
    i = 0
    while i < len(cols):
        c = cols[i]
        name, unit, part = parsed[c]
        name = name or f"channel {c}"
        if part == "re":
            if i + 1 >= len(cols) or parsed[cols[i + 1]][2] != "im":
                raise _fail(p, f"column {c + 1} ({header[c]!r}) has no matching (im) column")
            vals: NDArray[Any] = values[:, c] + 1j * values[:, cols[i + 1]]
            i += 2
        elif part == "im":
            raise _fail(p, f"column {c + 1} ({header[c]!r}) has no (re) column before it")
        else:
            vals = values[:, c]
            i += 1
        records.append(
            Record(
                name,
                abscissa,
                vals,
                kind=kind,
                unit=unit.strip(),
                abscissa_unit=abscissa_unit,
                reference=reference if kind != "time" else "",
            )
        )
    names = [r.name for r in records]
    if len(set(names)) != len(names):
        raise _fail(p, f"duplicate column names: {names}")
    return Records(records, str(p))


def _read_npy(p: Path, fs_hz: float | None) -> Records:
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
    except zipfile.BadZipFile as exc:
        raise _fail(p, f"not a valid NPZ (zip) file: {exc}") from exc
    _check_memory(p, max(total, size), _BINARY_MEMORY_FACTOR)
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


def _clean_label(s: Any) -> str:
    txt = str(s).strip()
    if txt.upper() == "NONE":
        return ""
    return txt.replace("\ufffd", "?")


def _read_uff(p: Path) -> Records:
    import pyuff

    try:
        uff = pyuff.UFF(str(p))
        types = [int(t) for t in np.atleast_1d(uff.get_set_types())]
    except Exception as exc:
        raise _fail(p, f"not a readable UFF file: {type(exc).__name__}: {exc}") from exc
    idx = [i for i, t in enumerate(types) if t == 58]
    if not idx:
        if types:
            found = ", ".join(str(t) for t in dict.fromkeys(types))
            raise _fail(
                p,
                f"a UFF file with no function records (no dataset 58): it holds datasets {found} "
                "(geometry, units, ...) only",
            )
        raise _fail(p, "not a UFF file: no datasets found (no '    -1' delimited blocks)")
    try:
        sets = uff.read_sets(idx if len(idx) > 1 else idx[0])
    except Exception as exc:
        raise _fail(p, f"a dataset 58 cannot be read: {exc}") from exc
    if isinstance(sets, dict):
        sets = [sets]
    recs: list[Record] = []
    for n_set, d in enumerate(sets):
        try:
            recs.append(_uff_to_record(d))
        except (KeyError, TypeError, ValueError) as exc:
            raise _fail(p, f"function record {n_set} is malformed: {exc}") from exc
    return Records(recs, str(p))


def _uff_to_record(d: dict[str, Any]) -> Record:
    func_type = int(d.get("func_type", 0))
    kind = UFF_FUNCTION_KINDS.get(func_type, "general")
    id1, id2 = _clean_label(d.get("id1", "")), _clean_label(d.get("id2", ""))
    if id2.startswith(_UFF_MARK):
        kind = id2[len(_UFF_MARK) :].strip()
        name = id1
    else:
        ent = _clean_label(d.get("rsp_ent_name", ""))
        name = ent or id1 or f"node {d.get('rsp_node', 0)}"
    unit = _clean_label(d.get("ordinate_axis_units_lab", "")) or _clean_label(d.get("ordinate_axis_lab", ""))
    denom = _clean_label(d.get("orddenom_axis_units_lab", ""))
    if denom and not id2.startswith(_UFF_MARK):
        unit = f"({unit})/{denom}" if unit else f"1/{denom}"
    ab_unit = _clean_label(d.get("abscissa_axis_units_lab", ""))
    if kind == "time":
        ab_unit = "s" if not ab_unit or ab_unit.lower() in _TIME_UNITS else ab_unit
    else:
        ab_unit = ab_unit or "Hz"
    values = np.asarray(d["data"])
    if np.iscomplexobj(values) and kind in {"time", "psd", "auto_spectrum", "coherence", "esd"}:
        if not np.any(values.imag):
            values = values.real
    ref = _clean_label(d.get("ref_ent_name", ""))
    rsp_node = d.get("rsp_node")
    return Record(
        name,
        np.asarray(d["x"], dtype=np.float64),
        values,
        kind=kind,
        unit=unit,
        abscissa_unit=ab_unit,
        node=int(rsp_node) if rsp_node is not None else None,
        reference=ref,
    )


# --------------------------------------------------------------------------------------------------
# simulated runs
# --------------------------------------------------------------------------------------------------
_QUANTITY_UNITS = {"acceleration": "m/s^2", "velocity": "m/s", "displacement": "m"}


def records_from_run(run: Any, quantity: str = "acceleration") -> Records:
    """The sensor records of a simulated run, exactly as simulated (no resampling, no noise).

    ``run`` is duck-typed: ``.t`` (n_times,) [s], ``.acceleration`` / ``.velocity`` /
    ``.displacement`` (n_times, n_sensors) SI, ``.sensors`` (element indices). The records are named
    ``"element <i>"``, kind ``"time"``, unit ``m/s^2`` (or ``m/s``, ``m``), node = element.
    For a record like a measurement (sample rate, noise, anti-alias filter, hammer force), see
    :func:`tyre_ring.measure.virtual_measurement`.

    Example:
        >>> from types import SimpleNamespace
        >>> run = SimpleNamespace(t=np.arange(3) * 1e-3, acceleration=np.zeros((3, 2)),
        ...                       sensors=[0, 18])
        >>> records_from_run(run).names
        ('element 0', 'element 18')
    """
    if quantity not in _QUANTITY_UNITS:
        raise InvalidParameterError(f"quantity must be one of {sorted(_QUANTITY_UNITS)}, got {quantity!r}")
    try:
        t = np.asarray(run.t, dtype=np.float64)
        data = np.asarray(getattr(run, quantity), dtype=np.float64)
        sensors = [int(s) for s in np.atleast_1d(np.asarray(run.sensors))]
    except AttributeError as exc:
        raise InvalidParameterError(f"not a simulated run (needs .t, .{quantity}, .sensors): {exc}") from exc
    if data.ndim == 1:
        data = data[:, np.newaxis]
    if data.shape != (t.size, len(sensors)):
        raise InvalidParameterError(
            f"run.{quantity} has shape {data.shape}, expected ({t.size}, {len(sensors)})"
        )
    unit = _QUANTITY_UNITS[quantity]
    return Records(
        [Record(f"element {s}", t, data[:, j], unit=unit, node=s) for j, s in enumerate(sensors)],
        source="simulated run",
    )


def _as_records(obj: Any) -> Records:
    if isinstance(obj, Records):
        return obj
    if isinstance(obj, Record):
        return Records([obj])
    if hasattr(obj, "t") and hasattr(obj, "acceleration") and hasattr(obj, "sensors"):
        return records_from_run(obj)
    if isinstance(obj, (list, tuple)) and all(isinstance(r, Record) for r in obj):
        return Records(obj)
    raise InvalidParameterError(
        f"write_records takes Records, a Record list or a simulated Run, got {type(obj).__name__}"
    )


# --------------------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------------------
def write_records(path: PathLike, records: Any, *, format: str | None = None, binary: bool = False) -> None:
    """Write records (or a simulated Run's sensor accelerations) to CSV, NPZ or UFF 58.

    Args:
        path: the file; its suffix picks the format (``.csv``, ``.npz``, ``.uff``/``.unv``).
        records: :class:`Records`, a list of :class:`Record`, or a simulated Run (its sensor
            accelerations, m/s^2, named ``"element <i>"``, see :func:`records_from_run`).
        format: ``"csv"``, ``"npz"`` or ``"uff"``, overriding the suffix.
        binary: UFF only: write binary dataset 58b instead of ASCII 58.

    CSV needs records that share one abscissa. UFF stores the abscissa as start and step with six
    significant digits (the format's fixed-width fields); CSV and NPZ keep every value exactly
    (CSV with ``repr`` precision). The kind, full name and unit survive a round trip in every
    format.

    Example:
        >>> import tempfile, os
        >>> p = os.path.join(tempfile.mkdtemp(), "r.uff")
        >>> write_records(p, Records.from_array(np.ones(4), 1000.0, names=["element 0"]))
        >>> read_records(p).names
        ('element 0',)
    """
    recs = _as_records(records)
    if len(recs) == 0:
        raise InvalidParameterError("no records to write")
    p = Path(path)
    fmt = (format or p.suffix.lstrip(".")).lower()
    if fmt == "unv":
        fmt = "uff"
    if fmt not in ("csv", "npz", "uff"):
        raise InvalidParameterError(
            f"{p}: unknown output format {fmt!r}: use .csv, .npz or .uff (or format=...)"
        )
    if not p.parent.is_dir():
        raise InvalidParameterError(f"{p}: the directory {p.parent} does not exist")
    try:
        if fmt == "csv":
            _write_csv(p, recs)
        elif fmt == "npz":
            _write_npz(p, recs)
        else:
            _write_uff(p, recs, binary)
    except InvalidParameterError:
        raise
    except OSError as exc:
        raise InvalidParameterError(f"{p}: cannot write: {exc.strerror or exc}") from exc


def _write_csv(p: Path, recs: Records) -> None:
    recs._check_stack()
    first = recs[0]
    names = list(recs.names)
    if len(set(names)) != len(names):
        raise InvalidParameterError(f"{p}: CSV needs distinct record names, got {names}")
    for nm in names:
        if any(ch in nm for ch in "[]\n\r") or nm.strip() != nm or nm.endswith(("(re)", "(im)")):
            raise InvalidParameterError(f"{p}: record name {nm!r} cannot be a CSV column name")
    lines = ["# tyre-ring records (format: docs/measurement.md)"]
    if first.kind == "time":
        ab_name = "time" if first.abscissa_unit == "s" else "sample"
        if first.abscissa_unit not in ("s", "sample"):
            raise InvalidParameterError(f"{p}: time abscissa in {first.abscissa_unit!r}")
        header = ["time [s]"] if ab_name == "time" else []
    else:
        lines.append(f"# kind: {first.kind}")
        refs = {r.reference for r in recs if r.reference}
        if len(refs) == 1:
            lines.append(f"# reference: {refs.pop()}")
        header = [f"frequency [{first.abscissa_unit}]"]
    cols: list[NDArray[Any]] = [] if not header else [first.abscissa]
    for r in recs:
        if r.is_complex:
            header += [f"{r.name} [{r.unit}] (re)", f"{r.name} [{r.unit}] (im)"]
            cols += [r.values.real, r.values.imag]
        else:
            header.append(f"{r.name} [{r.unit}]")
            cols.append(r.values)
    buf = _stdio.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    data = np.stack(cols, axis=1)
    for row in data:
        writer.writerow([repr(float(v)) for v in row])
    p.write_text("\n".join(lines) + "\n" + buf.getvalue(), encoding="utf-8")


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


def _ascii(s: str, width: int, what: str, p: Path) -> str:
    enc = s.encode("ascii", "replace").decode("ascii")
    if len(enc) > width:
        raise InvalidParameterError(f"{p}: {what} {s!r} is longer than UFF's {width} characters")
    return enc or "NONE"


def _write_uff(p: Path, recs: Records, binary: bool) -> None:
    sets = []
    for r in recs:
        if len(r) < 2:
            raise InvalidParameterError(f"{p}: record {r.name!r}: UFF needs at least 2 points")
        func_type = _KIND_TO_UFF[r.kind]
        if func_type not in _PYUFF_WRITABLE:
            func_type = 0
        even = r.step is not None
        unit = _ascii(r.unit, 20, "unit", p) if r.unit else "NONE"
        ab_unit = r.abscissa_unit or ("s" if r.kind == "time" else "Hz")
        d: dict[str, Any] = {
            "type": 58,
            "binary": 1 if binary else 0,
            "id1": _ascii(r.name, 80, "name", p),
            "id2": _UFF_MARK + r.kind,
            "id3": "NONE",
            "id4": _ascii(r.reference, 80, "reference", p) if r.reference else "NONE",
            "id5": "NONE",
            "func_type": func_type,
            "rsp_ent_name": _ascii(r.name[:10], 10, "name", p),
            "rsp_node": int(r.node) if r.node is not None else 0,
            "rsp_dir": 0,
            "ref_ent_name": _ascii(r.reference[:10], 10, "reference", p) if r.reference else "NONE",
            "ref_node": 0,
            "ref_dir": 0,
            "abscissa_spacing": 1 if even else 0,
            "abscissa_min": float(r.abscissa[0]),
            "abscissa_inc": float(r.step) if even and r.step is not None else 0.0,
            "abscissa_spec_data_type": _UFF_DATA_TYPES.get(ab_unit, 0),
            "abscissa_axis_lab": "Time" if r.kind == "time" else "Frequency",
            "abscissa_axis_units_lab": _ascii(ab_unit, 20, "abscissa unit", p),
            "ordinate_spec_data_type": _UFF_DATA_TYPES.get(r.unit, 0),
            "ordinate_axis_lab": _ascii(r.unit[:20], 20, "unit", p) if r.unit else "NONE",
            "ordinate_axis_units_lab": unit,
            "orddenom_spec_data_type": 0,
            "orddenom_axis_lab": "NONE",
            "orddenom_axis_units_lab": "NONE",
            "z_axis_spec_data_type": 0,
            "z_axis_axis_lab": "NONE",
            "z_axis_axis_units_lab": "NONE",
            "z_axis_value": 0.0,
            "x": np.asarray(r.abscissa, dtype=np.float64),
            "data": np.array(r.values),
        }
        sets.append(d)
    chunks: list[bytes] = []
    for d in sets:
        chunks.append(_uff58_bytes(d, binary))
    p.write_bytes(b"".join(chunks))


def _uff58_bytes(d: dict[str, Any], binary: bool) -> bytes:
    """One dataset 58 (ASCII) or 58b (binary, little-endian doubles) as bytes.

    The header lines are pyuff's own (its ASCII writer, into memory); the binary body is written
    here, because pyuff's binary writer reopens the file (truncating it in overwrite mode and
    leaving handles open).
    """
    from pyuff.datasets.dataset_58 import _write58

    buf = _stdio.StringIO()
    try:
        _write58(buf, dict(d, binary=0), mode="add", _filename=None, force_double=True)
    except Exception as exc:
        raise InvalidParameterError(f"cannot write record {d.get('id1', '')!r} as UFF: {exc}") from exc
    text = buf.getvalue()
    if not binary:
        return text.encode("ascii", "replace")
    lines = text.split("\n")
    x = np.asarray(d["x"], dtype=np.float64)
    v = np.asarray(d["data"])
    even = bool(d["abscissa_spacing"])
    if np.iscomplexobj(v):
        cols = [v.real, v.imag] if even else [x, v.real, v.imag]
    else:
        cols = [v] if even else [x, v]
    body = np.stack([np.asarray(c, dtype="<f8") for c in cols], axis=1).ravel().tobytes()
    head = f"{-1:6d}\n{58:6d}b{1:6d}{2:6d}{11:12d}{len(body):12d}{0:6d}{0:6d}{0:12d}{0:12d}\n"
    header = head + "\n".join(lines[2:13]) + "\n"
    return header.encode("ascii", "replace") + body + f"{-1:6d}\n".encode("ascii")
