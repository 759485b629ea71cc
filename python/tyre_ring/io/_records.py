"""The record model: one function record (:class:`Record`), a file's records (:class:`Records`), the
record kinds, and the records of a simulated run.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, TypeAlias, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tyre_ring._checks import positive
from tyre_ring._display import Cell, Field, fields_html, fields_text, html_table, text_table
from tyre_ring._extras import needs
from tyre_ring._typing import FloatArray
from tyre_ring.errors import InvalidParameterError
from tyre_ring.units import UNITS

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
#: The SI unit label of each physical quantity a record holds (from :data:`tyre_ring.units.UNITS`, the
#: package's one table of units): the records of a simulated run, the UFF data types the writer sets
#: and :attr:`Record.is_force` all read it.
_QUANTITIES = ("displacement", "velocity", "acceleration", "force", "pressure", "time", "frequency")
QUANTITY_UNITS: dict[str, str] = {q: UNITS[q] for q in _QUANTITIES}
#: labels measured files give time and force in, besides the SI one
_TIME_UNITS = {QUANTITY_UNITS["time"], "sec", "second", "seconds"}
_FORCE_UNITS = {QUANTITY_UNITS["force"], "kN", "lbf"}
#: the sensor quantities a simulated run records
_RUN_QUANTITIES = ("acceleration", "velocity", "displacement")
#: the dimension of :meth:`Records.to_xarray` for each abscissa unit
_ABSCISSA_DIMS = {"s": "time", "Hz": "frequency", "sample": "sample"}


@dataclass(frozen=True, eq=False, repr=False)
class Record:
    """One function record.

    Attributes:
        name: channel name, e.g. ``"element 18"``.
        abscissa: (n,) increasing abscissa: time [s] for time records, frequency [Hz] otherwise
            (or the sample index when the sample rate is unknown: ``abscissa_unit == "sample"``),
            stored as float64.
        values: (n,) values, stored as float64, or complex128 when any is complex.
        kind: one of :data:`KINDS` (``"time"``, ``"frf"``, ``"psd"``, ``"spectrum"``, ...).
        unit: unit of the values, e.g. ``"m/s^2"``, ``"N"``, ``"(m/s^2)/N"`` (free text).
        abscissa_unit: ``"s"``, ``"Hz"`` or ``"sample"``.
        node: measurement point (UFF response node; the ring element for simulated records).
        reference: name of the reference (input) channel of an FRF or cross function.
        reference_node: the reference's measurement point (UFF reference node: where the hammer hit
            for an FRF), None when unknown.

    Both may be given as any 1-D sequence of finite numbers; the stored arrays are read-only copies.

    Printed, one line: name, kind, length and sample rate (or abscissa range), unit, node.

    Example:
        >>> r = Record("element 0", np.arange(4) / 100.0, np.ones(4), unit="m/s^2", node=0)
        >>> r.fs_hz, len(r)
        (100.0, 4)
        >>> r
        Record('element 0': time, 4 samples at 100 Hz, m/s^2, node 0)
    """

    name: str
    abscissa: FloatArray
    values: NDArray[Any]
    kind: str = "time"
    unit: str = ""
    abscissa_unit: str = "s"
    node: int | None = None
    reference: str = ""
    reference_node: int | None = None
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

    def __repr__(self) -> str:
        x = self.abscissa
        if self.fs_hz is not None:
            extent = f"{x.size} samples at {self.fs_hz:.6g} Hz"
        else:
            extent = f"{x.size} points, {x[0]:.6g} to {x[-1]:.6g} {self.abscissa_unit}"
        parts = [f"{self.kind}{' (complex)' if self.is_complex else ''}", extent]
        parts += [self.unit] if self.unit else []
        parts += [f"node {self.node}"] if self.node is not None else []
        parts += [f"reference {self.reference!r}"] if self.reference else []
        parts += [f"reference node {self.reference_node}"] if self.reference_node is not None else []
        return f"Record({self.name!r}: {', '.join(parts)})"

    @property
    def is_complex(self) -> bool:
        """True when the values are complex."""
        return bool(np.iscomplexobj(self.values))

    @property
    def step(self) -> float | None:
        """Uniform abscissa step (s or Hz), None if the spacing is not uniform."""
        return self._step

    @property
    def is_force(self) -> bool:
        """True when the record carries a force: its unit is one of force (N, kN, lbf), or its name
        says "force" or "hammer" (a hammer's force channel).

        Example:
            >>> Record("hammer", [0.0, 1.0], [0.0, 2.0], unit="").is_force
            True
        """
        name = self.name.lower()
        return self.unit.strip() in _FORCE_UNITS or "force" in name or "hammer" in name

    @property
    def fs_hz(self) -> float | None:
        """Sample rate [Hz] of a uniformly sampled time record in seconds, else None."""
        if self.kind != "time" or self.abscissa_unit != "s" or self._step is None:
            return None
        return 1.0 / self._step


class Records(Sequence[Record]):
    """An ordered collection of :class:`Record` (a file's function records).

    ``len(records)`` is the number of function records; index by position or by name. Printed, a
    short summary (source, kinds, sample rate, length, a table of the channels with their units);
    in Jupyter the same as HTML; :meth:`to_xarray` hands stackable records to xarray.

    Example:
        >>> recs = Records.from_array(np.zeros((100, 2)), 1000.0, names=["a", "b"], unit="m/s^2")
        >>> len(recs), recs.names, recs.stack().shape, recs.fs_hz
        (2, ('a', 'b'), (100, 2), 1000.0)
        >>> print(recs)
        Records: 2 time records
          sample rate  1000 Hz
          length       100 samples, 0.1 s
        channel   unit  node  points
              a  m/s^2     –     100
              b  m/s^2     –     100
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
        """Time records from real values (n_times,) or (n_times, n_channels), any array of numbers,
        sampled at ``fs_hz`` [Hz], first sample at ``t0`` [s]. Names default to ``"channel 0"``,
        ``"channel 1"``, ...

        Example:
            >>> float(Records.from_array(np.zeros(8), 8.0)[0].abscissa[-1])
            0.875
        """
        if np.iscomplexobj(values):
            raise InvalidParameterError("values must be real (time records), got complex values")
        try:
            arr = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidParameterError(f"values is not an array of numbers: {exc}") from exc
        if arr.ndim == 1:
            arr = arr[:, np.newaxis]
        if arr.ndim != 2:
            raise InvalidParameterError(f"values must be 1-D or 2-D, got shape {arr.shape}")
        fs = positive(fs_hz, "fs_hz")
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

    def _summary(self) -> tuple[str, list[Field], list[list[Cell]]]:
        kinds = sorted(set(self.kinds))
        if not kinds:
            title = "Records: empty"
        elif len(kinds) == 1:
            title = f"Records: {len(self)} {kinds[0]} record{'s' if len(self) != 1 else ''}"
        else:
            title = f"Records: {len(self)} records ({', '.join(kinds)})"
        fields: list[Field] = [("source", self.source, "", "")] if self.source else []
        if self.can_stack():
            x = self.abscissa
            unit = self._records[0].abscissa_unit
            fs = self.fs_hz_or_none()
            if fs is not None:
                fields.append(("sample rate", fs, ".6g", "Hz"))
                fields.append(("length", f"{x.size} samples, {x.size / fs:.4g} s", "", ""))
            elif unit == "Hz":
                step = self._records[0].step
                fields.append(("frequency", f"{x[0]:.6g} to {x[-1]:.6g}", "", "Hz"))
                if step is not None:
                    fields.append(("resolution", step, ".6g", "Hz"))
                fields.append(("length", x.size, "", "points"))
            else:
                fields.append(("length", x.size, "", f"points (abscissa in {unit})"))
        elif self._records:
            fields.append(("abscissa", "not shared (kinds, lengths or steps differ: no stack)", "", ""))
        channels: list[list[Cell]] = [
            [r.name, *([r.kind] if len(kinds) > 1 else []), r.unit or "–", r.node, len(r)]
            for r in self._records
        ]
        return title, fields, channels

    def _headers(self) -> list[str]:
        return ["channel", *(["kind"] if len(set(self.kinds)) > 1 else []), "unit", "node", "points"]

    def __repr__(self) -> str:
        title, fields, channels = self._summary()
        head = fields_text(title, fields)
        return head + ("\n" + text_table(self._headers(), channels) if channels else "")

    def _repr_html_(self) -> str:
        title, fields, channels = self._summary()
        return fields_html(title, fields) + (html_table(self._headers(), channels) if channels else "")

    def to_xarray(self) -> Any:
        """The records as one :class:`xarray.DataArray` of dims (time, channel), or (frequency,
        channel) for frequency records ((sample, channel) when the abscissa is the sample index).
        Needs xarray, and records that stack (one kind, one abscissa).

        Coordinates: the abscissa (its unit in ``attrs["units"]``: s, Hz or sample), and along
        ``channel`` the record names, their ``unit`` (values differ per channel: an accelerometer and
        the hammer's force), their ``node`` (-1: none) and ``reference``. Attributes: ``kind``,
        ``source``, and ``units`` when every channel has the same unit. The name is the quantity of
        that common unit (``acceleration`` for m/s^2, as :data:`QUANTITY_UNITS`), else ``records``.
        :meth:`from_xarray` turns it back into records.

        Example:
            >>> recs = Records.from_array(np.ones((4, 2)), 1000.0, names=["a", "b"], unit="m/s^2")
            >>> da = recs.to_xarray()
            >>> da.dims, da.name, da.attrs["units"], da["time"].attrs["units"]
            (('time', 'channel'), 'acceleration', 'm/s^2', 's')
            >>> da.sel(channel="b").values.tolist()
            [1.0, 1.0, 1.0, 1.0]
            >>> Records.from_xarray(da).names
            ('a', 'b')
        """
        with needs("sweep", "Records.to_xarray"):
            import xarray as xr
        self._check_stack()
        first = self._records[0]
        dim = _ABSCISSA_DIMS.get(first.abscissa_unit, "abscissa")
        units = sorted(set(self.units))
        quantity = {v: k for k, v in QUANTITY_UNITS.items()}.get(units[0]) if len(units) == 1 else None
        attrs = {"kind": first.kind, "source": self.source}
        if len(units) == 1:
            attrs["units"] = units[0]
        return xr.DataArray(
            self.stack(),
            dims=(dim, "channel"),
            coords={
                dim: xr.Variable((dim,), first.abscissa, attrs={"units": first.abscissa_unit}),
                "channel": list(self.names),
                "unit": ("channel", list(self.units)),
                "node": ("channel", [-1 if r.node is None else int(r.node) for r in self._records]),
                "reference": ("channel", [r.reference for r in self._records]),
            },
            name=quantity or "records",
            attrs=attrs,
        )

    @classmethod
    def from_xarray(cls, data: Any) -> Records:
        """Records from a (abscissa, channel) :class:`xarray.DataArray`, as :meth:`to_xarray`
        writes it: the abscissa's ``units`` attribute (s, Hz or sample), and the optional
        ``unit``, ``node`` (-1: none) and ``reference`` channel coordinates, ``kind`` (default
        ``"time"`` for a time abscissa, else ``"spectrum"``), ``units`` and ``source`` attributes.

        Example:
            >>> recs = Records.from_array(np.arange(6.0).reshape(3, 2), 10.0, unit=["N", "m"])
            >>> back = Records.from_xarray(recs.to_xarray())
            >>> back.units, back.fs_hz, back.stack().tolist() == recs.stack().tolist()
            (('N', 'm'), 10.0, True)
        """
        if getattr(data, "ndim", None) != 2 or "channel" not in getattr(data, "dims", ()):
            raise InvalidParameterError(
                "from_xarray takes a 2-D DataArray with a 'channel' dimension, as Records.to_xarray writes"
            )
        dim = next(d for d in data.dims if d != "channel")
        data = data.transpose(dim, "channel")
        x = np.asarray(data[dim].values, dtype=np.float64)
        x_unit = str(data[dim].attrs.get("units", {"time": "s", "frequency": "Hz"}.get(dim, "sample")))
        kind = str(data.attrs.get("kind", "time" if x_unit == "s" else "spectrum"))
        names = [str(c) for c in data["channel"].values]

        def per_channel(coord: str, default: Any) -> list[Any]:
            return list(data[coord].values) if coord in data.coords else [default] * len(names)

        units = per_channel("unit", str(data.attrs.get("units", "")))
        nodes = per_channel("node", -1)
        references = per_channel("reference", "")
        values = np.asarray(data.values)
        return cls(
            (
                Record(
                    name,
                    x,
                    values[:, j],
                    kind=kind,
                    unit=str(units[j]),
                    abscissa_unit=x_unit,
                    node=None if int(nodes[j]) < 0 else int(nodes[j]),
                    reference=str(references[j]),
                )
                for j, name in enumerate(names)
            ),
            source=str(data.attrs.get("source", "")),
        )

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
    if quantity not in _RUN_QUANTITIES:
        raise InvalidParameterError(f"quantity must be one of {sorted(_RUN_QUANTITIES)}, got {quantity!r}")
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
    unit = QUANTITY_UNITS[quantity]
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
