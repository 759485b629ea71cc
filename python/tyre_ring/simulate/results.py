"""The results of a run: :class:`BatchRun` (the kernel's arrays, batch axis first) and :class:`Run`
(one tyre's row of it, a view), with their summaries and xarray forms."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Generic, TypeVar, cast, overload

import numpy as np
import numpy.typing as npt

from .. import _core
from .._display import Cell, Field, byte_size, fields_html, fields_text, html_table, short_list, text_table
from .._extras import needs
from .._typing import FloatArray
from ..model import PER_ELEMENT, Tyre
from ..units import UNITS
from .excitations import (
    RECORDABLE,
    Excitation,
    Hammer,
    IntegratorName,
    MovingLoad,
    _describe,
    _excitation_data,
)
from .tyres import TyreBatch


def _xarray() -> Any:
    with needs("sweep", "to_xarray"):
        import xarray as xr
    return xr


_T = TypeVar("_T")


class _Read(Generic[_T]):
    """An attribute read through to the same name on ``obj.<source>`` (the kernel's output of a batch, or
    the batch of a run), or with ``row`` its row ``obj.index`` (a view, no copy; a scalar as float): one
    line per field instead of a property each, typed for mypy."""

    def __init__(self, source: str, *, row: bool = False) -> None:
        self.source = source
        self.row = row

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    @overload
    def __get__(self, obj: None, owner: type | None = None) -> _Read[_T]: ...
    @overload
    def __get__(self, obj: object, owner: type | None = None) -> _T: ...
    def __get__(self, obj: object | None, owner: type | None = None) -> _Read[_T] | _T:
        if obj is None:
            return self
        value = getattr(getattr(obj, self.source), self.name)
        if self.row:
            value = value[getattr(obj, "index")]  # noqa: B009 (obj is any holder of an index)
            value = float(value) if np.ndim(value) == 0 else value
        return cast(_T, value)


@dataclass(frozen=True, eq=False)
class BatchRun:
    """The result of :func:`simulate_batch`: the kernel's arrays, with the batch axis first.

    ``len(batch)`` is the number of tyres; ``batch[k]`` is the :class:`Run` of tyre k, a view of row k
    (no copy). The shapes are those of :class:`Run` with a leading axis of B tyres, except the ones
    every tyre shares: ``t``, ``snapshot_t``, ``sensors``, ``dt``, ``n_steps``, ``integrator``.
    The time series (``t``, the records, snapshots, load angle, contact force) are views of one
    buffer the kernel filled: keeping any one of them keeps the whole buffer in memory (``.copy()``
    the one you want to keep alone). A batch and its runs pickle (multiprocessing, joblib, Dask),
    each array as its own copy.

    Attributes:
        tyres, excitation: what was run (one excitation, or a tuple of one per tyre).
        output: the kernel's arrays (:class:`tyre_ring._core.BatchOutput`), read through the
            properties below.

    Printed, a short summary (what was run, the step, the sensors, the varied parameters, what was
    recorded and its size) and a table of each tyre; in Jupyter the same as HTML; :meth:`to_xarray`
    gives the whole batch to xarray with the varied parameters as coordinates.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> base = tr.Tyre.preset("pirelli-175-70-r13")
        >>> batch = tr.TyreBatch.from_tyre(base, s_n=base.s_n * np.array([0.8, 1.25]))
        >>> runs = tr.simulate_batch(batch, tr.Hammer(), duration=0.03)
        >>> len(runs), runs.acceleration.shape, bool(runs[1].half_delay == runs.half_delay[1])
        (2, (2, 1501, 4), True)
        >>> print(repr(runs).splitlines()[5])
          varied s_n   1.66e+05 to 2.594e+05 N/m
    """

    tyres: TyreBatch
    excitation: Excitation | tuple[Excitation, ...]
    output: _core.BatchOutput

    integrator = _Read[IntegratorName]("output")
    dt = _Read[float]("output")
    n_steps = _Read[int]("output")
    sensors = _Read[npt.NDArray[np.int64]]("output")
    t = _Read[FloatArray]("output")
    displacement = _Read[FloatArray]("output")
    velocity = _Read[FloatArray]("output")
    acceleration = _Read[FloatArray]("output")
    snapshot_t = _Read[FloatArray]("output")
    snapshots = _Read[FloatArray]("output")
    arrival_time = _Read[FloatArray]("output")
    front_speed = _Read[FloatArray]("output")
    half_delay = _Read[FloatArray]("output")
    stability_limit = _Read[FloatArray]("output")
    snapshot_load_angle = _Read[FloatArray]("output")

    @property
    def load_angle(self) -> FloatArray:
        return _road(self.output.load_angle, self.t)

    @property
    def contact_force(self) -> FloatArray:
        return _road(self.output.contact_force, self.t)

    def __len__(self) -> int:
        return len(self.output)

    def __getitem__(self, k: int) -> Run:
        if not -len(self) <= k < len(self):
            raise IndexError(f"tyre {k} is out of range for a batch of {len(self)}")
        return Run(self, k % len(self))

    def __iter__(self) -> Iterator[Run]:
        return (self[k] for k in range(len(self)))

    # ---- what was run, for people and for xarray ------------------------------------------------
    def _excitations(self) -> tuple[Excitation, ...]:
        e = self.excitation
        return e if isinstance(e, tuple) else (e,)

    def _recorded(self) -> list[str]:
        return [q for q in RECORDABLE if getattr(self.output, q).shape[1] > 0]

    def _hammered(self) -> bool:
        return any(isinstance(e, Hammer) for e in self._excitations())

    def varied(self) -> dict[str, FloatArray]:
        """The tyre parameters that differ between the tyres of the batch: name → (B,) values, or
        (B, N) for a parameter given per element; the batch's own arrays for
        :meth:`TyreBatch.from_tyre`, found by comparing the tyres for :meth:`TyreBatch.from_tyres`.

        Example:
            >>> import numpy as np, tyre_ring as tr
            >>> base = tr.Tyre.preset("pirelli-175-70-r13")
            >>> tyres = [base, base.replace(s_n=2 * base.s_n)]
            >>> runs = tr.simulate_batch(tyres, tr.Hammer(), duration=1e-3)
            >>> {name: (values / base.s_n).tolist() for name, values in runs.varied().items()}
            {'s_n': [1.0, 2.0]}
        """
        tyres = self.tyres
        if tyres.tyres is None:
            return dict(tyres.varied)
        out: dict[str, FloatArray] = {}
        n = tyres.base.n_elements
        for name in ("diameter", *PER_ELEMENT, "s_b"):
            values = [getattr(t, name) for t in tyres.tyres]
            if all(isinstance(v, float) for v in values):
                column = np.array(values, dtype=np.float64)
            else:
                column = np.stack([np.broadcast_to(np.asarray(v, dtype=np.float64), (n,)) for v in values])
            if not np.all(column == column[:1]):
                out[name] = column
        return out

    def _sizes(self, k: int | None) -> tuple[str, str]:
        """What the sensors recorded, and the snapshots, with their sizes (of tyre k, or all)."""
        recorded = self._recorded()
        shape = ("" if k is not None else f"{len(self)} × ") + f"{self.t.size} × {self.sensors.size}"
        nbytes = sum(getattr(self.output, q)[k if k is not None else slice(None)].nbytes for q in recorded)
        sensors = (
            f"{', '.join(recorded)}: {shape} {'each ' if len(recorded) > 1 else ''}({byte_size(nbytes)})"
            if recorded
            else "nothing"
        )
        snaps = self.output.snapshots[k if k is not None else slice(None)]
        n_snap = self.snapshot_t.size
        snapshots = f"{n_snap} × {snaps.shape[-1]} ({byte_size(snaps.nbytes)})" if n_snap else "none"
        return sensors, snapshots

    def _common_fields(self) -> list[Field]:
        duration = self.n_steps * self.dt
        return [
            ("integrator", self.integrator, "", ""),
            ("dt", 1e6 * self.dt, ".4g", "µs"),
            ("duration", f"{1e3 * duration:.4g} ms ({self.n_steps} steps)", "", ""),
            ("sensors", short_list([int(s) for s in self.sensors]) or "none", "", ""),
        ]

    def _summary(self) -> tuple[str, list[Field], list[str], list[list[Cell]]]:
        kinds = {type(e) for e in self._excitations()}
        what = (
            _describe(self._excitations()[0])
            if not isinstance(self.excitation, tuple)
            else f"one {'/'.join(sorted(k.__name__ for k in kinds))} per tyre"
        )
        title = f"BatchRun: {len(self)} tyres of {self.tyres.base.n_elements} elements, {what}"
        rows = self._common_fields()
        varied = self.varied()
        for name, values in varied.items():
            rows.append((f"varied {name}", f"{values.min():.4g} to {values.max():.4g}", "", UNITS[name]))
        headers = ["tyre", *varied]
        speeds = [e.speed for e in self._excitations() if isinstance(e, MovingLoad)]
        if isinstance(self.excitation, tuple) and len(speeds) == len(self):
            headers.append("speed km/h")
        if self._hammered():
            for label, values, unit in (
                ("half delay", 1e3 * self.half_delay, "ms"),
                ("front speed", 3.6 * self.front_speed, "km/h"),
            ):
                found = values[np.isfinite(values)]
                span = f"{found.min():.4g} to {found.max():.4g}" if found.size else "none in the record"
                rows.append((label, span, "", unit if found.size else ""))
            headers += ["half delay ms", "front speed km/h"]
        sensors, snapshots = self._sizes(None)
        rows += [("recorded", sensors, "", ""), ("snapshots", snapshots, "", "")]
        table: list[list[Cell]] = []
        for k in range(len(self)):
            row: list[Cell] = [k]
            for values in varied.values():
                v = values[k]
                row.append(float(v) if v.ndim == 0 else f"{v.min():.4g}..{v.max():.4g}")
            if "speed km/h" in headers:
                row.append(3.6 * speeds[k])
            if self._hammered():
                row += [1e3 * float(self.half_delay[k]), 3.6 * float(self.front_speed[k])]
            table.append(row)
        return title, rows, headers, table

    def __repr__(self) -> str:
        title, rows, headers, table = self._summary()
        return fields_text(title, rows) + "\n" + text_table(headers, table)

    def _repr_html_(self) -> str:
        title, rows, headers, table = self._summary()
        return fields_html(title, rows) + html_table(headers, table)

    def to_xarray(self) -> Any:
        """The batch as an :class:`xarray.Dataset` with dims (batch, time, sensor), the arrays shared
        with the run (no copy). Needs xarray.

        Variables, named and in the units of :data:`tyre_ring.units.UNITS` (the sweep's Zarr
        variables use the same): ``displacement``, ``velocity``, ``acceleration`` (those recorded),
        m, m/s, m/s^2; for a hammer, ``arrival_time_ms`` (batch, sensor), ``half_delay_ms`` and
        ``front_speed_kmh`` (batch); ``snapshots`` (batch, snapshot_time, element), m, when taken;
        for a moving load ``load_angle`` (batch, time), rad, and for a penalty contact
        ``contact_force``, N; ``stability_limit`` (batch), s. Coordinates: ``time`` and
        ``snapshot_time`` (s), ``sensor`` (the element) and its ``angle`` (rad), ``batch`` (0..B-1)
        and the tyre parameters that vary over it (:meth:`varied`, in their units; ``speed_kmh`` for
        moving loads of different speeds). Every unit is in its variable's ``attrs["units"]``.
        Attributes: ``tyre`` (the base tyre) and ``excitation`` as JSON, ``integrator``, ``dt_s``,
        ``n_steps``.

        Example:
            >>> import numpy as np, tyre_ring as tr
            >>> base = tr.Tyre.preset("pirelli-175-70-r13")
            >>> batch = tr.TyreBatch.from_tyre(base, s_n=base.s_n * np.array([0.8, 1.25]))
            >>> ds = tr.simulate_batch(batch, tr.Hammer(), duration=0.03).to_xarray()
            >>> ds["acceleration"].dims, ds["acceleration"].attrs["units"], ds["s_n"].attrs["units"]
            (('batch', 'time', 'sensor'), 'm/s^2', 'N/m')
            >>> half_delay = ds["half_delay_ms"]   # ms: a stiffer belt carries the front faster
            >>> half_delay.attrs["units"], bool(half_delay[1] < half_delay[0])
            ('ms', True)
        """
        xr = _xarray()
        n = self.tyres.base.n_elements

        def var(dims: tuple[str, ...], values: Any, name: str) -> Any:
            return xr.Variable(dims, values, attrs={"units": UNITS[name]})

        coords: dict[str, Any] = {
            "batch": ("batch", np.arange(len(self))),
            "time": var(("time",), self.t, "time"),
            "sensor": xr.Variable(("sensor",), self.sensors, attrs={"units": "1", "long_name": "element"}),
            "angle": var(("sensor",), 2 * math.pi * self.sensors / n, "angle"),
        }
        for name, values in self.varied().items():
            coords[name] = var(("batch",) if values.ndim == 1 else ("batch", "element"), values, name)
        loads = [e for e in self._excitations() if isinstance(e, MovingLoad)]
        if isinstance(self.excitation, tuple) and len(loads) == len(self):
            coords["speed_kmh"] = var(("batch",), 3.6 * np.array([e.speed for e in loads]), "speed_kmh")
        data: dict[str, Any] = {
            q: var(("batch", "time", "sensor"), getattr(self.output, q), q) for q in self._recorded()
        }
        if self._hammered():
            data["arrival_time_ms"] = var(("batch", "sensor"), 1e3 * self.arrival_time, "arrival_time_ms")
            data["half_delay_ms"] = var(("batch",), 1e3 * self.half_delay, "half_delay_ms")
            data["front_speed_kmh"] = var(("batch",), 3.6 * self.front_speed, "front_speed_kmh")
        if self.snapshot_t.size or any(v.ndim == 2 for v in self.varied().values()):
            coords["element"] = xr.Variable(("element",), np.arange(n), attrs={"units": "1"})
        if self.snapshot_t.size:
            coords["snapshot_time"] = var(("snapshot_time",), self.snapshot_t, "time")
            data["snapshots"] = var(("batch", "snapshot_time", "element"), self.snapshots, "displacement")
        if loads:
            data["load_angle"] = var(("batch", "time"), self.load_angle, "load_angle")
            if any(e.mode == "penalty" for e in loads):
                data["contact_force"] = var(("batch", "time"), self.contact_force, "contact_force")
        data["stability_limit"] = var(("batch",), self.stability_limit, "stability_limit")
        excitation = (
            [_excitation_data(e) for e in self.excitation]
            if isinstance(self.excitation, tuple)
            else _excitation_data(self.excitation)
        )
        attrs = {
            "tyre": json.dumps(self.tyres.base.to_dict()),
            "excitation": json.dumps(excitation),
            "integrator": self.integrator,
            "dt_s": self.dt,
            "n_steps": self.n_steps,
            "created_by": "tyre-ring simulate",
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)


def _road(values: FloatArray, t: FloatArray) -> FloatArray:
    """A road quantity of the batch; without a road the kernel keeps none: NaN, without memory."""
    if values.shape[1] == t.shape[0]:
        return values
    return np.broadcast_to(np.float64(np.nan), (values.shape[0], t.shape[0]))


@dataclass(frozen=True, eq=False)
class Run:
    """The result of :func:`simulate`: tyre ``index`` of a :class:`BatchRun` (a view, no copy).
    Arrays are float64, SI units.

    Attributes:
        tyre, excitation, integrator: what was run.
        dt: the time step used, s. n_steps: the steps made.
        t: record times (n_times,), s.
        displacement, velocity, acceleration: (n_times, n_sensors) at the sensor elements;
            m, m/s, m/s² ((0, n_sensors) for a quantity not recorded).
        sensors: the sensor elements (n_sensors,).
        snapshot_t: (n_snapshots,) s; snapshots: (n_snapshots, N) displacement of every element, m.
        arrival_time: (n_sensors,) first arrival of the hammer's wave front at each sensor, s (NaN
            where none came, and for excitations other than a hammer).
        front_speed: least-squares front speed over the sensors between the hit and the opposite
            point, m/s (NaN if undefined).
        half_delay: arrival time at the point opposite the hit, s.
        stability_limit: the integrator's largest stable step for this tyre, s.
        load_angle, snapshot_load_angle: a moving load's contact angle at each record and snapshot,
            rad (NaN without one). contact_force: the road's normal force of a penalty contact at
            each record, N (NaN without one).

    Printed, a short summary with units; in Jupyter the same as HTML; :meth:`to_xarray` gives it to
    xarray.

    Example:
        >>> import tyre_ring as tr
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(duration=1e-3), duration=0.03)
        >>> print(run)
        Run: hammer on element 0, 0.01 N s, 1 ms pulse, on pirelli-175-70-r13 (72 elements)
          integrator        symplectic_euler
          dt                20 µs
          duration          30 ms (1500 steps)
          sensors           0, 18, 36, 54
          half delay        17.25 ms
          front speed       195.3 km/h
          wave speed πD/2T  196.7 km/h
          recorded          displacement, velocity, acceleration: 1501 × 4 each (144 kB)
          snapshots         none
    """

    batch: BatchRun
    index: int = 0

    @cached_property
    def tyre(self) -> Tyre:
        return self.batch.tyres[self.index]

    @property
    def excitation(self) -> Excitation:
        e = self.batch.excitation
        return e[self.index] if isinstance(e, tuple) else e

    integrator = _Read[IntegratorName]("batch")
    dt = _Read[float]("batch")
    n_steps = _Read[int]("batch")
    sensors = _Read[npt.NDArray[np.int64]]("batch")
    t = _Read[FloatArray]("batch")
    displacement = _Read[FloatArray]("batch", row=True)
    velocity = _Read[FloatArray]("batch", row=True)
    acceleration = _Read[FloatArray]("batch", row=True)
    snapshot_t = _Read[FloatArray]("batch")
    snapshots = _Read[FloatArray]("batch", row=True)
    arrival_time = _Read[FloatArray]("batch", row=True)
    front_speed = _Read[float]("batch", row=True)
    half_delay = _Read[float]("batch", row=True)
    stability_limit = _Read[float]("batch", row=True)
    load_angle = _Read[FloatArray]("batch", row=True)
    snapshot_load_angle = _Read[FloatArray]("batch", row=True)
    contact_force = _Read[FloatArray]("batch", row=True)

    @property
    def half_delay_speed(self) -> float:
        """The paper's wave speed V_w = πD/(2T) from the half delay T, m/s."""
        return math.pi * self.tyre.diameter / (2.0 * self.half_delay)

    def summary(self) -> dict[str, Any]:
        """JSON-ready figures of a hammer run (the keys of ``tyre-ring hammer --json``)."""
        return {
            "sensors": [int(s) for s in self.sensors],
            "arrival_ms": [None if math.isnan(a) else 1e3 * float(a) for a in self.arrival_time],
            "half_delay_ms": None if math.isnan(self.half_delay) else 1e3 * self.half_delay,
            "front_speed_kmh": None if math.isnan(self.front_speed) else 3.6 * self.front_speed,
            "half_delay_speed_kmh": (None if math.isnan(self.half_delay) else 3.6 * self.half_delay_speed),
            "integrator": self.integrator,
            "dt_s": self.dt,
        }

    def _summary(self) -> tuple[str, list[Field]]:
        tyre = self.tyre
        name = (
            f"{tyre.name} ({tyre.n_elements} elements)"
            if tyre.name
            else f"a tyre of {tyre.n_elements} elements"
        )
        rows = self.batch._common_fields()
        e = self.excitation
        if isinstance(e, Hammer):
            rows += [
                ("half delay", 1e3 * self.half_delay, ".4g", "ms"),
                ("front speed", 3.6 * self.front_speed, ".4g", "km/h"),
                ("wave speed πD/2T", 3.6 * self.half_delay_speed, ".4g", "km/h"),
            ]
        sensors, snapshots = self.batch._sizes(self.index)
        rows += [("recorded", sensors, "", ""), ("snapshots", snapshots, "", "")]
        return f"Run: {_describe(e)}, on {name}", rows

    def __repr__(self) -> str:
        return fields_text(*self._summary())

    def _repr_html_(self) -> str:
        return fields_html(*self._summary())

    def to_xarray(self) -> Any:
        """The run as an :class:`xarray.Dataset` with dims (time, sensor): the variables,
        coordinates and units of :meth:`BatchRun.to_xarray` without the batch dimension (a
        parameter varied over the batch stays as a scalar coordinate), the arrays shared with the
        run (no copy). Attributes: ``tyre`` (this run's tyre) and ``excitation`` as JSON
        (:meth:`tyre_ring.Tyre.from_dict` reads the tyre back), ``integrator``, ``dt_s``,
        ``n_steps``. Needs xarray.

        Example:
            >>> import json, tyre_ring as tr
            >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
            >>> ds = tr.simulate(tyre, tr.Hammer(), duration=0.03).to_xarray()
            >>> ds["displacement"].dims, ds["displacement"].attrs["units"], ds["time"].attrs["units"]
            (('time', 'sensor'), 'm', 's')
            >>> round(float(ds["half_delay_ms"])), ds["half_delay_ms"].attrs["units"]
            (17, 'ms')
            >>> tr.Tyre.from_dict(json.loads(ds.attrs["tyre"])) == tyre
            True
        """
        ds = self.batch.to_xarray().isel(batch=self.index).drop_vars("batch")
        ds.attrs["tyre"] = json.dumps(self.tyre.to_dict())
        ds.attrs["excitation"] = json.dumps(_excitation_data(self.excitation))
        return ds
