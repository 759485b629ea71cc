"""What a run does to the ring: :class:`Hammer`, :class:`ModeShape`, :class:`InitialState`,
:class:`MovingLoad`, and the kernel's names (integrators, contact modes, recordable quantities)."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any, TypeAlias, get_args

import numpy as np

from .. import _core
from .._checks import real_number, whole_number
from .._typing import FloatArray
from ..dispersion import force_for_depth
from ..errors import InvalidParameterError
from ..model import Tyre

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
