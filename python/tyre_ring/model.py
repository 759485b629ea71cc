"""The ring tyre: parameters, presets, the continuum mapping, load and save.

A :class:`Tyre` is N radial mass elements on a circle of diameter D, tied to the rigid rim by springs
``s_f`` and dampers ``d_f``, and to their neighbours by springs ``s_n`` and dampers ``d_n`` (link i joins
elements i and i+1); ``s_b`` adds bending (a coupling of second neighbours). See docs/physics.md §1.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, Protocol, TypeAlias

import numpy as np

from . import _core
from ._checks import integer, not_bool
from ._display import Field, fields_html, ring_svg
from ._typing import FloatArray
from .errors import InvalidParameterError
from .units import UNITS

if sys.version_info >= (3, 11):
    import tomllib
else:  # the same parser before it joined the standard library
    import tomli as tomllib

__all__ = ["PRESETS", "Tyre", "presets"]

Parameter: TypeAlias = float | FloatArray

#: Fields that may be given per element (or per link) as length-N arrays.
PER_ELEMENT = ("mass", "s_f", "d_f", "s_n", "d_n")


def _parameter(name: str, value: object, n: int) -> Parameter:
    """A scalar as float, an array as a read-only float64 copy of length n."""
    not_bool(value, name, f"a number or an array of {n} numbers")
    if isinstance(value, int | float | np.floating | np.integer):
        return float(value)
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(
            f"{name} must be a number or an array of {n} numbers (got {type(value).__name__})"
        ) from exc
    if array.ndim == 0:
        return float(array)
    if array.shape != (n,):
        raise InvalidParameterError(
            f"{name} must be a number or an array of {n} numbers (one per element), got shape {array.shape}"
        )
    array.setflags(write=False)
    return array


class _Excitation(Protocol):
    """An excitation of :mod:`tyre_ring.simulate` (Hammer, ModeShape, InitialState, MovingLoad): what
    the kernel runs for it on a tyre."""

    def _to_core(self, tyre: Tyre) -> _core.Excitation: ...


@dataclass(frozen=True, eq=False, kw_only=True)
class Tyre:
    """A ring tyre model. Frozen: use :meth:`replace` for a modified copy.

    Every parameter is in SI units. ``mass``, ``s_f`` and ``d_f`` are a number (the same for every
    element) or a length-N array (per element); ``s_n`` and ``d_n`` a number or a length-N array per
    link (link i joins elements i and i+1 mod N).

    Printed, its parameters with their units (a range where they vary round the ring); in Jupyter a
    table beside a small picture of the ring, its non-uniform elements marked.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre(n_elements=72, diameter=0.6, mass=0.05, s_f=1.17e4, s_n=2.07e5)
        >>> tyre.is_uniform
        True
        >>> repr(tyre).split(", ")[:4]
        ['Tyre(n_elements=72', 'diameter=0.6 m', 'mass=0.05 kg', 's_f=11700 N/m']
    """

    #: Number of mass elements N (>= 3). Default 72, the paper's.
    n_elements: int = 72
    #: Outer diameter D of the tyre, m. Default 0.6 m (the paper's Pirelli 175/70 R13).
    diameter: float = 0.6
    #: Mass of each element, kg (> 0).
    mass: Parameter
    #: Element-to-rim stiffness S_f, N/m (>= 0): tyre side wall and inflation pressure.
    s_f: Parameter
    #: Element-to-rim damping D_f, N·s/m (>= 0). Default 0.
    d_f: Parameter = 0.0
    #: Link stiffness S_n between neighbours, N/m (>= 0): the belt's tension.
    s_n: Parameter
    #: Link damping D_n between neighbours, N·s/m (>= 0). Default 0.
    d_n: Parameter = 0.0
    #: Bending stiffness S_b coupling second neighbours, N/m (>= 0). Default 0 (the paper's model).
    s_b: float = 0.0
    #: A name for reports (the preset's name, or None).
    name: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        n = integer(self.n_elements, "n_elements")
        if n < 3:
            raise InvalidParameterError(f"a ring needs at least 3 elements, got n_elements = {n}")
        object.__setattr__(self, "n_elements", n)
        for name in PER_ELEMENT:
            object.__setattr__(self, name, _parameter(name, getattr(self, name), n))
        for name in ("diameter", "s_b"):
            value = _parameter(name, getattr(self, name), 1)
            if not isinstance(value, float):
                raise InvalidParameterError(f"{name} must be a single number")
            object.__setattr__(self, name, value)
        arrays = self.element_arrays()
        ring = _core.Ring(
            self.diameter,
            arrays["mass"],
            arrays["s_f"],
            arrays["d_f"],
            arrays["s_n"],
            arrays["d_n"],
            self.s_b,
        )
        object.__setattr__(self, "_ring", ring)

    # ---- identity -------------------------------------------------------------------------
    def _key(self) -> tuple[Any, ...]:
        return tuple((f.name, np.asarray(getattr(self, f.name)).tobytes()) for f in fields(self) if f.compare)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Tyre):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def _shown(self, name: str) -> str:
        """A parameter as text with its unit: the value, or min..max where it varies."""
        v = getattr(self, name)
        if isinstance(v, float | int):
            text = f"{v:.6g}"
        else:
            text = f"{v.min():.4g}..{v.max():.4g}"
        unit = UNITS[name]
        return text if unit == "1" else f"{text} {unit}"

    def __repr__(self) -> str:
        names = ("n_elements", "diameter", *PER_ELEMENT, "s_b")
        parts = [f"name={self.name!r}"] if self.name else []
        parts += [f"{k}={self._shown(k)}" for k in names]
        return f"Tyre({', '.join(parts)})"

    def _repr_html_(self) -> str:
        rows: list[Field] = [
            ("elements N", self.n_elements, "", ""),
            ("diameter D", self._shown("diameter"), "", ""),
            ("mass m", self._shown("mass"), "", "per element"),
            ("to the rim S_f, D_f", f"{self._shown('s_f')}, {self._shown('d_f')}", "", ""),
            ("to the neighbours S_n, D_n", f"{self._shown('s_n')}, {self._shown('d_n')}", "", ""),
            ("bending S_b", self._shown("s_b"), "", ""),
        ]
        # elements (or links) whose parameters differ from the ring's typical value: a defect, a valve
        marked = sorted(
            {
                int(i)
                for name in PER_ELEMENT
                if isinstance(v := getattr(self, name), np.ndarray)
                for i in np.flatnonzero(v != np.median(v))
            }
        )
        title = f"Tyre {self.name}" if self.name else "Tyre"
        differ = f"{len(marked)} element{' differs' if len(marked) == 1 else 's differ'}"
        title += " (uniform)" if self.is_uniform else f" ({differ})"
        return (
            '<div class="tyre-ring" style="display:flex;gap:1em;align-items:center">'
            f"{ring_svg(self.n_elements, marked=marked)}{fields_html(title, rows)}</div>"
        )

    def __reduce__(self) -> tuple[Any, ...]:
        # the kernel ring is rebuilt (and re-checked) on unpickling, e.g. on a Dask worker
        return (_rebuild, (type(self), {f.name: getattr(self, f.name) for f in fields(self)}))

    # ---- derived --------------------------------------------------------------------------
    @property
    def ring(self) -> _core.Ring:
        """The checked kernel ring of this tyre."""
        ring: _core.Ring = self.__dict__["_ring"]
        return ring

    @property
    def is_uniform(self) -> bool:
        """True when every element and link has the same parameters."""
        return self.ring.is_uniform

    @property
    def radius(self) -> float:
        """R = D/2, m."""
        return 0.5 * self.diameter

    @property
    def spacing(self) -> float:
        """Arc length between neighbouring elements, Δ = πD/N, m."""
        return math.pi * self.diameter / self.n_elements

    @property
    def circumference(self) -> float:
        """πD, m."""
        return math.pi * self.diameter

    def element_arrays(self) -> dict[str, FloatArray]:
        """Every per-element parameter as a length-N float64 array."""
        n = self.n_elements
        out: dict[str, FloatArray] = {}
        for name in PER_ELEMENT:
            value = getattr(self, name)
            out[name] = np.full(n, value) if isinstance(value, float) else np.asarray(value)
        return out

    def uniform_value(self, name: str) -> float:
        """The scalar value of a per-element parameter; InvalidParameterError if it varies."""
        value = getattr(self, name)
        if isinstance(value, float):
            return value
        if np.all(value == value[0]):
            return float(value[0])
        raise InvalidParameterError(f"{name} varies round the ring; this needs a uniform tyre")

    def stability_limit(self, integrator: _core._Integrator = "symplectic_euler") -> float:
        """The largest stable time step of ``integrator`` on this tyre, s (inf for "exact")."""
        return float(self.ring.stability_limit(integrator))

    def default_dt(
        self, integrator: _core._Integrator = "symplectic_euler", excitation: _Excitation | None = None
    ) -> float:
        """The time step ``simulate(tyre, excitation, dt=None)`` takes with ``integrator``, s: the
        kernel's safe default (docs/physics.md §4), below the stability limit and resolving the highest
        mode and the excitation's own time scale (a hammer pulse, a load ramp). Without an excitation,
        the step of the free ring (as a :class:`~tyre_ring.Stepper` takes it). Nothing is simulated.

        Example:
            >>> import tyre_ring as tr
            >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
            >>> hammer = tr.Hammer(duration=1e-4)
            >>> tyre.default_dt("symplectic_euler", hammer) == tr.simulate(tyre, hammer, duration=1e-3).dt
            True
            >>> tyre.default_dt() >= tyre.default_dt(excitation=hammer)
            True
        """
        core = None if excitation is None else excitation._to_core(self)
        return float(self.ring.default_dt(integrator, core))

    # ---- copies ---------------------------------------------------------------------------
    def replace(self, **changes: Any) -> Tyre:
        """A copy with some fields changed, e.g. ``tyre.replace(s_n=2 * tyre.s_n)``."""
        return replace(self, **changes)

    # ---- the continuum ------------------------------------------------------------------------
    @classmethod
    def from_continuum(
        cls,
        *,
        diameter: float,
        n_elements: int,
        mass_per_length: float,
        tension: float,
        foundation_stiffness: float,
        foundation_damping: float = 0.0,
        tension_damping: float = 0.0,
        bending_stiffness: float = 0.0,
        name: str | None = None,
    ) -> Tyre:
        """The ring that discretises a string (plus beam) on an elastic foundation (docs/physics.md §2).

        Args:
            diameter: D, m.
            n_elements: N.
            mass_per_length: μ, kg/m.
            tension: belt tension T, N (from inflation, T ≈ p·b·R).
            foundation_stiffness: k, N/m² (force per length per displacement).
            foundation_damping: c_f, N·s/m².
            tension_damping: damping of the stretching of the belt, N·s (so that D_n = it/Δ).
            bending_stiffness: EI, N·m².

        Example:
            >>> t = Tyre.from_continuum(diameter=0.6, n_elements=72, mass_per_length=1.91,
            ...                         tension=7.9e3, foundation_stiffness=4.48e5)
            >>> round(t.continuum()["wave_speed"], 1)
            64.3
        """
        for key, value in {
            "diameter": diameter,
            "mass_per_length": mass_per_length,
        }.items():
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InvalidParameterError(f"{key} = {value!r} must be a positive number")
        n_elements = integer(n_elements, "n_elements", minimum=3)
        spacing = math.pi * diameter / n_elements
        return cls(
            n_elements=n_elements,
            diameter=diameter,
            mass=mass_per_length * spacing,
            s_f=foundation_stiffness * spacing,
            d_f=foundation_damping * spacing,
            s_n=tension / spacing,
            d_n=tension_damping / spacing,
            s_b=bending_stiffness / spacing**3,
            name=name,
        )

    def continuum(self) -> dict[str, float]:
        """The continuum quantities this uniform ring stands for (docs/physics.md §2), SI units.

        Keys: ``mass_per_length`` (kg/m), ``tension`` (N), ``foundation_stiffness`` (N/m²),
        ``foundation_damping`` (N·s/m²), ``tension_damping`` (N·s), ``bending_stiffness`` (N·m²),
        ``wave_speed`` c = √(T/μ) (m/s).
        """
        d = self.spacing
        m = self.uniform_value("mass")
        out = {
            "mass_per_length": m / d,
            "tension": self.uniform_value("s_n") * d,
            "foundation_stiffness": self.uniform_value("s_f") / d,
            "foundation_damping": self.uniform_value("d_f") / d,
            "tension_damping": self.uniform_value("d_n") * d,
            "bending_stiffness": self.s_b * d**3,
        }
        out["wave_speed"] = math.sqrt(out["tension"] / out["mass_per_length"])
        return out

    def with_elements(self, n_elements: int) -> Tyre:
        """The same continuum physics discretised with another number of elements.

        Example:
            >>> fine = Tyre.preset("pirelli-175-70-r13").with_elements(288)
            >>> fine.n_elements
            288
        """
        c = self.continuum()
        c.pop("wave_speed")
        return Tyre.from_continuum(diameter=self.diameter, n_elements=n_elements, name=self.name, **c)

    # ---- inflation pressure -------------------------------------------------------------------
    def at_pressure(
        self,
        pressure: float,
        *,
        reference_pressure: float = 2e5,
        foundation_pressure_share: float = 0.5,
    ) -> Tyre:
        """The same tyre inflated to ``pressure`` Pa, this tyre being at ``reference_pressure`` Pa.

        The mapping (docs/physics.md §2): the belt's tension comes from the inflation, T = p·b·R with an
        effective belt width b = T_ref/(p_ref·R) fixed by this tyre, so S_n scales with p. The rim
        stiffness S_f has a structural share (the side walls' own stiffness) and a pressure share
        ``foundation_pressure_share`` that scales with p: S_f = S_f,ref·(1 − s + s·p/p_ref).
        Mass, damping and bending stay. Assumptions: the belt carries no tension of its own, the
        geometry does not change with pressure, and the relation is linear in p.

        Example:
            >>> import tyre_ring as tr
            >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
            >>> soft = tyre.at_pressure(1.5e5)
            >>> tr.critical_speed(soft) < tr.critical_speed(tyre)
            True
        """
        for name, value in (("pressure", pressure), ("reference_pressure", reference_pressure)):
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InvalidParameterError(f"{name} = {value!r} Pa must be a positive number")
        share = foundation_pressure_share
        if not (isinstance(share, int | float) and 0.0 <= share <= 1.0):
            raise InvalidParameterError(f"foundation_pressure_share = {share!r} must lie in [0, 1]")
        ratio = pressure / reference_pressure
        s_f_scale = 1.0 - share + share * ratio
        return self.replace(
            s_n=self.s_n * ratio,
            s_f=self.s_f * s_f_scale,
            name=None if self.name is None else f"{self.name} at {pressure / 1e6:.3g} MPa",
        )

    def belt_width(self, pressure: float = 2e5) -> float:
        """The effective belt width b = T/(p·R) this tyre implies at ``pressure`` Pa, m."""
        return self.continuum()["tension"] / (pressure * self.radius)

    # ---- presets and files --------------------------------------------------------------------
    @classmethod
    def preset(cls, name: str) -> Tyre:
        """A named tyre; :func:`presets` lists the names.

        Example:
            >>> Tyre.preset("pirelli-175-70-r13").n_elements
            72
        """
        try:
            values = PRESETS[name]
        except KeyError:
            known = ", ".join(sorted(PRESETS))
            raise InvalidParameterError(f"unknown preset {name!r}: known presets are {known}") from None
        return cls(name=name, **values["parameters"])

    def to_dict(self) -> dict[str, Any]:
        """Plain data (numbers and lists) that :meth:`from_dict` reads back."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            out[f.name] = value.tolist() if isinstance(value, np.ndarray) else value
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Tyre:
        """A tyre from :meth:`to_dict` data; unknown keys are refused."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise InvalidParameterError(
                f"unknown tyre field(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}"
            )
        missing = sorted({"mass", "s_f", "s_n"} - set(data))
        if missing:
            raise InvalidParameterError(f"missing tyre field(s): {', '.join(missing)}")
        return cls(**dict(data))

    def save(self, path: str | Path) -> Path:
        """Write the tyre to a TOML (``.toml``) or JSON (``.json``) file; returns the path."""
        import tomli_w

        path = Path(path)
        data = self.to_dict()
        if path.suffix == ".toml":
            path.write_text(tomli_w.dumps({"tyre": data}))
        elif path.suffix == ".json":
            path.write_text(json.dumps({"tyre": data}, indent=2) + "\n")
        else:
            raise InvalidParameterError(f"{path}: use a .toml or .json file name")
        return path

    @classmethod
    def load(cls, path: str | Path) -> Tyre:
        """Read a tyre written by :meth:`save` (a ``[tyre]`` table in TOML, or ``{"tyre": ...}``)."""
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as exc:
            raise InvalidParameterError(f"{path}: cannot read the tyre file ({exc.strerror})") from exc
        try:
            if path.suffix == ".toml":
                doc: Any = tomllib.loads(text)
            elif path.suffix == ".json":
                doc = json.loads(text)
            else:
                raise InvalidParameterError(f"{path}: a tyre file is .toml or .json")
        except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
            raise InvalidParameterError(f"{path}: not a valid {path.suffix[1:]} file: {exc}") from exc
        if not isinstance(doc, dict) or not isinstance(doc.get("tyre"), dict):
            raise InvalidParameterError(f"{path}: expected a 'tyre' table")
        try:
            return cls.from_dict(doc["tyre"])
        except InvalidParameterError as exc:
            raise InvalidParameterError(f"{path}: {exc}") from exc
        except TypeError as exc:
            raise InvalidParameterError(f"{path}: {exc}") from exc


# The paper's tyre (Pirelli 175/70 R13 at 0.2 MPa, D = 0.6 m, N = 72), as tr.identify derives it from the
# paper's Table 1 (docs/model.md; tests/test_identify.py re-derives it):
#     identify(table_1_hz, diameter=0.6, orders=range(1, 10), mass=0.05,
#              damping_ratios=[0.02, nan, nan, nan, nan, nan, nan, nan, 0.02])
# Stiffness per mass is the least-squares fit in Hz of f_n = √(S_f/m + 4 S_n/m sin²(πn/N))/2π to the nine
# rows (every row within 0.9 % in frequency and in wave speed). The element mass is a documented choice
# (3.6 kg of belt and tread over 72 elements); the dynamics depend only on the ratios. The paper gives no
# damping: D_f and D_n give ζ = 2 % at orders 1 and 9 (the same as Rayleigh damping αm + βS), so that a
# half-second hammer record decays visibly and high orders are damped more (ζ = 4 % at N/2).
_PRESET_ELEMENT_MASS_KG = 0.05  # 3.6 kg over 72 elements
_PRESET_S_F_PER_MASS = 233_081.160_216  # N/m per kg, 1/s²
_PRESET_S_N_PER_MASS = 4_150_909.702_97  # N/m per kg, 1/s²
_PRESET_D_F = 0.999_495_546_593  # N·s/m
_PRESET_D_N = 3.867_009_933_21  # N·s/m

PRESETS: dict[str, dict[str, Any]] = {
    "pirelli-175-70-r13": {
        "description": (
            "The paper's Pirelli 175/70 R13 at 0.2 MPa: identified from Table 1 with D = 0.6 m, "
            "N = 72, 3.6 kg vibrating mass, 2 % damping at orders 1 and 9"
        ),
        "parameters": {
            "n_elements": 72,
            "diameter": 0.6,
            "mass": _PRESET_ELEMENT_MASS_KG,
            "s_f": _PRESET_S_F_PER_MASS * _PRESET_ELEMENT_MASS_KG,
            "d_f": _PRESET_D_F,
            "s_n": _PRESET_S_N_PER_MASS * _PRESET_ELEMENT_MASS_KG,
            "d_n": _PRESET_D_N,
            "s_b": 0.0,
        },
    },
}


def _rebuild(cls: type[Tyre], values: dict[str, Any]) -> Tyre:
    return cls(**values)


def presets() -> dict[str, str]:
    """The preset names with a line on each.

    Example:
        >>> "pirelli-175-70-r13" in presets()
        True
    """
    return {name: str(p["description"]) for name, p in PRESETS.items()}
