"""Large parameter sweeps: a grid over tyre parameters (and pressure, N, rolling speed) and one
analysis, run in chunks, each chunk one batched kernel call, written to Zarr as it finishes.

A sweep is described by a plain mapping (usually a TOML file, see ``examples/pressure-speed-map.toml``)::

    [sweep]
    analysis = "steady_wave"    # "modes", "critical_speed", "hammer" or "steady_wave"
    chunk_size = 2000           # runs per chunk (rounded to whole rows of the first variable)
    [tyre]
    preset = "pirelli-175-70-r13"   # or: file = "my-tyre.toml"
    [grid]                      # one dimension per variable, in this order
    pressure_mpa = [0.15, 0.2, 0.25]
    speed_kmh = { start = 100, stop = 300, step = 10 }
    [options]                   # analysis options (see ANALYSES)

Variables: the Tyre fields ``mass``, ``s_f``, ``d_f``, ``s_n``, ``d_n``, ``s_b``, ``diameter``; the
ratios ``s_f_per_mass`` and ``s_n_per_mass`` (1/s², at the base tyre's mass); ``pressure_mpa`` (through
:meth:`Tyre.at_pressure`); ``n_elements``; and ``speed_kmh`` (the analysis ``steady_wave`` only). A value
list is given as a list, ``{start, stop, step}`` (stop included), or ``{start, stop, num}`` with an
optional ``scale = "log"``.

Results are an :class:`xarray.Dataset` with one dimension per variable (units in attributes), stored in
Zarr. Each chunk is on disk before more are scheduled; running the same sweep with the same output
again resumes and recomputes nothing done; a changed configuration against an existing output is
refused. Each chunk's checksum is recorded with it and checked on resume (and by
:func:`verify_results`): a damaged or missing chunk is recomputed, never kept. Executors: the local
kernel threads (default), or Dask distributed (a Client or a scheduler address): workers run chunks,
the caller writes them.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import integer, real_number
from ._extras import require
from ._typing import FloatArray
from .dispersion import order_damping, order_stiffness, order_weights
from .errors import InvalidParameterError
from .model import Tyre
from .paper import DEFAULT_PRESET
from .units import UNITS as _UNITS

if sys.version_info >= (3, 11):
    import tomllib
else:  # the same parser before it joined the standard library
    import tomli as tomllib

__all__ = [
    "ANALYSES",
    "StoreCheck",
    "SweepSpec",
    "load_config",
    "open_results",
    "run_sweep",
    "verify_results",
]


TYRE_FIELDS = ("mass", "s_f", "d_f", "s_n", "d_n", "s_b", "diameter")
#: The grid variables and their units (from the package's one table, :data:`tyre_ring.units.UNITS`).
UNITS = {
    name: _UNITS[name]
    for name in (*TYRE_FIELDS, "s_f_per_mass", "s_n_per_mass", "pressure_mpa", "n_elements", "speed_kmh")
}

#: analysis -> (its options with defaults, its output variables with units and extra dimensions)
ANALYSES: dict[str, dict[str, Any]] = {
    "modes": {
        "options": {"orders": [1, 2, 3, 4, 5, 6, 7, 8, 9]},
        "outputs": {"frequency_hz": ("Hz", ("order",)), "damping_ratio": ("1", ("order",))},
    },
    "critical_speed": {"options": {}, "outputs": {"critical_speed_kmh": ("km/h", ())}},
    "hammer": {
        "options": {"duration_s": 0.04, "dt_s": None, "integrator": "auto", "impulse_ns": 0.01},
        "outputs": {"half_delay_ms": ("ms", ()), "front_speed_kmh": ("km/h", ())},
    },
    "steady_wave": {
        "options": {"depth_m": 0.005},
        "outputs": {
            "standing_wave": ("1", ()),
            "dominant_order": ("1", ()),
            "amplitude_m": ("m", ()),
            "critical_speed_kmh": ("km/h", ()),
        },
    },
}


def _values(name: str, spec: object) -> FloatArray:
    if isinstance(spec, list):
        try:
            values = np.array(spec, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidParameterError(f"grid.{name}: the list must hold numbers") from None
    elif isinstance(spec, Mapping):
        unknown = set(spec) - {"start", "stop", "step", "num", "scale"}
        if unknown:
            raise InvalidParameterError(f"grid.{name}: unknown key(s) {', '.join(sorted(unknown))}")
        try:
            start, stop = float(spec["start"]), float(spec["stop"])
        except (KeyError, TypeError, ValueError):
            raise InvalidParameterError(f"grid.{name}: give numbers 'start' and 'stop'") from None
        if ("step" in spec) == ("num" in spec):
            raise InvalidParameterError(f"grid.{name}: give exactly one of 'step' or 'num'")
        if "step" in spec:
            step = spec["step"]
            if not isinstance(step, int | float) or step <= 0 or stop < start:
                raise InvalidParameterError(f"grid.{name}: step must be positive and stop >= start")
            values = np.asarray(
                start + step * np.arange(math.floor((stop - start) / step + 1e-9) + 1), dtype=np.float64
            )
        else:
            num = integer(spec["num"], f"grid.{name}.num", minimum=1)
            if spec.get("scale", "linear") == "log":
                if start <= 0 or stop <= 0:
                    raise InvalidParameterError(f"grid.{name}: a log scale needs positive start and stop")
                values = np.asarray(np.geomspace(start, stop, num), dtype=np.float64)
            elif spec.get("scale", "linear") == "linear":
                values = np.linspace(start, stop, num)
            else:
                raise InvalidParameterError(f"grid.{name}: scale is 'linear' or 'log'")
    else:
        raise InvalidParameterError(
            f"grid.{name}: give a list of values or {{start, stop, step|num}}, got {type(spec).__name__}"
        )
    if values.size == 0:
        raise InvalidParameterError(f"grid.{name} is empty")
    if not np.all(np.isfinite(values)):
        raise InvalidParameterError(f"grid.{name} has non-finite values")
    return values


@dataclass(frozen=True)
class SweepSpec:
    """A checked sweep: base tyre, grid, analysis and its options.

    Example:
        >>> from tyre_ring.sweep import parse_config
        >>> speeds = {"start": 100, "stop": 300, "step": 50}   # km/h, stop included
        >>> grid = {"pressure_mpa": [0.15, 0.2, 0.25], "speed_kmh": speeds}
        >>> spec = parse_config({"sweep": {"analysis": "steady_wave"}, "grid": grid})
        >>> spec.dims, spec.shape, spec.n_runs   # speed_kmh: each tyre's inner sweep, not a dimension
        (('pressure_mpa',), (3,), 15)
    """

    base: Tyre
    grid: dict[str, FloatArray]
    analysis: str
    options: dict[str, Any]
    chunk_size: int
    config: dict[str, Any]

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(n for n in self.grid if n != "speed_kmh")

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.grid[n].size for n in self.dims)

    @property
    def n_runs(self) -> int:
        return int(np.prod(self.shape)) * (self.grid["speed_kmh"].size if "speed_kmh" in self.grid else 1)

    @property
    def block(self) -> int:
        """Slices of the first dimension per chunk: chunks are whole rows, so each is a region."""
        inner = int(np.prod(self.shape[1:])) if len(self.shape) > 1 else 1
        per = inner * (self.grid["speed_kmh"].size if "speed_kmh" in self.grid else 1)
        return max(1, self.chunk_size // max(per, 1))

    @property
    def n_chunks(self) -> int:
        return math.ceil(self.shape[0] / self.block) if self.dims else 1

    def fingerprint(self) -> str:
        """What the results depend on: tyre, grid, analysis and options, not the chunking (each run's
        result is the same whatever chunk computes it), so ``chunk_size`` written out or left to its
        default is the same sweep. The store's layout is checked apart (:func:`run_sweep`)."""
        results = {k: v for k, v in self.config.items() if k != "sweep"}
        results["analysis"] = self.analysis
        text = json.dumps(results, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()

    def chunk_bounds(self, chunk: int) -> tuple[int, int]:
        if not self.dims:
            return 0, 1
        start = chunk * self.block
        return start, min(start + self.block, self.shape[0])

    def columns(self, start: int, stop: int) -> dict[str, FloatArray] | None:
        """The varied Tyre fields of rows start..stop as arrays of one value per run (C order), as
        :meth:`tyres` would set them; None where runs need a Tyre each (pressure or element count
        varied). An empty mapping: the base tyre alone."""
        if not self.dims:
            return {}
        if {"pressure_mpa", "n_elements"} & set(self.dims):
            return None
        axes = [self.grid[n] for n in self.dims]
        axes[0] = axes[0][start:stop]
        mass = self.base.uniform_value("mass") if not isinstance(self.base.mass, np.ndarray) else None
        per_mass = mass if mass is not None else 1.0
        scale = {"s_f_per_mass": ("s_f", per_mass), "s_n_per_mass": ("s_n", per_mass)}
        grids = np.meshgrid(*axes, indexing="ij")
        out: dict[str, FloatArray] = {}
        for name, values in zip(self.dims, grids, strict=True):
            field, factor = scale.get(name, (name, 1.0))
            out[field] = np.ascontiguousarray(values.reshape(-1) * factor, dtype=np.float64)
        return out

    def omega_max(self) -> float | None:
        """The highest undamped circular frequency of any run, rad/s, where every run is a uniform
        tyre set through :meth:`columns` (else None). The highest order's stiffness grows with S_f,
        S_n and S_b and the frequency falls with the mass, so the grid's corner of largest
        stiffnesses and smallest mass has it."""
        from .simulate import TyreBatch

        if self.columns(0, 1) is None or not self.base.is_uniform:
            return None
        pick = {name: (np.min if name == "mass" else np.max) for name in self.dims}
        corner = {name: np.array([pick[name](values)]) for name, values in self.grid.items()}
        spec = SweepSpec(self.base, corner, self.analysis, self.options, 1, self.config)
        columns = spec.columns(0, 1)
        assert columns is not None
        return _omega_max(
            TyreBatch.from_tyre(self.base, **columns) if columns else TyreBatch.from_tyres([self.base])
        )

    def tyres(self, start: int, stop: int) -> Iterator[Tyre]:
        """The tyres of rows start..stop of the first dimension, in C order."""
        if not self.dims:
            yield self.base
            return
        axes = [self.grid[n] for n in self.dims]
        axes[0] = axes[0][start:stop]
        mass = self.base.uniform_value("mass") if not isinstance(self.base.mass, np.ndarray) else None
        for values in np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes)):
            changes: dict[str, Any] = {}
            pressure = None
            n_elements = None
            for name, value in zip(self.dims, values, strict=True):
                if name in TYRE_FIELDS:
                    changes[name] = float(value)
                elif name == "s_f_per_mass":
                    changes["s_f"] = float(value) * (mass if mass is not None else 1.0)
                elif name == "s_n_per_mass":
                    changes["s_n"] = float(value) * (mass if mass is not None else 1.0)
                elif name == "pressure_mpa":
                    pressure = float(value)
                elif name == "n_elements":
                    n_elements = int(value)
            tyre = self.base.with_elements(n_elements) if n_elements else self.base
            tyre = tyre.replace(**changes) if changes else tyre
            if pressure is not None:
                tyre = tyre.at_pressure(pressure * 1e6)
            yield tyre


