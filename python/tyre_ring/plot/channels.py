"""The sensor channels of a figure: a Run's chosen quantity or measured time Records, as one table."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidParameterError
from ..io import Records
from ..simulate import Run
from .style import angle_from, hit_element

__all__ = ["Channels", "sensor_channels"]

# --------------------------------------------------------------------------------------------------
# records: a Run or measured Records as (t, X, labels, unit)
# --------------------------------------------------------------------------------------------------
_UNITS = {"acceleration": "m/s²", "velocity": "m/s", "displacement": "m"}


@dataclass(frozen=True)
class Channels:
    """The sensor channels of a figure, from :func:`sensor_channels`: times ``t`` (n,) in s (the
    hit at 0 for a run), values ``x`` (n, k) in ``unit``, a legend label and a short name per
    channel, the sample rate ``fs`` in Hz, and the Run they came from (None for Records).

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> run = tr.simulate(tyre, tr.Hammer(), duration=0.01, sensors=[0, 36])
        >>> ch = sensor_channels(run, "velocity", "a figure")
        >>> ch.x.shape == (run.t.size, 2), ch.unit, ch.names
        (True, 'm/s', ['element 0', 'element 36'])
    """

    t: FloatArray  # (n,) s, the hit at t = 0 for a run
    x: FloatArray  # (n, k)
    labels: list[str]
    unit: str
    fs: float
    run: Run | None
    names: list[str]


def _is_force(name: str, unit: str) -> bool:
    low = name.lower()
    return unit.strip() in ("N", "kN", "lbf") or "force" in low or "hammer" in low


def sensor_channels(data: object, quantity: str, what: str) -> Channels:
    """Sensor channels of a Run (the chosen quantity) or of time Records (force channels left out);
    ``what`` names the figure in error messages.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> run = tr.simulate(tyre, tr.Hammer(), duration=0.02, sensors=[0, 18, 36])
        >>> ch = sensor_channels(run, "acceleration", "time_series")
        >>> ch.labels, ch.unit, round(ch.fs)   # angles from the hit point; Hz
        (['element 0 (0°)', 'element 18 (90°)', 'element 36 (180°)'], 'm/s²', 50000)
        >>> sensor_channels(run, "jerk", "time_series")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: quantity must be one of [...], got 'jerk'
    """
    if quantity not in _UNITS:
        raise InvalidParameterError(f"quantity must be one of {sorted(_UNITS)}, got {quantity!r}")
    if isinstance(data, Run):
        t = np.asarray(data.t, dtype=np.float64)
        if t.size < 4:
            raise InvalidParameterError(f"{what}: the run recorded only {t.size} samples")
        x = np.asarray(getattr(data, quantity), dtype=np.float64)
        n = data.tyre.n_elements
        hit = hit_element(data)
        origin = 0 if hit is None else hit
        labels = [f"element {int(s)} ({angle_from(int(s), origin, n) % 360:.0f}°)" for s in data.sensors]
        fs = float((t.size - 1) / (t[-1] - t[0]))
        return Channels(t, x, labels, _UNITS[quantity], fs, data, [f"element {int(s)}" for s in data.sensors])
    if isinstance(data, Records):
        recs = [r for r in data if r.kind == "time" and not _is_force(r.name, r.unit)]
        if not recs:
            raise InvalidParameterError(f"{what}: the records hold no response time record")
        sub = Records(recs, data.source)
        try:
            x = np.asarray(sub.stack(), dtype=np.float64)
            fs = sub.fs_hz
        except InvalidParameterError as exc:
            raise InvalidParameterError(f"{what}: {exc}") from None
        t = np.asarray(sub.abscissa, dtype=np.float64)
        unit = recs[0].unit.replace("^2", "²") or "unit"
        return Channels(t, x, [r.name for r in recs], unit, fs, None, [r.name for r in recs])
    raise InvalidParameterError(f"{what} takes a Run or tyre_ring.io.Records, got {type(data).__name__}")
