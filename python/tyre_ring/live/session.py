"""One viewer's live tyre: a :class:`~tyre_ring.Stepper` driven by the page's commands and clock.

The page sends, once a frame, the wall-clock time since its last frame and the commands queued since
(hit, mode start, speed, sliders, reset); the session applies them, advances the stepper by that time
times the time scale, and answers with the ring's displacement and the read-outs. A refused command
leaves the simulation running and comes back as a message; a blow-up resets the ring to rest with a
message. Nothing here steps time in a Python loop: one ``Stepper.step(n)`` call a frame.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, ClassVar, Literal, TypeAlias

import numpy as np

from .._checks import integer, real_number
from .._typing import FloatArray
from ..errors import DivergenceError, InvalidParameterError, TyreRingError, UnstableStepError
from ..modal import critical_speed, modes, resolved_orders, wave_speed_table
from ..model import Tyre
from ..rolling import MIN_RELATIVE_AMPLITUDE
from ..simulate import IntegratorName
from ..stepper import Stepper

__all__ = ["Controls", "LiveSession", "order_amplitudes", "resolved_wave_speeds", "standing_wave"]

View: TypeAlias = Literal["load", "tyre"]
LoadMode: TypeAlias = Literal["force", "prescribed"]

#: Default slow motion: a hit takes 17 ms to cross half the tyre, 1.7 s on the screen.
DEFAULT_TIME_SCALE = 0.01
#: The page's clock is trusted for at most this much wall time a frame (a stalled tab must not ask
#: for minutes of simulation at once), s.
MAX_FRAME_WALL_S = 0.1
#: The road's depth, m (the paper's deformation; the force mode's load gives this static deflection).
ROAD_DEPTH = 0.005
#: The hammer of a click: an ideal impulse inward, N·s.
CLICK_IMPULSE = -1e-2
#: Amplitude of a mode start, m.
MODE_AMPLITUDE = 1e-3


@dataclass(frozen=True)
class Controls:
    """The sliders: factors on the tyre's S_f, S_n and damping (D_f and D_n together), then the
    inflation pressure through :meth:`Tyre.at_pressure` (the tyre is taken to be at 2 bar).

    Example:
        >>> import tyre_ring as tr
        >>> base = tr.Tyre.preset("pirelli-175-70-r13")
        >>> controls = Controls().changed("pressure_bar", 2.5)
        >>> round(controls.tyre(base).s_n / base.s_n, 6)   # the belt's tension grows with the pressure
        1.25
        >>> Controls().changed("s_f_scale", 100.0)
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: s_f_scale = 100.0 is outside [0.05, 20.0]
    """

    s_f_scale: float = 1.0
    s_n_scale: float = 1.0
    damping_scale: float = 1.0
    pressure_bar: float = 2.0

    LIMITS: ClassVar[dict[str, tuple[float, float]]] = {
        "s_f_scale": (0.05, 20.0),
        "s_n_scale": (0.05, 20.0),
        "damping_scale": (0.0, 20.0),
        "pressure_bar": (0.5, 5.0),
    }

    def changed(self, name: str, value: object) -> Controls:
        """These controls with ``name`` set to ``value``, checked."""
        if name not in self.LIMITS:
            raise InvalidParameterError(f"unknown parameter {name!r}: choose among {', '.join(self.LIMITS)}")
        v = real_number(value, name)
        if not math.isfinite(v):
            raise InvalidParameterError(f"{name} = {value!r} must be a finite number")
        lo, hi = self.LIMITS[name]
        if not lo <= v <= hi:
            raise InvalidParameterError(f"{name} = {value} is outside [{lo}, {hi}]")
        return replace(self, **{name: v})

    def tyre(self, base: Tyre) -> Tyre:
        """The base tyre with these controls applied."""
        scaled = base.replace(
            s_f=base.s_f * self.s_f_scale,
            s_n=base.s_n * self.s_n_scale,
            d_f=base.d_f * self.damping_scale,
            d_n=base.d_n * self.damping_scale,
        )
        return scaled.at_pressure(self.pressure_bar * 1e5)


def order_amplitudes(x: FloatArray) -> FloatArray:
    """Amplitude of each order k = 0..N/2 in a ring's displacement, m: x_i = Σ a_k cos(kθ_i − φ_k).

    Example:
        >>> theta = 2 * np.pi * np.arange(72) / 72
        >>> order_amplitudes(2e-3 + 1e-3 * np.cos(4 * theta - 0.3))[:6].round(12).tolist()
        [0.002, 0.0, 0.0, 0.0, 0.001, 0.0]
    """
    n = x.shape[0]
    spectrum = np.abs(np.fft.rfft(x)) / n
    spectrum[1 : (n + 1) // 2] *= 2.0
    return np.asarray(spectrum, dtype=np.float64)


def resolved_wave_speeds(tyre: Tyre) -> dict[int, float]:
    """The wave speed (m/s) of each resolved order k ≥ 2: the orders a standing wave is read from.

    Example:
        >>> import tyre_ring as tr
        >>> speeds = resolved_wave_speeds(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> sorted(speeds), round(3.6 * speeds[4], 1)   # km/h; Table 1's 230.4
        ([2, 3, 4, 5, 6, 7, 8, 9], 231.3)
    """
    m = modes(tyre)
    return {k: float(m.wave_speed[m.index_of(k)]) for k in resolved_orders(tyre) if k >= 2}


def standing_wave(
    x: FloatArray, speed: float, depth: float, wave_speeds: Mapping[int, float]
) -> tuple[int, float, bool]:
    """The dominant resolved order (k ≥ 2) of a rolling ring's displacement, its amplitude (m), and
    whether a wave stands: the criterion of :attr:`tyre_ring.SteadyWave.standing_wave` applied to the
    stepped state (a resolved order driven above its wave speed, ``wave_speeds`` m/s by order,
    answering with at least 2 % of the depth).

    Example:
        >>> import tyre_ring as tr
        >>> speeds = resolved_wave_speeds(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> x = 1e-3 * np.cos(8 * 2 * np.pi * np.arange(72) / 72)   # order 8 (199 km/h), 1 mm
        >>> standing_wave(x, 230 / 3.6, 0.005, speeds), standing_wave(x, 150 / 3.6, 0.005, speeds)
        ((8, 0.001, True), (8, 0.001, False))
    """
    amplitude = order_amplitudes(x)
    ks = np.array(sorted(wave_speeds))
    dominant = int(ks[np.argmax(amplitude[ks])])
    speeds = np.array([wave_speeds[int(k)] for k in ks])
    standing = bool(np.any((speed > speeds) & (amplitude[ks] >= MIN_RELATIVE_AMPLITUDE * depth)))
    return dominant, float(amplitude[dominant]), standing


class LiveSession:
    """A viewer's tyre, stepper and controls. Every public method takes the session's lock.

    Example:
        >>> import tyre_ring as tr
        >>> session = LiveSession(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> session.apply([{"action": "hit", "element": 0}, {"action": "warp"}])
        >>> session.advance(0.1)   # 0.1 s of the page's clock: 1 ms of the tyre's in slow motion
        >>> frame = session.frame()
        >>> len(frame["x_m"]), frame["front"]["element"], frame["messages"][0]["level"]
        (72, 0, 'error')
    """

    def __init__(
        self,
        base: Tyre,
        *,
        integrator: IntegratorName = "symplectic_euler",
        dt: float | None = None,
        allow_unstable: bool = False,
        time_scale: float = DEFAULT_TIME_SCALE,
    ) -> None:
        self.base = base
        self.integrator: IntegratorName = integrator
        self.dt = dt
        self.allow_unstable = allow_unstable
        self.lock = threading.Lock()
        self.last_seen = time.monotonic()
        self.controls = Controls()
        self.tyre = base
        self.stepper = Stepper(base, integrator, dt, allow_unstable=allow_unstable)
        self.time_scale = time_scale
        self.speed_kmh = 0.0
        self.load_mode: LoadMode = "force"
        self.view: View = "load"
        self.messages: list[dict[str, str]] = []
        self.version = 0
        self.hit_at_rest = True
        self._wave_speeds = resolved_wave_speeds(base)
        self._info = self._tyre_info()

    # ---- the tyre's read-outs -----------------------------------------------------------------
    def _tyre_info(self) -> dict[str, Any]:
        rows = wave_speed_table(self.tyre, range(1, 10))
        m = modes(self.tyre)
        return {
            "name": self.tyre.name or "tyre",
            "n_elements": self.tyre.n_elements,
            "diameter_m": self.tyre.diameter,
            "table": [
                {
                    "order": r.order,
                    "frequency_hz": r.frequency_hz,
                    "wave_speed_kmh": r.wave_speed_kmh,
                    "damping_ratio": float(m.damping_ratio[m.index_of(r.order)]),
                }
                for r in rows
            ],
            "critical_speed_kmh": 3.6 * critical_speed(self.tyre),
            "s_f_per_mass": float(np.mean(self.tyre.s_f / self.tyre.mass)),
            "s_n_per_mass": float(np.mean(self.tyre.s_n / self.tyre.mass)),
            "dt_s": self.stepper.dt,
            "stability_limit_s": self.stepper.stability_limit,
            "integrator": self.stepper.integrator,
            "controls": {
                "s_f_scale": self.controls.s_f_scale,
                "s_n_scale": self.controls.s_n_scale,
                "damping_scale": self.controls.damping_scale,
                "pressure_bar": self.controls.pressure_bar,
            },
            "version": self.version,
        }

    def info(self) -> dict[str, Any]:
        with self.lock:
            return dict(self._info)

    def _say(self, level: str, text: str) -> None:
        self.messages.append({"level": level, "text": " ".join(text.split())})
        del self.messages[:-20]

    # ---- commands -----------------------------------------------------------------------------
    def apply(self, commands: object) -> None:
        """Apply the page's commands in order; a refused one becomes a message, the rest go on."""
        if not isinstance(commands, list):
            raise InvalidParameterError("commands must be a list")
        with self.lock:
            for command in commands[:64]:
                try:
                    self._apply(command)
                except TyreRingError as exc:
                    self._say("error", f"refused: {exc}")

    def _apply(self, command: object) -> None:
        if not isinstance(command, Mapping):
            raise InvalidParameterError(f"a command must be an object, got {command!r}")
        action = command.get("action")
        if action == "hit":
            element = integer(command.get("element"), "hit element")
            x, v = self.stepper.state()
            self.stepper.hit(element, CLICK_IMPULSE)
            # the detector times the first rise at the opposite point: only a ring at rest has one
            self.hit_at_rest = not (np.any(x) or np.any(v))
        elif action == "mode":
            order = integer(command.get("order"), "mode order")
            self.stepper.start_mode(order, MODE_AMPLITUDE)
        elif action == "speed":
            self._set_speed(command.get("kmh"))
        elif action == "load_mode":
            mode = command.get("mode")
            if mode not in ("force", "prescribed"):
                raise InvalidParameterError(f"load mode must be 'force' or 'prescribed', got {mode!r}")
            self.load_mode = mode
            if self.speed_kmh > 0:
                self._put_load(self.speed_kmh, fresh=False)
        elif action == "view":
            view = command.get("view")
            if view not in ("load", "tyre"):
                raise InvalidParameterError(f"view must be 'load' or 'tyre', got {view!r}")
            self.view = view
        elif action == "time_scale":
            scale = real_number(command.get("scale"), "time scale")
            if not 1e-4 <= scale <= 1.0:
                raise InvalidParameterError(f"time scale = {scale!r} must lie in [0.0001, 1]")
            self.time_scale = scale
        elif action == "param":
            self._set_controls(self.controls.changed(str(command.get("name")), command.get("value")))
        elif action == "reset":
            self.controls = Controls()
            self.speed_kmh = 0.0
            self.tyre = self.base
            self.stepper = Stepper(self.base, self.integrator, self.dt, allow_unstable=self.allow_unstable)
            self._changed()
        else:
            raise InvalidParameterError(f"unknown action {action!r}")

    def _set_speed(self, kmh: object) -> None:
        v = real_number(kmh, "rolling speed in km/h")
        if not 0.0 <= v <= 400.0:
            raise InvalidParameterError(f"rolling speed = {kmh!r} km/h must lie in [0, 400]")
        if v == 0:
            self.stepper.clear_load()
        else:
            self._put_load(v, fresh=self.speed_kmh == 0)
        self.speed_kmh = v

    def _put_load(self, kmh: float, *, fresh: bool) -> None:
        # a new road ramps on; a speed change keeps the road where it is, at full depth
        if fresh:
            self.stepper.set_load(kmh / 3.6, ROAD_DEPTH, mode=self.load_mode)
        else:
            self.stepper.set_load(kmh / 3.6, ROAD_DEPTH, mode=self.load_mode, load_ramp=0.0, speed_ramp=0.0)

    def _set_controls(self, controls: Controls) -> None:
        tyre = controls.tyre(self.base)
        try:
            self.stepper.set_tyre(tyre)
        except UnstableStepError:
            # too stiff for the step: take the new tyre's safe step instead (the state carries over)
            dt = Stepper(tyre, self.integrator).dt
            self.stepper.set_tyre(tyre, dt=dt)
            self._say("info", f"the stiffer tyre needs a smaller step: dt is now {dt:.3g} s")
        self.controls = controls
        self.tyre = tyre
        if self.speed_kmh > 0:
            # the force mode's load depends on the tyre (the force whose deflection is the depth)
            self._put_load(self.speed_kmh, fresh=False)
        self._changed()

    def _changed(self) -> None:
        self.version += 1
        self._wave_speeds = resolved_wave_speeds(self.tyre)
        self._info = self._tyre_info()

    # ---- the clock and the frame --------------------------------------------------------------
    def advance(self, wall_s: object) -> None:
        """Advance by ``wall_s`` seconds of the page's clock times the time scale."""
        wall = real_number(wall_s, "wall time in s")
        if not math.isfinite(wall):
            raise InvalidParameterError(f"wall time = {wall_s!r} s must be a finite number")
        with self.lock:
            self.last_seen = time.monotonic()
            simulated = min(max(wall, 0.0), MAX_FRAME_WALL_S) * self.time_scale
            steps = round(simulated / self.stepper.dt)
            try:
                self.stepper.step(steps)
            except DivergenceError as exc:
                self.stepper.reset()
                self.speed_kmh = 0.0
                self._say("error", f"the simulation blew up and was reset to rest: {exc}")

    def frame(self) -> dict[str, Any]:
        """The ring's displacement and the read-outs, JSON-ready."""
        with self.lock:
            s = self.stepper
            x = s.x
            out: dict[str, Any] = {
                "t_s": s.time,
                "x_m": x.tolist(),
                "time_scale": self.time_scale,
                "speed_kmh": self.speed_kmh,
                "view": self.view,
                "load_mode": self.load_mode,
                "version": self.version,
                "messages": self.messages,
            }
            self.messages = []
            road = s.road
            out["road"] = None if road is None else {"angle": road.angle, "depth_m": road.depth}
            front = s.front
            if front is None:
                out["front"] = None
            else:
                half = front.half_delay if self.hit_at_rest else math.nan
                out["front"] = {
                    "element": front.element,
                    "since_s": front.since,
                    "at_rest": self.hit_at_rest,
                    "half_delay_ms": None if math.isnan(half) else 1e3 * half,
                    "half_delay_speed_kmh": None if math.isnan(half) else 3.6 * front.half_delay_speed,
                }
            if road is not None and road.depth > 0:
                order, amplitude, standing = standing_wave(
                    x, self.speed_kmh / 3.6, ROAD_DEPTH, self._wave_speeds
                )
                out["wave"] = {"dominant_order": order, "amplitude_m": amplitude, "standing": standing}
            else:
                out["wave"] = None
            return out