def parse_config(config: Mapping[str, Any], base_dir: Path | None = None) -> SweepSpec:
    """Check a sweep configuration (the mapping a TOML file holds); every error names the key."""
    known = {"sweep", "tyre", "grid", "options"}
    unknown = set(config) - known
    if unknown:
        raise InvalidParameterError(
            f"unknown section(s) {', '.join(sorted(unknown))}; known: {sorted(known)}"
        )
    sweep = config.get("sweep", {})
    if not isinstance(sweep, Mapping):
        raise InvalidParameterError("[sweep] must be a table")
    analysis = sweep.get("analysis")
    if analysis is None:
        raise InvalidParameterError(f"sweep.analysis is missing: choose one of {', '.join(ANALYSES)}")
    if analysis not in ANALYSES:
        raise InvalidParameterError(
            f"unknown sweep.analysis {analysis!r}: choose one of {', '.join(ANALYSES)}"
        )
    chunk_size = integer(sweep.get("chunk_size", 2000), "sweep.chunk_size", minimum=1)
    if set(sweep) - {"analysis", "chunk_size"}:
        raise InvalidParameterError(
            f"unknown key(s) in [sweep]: {sorted(set(sweep) - {'analysis', 'chunk_size'})}"
        )

    tyre_cfg = config.get("tyre", {"preset": DEFAULT_PRESET})
    if not isinstance(tyre_cfg, Mapping) or len(tyre_cfg) != 1 or not ({"preset", "file"} & set(tyre_cfg)):
        raise InvalidParameterError("[tyre] takes exactly one of preset = NAME or file = PATH")
    if "preset" in tyre_cfg:
        base = Tyre.preset(str(tyre_cfg["preset"]))
    else:
        path = Path(str(tyre_cfg["file"]))
        base = Tyre.load(path if path.is_absolute() or base_dir is None else base_dir / path)

    grid_cfg = config.get("grid")
    if not isinstance(grid_cfg, Mapping) or not grid_cfg:
        raise InvalidParameterError("[grid] is missing or empty: give at least one variable to sweep")
    grid: dict[str, FloatArray] = {}
    for name, spec in grid_cfg.items():
        if name not in UNITS:
            raise InvalidParameterError(f"unknown grid variable {name!r}; known: {', '.join(UNITS)}")
        grid[name] = _values(name, spec)
    if "speed_kmh" in grid and analysis != "steady_wave":
        raise InvalidParameterError("grid.speed_kmh needs sweep.analysis = 'steady_wave'")
    if analysis == "steady_wave" and "speed_kmh" not in grid:
        raise InvalidParameterError("sweep.analysis = 'steady_wave' needs grid.speed_kmh")
    if {"s_f", "s_f_per_mass"} <= set(grid) or {"s_n", "s_n_per_mass"} <= set(grid):
        raise InvalidParameterError("sweep a stiffness or its ratio to the mass, not both")
    if "n_elements" in grid:
        n = grid["n_elements"]
        if np.any(n != np.round(n)) or np.any(n < 3):
            raise InvalidParameterError("grid.n_elements must be integers >= 3")
        if analysis == "hammer" and n.size > 1:
            raise InvalidParameterError("a hammer sweep runs one element count (batches share N)")
    if "speed_kmh" in grid and np.any(grid["speed_kmh"] <= 0):
        raise InvalidParameterError("grid.speed_kmh must be positive")
    if "speed_kmh" in grid and list(grid).index("speed_kmh") != len(grid) - 1:
        raise InvalidParameterError("put speed_kmh last in [grid] (it is the innermost dimension)")

    options = dict(ANALYSES[analysis]["options"])
    given = config.get("options", {})
    if not isinstance(given, Mapping):
        raise InvalidParameterError("[options] must be a table")
    for key, value in given.items():
        if key not in options:
            raise InvalidParameterError(
                f"unknown option {key!r} for analysis {analysis!r}; known: {', '.join(options) or 'none'}"
            )
        default = options[key]
        if isinstance(default, float):
            real_number(value, f"option {key}")  # an int is a float option's value too, a bool is not
        elif default is not None and not isinstance(value, type(default)):
            raise InvalidParameterError(f"option {key} must be a {type(default).__name__}, got {value!r}")
        options[key] = value
    spec = SweepSpec(
        base=base,
        grid=grid,
        analysis=analysis,
        options=options,
        chunk_size=chunk_size,
        config={
            "sweep": dict(sweep),
            "tyre": base.to_dict(),
            "grid": {k: v.tolist() for k, v in grid.items()},
            "options": options,
        },
    )
    # build the first tyre now, so that a grid value that makes no tyre fails before any work
    next(spec.tyres(0, 1))
    return spec


