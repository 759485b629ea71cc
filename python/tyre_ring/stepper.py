"""A tyre stepped on demand: the state stays in the Rust kernel between calls.

:class:`Stepper` is the paper's real-time program as an API: step a few steps, look at the ring, hit
it, start an eigenmode, put the rolling road on or take it off, change the tyre, and read the
wave-front timer of the last hit. Each step is the one :func:`tyre_ring.simulate` makes, so a
stepper hit at rest and stepped n times gives the same bits as ``simulate`` of that hammer for
n·dt (tests/test_stepper.py). Useful beyond the live viewer, e.g. to co-simulate the tyre with a
vehicle model that advances it step by step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from . import _core
from ._checks import real_number, whole_number
from ._typing import FloatArray
from .errors import InvalidParameterError
from .model import Tyre
from .simulate import INTEGRATORS, ContactMode, Hammer, IntegratorName, ModeShape, MovingLoad

__all__ = ["Front", "Road", "Stepper"]


@dataclass(frozen=True, eq=False)
class Front:
    """The wave front of the last hit, so far.

    Attributes:
        element: the element hit. since: time since the hit, s.
        sensors: the timed elements; arrival_time: the front's arrival at each, s after the hit
            (NaN where it has not come yet).
        half_delay: arrival at the point opposite the hit, s (NaN until it comes): the paper's T.
        front_speed: least-squares front speed over the sensors between the hit and the opposite
            point, m/s (NaN if undefined).

    Example:
        >>> import math, tyre_ring as tr
        >>> stepper = tr.Stepper(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> stepper.hit(0)
        >>> stepper.step(1500)   # 30 ms
        >>> front = stepper.front
        >>> front.element, round(1e3 * front.half_delay, 1)   # ms: the paper measured 14-17
        (0, 16.9)
        >>> math.isclose(front.half_delay_speed, math.pi * 0.6 / (2 * front.half_delay))   # m/s
        True
    """

    element: int
    since: float
    sensors: tuple[int, ...]
    arrival_time: FloatArray
    half_delay: float
    front_speed: float
    diameter: float

    @property
    def half_delay_speed(self) -> float:
        """The paper's wave speed V_w = πD/(2T) from the half delay T, m/s (NaN until it comes, or
        when the opposite point was already moving at the hit: T = 0)."""
        if not self.half_delay > 0:
            return math.nan
        return math.pi * self.diameter / (2.0 * self.half_delay)


@dataclass(frozen=True)
class Road:
    """The moving load now.

    Attributes:
        speed: rolling speed once ramped up, m/s. angle: contact angle φ, rad. omega: dφ/dt now,
        rad/s. depth: the road's depth now, m. normal_force: the road's total normal force, N
        (penalty contact, mode "penalty"; NaN for the others).

    Example:
        >>> import math, tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> stepper = tr.Stepper(tyre)
        >>> stepper.set_load(230 / 3.6)   # m/s, the paper's 230 km/h
        >>> stepper.step(5000)            # 0.1 s: the ramps are over
        >>> road = stepper.road
        >>> round(3.6 * road.speed), road.depth, math.isclose(road.omega * tyre.radius, road.speed)
        (230, 0.005, True)
    """

    speed: float
    angle: float
    omega: float
    depth: float
    normal_force: float


class Stepper:
    """A tyre whose state the kernel keeps between calls, advanced ``step(n)`` steps at a time.

    Args:
        tyre: the ring.
        integrator: ``"euler"``, ``"symplectic_euler"`` (default) or ``"exact"``.
        dt: time step, s; None picks the safe default :func:`tyre_ring.simulate` picks.
        sensors: elements whose front arrival is timed; None is [0, N/4, N/2, 3N/4].
        front_fraction: the wave-front threshold, a fraction of the hit element's peak so far.
        allow_unstable: step even above the stability limit (to watch it blow up).

    Raises:
        InvalidParameterError: bad input. UnstableStepError: dt not below the stability limit.

    Example:
        >>> import tyre_ring as tr
        >>> stepper = tr.Stepper(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> stepper.hit(0, impulse=-1e-2)
        >>> stepper.step(1500)                      # 30 ms at dt = 20 µs
        >>> round(stepper.front.half_delay * 1e3, 1)   # ms to the opposite point
        16.9
    """

    def __init__(
        self,
        tyre: Tyre,
        integrator: IntegratorName = "symplectic_euler",
        dt: float | None = None,
        *,
        sensors: Sequence[int] | None = None,
        front_fraction: float = 0.05,
        allow_unstable: bool = False,
    ) -> None:
        if not isinstance(tyre, Tyre):
            raise InvalidParameterError(f"tyre must be a Tyre, got {type(tyre).__name__}")
        if integrator not in INTEGRATORS:
            raise InvalidParameterError(
                f"unknown integrator {integrator!r}: choose one of {', '.join(map(repr, INTEGRATORS))}"
            )
        sensor_list = None if sensors is None else [whole_number(s, "sensor") for s in sensors]
        self._tyre = tyre
        self._kernel = _core.Stepper(
            tyre.ring,
            integrator,
            None if dt is None else real_number(dt, "dt"),
            sensor_list,
            real_number(front_fraction, "front_fraction"),
            bool(allow_unstable),
        )

    # ---- what it is ---------------------------------------------------------------------------
    @property
    def tyre(self) -> Tyre:
        return self._tyre

    @property
    def integrator(self) -> str:
        return self._kernel.integrator

    @property
    def dt(self) -> float:
        """The time step, s."""
        return self._kernel.dt

    @property
    def stability_limit(self) -> float:
        """The integrator's largest stable step for this tyre (and load), s."""
        return self._kernel.stability_limit

    @property
    def time(self) -> float:
        """Time since the start or the last :meth:`reset`, s."""
        return self._kernel.time

    @property
    def steps(self) -> int:
        """Steps made since the start or the last :meth:`reset`."""
        return self._kernel.steps

    # ---- the state ----------------------------------------------------------------------------
    def state(self) -> tuple[FloatArray, FloatArray]:
        """(displacement m, velocity m/s) of every element: new arrays, one copy each."""
        return self._kernel.state()

    @property
    def x(self) -> FloatArray:
        """Displacement of every element, m (positive outward): a new array."""
        return self.state()[0]

    @property
    def v(self) -> FloatArray:
        """Velocity of every element, m/s: a new array."""
        return self.state()[1]

    @property
    def a(self) -> FloatArray:
        """Acceleration of every element under the forces acting now, m/s²: a new array."""
        return self._kernel.acceleration()

    # ---- driving it ---------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance n steps (in the kernel, the GIL released).

        Raises:
            DivergenceError: the state stopped being finite or grew beyond what the energy put in
                can explain (only above the stability limit): :meth:`reset` it.
        """
        self._kernel.step(whole_number(n, "step count"))

    def hit(self, element: int, impulse: float = 1e-2, duration: float = 0.0) -> None:
        """Hit ``element`` with ``impulse`` N·s on top of whatever moves (positive outward; a blow on
        the tread is negative). ``duration`` 0 s is an ideal impulse, > 0 a half-sine pulse of that
        length. The wave-front timer starts again from this hit."""
        hammer = Hammer(element, impulse, duration)  # checks the values as simulate does
        self._kernel.hit(hammer.element, hammer.impulse, hammer.duration)

    def start_mode(self, order: int, amplitude: float = 1e-3, phase: float = 0.0) -> None:
        """Start from rest in x_i = amplitude·cos(order·θ_i − phase) (m, rad): the eigenmode of
        that order on a uniform tyre. A load that is on stays on."""
        mode = ModeShape(order, amplitude, phase)
        self._kernel.start_mode(mode.order, mode.amplitude, mode.phase)

    def set_load(
        self,
        speed: float,
        depth: float | None = None,
        *,
        patch_length: float | None = None,
        mode: ContactMode = "prescribed",
        load: float | None = None,
        contact_stiffness: float = 1e5,
        contact_damping: float = 0.0,
        start_angle: float | None = None,
        load_ramp: float = 0.01,
        speed_ramp: float = 0.05,
    ) -> None:
        """Put the rolling road on at ``speed`` m/s (replacing a load that is on), with the meaning
        of :class:`tyre_ring.MovingLoad`'s fields. Its clock starts now: depth and speed ramp on
        over ``load_ramp`` and ``speed_ramp`` s. ``start_angle`` None starts where the load that
        is on stands now (else at element 0).

        Raises:
            InvalidParameterError: bad values. UnstableStepError: a penalty contact too stiff for
                the step (the load stays as it was).
        """
        if start_angle is None:
            road = self.road
            start_angle = 0.0 if road is None else road.angle
        moving = MovingLoad(
            speed=speed,
            depth=depth,
            patch_length=patch_length,
            mode=mode,
            load=load,
            contact_stiffness=contact_stiffness,
            contact_damping=contact_damping,
            start_angle=start_angle,
            load_ramp=load_ramp,
            speed_ramp=speed_ramp,
        )
        self._kernel.set_load(moving._to_core(self._tyre))

    def clear_load(self) -> None:
        """Take the road off."""
        self._kernel.clear_load()

    @property
    def road(self) -> Road | None:
        """The moving load now, or None."""
        r = self._kernel.road()
        return None if r is None else Road(*r)

    def set_tyre(self, tyre: Tyre, dt: float | None = None) -> None:
        """Change the tyre between steps (same number of elements), keeping the state, the load and
        the timer; ``dt`` None keeps the step.

        Raises:
            UnstableStepError: the step is not below the new tyre's stability limit (nothing
                changes). InvalidParameterError: another element count, a bad dt.
        """
        if not isinstance(tyre, Tyre):
            raise InvalidParameterError(f"tyre must be a Tyre, got {type(tyre).__name__}")
        self._kernel.set_ring(tyre.ring, None if dt is None else real_number(dt, "dt"))
        self._tyre = tyre

    def reset(self) -> None:
        """Back to rest: no hit, no load, the clock at 0 (the tyre and step stay)."""
        self._kernel.reset()

    # ---- the wave-front timer -----------------------------------------------------------------
    @property
    def front(self) -> Front | None:
        """The last hit's wave front so far, or None before any hit (and after a mode start)."""
        f = self._kernel.front()
        hit = self._kernel.last_hit()
        if f is None or hit is None:
            return None
        arrival, half_delay, front_speed = f
        return Front(
            element=hit[0],
            since=hit[1],
            sensors=tuple(self._kernel.sensors),
            arrival_time=arrival,
            half_delay=half_delay,
            front_speed=front_speed,
            diameter=self._tyre.diameter,
        )

    def __repr__(self) -> str:
        return (
            f"Stepper({self._tyre.name or 'tyre'}, {self.integrator}, dt={self.dt:.3g} s, "
            f"t={self.time:.6g} s)"
        )
