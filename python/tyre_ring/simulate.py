"""Time-stepped runs: excitations, :func:`simulate`, :func:`simulate_batch` and their results.

The stepping happens in the Rust kernel with the GIL released; this module only checks arguments,
builds the kernel's inputs and wraps its arrays.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import Any, Generic, TypeAlias, TypeVar, cast, get_args, overload

import numpy as np
import numpy.typing as npt

from . import _core
from ._checks import real_number, whole_number
from ._display import Cell, Field, byte_size, fields_html, fields_text, html_table, short_list, text_table
from ._extras import needs
from ._typing import FloatArray
from .dispersion import force_for_depth
from .errors import InvalidParameterError
from .model import PER_ELEMENT, Tyre
from .units import UNITS

__all__ = [
    "DEFAULT_DEPTH",
    "BatchRun",
    "ContactMode",
    "Excitation",
    "Hammer",
    "InitialState",
    "IntegratorName",
    "ModeShape",
    "MovingLoad",
    "Quantity",
    "Run",
    "TyreBatch",
    "simulate",
    "simulate_batch",
]

Progress: TypeAlias = Callable[[int, int], object]

#: The kernel's names, as ``Literal`` types the extension builds from its own enums: the time
#: integrators, how a moving load's road acts on the ring, and the quantities a run records.
IntegratorName: TypeAlias = _core._Integrator
ContactMode: TypeAlias = _core._Contact
Quantity: TypeAlias = _core._Quantity
#: How the wave-front detector reads the state: "steps" (at every step, interpolated linearly) or
#: "continuous" (crossings located inside a step from the closed form; ``exact`` on uniform tyres).
FrontDetection: TypeAlias = _core._FrontDetection


def _names(choice: object) -> tuple[str, ...]:
    """The names of a choice type: ``Literal["a", "b"]`` (or its union form) gives ("a", "b")."""
    args = get_args(choice)
    return tuple(name for a in args for name in (get_args(a) or (a,)))


INTEGRATORS = tuple(_core.integrators())
RECORDABLE = _names(Quantity)
CONTACT_MODES = _names(ContactMode)

#: The road's indentation of a :class:`MovingLoad` given neither depth nor patch length, m.
DEFAULT_DEPTH = 5e-3


def _record(record: object) -> list[Quantity] | None:
    """The quantities to record as a list (None: all three); the kernel refuses unknown names."""
    if record is None:
        return None
    names = [record] if isinstance(record, str) else record
    try:
        return list(names)  # type: ignore[call-overload,no-any-return]
    except TypeError:
        raise InvalidParameterError(f"record must be a sequence of quantity names, got {record!r}") from None


def _check_fields(excitation: object, what: str, **checks: Callable[[object, str], object]) -> None:
    """Replace each named field of a frozen excitation by its checked value; a refusal names it
    "<what> <field>"."""
    for name, check in checks.items():
        object.__setattr__(excitation, name, check(getattr(excitation, name), f"{what} {name}"))


@dataclass(frozen=True)
class Hammer:
    """A hammer hit on one element (docs/physics.md §5).

    Attributes:
        element: the element hit (0..N-1). Default 0.
        impulse: J, N·s (non-zero). Default 0.01 N·s. Positive pushes outward; the linear ring's
            response to an inward blow is the same with the sign turned.
        duration: τ, s. 0 (default) is an ideal impulse (v += J/m at t = 0); τ > 0 a half-sine force
            (πJ/2τ)·sin(πt/τ) on 0 ≤ t ≤ τ with the same impulse, like a real hammer tip.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> run = tr.simulate(tyre, Hammer(element=0, impulse=0.01), duration=1e-3, sensors=[0])
        >>> float(run.velocity[0, 0]) == 0.01 / tyre.mass   # an ideal impulse: v = J/m at t = 0, m/s
        True
        >>> pulse = tr.simulate(tyre, Hammer(duration=1e-3), duration=0.03)   # a 1 ms hammer tip
        >>> 14 < 1e3 * pulse.half_delay < 18   # ms to the opposite point: the paper measured 14-17
        True
    """

    element: int = 0
    impulse: float = 1e-2
    duration: float = 0.0

    def __post_init__(self) -> None:
        _check_fields(self, "hammer", element=whole_number, impulse=real_number, duration=real_number)

    def _to_core(self, tyre: Tyre) -> _core.Excitation:
        return _core.Excitation.hammer(self.element, self.impulse, self.duration)


@dataclass(frozen=True)
class ModeShape:
    """Start at rest in the shape x_i = amplitude·cos(order·θ_i − phase), θ_i = 2πi/N.

    On a uniform ring this is exactly the eigenmode of that order, so the run shows it vibrating at
    its own frequency; on a non-uniform ring it is an initial shape.

    Attributes:
        order: n, waves round the circumference (0..N/2).
        amplitude: m. Default 1 mm.
        phase: rad; π/(2n) turns the cosine shape into the sine one. Default 0.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> run = tr.simulate(tyre, ModeShape(order=4), duration=0.02, integrator="exact", sensors=[0, 9])
        >>> (1e3 * run.displacement[0]).round(12).tolist()   # cos 4θ at θ = 0° and 45°, mm
        [1.0, -1.0]
        >>> bool(np.allclose(run.displacement[:, 1], -run.displacement[:, 0]))   # it keeps its shape
        True
    """

    order: int
    amplitude: float = 1e-3
    phase: float = 0.0

    def __post_init__(self) -> None:
        _check_fields(self, "mode", order=whole_number, amplitude=real_number, phase=real_number)

    def _to_core(self, tyre: Tyre) -> _core.Excitation:
        return _core.Excitation.mode_shape(self.order, self.amplitude, self.phase)


@dataclass(frozen=True, eq=False)
class InitialState:
    """Start from a given displacement x (m) and velocity v (m/s) of every element.

    ``v`` defaults to rest. Both are copied and made read-only.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> theta = 2 * np.pi * np.arange(72) / 72
        >>> start = InitialState(x=1e-3 * np.cos(4 * theta))   # m, at rest
        >>> shape = tr.simulate(tyre, start, duration=0.01, integrator="exact")
        >>> mode = tr.simulate(tyre, ModeShape(order=4), duration=0.01, integrator="exact")
        >>> bool(np.allclose(shape.displacement, mode.displacement, rtol=0, atol=1e-15))   # the same start
        True
    """

    x: FloatArray
    v: FloatArray | None = None

    def __post_init__(self) -> None:
        for name in ("x", "v"):
            value = getattr(self, name)
            if value is None:
                continue
            try:
                array = np.array(value, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise InvalidParameterError(f"initial {name} must be an array of numbers") from exc
            if array.ndim != 1:
                raise InvalidParameterError(
                    f"initial {name} must be 1-D (one value per element), got shape {array.shape}"
                )
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    def _to_core(self, tyre: Tyre) -> _core.Excitation:
        v = self.v if self.v is not None else np.zeros_like(self.x)
        return _core.Excitation.initial_state(self.x, v)


@dataclass(frozen=True)
class MovingLoad:
    """The road's contact moving round the still ring at the rolling speed (docs/physics.md §6).

    The contact centre starts at ``start_angle`` and moves toward increasing θ at speed/R; the road
    is a straight line R − δ from the centre. Depth and speed ramp on smoothly (C¹ ramps of
    ``load_ramp`` and ``speed_ramp`` seconds) so that a start transient is not a standing wave.

    Attributes:
        speed: rolling speed V, m/s (> 0).
        depth: road indentation δ at the centre, m (0 < δ < R); or give ``patch_length`` instead
            (on a flat road L = 2√(2Rδ − δ²)). Default :data:`DEFAULT_DEPTH` (5 mm).
        patch_length: contact patch length L, m (instead of depth).
        mode: "prescribed" (the paper's: the patch follows the road exactly), "penalty"
            (unilateral penalty contact; the road's normal force is recorded) or "force" (a smooth
            raised-cosine force footprint over the patch: the linear model's load, whose steady state
            :func:`tyre_ring.steady_wave` computes exactly).
        load: total force of mode "force", N; None is the force whose static deflection at the
            contact centre equals the depth (uniform tyres).
            The old name "contact" of "penalty" still works, with a DeprecationWarning.
        contact_stiffness: penalty stiffness per element, N/m (mode "penalty"). Default 1e5 N/m.
        contact_damping: penalty damping per element, N·s/m (mode "penalty"). Default 0.
        start_angle: contact angle at t = 0, rad. Default 0 (element 0).
        load_ramp: s over which the depth ramps on. Default 0.01 s.
        speed_ramp: s over which the speed ramps up. Default 0.05 s.

    Example:
        >>> load = MovingLoad(speed=230 / 3.6)
        >>> round(load.depth_for(0.3) * 1e3, 1)
        5.0
    """

    speed: float
    depth: float | None = None
    patch_length: float | None = None
    mode: ContactMode = "prescribed"
    load: float | None = None
    contact_stiffness: float = 1e5
    contact_damping: float = 0.0
    start_angle: float = 0.0
    load_ramp: float = 0.01
    speed_ramp: float = 0.05

    def __post_init__(self) -> None:
        for name in (
            "speed",
            "contact_stiffness",
            "contact_damping",
            "start_angle",
            "load_ramp",
            "speed_ramp",
        ):
            object.__setattr__(self, name, real_number(getattr(self, name), name))
        for name in ("depth", "patch_length"):
            value = getattr(self, name)
            if value is not None:
                value = real_number(value, name)
                if not value > 0:
                    raise InvalidParameterError(f"{name} = {value} m must be positive")
                object.__setattr__(self, name, value)
        if self.depth is not None and self.patch_length is not None:
            raise InvalidParameterError(
                "give depth or patch_length, not both: on a flat road one fixes the other (L = 2√(2Rδ − δ²))"
            )
        if self.mode == "contact":  # type: ignore[comparison-overlap]
            warnings.warn(
                'MovingLoad(mode="contact") is now mode="penalty", the name the kernel uses too',
                DeprecationWarning,
                stacklevel=3,
            )
            object.__setattr__(self, "mode", "penalty")
        if self.mode not in CONTACT_MODES:
            raise InvalidParameterError(
                f"unknown mode {self.mode!r}: choose one of {', '.join(map(repr, CONTACT_MODES))}"
            )
        if self.load is not None:
            object.__setattr__(self, "load", real_number(self.load, "load"))
            if not self.load > 0:
                raise InvalidParameterError(f"load = {self.load} N must be positive")
        if not self.speed > 0:
            raise InvalidParameterError(f"rolling speed = {self.speed} m/s must be positive")

    def depth_for(self, radius: float) -> float:
        """The depth δ on a tyre of this radius, m."""
        if self.patch_length is not None:
            half = 0.5 * self.patch_length
            if half >= radius:
                raise InvalidParameterError(
                    f"patch_length = {self.patch_length} m must be shorter than the diameter {2 * radius} m"
                )
            return radius - math.sqrt(radius * radius - half * half)
        return DEFAULT_DEPTH if self.depth is None else self.depth

    def patch_half_angle(self, radius: float) -> float:
        """Half the angle the patch spans, rad: acos((R − δ)/R)."""
        return math.acos(max(-1.0, (radius - self.depth_for(radius)) / radius))

    def force_for(self, tyre: Tyre) -> float:
        """The total force of mode "force", N: ``load``, or the force whose static deflection at
        the contact centre is the depth."""
        if self.load is not None:
            return self.load
        return force_for_depth(tyre, self.depth_for(tyre.radius), self.patch_half_angle(tyre.radius))

    def _to_core(self, tyre: Tyre) -> _core.Excitation:
        return _core.Excitation.moving_load(
            self.speed,
            self.depth_for(tyre.radius),
            self.start_angle,
            self.load_ramp,
            self.speed_ramp,
            self.mode,
            stiffness=self.contact_stiffness,
            damping=self.contact_damping,
            force=self.force_for(tyre) if self.mode == "force" else 0.0,
            half_angle=self.patch_half_angle(tyre.radius),
        )


Excitation: TypeAlias = Hammer | ModeShape | InitialState | MovingLoad


def _describe(excitation: Excitation) -> str:
    """An excitation in a few words, with its units."""
    e = excitation
    if isinstance(e, Hammer):
        pulse = f"{1e3 * e.duration:.3g} ms pulse" if e.duration else "ideal impulse"
        return f"hammer on element {e.element}, {e.impulse:.3g} N s, {pulse}"
    if isinstance(e, ModeShape):
        return f"mode shape of order {e.order}, {1e3 * e.amplitude:.3g} mm"
    if isinstance(e, InitialState):
        return "initial state" + (" (x and v)" if e.v is not None else " (x, at rest)")
    return f"moving load at {3.6 * e.speed:.1f} km/h ({e.mode})"


def _excitation_data(excitation: Excitation) -> dict[str, Any]:
    """An excitation as plain data (its type and fields), for a JSON attribute."""
    data: dict[str, Any] = {"type": type(excitation).__name__}
    for f in fields(excitation):
        value = getattr(excitation, f.name)
        data[f.name] = value.tolist() if isinstance(value, np.ndarray) else value
    return data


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


@dataclass(frozen=True, eq=False)
class TyreBatch:
    """Many tyres of one element count.

    Build it from a list of tyres (:meth:`from_tyres`), or from one tyre and arrays of parameters
    with :meth:`from_tyre`: each varied field is an array of shape (B,) (one value per tyre) or
    (B, N) (per element, per tyre). A batch made by :meth:`from_tyre` holds no Python object per tyre:
    its arrays cross to the kernel as they are, and the kernel builds the rings (``batch[k]`` makes
    tyre k's :class:`Tyre` when asked).

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> base = tr.Tyre.preset("pirelli-175-70-r13")
        >>> batch = tr.TyreBatch.from_tyre(base, s_n=base.s_n * np.linspace(0.8, 1.2, 5))
        >>> len(batch)
        5
    """

    base: Tyre
    varied: Mapping[str, FloatArray] = field(default_factory=dict)
    tyres: tuple[Tyre, ...] | None = None

    @classmethod
    def from_tyres(cls, tyres: Sequence[Tyre]) -> TyreBatch:
        tyres = tuple(tyres)
        if not tyres:
            raise InvalidParameterError("the batch holds no tyre")
        for k, t in enumerate(tyres):
            if not isinstance(t, Tyre):
                raise InvalidParameterError(f"batch item {k} is a {type(t).__name__}, not a Tyre")
        return cls(base=tyres[0], tyres=tyres)

    @classmethod
    def from_tyre(cls, tyre: Tyre, **varied: npt.ArrayLike) -> TyreBatch:
        allowed = (*PER_ELEMENT, "diameter", "s_b")
        n = tyre.n_elements
        arrays: dict[str, FloatArray] = {}
        size: int | None = None
        for name, value in varied.items():
            if name not in allowed:
                raise InvalidParameterError(f"cannot vary {name!r}: choose among {', '.join(allowed)}")
            try:
                a = np.array(value, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise InvalidParameterError(f"{name} must be an array of numbers") from exc
            per_element = name in PER_ELEMENT
            if a.ndim == 1 or (per_element and a.ndim == 2 and a.shape[1] == n):
                pass
            else:
                want = "(B,) or (B, N)" if per_element else "(B,)"
                raise InvalidParameterError(f"{name} must have shape {want}, got {a.shape}")
            if size is None:
                size = a.shape[0]
            elif a.shape[0] != size:
                raise InvalidParameterError(
                    f"varied fields disagree on the batch size: {name} has {a.shape[0]}, not {size}"
                )
            a.setflags(write=False)
            arrays[name] = a
        if not size:
            raise InvalidParameterError("give at least one field to vary, with at least one value")
        return cls(base=tyre, varied=arrays)

    def __len__(self) -> int:
        if self.tyres is not None:
            return len(self.tyres)
        return int(next(iter(self.varied.values())).shape[0])

    def _row(self, name: str, k: int) -> Any:
        a = self.varied[name]
        return float(a[k]) if a.ndim == 1 else a[k]

    def __getitem__(self, k: int) -> Tyre:
        if self.tyres is not None:
            return self.tyres[k]
        if not -len(self) <= k < len(self):
            raise IndexError(f"tyre {k} is out of range for a batch of {len(self)}")
        return self.base.replace(**{name: self._row(name, k) for name in self.varied})

    def rings(self) -> _core.RingBatch | list[_core.Ring]:
        """The checked kernel rings (an error names the tyre that is wrong): each tyre's own ring for
        a batch of tyres, or one :class:`tyre_ring._core.RingBatch` built from the arrays."""
        if self.tyres is not None:
            return [t.ring for t in self.tyres]
        b, n = len(self), self.base.n_elements

        def column(name: str) -> FloatArray:
            """(B,) or (B, N): the varied values, or the base tyre's for every tyre."""
            if name in self.varied:
                return self.varied[name]
            value = getattr(self.base, name)
            if isinstance(value, float):
                return np.full(b, value)
            return np.broadcast_to(np.asarray(value, dtype=np.float64), (b, n))

        return _core.RingBatch(
            n,
            column("diameter"),
            column("mass"),
            column("s_f"),
            column("d_f"),
            column("s_n"),
            column("d_n"),
            column("s_b"),
        )


def _excitation(excitation: object, tyre: Tyre) -> _core.Excitation:
    if not isinstance(excitation, Hammer | ModeShape | InitialState | MovingLoad):
        raise InvalidParameterError(
            "excitation must be a Hammer, ModeShape, InitialState or MovingLoad, "
            f"got {type(excitation).__name__}"
        )
    return excitation._to_core(tyre)


def _options(
    integrator: object,
    sensors: object,
    record_every: object,
    snapshot_every: object,
    dt: object,
    duration: object,
    front_fraction: object,
) -> dict[str, Any]:
    if sensors is not None:
        try:
            items = list(sensors)  # type: ignore[call-overload]
        except TypeError:
            raise InvalidParameterError(
                f"sensors must be a list of element indices, got {sensors!r}"
            ) from None
        sensors = [whole_number(s, "sensor element") for s in items]
    return {
        "integrator": integrator,
        "sensors": sensors,
        "record_every": whole_number(record_every, "record_every"),
        "snapshot_every": None if snapshot_every is None else whole_number(snapshot_every, "snapshot_every"),
        "dt": None if dt is None else real_number(dt, "dt"),
        "duration": real_number(duration, "duration"),
        "front_fraction": real_number(front_fraction, "front_fraction"),
    }


def simulate_batch(
    tyres: Sequence[Tyre] | TyreBatch,
    excitation: Excitation | Sequence[Excitation],
    *,
    duration: float = 0.05,
    dt: float | None = None,
    integrator: IntegratorName = "symplectic_euler",
    sensors: Sequence[int] | None = None,
    record_every: int = 1,
    snapshot_every: int | None = None,
    front_fraction: float = 0.05,
    allow_unstable: bool = False,
    threads: int | None = None,
    progress: Progress | None = None,
    record: Sequence[Quantity] | None = None,
    front_detection: FrontDetection = "steps",
) -> BatchRun:
    """Run many tyres with one excitation, in parallel in the Rust kernel.

    Takes the keywords of :func:`simulate` and ``threads`` (None: every core, or ``RAYON_NUM_THREADS``).
    All tyres need the same number of elements; one ``dt`` serves them all (dt=None: the smallest safe
    default among them). ``excitation`` is one for all, or a sequence of one per tyre (e.g. moving
    loads at different speeds). Results are bit-identical for any number of threads.
    ``record`` (as in :func:`simulate`) keeps the memory of a large batch to what it needs.
    ``front_detection = "continuous"`` (``exact`` on uniform tyres) locates the wave front inside
    each step from the closed form, so a hammer analysis may step as coarsely as 1/ω_max.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> base = tr.Tyre.preset("pirelli-175-70-r13")
        >>> batch = tr.TyreBatch.from_tyre(base, s_n=base.s_n * np.array([0.8, 1.0, 1.25]))
        >>> runs = tr.simulate_batch(batch, tr.Hammer(), duration=0.03)
        >>> bool(np.all(np.diff(runs.half_delay) < 0))   # a stiffer belt carries the front faster
        True
    """
    batch = tyres if isinstance(tyres, TyreBatch) else TyreBatch.from_tyres(tyres)
    if threads is not None:
        threads = whole_number(threads, "threads")
        if threads == 0:
            raise InvalidParameterError("threads must be at least 1 (or None for every core)")
    opts = _options(integrator, sensors, record_every, snapshot_every, dt, duration, front_fraction)
    if progress is not None and not callable(progress):
        raise InvalidParameterError("progress must be a callable progress(done_steps, total_steps)")
    if isinstance(excitation, Sequence) and not isinstance(excitation, str):
        excitations = tuple(excitation)
        if len(excitations) != len(batch):
            raise InvalidParameterError(
                f"give one excitation or one per tyre: {len(excitations)} excitations for {len(batch)} tyres"
            )
        core_excitations = [_excitation(e, batch[k]) for k, e in enumerate(excitations)]
        kept: Excitation | tuple[Excitation, ...] = excitations
    else:
        core_excitations = [_excitation(excitation, batch.base)]
        kept = excitation
    out = _core.simulate_batch(
        batch.rings(),
        core_excitations,
        allow_unstable=bool(allow_unstable),
        threads=threads,
        progress=progress,
        record=_record(record),
        front_detection=front_detection,
        **opts,
    )
    return BatchRun(tyres=batch, excitation=kept, output=out)


def simulate(
    tyre: Tyre,
    excitation: Excitation,
    *,
    duration: float = 0.05,
    dt: float | None = None,
    integrator: IntegratorName = "symplectic_euler",
    sensors: Sequence[int] | None = None,
    record_every: int = 1,
    snapshot_every: int | None = None,
    front_fraction: float = 0.05,
    allow_unstable: bool = False,
    progress: Progress | None = None,
    record: Sequence[Quantity] | None = None,
    front_detection: FrontDetection = "steps",
) -> Run:
    """Step one tyre through time in the Rust kernel.

    Args:
        tyre: the ring.
        excitation: a :class:`Hammer`, :class:`ModeShape`, :class:`InitialState` or
            :class:`MovingLoad`.
        duration: simulated time, s; the run makes round(duration/dt) steps.
        dt: time step, s. None picks a safe one: ω_max·dt ≤ 0.1, a quarter of the integrator's
            stability limit at most, and a twentieth of a hammer pulse, rounded down to 1-2-5.
        integrator: ``"euler"`` (explicit, the paper's), ``"symplectic_euler"`` (semi-implicit) or
            ``"exact"`` (exact for the linear ring, unconditionally stable).
        sensors: elements recorded; None is [0, N/4, N/2, 3N/4], the paper's four accelerometers.
        record_every: record the sensors every this many steps.
        snapshot_every: record the whole ring every this many steps (None: no snapshots).
        front_fraction: wave-front threshold as a fraction of the hit element's peak so far.
        allow_unstable: run even at a step the integrator cannot take stably (to watch it blow up).
        progress: optional ``progress(done_steps, total_steps)``, called about every 50 ms.
        record: the sensor quantities to record, e.g. ``("displacement",)``; None records all three
            (displacement, velocity, acceleration). A quantity left out is not computed and comes
            back as an empty array of shape (0, n_sensors).
        front_detection: how the wave-front detector reads the state (docs/physics.md §5):
            ``"steps"`` at every step, the crossing interpolated linearly between steps;
            ``"continuous"`` (``exact`` on a uniform tyre only) the crossing and the hit element's
            peak located inside each step from the closed form of the modes, so that a coarse step
            gives the fronts of a fine one.

    Raises:
        InvalidParameterError: bad input. UnstableStepError: dt at or above the stability limit
            (its ``dt``, ``limit`` and ``integrator`` say which). DivergenceError: the run blew up
            (with allow_unstable=True; its ``step`` and ``time`` say when). TooLargeError (an
            InvalidParameterError and a MemoryError): the records would not fit in memory.

    Example:
        >>> import tyre_ring as tr
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=0.03)
        >>> round(run.half_delay * 1e3)    # ms from the hit to the opposite point
        17
    """
    if not isinstance(tyre, Tyre):
        raise InvalidParameterError(f"tyre must be a Tyre, got {type(tyre).__name__}")
    batch = simulate_batch(
        [tyre],
        excitation,
        duration=duration,
        dt=dt,
        integrator=integrator,
        sensors=sensors,
        record_every=record_every,
        snapshot_every=snapshot_every,
        front_fraction=front_fraction,
        allow_unstable=allow_unstable,
        threads=1,
        progress=progress,
        record=record,
        front_detection=front_detection,
    )
    return batch[0]