def load_config(path: str | Path) -> SweepSpec:
    """Read and check a sweep configuration file (TOML).

    Example:
        >>> import tempfile
        >>> from pathlib import Path
        >>> import tomli_w
        >>> config = {"sweep": {"analysis": "critical_speed"}, "grid": {"s_n": [1e5, 2e5]}}
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     path = Path(folder) / "map.toml"
        ...     _ = path.write_text(tomli_w.dumps(config))
        ...     spec = load_config(path)
        >>> spec.analysis, spec.grid["s_n"].tolist()
        ('critical_speed', [100000.0, 200000.0])
    """
    path = Path(path)
    try:
        config = tomllib.loads(path.read_text())
    except OSError as exc:
        raise InvalidParameterError(f"{path}: cannot read the sweep configuration ({exc.strerror})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise InvalidParameterError(f"{path}: not valid TOML: {exc}") from exc
    try:
        return parse_config(config, base_dir=path.parent)
    except InvalidParameterError as exc:
        raise InvalidParameterError(f"{path}: {exc}") from None


def run_chunk(spec: SweepSpec, chunk: int, threads: int | None = None) -> dict[str, np.ndarray]:
    """Compute one chunk: each output variable as an array of the chunk's region shape.

    Uniform tyres whose varied fields are plain numbers go to the kernel as arrays (no Python
    object per run), and ``modes`` and ``critical_speed`` come from the closed forms of
    :mod:`tyre_ring.dispersion` for the whole chunk at once.
    """
    from .simulate import TyreBatch

    start, stop = spec.chunk_bounds(chunk)
    region = (stop - start, *spec.shape[1:])
    columns = spec.columns(start, stop)
    opts = spec.options
    out: dict[str, np.ndarray] = {}
    if spec.analysis == "hammer":
        if columns:
            batch = TyreBatch.from_tyre(spec.base, **columns)
        else:
            batch = TyreBatch.from_tyres(list(spec.tyres(start, stop)))
        half_delay, front_speed = _hammer(batch, opts, threads, spec.omega_max())
        out["half_delay_ms"] = 1e3 * half_delay.reshape(region)
        out["front_speed_kmh"] = 3.6 * front_speed.reshape(region)
    elif spec.analysis in ("critical_speed", "modes"):
        closed = _closed_form_parameters(spec, columns, int(np.prod(region)))
        if spec.analysis == "critical_speed":
            out["critical_speed_kmh"] = 3.6 * _critical_speeds(spec, closed, start, stop).reshape(region)
        else:
            orders = list(opts["orders"])
            f, z = _modes(spec, closed, start, stop, orders)
            out["frequency_hz"] = f.reshape(*region, len(orders))
            out["damping_ratio"] = z.reshape(*region, len(orders))
    else:
        from .rolling import speed_sweep

        tyres = list(spec.tyres(start, stop))
        speeds = spec.grid["speed_kmh"] / 3.6
        shape = (*region, speeds.size)
        results = [speed_sweep(t, speeds, depth=float(opts["depth_m"])) for t in tyres]
        out["standing_wave"] = np.array([r.standing_wave for r in results]).reshape(shape)
        out["dominant_order"] = np.array([r.dominant_order for r in results]).reshape(shape)
        out["amplitude_m"] = np.array([r.amplitude for r in results]).reshape(shape)
        out["critical_speed_kmh"] = np.array(
            [[3.6 * r.critical_speed] * speeds.size for r in results]
        ).reshape(shape)
    return out


def hammer_integrator(
    batch: Any, opts: Mapping[str, Any], omega_max: float | None = None
) -> tuple[str, float | None, str]:
    """The integrator, step (s; None: the kernel's default) and front detection of a hammer
    analysis of ``batch``.

    ``integrator = "auto"`` is ``exact`` on uniform tyres at a step of 1/ω_max, its detector in
    continuous time (the threshold crossings found inside each step from the closed form, so nothing
    finer is needed), and symplectic Euler at its default step on any other tyre. ``omega_max``
    (rad/s) is the highest over the whole sweep when known, so that no result depends on the chunk
    that computes it; else the batch's own.
    """
    integrator = str(opts["integrator"])
    dt = opts["dt_s"]
    detection = "steps"
    if integrator == "auto":
        omega_max = omega_max if omega_max is not None else _omega_max(batch)
        integrator = "exact" if omega_max is not None else "symplectic_euler"
        if omega_max is not None:
            detection = "continuous"
            if dt is None:
                dt = 1.0 / omega_max
    return integrator, None if dt is None else float(dt), detection


def _hammer(
    batch: Any, opts: Mapping[str, Any], threads: int | None, omega_max: float | None = None
) -> tuple[FloatArray, FloatArray]:
    """Half delay (s) and front speed (m/s) of every tyre of the batch after an ideal hammer hit."""
    from .simulate import Hammer, simulate_batch

    n = batch.base.n_elements
    integrator, dt, detection = hammer_integrator(batch, opts, omega_max)
    run = simulate_batch(
        batch,
        Hammer(impulse=float(opts["impulse_ns"])),
        duration=float(opts["duration_s"]),
        dt=dt,
        integrator=integrator,  # type: ignore[arg-type]
        sensors=[0, n // 4, n // 2, 3 * n // 4],
        record_every=10**9,
        threads=threads,
        record=["displacement"],
        front_detection=detection,  # type: ignore[arg-type]
    )
    return np.asarray(run.half_delay), np.asarray(run.front_speed)


def _omega_max(batch: Any) -> float | None:
    """The highest undamped circular frequency over a batch of uniform tyres, rad/s (None if a
    tyre is not uniform)."""
    base = batch.base
    if not base.is_uniform or any(np.ndim(a) > 1 for a in batch.varied.values()):
        return None
    if batch.tyres is not None and not all(t.is_uniform for t in batch.tyres):
        return None

    def column(name: str) -> FloatArray:
        if batch.tyres is not None:
            return np.array([float(np.ravel(getattr(t, name))[0]) for t in batch.tyres])
        value = batch.varied.get(name)
        return np.full(len(batch), float(np.ravel(getattr(base, name))[0])) if value is None else value

    n = base.n_elements
    k, _ = order_weights(n)
    stiffness = order_stiffness(column("s_f")[:, None], column("s_n")[:, None], k, n, column("s_b")[:, None])
    return float(np.sqrt(np.max(stiffness / column("mass")[:, None])))


def _closed_form_parameters(
    spec: SweepSpec, columns: Mapping[str, FloatArray] | None, size: int
) -> dict[str, FloatArray] | None:
    """Per-run arrays of the uniform parameters of the chunk (mass, s_f, d_f, s_n, d_n, s_b,
    diameter), or None where the closed forms do not apply (a non-uniform base, or runs that need a
    Tyre each)."""
    if columns is None or not spec.base.is_uniform:
        return None
    base = spec.base
    return {
        name: np.asarray(columns[name])
        if name in columns
        else np.full(size, float(np.ravel(getattr(base, name))[0]))
        for name in TYRE_FIELDS
    }


def _modes(
    spec: SweepSpec, p: Mapping[str, FloatArray] | None, start: int, stop: int, orders: list[int]
) -> tuple[FloatArray, FloatArray]:
    """Undamped eigenfrequency (Hz) and damping ratio of each order, (runs, orders)."""
    if p is None:
        from .modal import modes

        tyres = list(spec.tyres(start, stop))
        f = np.empty((len(tyres), len(orders)))
        z = np.empty_like(f)
        for i, t in enumerate(tyres):
            m = modes(t)
            idx = [m.index_of(o) for o in orders]
            f[i], z[i] = m.frequency_hz[idx], m.damping_ratio[idx]
        return f, z
    n = spec.base.n_elements
    k = np.asarray(orders)
    if np.any(k > n // 2) or np.any(k < 0):
        raise InvalidParameterError(f"mode orders must lie in 0..{n // 2} for {n} elements, got {orders}")
    mass = p["mass"][:, None]
    stiffness = order_stiffness(p["s_f"][:, None], p["s_n"][:, None], k, n, p["s_b"][:, None])
    omega = np.sqrt(np.maximum(stiffness, 0.0) / mass)
    sigma = order_damping(p["d_f"][:, None], p["d_n"][:, None], k, n) / (2.0 * mass)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(omega > 0, sigma / omega, np.where(sigma > 0, np.inf, 0.0))
    return omega / (2.0 * math.pi), zeta


def _critical_speeds(
    spec: SweepSpec, p: Mapping[str, FloatArray] | None, start: int, stop: int
) -> FloatArray:
    """The critical speed of each run, m/s: the lowest wave speed πD f_n/n over the resolved orders."""
    from .modal import critical_speed, resolved_orders

    if p is None:
        return np.array([critical_speed(t) for t in spec.tyres(start, stop)])
    k = np.asarray(list(resolved_orders(spec.base)))
    f, _ = _modes(spec, p, start, stop, k.tolist())
    return np.asarray(np.min(math.pi * p["diameter"][:, None] * f / k, axis=1))


#: The store's per-chunk checksums: (chunk, output) int64, 0 where none is recorded.
CHECKSUM = "chunk_checksum"


def _dtype(name: str) -> Any:
    """The stored type of an output variable."""
    return bool if name == "standing_wave" else (np.int64 if name == "dominant_order" else np.float64)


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


@dataclass(frozen=True)
class SweepReport:
    """What a call of :func:`run_sweep` did."""

    out: Path
    n_chunks: int
    computed: int
    skipped: int
    seconds: float
    interrupted: bool
    #: the chunks found damaged (or missing) on disk and computed again
    healed: tuple[int, ...] = ()


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    client: Any = None,
    threads: int | None = None,
    progress: bool | None = None,
    on_chunk: Callable[[int], None] | None = None,
) -> SweepReport:
    """Run (or resume) a sweep into the Zarr store ``out``.

    Args:
        spec: from :func:`load_config` or :func:`parse_config`.
        out: the Zarr folder; an existing one of the same sweep is resumed.
        client: a ``dask.distributed.Client`` (or a scheduler address string) to run chunks on its
            workers; None runs them here with the kernel's threads.
        threads: kernel threads per chunk (local), or per worker task (Dask: default 1, so the
            workers' processes share the cores).
        progress: a progress bar with chunk counts and ETA (tqdm); None shows one on a terminal.
        on_chunk: called with the chunk index after each chunk is on disk.

    Ctrl-C stops cleanly: what is done is saved, and running again resumes. On resume each done
    chunk is read back and checked against its recorded checksum: one that is damaged or missing is
    computed again (``SweepReport.healed``); one whose inputs (the grid's coordinates in the store)
    no longer match is refused, naming it.

    Example:
        >>> import tempfile
        >>> from pathlib import Path
        >>> grid = {"pressure_mpa": [0.15, 0.25]}
        >>> spec = parse_config({"sweep": {"analysis": "critical_speed"}, "grid": grid})
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     first = run_sweep(spec, Path(folder) / "map.zarr", progress=False)
        ...     again = run_sweep(spec, Path(folder) / "map.zarr", progress=False)   # resumes: all done
        >>> (first.computed, first.skipped), (again.computed, again.skipped)
        ((1, 0), (0, 1))
    """
    require("sweep", "run_sweep (tyre-ring sweep --config)")
    if client is not None:
        require("dask", "a sweep on Dask workers (run_sweep(client=...), --scheduler, --local-cluster)")
    out = Path(out)
    done, damaged = _prepare_store(spec, out)
    todo = [c for c in range(spec.n_chunks) if not done[c]]
    show = sys.stderr.isatty() if progress is None else progress
    from tqdm import tqdm

    bar = tqdm(total=spec.n_chunks, initial=spec.n_chunks - len(todo), unit="chunk", disable=not show)
    t0 = time.perf_counter()
    computed = 0
    owned_client = None
    # Ctrl-C asks to stop after the chunk in hand (so no write is cut); a second Ctrl-C stops at once
    stop = _StopRequest()
    previous = stop.install()
    try:
        if client is None:
            for c in todo:
                if stop.requested:
                    break
                _write_chunk(spec, out, c, run_chunk(spec, c, threads))
                computed += 1
                bar.update()
                if on_chunk:
                    on_chunk(c)
        else:
            from dask.distributed import Client, as_completed

            if isinstance(client, str):
                owned_client = Client(client)
                client = owned_client
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            remote_spec = client.scatter(spec, broadcast=True)
            pending = iter(todo)
            flight = as_completed()
            for c in list(_take(pending, 2 * n_workers)):
                flight.add(client.submit(_remote_chunk, remote_spec, c, threads or 1, pure=False))
            for future in flight:
                c, result = future.result()
                _write_chunk(spec, out, c, result)
                computed += 1
                bar.update()
                if on_chunk:
                    on_chunk(c)
                if stop.requested:
                    for other in list(flight.futures):
                        other.cancel()
                    break
                for nxt in _take(pending, 1):
                    flight.add(client.submit(_remote_chunk, remote_spec, nxt, threads or 1, pure=False))
    except KeyboardInterrupt:
        stop.requested = True
    finally:
        stop.restore(previous)
        bar.close()
        if owned_client is not None:
            owned_client.close()
    interrupted = stop.requested and computed < len(todo)
    return SweepReport(
        out=out,
        n_chunks=spec.n_chunks,
        computed=computed,
        skipped=spec.n_chunks - len(todo),
        seconds=time.perf_counter() - t0,
        interrupted=interrupted,
        healed=damaged,
    )


class _StopRequest:
    """A SIGINT handler for the main thread that records a request to stop."""

    def __init__(self) -> None:
        self.requested = False

    def _handle(self, signum: int, frame: object) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def install(self) -> Any:
        if threading.current_thread() is not threading.main_thread():
            return None
        return signal.signal(signal.SIGINT, self._handle)

    def restore(self, previous: Any) -> None:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def _take(it: Iterator[int], n: int) -> list[int]:
    taken = []
    for _ in range(n):
        try:
            taken.append(next(it))
        except StopIteration:
            break
    return taken


def _remote_chunk(spec: SweepSpec, chunk: int, threads: int) -> tuple[int, dict[str, np.ndarray]]:
    return chunk, run_chunk(spec, chunk, threads)


def open_results(path: str | Path) -> Any:
    """The results of a sweep as an xarray Dataset (lazy, from Zarr), with ``complete`` in attrs.

    Example:
        >>> import tempfile
        >>> from pathlib import Path
        >>> import tyre_ring as tr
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
        if isinstance(flag, str) or not bool(flag[0]):
            continue  # not done (or its flag is unreadable): computed when the sweep runs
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
        problems = []
        for i, name in enumerate(outputs):
            values = _read(ds, name, region)
            if isinstance(values, str):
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
