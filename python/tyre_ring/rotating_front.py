"""Which front: the flexural front and the membrane precursor of a hammer hit on the in-plane ring.

The in-plane ring (:class:`tyre_ring.RotatingTyre`, radial and tangential motion) answers a radial
hit with two waves: the membrane (extensional) wave at about √(EA/μ), which reaches the point
opposite the hit within a millisecond or two but moves it by only a few % of the hit's peak, and the
flexural (tension) wave the paper timed, 14–17 ms for the half turn. The radial model's 5 % rule on
the whole radial displacement catches the precursor or, in a hoop-stiff ring, the global motion of
the low orders, not the flexural front. This module times the two apart (docs/rotating.md, "Which
front"):

- the flexural front: the 5 % rule (docs/physics.md §5) on the flexural branch of the radial
  displacement (the kernel's exact split of every order's state, ``RotatingTyre.simulate(...,
  branches=True)``), with the ring's global low-order motion taken out by a smooth high-pass in
  order space, the weight 1 − exp(−(n/n_c)²/2) on order n (n_c = ``global_order``, 2 by default);
- the membrane precursor: the same rule with a small fraction (``membrane_fraction``, 1 %) on the
  whole radial displacement, which is exactly causal and first moved by the membrane wave.

The kernel steps and splits; here only the records are read (no time loop).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ._checks import real_number
from ._typing import FloatArray
from .errors import InvalidParameterError

__all__ = [
    "DEFAULT_GLOBAL_ORDER",
    "DEFAULT_MEMBRANE_FRACTION",
    "FLEXURAL_MIN_ANGLE",
    "HammerFronts",
    "hammer_fronts",
]

#: n_c of the order-space high-pass 1 − exp(−(n/n_c)²/2) that takes the global low-order motion out of
#: the flexural record before the 5 % rule (docs/rotating.md, "Which front").
DEFAULT_GLOBAL_ORDER = 2.0
#: The fraction of the hit's running peak at which the membrane precursor counts as arrived.
DEFAULT_MEMBRANE_FRACTION = 0.01
#: Sensors nearer the hit than this angle (rad, 115°) get no flexural arrival (NaN) rather than an early
#: one: there the high-pass spreads the hit's own displacement and the hoop-stiff ring's instantaneous
#: tail over the sensor (measured at n_c = 2 against the string, docs/rotating.md, "Which front").
FLEXURAL_MIN_ANGLE = 2.0


@dataclass(frozen=True, eq=False)
class HammerFronts:
    """The two fronts of a hammer hit on the in-plane ring, per sensor (see :func:`hammer_fronts`).

    Attributes:
        sensors: indices of the recorded material points used as sensors.
        sensor_angle: their material angle from the hit point, in [0, 2π), rad.
        arc_distance: their distance from the hit the shorter way round, m.
        flexural_arrival: (n_sensors,) arrival of the flexural front, s (NaN where none came, and at
            sensors nearer the hit than FLEXURAL_MIN_ANGLE, 115°, where the detector reads early).
        membrane_arrival: (n_sensors,) arrival of the membrane precursor, s (NaN where none came; all
            NaN for a radial-only ring, which has no membrane).
        flexural_half_delay, membrane_half_delay: the arrivals at the point opposite the hit, s.
        flexural_front_speed, membrane_front_speed: πR over the half delay (the paper's V_w = πD/2T), m/s.
        membrane_wave_speed: √(EA/μ), m/s, for comparison (NaN for a radial-only ring).
        front_fraction, membrane_fraction, global_order: the detector's settings.

    Example:
        >>> import tyre_ring as tr
        >>> run = tr.RotatingTyre().simulate(tr.Hammer(), 0.03, record_every=1, branches=True)
        >>> f = run.hammer_fronts(sensors=[18, 37, 55])   # 88°, 180° and 268° of the 74 points
        >>> [round(float(a) * 1e3, 2) for a in f.membrane_arrival]   # ms: the precursor, at once
        [0.42, 0.7, 0.44]
        >>> f.summary()["flexural_arrival_ms"][1] == f.flexural_half_delay * 1e3   # 88° and 268°: NaN
        True
    """

    sensors: npt.NDArray[np.int64]
    sensor_angle: FloatArray
    arc_distance: FloatArray
    flexural_arrival: FloatArray
    membrane_arrival: FloatArray
    flexural_half_delay: float
    membrane_half_delay: float
    flexural_front_speed: float
    membrane_front_speed: float
    membrane_wave_speed: float
    front_fraction: float
    membrane_fraction: float
    global_order: float

    def summary(self) -> dict[str, Any]:
        """JSON-ready figures, units in the keys."""

        def ms(x: float) -> float | None:
            return None if math.isnan(x) else 1e3 * x

        def kmh(x: float) -> float | None:
            return None if math.isnan(x) else 3.6 * x

        return {
            "flexural_half_delay_ms": ms(self.flexural_half_delay),
            "flexural_front_speed_kmh": kmh(self.flexural_front_speed),
            "membrane_half_delay_ms": ms(self.membrane_half_delay),
            "membrane_front_speed_kmh": kmh(self.membrane_front_speed),
            "membrane_wave_speed_kmh": kmh(self.membrane_wave_speed),
            "sensor_angle_deg": [math.degrees(float(a)) for a in self.sensor_angle],
            "flexural_arrival_ms": [ms(float(a)) for a in self.flexural_arrival],
            "membrane_arrival_ms": [ms(float(a)) for a in self.membrane_arrival],
            "front_fraction": self.front_fraction,
            "membrane_fraction": self.membrane_fraction,
            "global_order": self.global_order,
        }


def _fraction(value: object, name: str) -> float:
    v = real_number(value, name)
    if not 0.0 < v < 1.0:
        raise InvalidParameterError(f"{name} must be in (0, 1), got {value!r}")
    return v


def _arrivals(
    records: FloatArray, t: FloatArray, hit: int, columns: list[int], fraction: float
) -> FloatArray:
    """The 5 % rule of docs/physics.md §5 (``signal.arrival_times``, noiseless) on ``records[:, columns]``
    against the running peak at column ``hit``; the record at the hit instant itself is left out (at
    t = 0 the split parts carry a displacement of rounding size, and nothing has arrived yet)."""
    from .signal import arrival_times

    x = records[1:][:, [hit, *columns]]
    fs = 1.0 / float(t[2] - t[1])
    a = arrival_times(
        x, fs, reference=0, front_fraction=fraction, pretrigger_s=0.0, noise_floor=0.0, t0=float(t[1])
    )
    return np.asarray(a.time_s[1:], dtype=np.float64)


def hammer_fronts(
    *,
    t: FloatArray,
    theta: FloatArray,
    radius: float,
    radial: FloatArray,
    radial_flexural: FloatArray,
    hit_point: int,
    membrane_wave_speed: float,
    sensors: Sequence[int] | None = None,
    front_fraction: float = 0.05,
    membrane_fraction: float = DEFAULT_MEMBRANE_FRACTION,
    global_order: float = DEFAULT_GLOBAL_ORDER,
) -> HammerFronts:
    """Time the flexural front and the membrane precursor of a hammer hit from a run's records.

    Normally called as :meth:`tyre_ring.rotating.RotatingRun.hammer_fronts`. ``radial`` and
    ``radial_flexural`` are (n_records, n_points) records of the whole radial displacement and of its
    flexural branch at the material angles ``theta`` (equally spaced, more than 2·max_order of them so
    that every order is recovered), at equally spaced times ``t`` starting at the hit. ``sensors``
    are indices into ``theta`` (default: every point); the opposite point is ``hit_point +
    n_points/2`` (the mean of the two nearest for an odd count). ``membrane_wave_speed`` is √(EA/μ), m/s
    (NaN: a radial-only ring, no membrane precursor).

    Example:
        >>> import tyre_ring as tr
        >>> run = tr.RotatingTyre().simulate(tr.Hammer(element=0), 0.03, record_every=1, branches=True)
        >>> f = run.hammer_fronts()
        >>> round(f.flexural_half_delay * 1e3, 1), round(f.membrane_half_delay * 1e3, 2)   # ms
        (16.6, 0.7)
    """
    ff = _fraction(front_fraction, "front_fraction")
    mf = _fraction(membrane_fraction, "membrane_fraction")
    nc = real_number(global_order, "global_order")
    if not (math.isfinite(nc) and nc >= 0):
        raise InvalidParameterError(f"global_order must be finite and >= 0, got {global_order!r}")
    t = np.asarray(t, dtype=np.float64)
    w = np.asarray(radial, dtype=np.float64)
    wf = np.asarray(radial_flexural, dtype=np.float64)
    n_rec, n_pts = w.shape
    if wf.shape != w.shape or t.shape != (n_rec,):
        raise InvalidParameterError("the records and their times differ in shape")
    if n_rec < 3 or not np.allclose(np.diff(t), t[1] - t[0], rtol=1e-9, atol=0.0):
        raise InvalidParameterError("the fronts need at least 3 records at equal intervals (record_every)")
    if not 0 <= hit_point < n_pts:
        raise InvalidParameterError(f"hit point {hit_point} is not in 0..{n_pts - 1}")
    chosen = list(range(n_pts)) if sensors is None else [int(s) for s in sensors]
    if not chosen or any(not 0 <= s < n_pts for s in chosen):
        raise InvalidParameterError(f"sensors must be indices in 0..{n_pts - 1}")
    # the global low orders out of the flexural record: a smooth high-pass in order space, local in angle
    coeff = np.fft.rfft(wf, axis=1)
    order = np.arange(coeff.shape[1])
    weight = 1.0 - np.exp(-0.5 * (order / nc) ** 2) if nc > 0 else np.ones(order.size)
    front = np.fft.irfft(coeff * weight, n=n_pts, axis=1)
    half = n_pts // 2
    opposite = (
        [(hit_point + half) % n_pts]
        if n_pts % 2 == 0
        else [(hit_point + half) % n_pts, (hit_point + half + 1) % n_pts]
    )
    columns = chosen + opposite
    flex = _arrivals(front, t, hit_point, columns, ff)
    memb = _arrivals(w, t, hit_point, columns, mf)
    k = len(chosen)
    angle = np.mod(np.asarray(theta, dtype=np.float64)[chosen] - float(theta[hit_point]), 2 * math.pi)
    apart = np.minimum(angle, 2 * math.pi - angle)
    arc = radius * apart
    flex[:k][apart < FLEXURAL_MIN_ANGLE] = math.nan
    if math.isnan(membrane_wave_speed):
        memb[:] = math.nan
    flex_half = float(np.mean(flex[k:]))
    memb_half = float(np.mean(memb[k:]))

    def speed(delay: float) -> float:
        return math.pi * radius / delay if delay > 0 else math.nan

    return HammerFronts(
        sensors=np.asarray(chosen, dtype=np.int64),
        sensor_angle=angle,
        arc_distance=arc,
        flexural_arrival=flex[:k],
        membrane_arrival=memb[:k],
        flexural_half_delay=flex_half,
        membrane_half_delay=memb_half,
        flexural_front_speed=speed(flex_half),
        membrane_front_speed=speed(memb_half),
        membrane_wave_speed=float(membrane_wave_speed),
        front_fraction=ff,
        membrane_fraction=mf,
        global_order=nc,
    )
