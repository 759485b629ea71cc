"""A sweep's description: the analyses it can run (:data:`ANALYSES`), the checked grid and options
(:class:`SweepSpec`), read from a mapping (:func:`parse_config`) or a TOML file (:func:`load_config`)."""

from __future__ import annotations

import hashlib
import json
import math
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import integer, real_number
from .._typing import FloatArray
from ..dispersion import order_stiffness, order_weights
from ..errors import InvalidParameterError
from ..model import Tyre
from ..paper import DEFAULT_PRESET
from ..units import UNITS as _UNITS

if sys.version_info >= (3, 11):
    import tomllib
else:  # the same parser before it joined the standard library
    import tomli as tomllib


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
    # time-stepped: each run one tyre under a moving load at one speed, a chunk one simulate_batch
    # call (the lane kernel), measured in the load's frame (sweep/rolling.py)
    "rolling": {
        "options": {
            "duration_s": 0.5,
            "dt_s": None,
            "integrator": "symplectic_euler",
            "mode": "force",
            "depth_m": 0.005,
            "load_n": None,
            "load_ramp_s": 0.01,
            "speed_ramp_s": 0.05,
            "settle_window_s": 0.05,
            "settle_tolerance": 0.02,
        },
        "outputs": {
            "peak_deflection_m": ("m", ()),
            "amplitude_behind_m": ("m", ()),
            "amplitude_m": ("m", ()),
            "ringing_order": ("1", ()),
            "standing_wave": ("1", ()),
            "settle_change": ("1", ()),
            "settled": ("1", ()),
        },
    },
}
#: The outputs stored as booleans and as integers (every other one is a float64).
BOOLEAN_OUTPUTS = frozenset({"standing_wave", "settled"})
INTEGER_OUTPUTS = frozenset({"dominant_order", "ringing_order"})
#: The analyses that sweep grid.speed_kmh (each tyre's innermost dimension).
SPEED_ANALYSES = ("steady_wave", "rolling")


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
        from ..simulate import TyreBatch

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
    if "speed_kmh" in grid and analysis not in SPEED_ANALYSES:
        raise InvalidParameterError("grid.speed_kmh needs sweep.analysis = 'steady_wave' or 'rolling'")
    if analysis in SPEED_ANALYSES and "speed_kmh" not in grid:
        raise InvalidParameterError(f"sweep.analysis = {analysis!r} needs grid.speed_kmh")
    if {"s_f", "s_f_per_mass"} <= set(grid) or {"s_n", "s_n_per_mass"} <= set(grid):
        raise InvalidParameterError("sweep a stiffness or its ratio to the mass, not both")
    if "n_elements" in grid:
        n = grid["n_elements"]
        if np.any(n != np.round(n)) or np.any(n < 3):
            raise InvalidParameterError("grid.n_elements must be integers >= 3")
        if analysis in ("hammer", "rolling") and n.size > 1:
            raise InvalidParameterError(f"a {analysis} sweep runs one element count (batches share N)")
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
    if analysis == "rolling":
        _check_rolling(options, base)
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


def _check_rolling(options: Mapping[str, Any], base: Tyre) -> None:
    """The rolling analysis's options: known names, positive times, room to settle, a load that the
    mode uses (the step's own rules: :func:`tyre_ring.sweep.rolling.rolling_step`)."""
    from ..simulate import CONTACT_MODES, INTEGRATORS

    if options["integrator"] not in INTEGRATORS:
        raise InvalidParameterError(
            f"option integrator = {options['integrator']!r}: choose one of {', '.join(INTEGRATORS)}"
        )
    if options["mode"] not in CONTACT_MODES:
        raise InvalidParameterError(
            f"option mode = {options['mode']!r}: choose one of {', '.join(CONTACT_MODES)}"
        )
    for key in ("duration_s", "depth_m", "settle_window_s", "settle_tolerance"):
        if not float(options[key]) > 0:
            raise InvalidParameterError(f"option {key} = {options[key]} must be positive")
    for key in ("load_ramp_s", "speed_ramp_s"):
        if not float(options[key]) >= 0:
            raise InvalidParameterError(f"option {key} = {options[key]} must not be negative")
    for key in ("dt_s", "load_n"):
        if options[key] is not None and not real_number(options[key], f"option {key}") > 0:
            raise InvalidParameterError(f"option {key} = {options[key]} must be positive")
    if options["load_n"] is not None and options["mode"] != "force":
        raise InvalidParameterError(
            f"option load_n is the footprint's force (mode = 'force'); with mode = {options['mode']!r} "
            "the patch's depth_m sets the load: leave load_n out"
        )
    if options["mode"] == "force" and options["load_n"] is None and not base.is_uniform:
        raise InvalidParameterError(
            "a non-uniform tyre needs option load_n (N) for the footprint: the force for a depth "
            "(depth_m) is defined for uniform tyres only"
        )
    ramps = max(float(options["load_ramp_s"]), float(options["speed_ramp_s"]))
    if float(options["duration_s"]) < ramps + 2 * float(options["settle_window_s"]):
        raise InvalidParameterError(
            f"option duration_s = {options['duration_s']} s leaves no room to settle: give at least the "
            f"ramps ({ramps} s) and two settle windows (2 x {options['settle_window_s']} s)"
        )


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
