"""Virtual measurement: turn a simulated hammer run into records like the paper's measurement.

The paper (Semsey 1992, §4) hit the tyre with a hammer and recorded four piezo accelerometers
through charge amplifiers on a multi-channel analyser, for no longer than half a second per hit.
:func:`virtual_measurement` does the same to a simulated :class:`tyre_ring.simulate.Run`: it
samples the sensors' accelerations (or velocities, displacements) at the analyser's rate after an
anti-alias filter, adds the hammer's force record, and optionally sensor noise and a pre-trigger
part, giving :class:`tyre_ring.io.Records` that every function of :mod:`tyre_ring.signal` and
:mod:`tyre_ring.io` takes like a real measurement.

The run is duck-typed: ``.t`` (n_times,) [s] uniformly spaced, ``.acceleration``, ``.velocity``,
``.displacement`` (n_times, n_sensors) SI, ``.sensors`` (element indices), optionally
``.excitation`` (a Hammer with ``.element``, ``.impulse`` [N·s], ``.duration`` [s]).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import scipy.interpolate
import scipy.signal
from numpy.typing import NDArray

from tyre_ring.errors import InvalidParameterError
from tyre_ring.io import Record, Records

__all__ = ["ANTI_ALIAS_ORDER", "ANTI_ALIAS_RATIO", "hammer_force", "virtual_measurement"]

#: The anti-alias low-pass cut-off is fs / ANTI_ALIAS_RATIO (2.56: the analysers' usable bandwidth).
ANTI_ALIAS_RATIO = 2.56
#: Butterworth order of the anti-alias filter (applied forward and backward: zero phase).
ANTI_ALIAS_ORDER = 8

_UNITS = {"acceleration": "m/s^2", "velocity": "m/s", "displacement": "m"}


def hammer_force(t: NDArray[np.float64], impulse: float, duration: float) -> NDArray[np.float64]:
    """The hammer's force [N] at times ``t`` [s] (PHYSICS.md §5): a half-sine pulse
    (πJ / 2τ) sin(πt/τ) on 0 ≤ t ≤ τ of impulse J [N·s] and duration τ [s] (τ > 0).

    Example:
        >>> t = np.linspace(0.0, 1e-3, 100001)
        >>> round(float(np.trapezoid(hammer_force(t, 0.01, 1e-3), t)), 6)
        0.01
    """
    if duration <= 0.0:
        raise InvalidParameterError("hammer_force needs duration > 0 (an ideal impulse has no shape)")
    tt = np.asarray(t, dtype=np.float64)
    inside = (tt >= 0.0) & (tt <= duration)
    return np.where(inside, math.pi * impulse / (2.0 * duration) * np.sin(math.pi * tt / duration), 0.0)


def _hammer_of(run: Any) -> tuple[int, float, float] | None:
    exc = getattr(run, "excitation", None)
    if exc is None or not all(hasattr(exc, a) for a in ("element", "impulse")):
        return None
    return int(exc.element), float(exc.impulse), float(getattr(exc, "duration", 0.0) or 0.0)


def _resample(
    t_sim: NDArray[np.float64],
    data: NDArray[np.float64],
    t_out: NDArray[np.float64],
    fs_out: float,
    anti_alias: str,
    at_rest_before: bool,
) -> NDArray[np.float64]:
    """Filter (Butterworth at fs_out/2.56) at the simulation rate and sample at t_out."""
    step = float(t_sim[1] - t_sim[0])
    fs_sim = 1.0 / step
    x = data
    n_pad = 0
    if anti_alias != "none":
        cutoff = fs_out / ANTI_ALIAS_RATIO
        sos = scipy.signal.butter(ANTI_ALIAS_ORDER, cutoff, btype="low", fs=fs_sim, output="sos")
        if at_rest_before:
            # before the hit the ring is at rest: pad with the true past (zeros), long enough for
            # the filter's response to settle (~10 periods of the cut-off)
            n_pad = math.ceil(10.0 * fs_sim / cutoff) + 1
            n_pad += max(0, math.ceil((float(t_sim[0]) - float(t_out[0])) * fs_sim))
            x = np.concatenate([np.zeros((n_pad, x.shape[1])), x], axis=0)
        if anti_alias == "causal":
            x = scipy.signal.sosfilt(sos, x, axis=0)
        else:
            padlen = min(x.shape[0] - 1, 3 * (2 * sos.shape[0] + 1))
            x = scipy.signal.sosfiltfilt(sos, x, axis=0, padlen=padlen)
    t_full = t_sim[0] + (np.arange(x.shape[0]) - n_pad) * step
    if t_full.size < 4:
        return np.asarray(np.interp(t_out, t_full, x[:, 0])[:, np.newaxis], dtype=np.float64)
    spline = scipy.interpolate.make_interp_spline(t_full, x, k=3, axis=0)
    return np.asarray(spline(t_out), dtype=np.float64)


def virtual_measurement(
    run: Any,
    fs_hz: float,
    *,
    noise: float = 0.0,
    force_noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    anti_alias: bool | str = True,
    quantity: str = "acceleration",
    pretrigger_s: float = 0.0,
    include_force: bool = True,
) -> Records:
    """Records like the paper's hammer test from a simulated run: four accelerometers and the force.

    Steps:
        1. Anti-alias filter: an 8th-order Butterworth low-pass at fs / 2.56 (the analysers'
           usable band) at the simulation rate. ``anti_alias=True`` (or ``"zero-phase"``) applies
           it forward and backward: zero phase, like the delay-compensated digital filters of
           modern analysers, so nothing is delayed, at the price of a pre-ringing before sharp
           events (the hit shows up to ~4 / cut-off early, at ~1 % of the peak: mind it when
           timing first arrivals of noisy records). ``anti_alias="causal"`` applies it forward
           only, like the analogue filters of the paper's 1992 analyser: nothing before the hit,
           but every filtered record is delayed by the filter's group delay (~0.8 / cut-off at low
           frequencies; the single-sample ideal impulse is not filtered, so it is not delayed).
           ``anti_alias=False`` samples without a filter (and aliases). Before the hit the ring
           is at rest, so the filter sees zeros there.
        2. Sampling at ``fs_hz`` by cubic interpolation of the (filtered) simulated record at the
           sample times.
        3. ``pretrigger_s`` of at-rest samples before the hit (t < 0; the hit is at t = 0, on a
           sample), useful for estimating the noise floor (:func:`tyre_ring.signal.arrival_times`).
        4. Noise: white Gaussian noise of RMS ``noise`` (in the unit of the quantity, e.g. m/s²)
           on every sensor record and ``force_noise`` [N] on the force, from
           ``numpy.random.default_rng(seed)``. For a level relative to the signal use e.g.
           ``noise=0.01 * np.abs(run.acceleration).max()``.

    The force record (when the run's excitation is a Hammer and ``include_force``) is named
    ``"hammer force"``, unit N, node = the hit element, and comes after the sensor records. An ideal
    impulse (duration 0) is a single-sample pulse of area = impulse (J · fs at t = 0, unfiltered);
    a half-sine pulse goes through the same filter and sampling as the responses.

    Args:
        run: a simulated Run (duck-typed, see the module docstring).
        fs_hz: sample rate of the records [Hz], at most the simulation rate.
        noise: sensor noise RMS [unit of the quantity].
        force_noise: force noise RMS [N].
        seed: seed or Generator for the noise.
        anti_alias: ``True``/``"zero-phase"``, ``"causal"`` or ``False``/``"none"``.
        quantity: ``"acceleration"`` (the paper's accelerometers), ``"velocity"`` or
            ``"displacement"``.
        pretrigger_s: length of the pre-trigger part [s] (needs a run that starts with the hit).
        include_force: add the hammer force record.

    Returns:
        :class:`tyre_ring.io.Records`: time records ``"element <i>"`` (then ``"hammer force"``).

    Example:
        >>> from types import SimpleNamespace
        >>> t = np.arange(20000) * 1e-5
        >>> a = np.sin(2 * np.pi * 100 * t)[:, None] * np.exp(-5 * t)[:, None]
        >>> run = SimpleNamespace(t=t, acceleration=a, sensors=[0], dt=1e-5,
        ...                       excitation=SimpleNamespace(element=0, impulse=0.01, duration=0.0))
        >>> rec = virtual_measurement(run, 2048.0)
        >>> rec.names, rec.fs_hz, float(rec["hammer force"].values.sum()) / 2048.0
        (('element 0', 'hammer force'), 2048.0, 0.01)
    """
    if quantity not in _UNITS:
        raise InvalidParameterError(f"quantity must be one of {sorted(_UNITS)}, got {quantity!r}")
    try:
        fs = float(fs_hz)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"fs_hz must be a number, got {fs_hz!r}") from exc
    if not math.isfinite(fs) or fs <= 0.0:
        raise InvalidParameterError(f"fs_hz must be positive and finite, got {fs_hz!r}")
    for val, nm in ((noise, "noise"), (force_noise, "force_noise"), (pretrigger_s, "pretrigger_s")):
        if not math.isfinite(float(val)) or float(val) < 0.0:
            raise InvalidParameterError(f"{nm} must be finite and >= 0, got {val!r}")
    try:
        t_sim = np.asarray(run.t, dtype=np.float64)
        data = np.asarray(getattr(run, quantity), dtype=np.float64)
        sensors = [int(s) for s in np.atleast_1d(np.asarray(run.sensors))]
    except AttributeError as exc:
        raise InvalidParameterError(f"not a simulated run (needs .t, .{quantity}, .sensors): {exc}") from exc
    if data.ndim == 1:
        data = data[:, np.newaxis]
    if t_sim.ndim != 1 or t_sim.size < 2 or data.shape != (t_sim.size, len(sensors)):
        raise InvalidParameterError(
            f"run.t has shape {t_sim.shape} and run.{quantity} {data.shape}: expected (n,) and "
            f"(n, {len(sensors)}) with n >= 2"
        )
    if not (np.all(np.isfinite(t_sim)) and np.all(np.isfinite(data))):
        raise InvalidParameterError("the run contains NaN or infinite values")
    steps = np.diff(t_sim)
    step = float(steps.mean())
    if step <= 0.0 or float(np.max(np.abs(steps - step))) > 1e-6 * step:
        raise InvalidParameterError("run.t must be uniformly spaced and increasing")
    fs_sim = 1.0 / step
    if fs > fs_sim * (1.0 + 1e-9):
        raise InvalidParameterError(
            f"fs_hz={fs:g} exceeds the simulation's sample rate {fs_sim:g} Hz (1/record step): "
            "a measurement cannot sample finer than the simulation"
        )
    hammer = _hammer_of(run)
    starts_at_rest = hammer is not None and abs(float(t_sim[0])) <= 0.5 * step
    if pretrigger_s > 0.0 and not starts_at_rest:
        raise InvalidParameterError("pretrigger_s needs a hammer run that starts with the hit at t = 0")

    t0 = float(t_sim[0])
    n_pre = round(pretrigger_s * fs)
    n_post = math.floor((float(t_sim[-1]) - t0) * fs + 1e-9) + 1
    t_out = t0 + (np.arange(n_pre + n_post) - n_pre) / fs
    mode = "zero-phase" if anti_alias is True else "none" if anti_alias is False else str(anti_alias)
    if mode not in ("zero-phase", "causal", "none"):
        raise InvalidParameterError(
            f"anti_alias must be True, False, 'zero-phase', 'causal' or 'none', got {anti_alias!r}"
        )
    sampled = _resample(t_sim, data, t_out, fs, mode, starts_at_rest)
    if mode == "none":
        sampled[t_out < t0 - 0.5 * step] = 0.0

    rng = np.random.default_rng(seed)
    if noise > 0.0:
        sampled = sampled + rng.normal(0.0, noise, size=sampled.shape)
    unit = _UNITS[quantity]
    records = [Record(f"element {s}", t_out, sampled[:, j], unit=unit, node=s) for j, s in enumerate(sensors)]
    if hammer is not None and include_force:
        element, impulse, duration = hammer
        if duration <= 0.0 or duration < 2.0 * step:
            force = np.zeros(t_out.size)
            k_hit = int(np.argmin(np.abs(t_out)))
            force[k_hit] = impulse * fs
        else:
            f_sim = hammer_force(t_sim, impulse, duration)[:, np.newaxis]
            if mode != "none":
                force = _resample(t_sim, f_sim, t_out, fs, mode, starts_at_rest)[:, 0]
            else:
                force = hammer_force(t_out, impulse, duration)
        if force_noise > 0.0:
            force = force + rng.normal(0.0, force_noise, size=force.shape)
        records.append(Record("hammer force", t_out, force, unit="N", node=element))
    return Records(records, source="virtual measurement")
