"""Timing of a hit between channels: cross-correlation delay and first arrivals."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import scipy.fft
import scipy.optimize
import scipy.signal
from numpy.typing import ArrayLike

from tyre_ring.errors import InvalidParameterError

from .._checks import positive
from .._typing import FloatArray
from ._validate import _as_1d, _as_series

#: An automatically found pre-trigger part counts as noise only if its standard deviation is at most
#: this fraction (1 %, -40 dB) of the reference channel's peak (see :func:`arrival_times`).
PRETRIGGER_QUIET = 0.01


class Delay(NamedTuple):
    """Result of :func:`cross_correlation_delay`; unpacks as ``delay_s, inverted, coefficient``.

    Attributes:
        delay_s: delay of b after a [s], positive when b arrives later (sub-sample).
        inverted: True when the extreme of the cross-correlation is a minimum (the wave inverted).
        coefficient: normalised cross-correlation at the extreme, in [-1, 1] (negative if inverted).

    Example:
        >>> t = np.arange(1000) / 1000.0
        >>> a = np.exp(-t) * np.sin(2 * np.pi * 5 * t)
        >>> delay_s, inverted, coefficient = cross_correlation_delay(a, -np.roll(a, 20), 1000.0)
        >>> round(delay_s * 1e3), inverted, coefficient < -0.99   # 20 samples late, inverted
        (20, True, True)
    """

    delay_s: float
    inverted: bool
    coefficient: float


class CrossCorrelation(NamedTuple):
    """Result of :func:`cross_correlation`; unpacks as ``lag_s, coefficient``.

    Attributes:
        lag_s: lag of b after a [s] for every integer lag, -(n - 1)/fs … (n - 1)/fs.
        coefficient: normalised cross-correlation at each lag, in [-1, 1].

    Example:
        >>> a = np.sin(np.linspace(0.0, 20.0, 200))
        >>> lag_s, coefficient = cross_correlation(a, a, 100.0)
        >>> lag_s.size, float(lag_s[np.argmax(coefficient)]), round(float(coefficient.max()), 6)
        (399, 0.0, 1.0)
    """

    lag_s: FloatArray
    coefficient: FloatArray


def _correlate(x: FloatArray, y: FloatArray) -> tuple[FloatArray, npt.NDArray[np.int64], float]:
    """(normalised cross-correlation of y after x, integer lags, the norm); x and y of equal length."""
    norm = math.sqrt(float(np.dot(x, x)) * float(np.dot(y, y)))
    c = np.asarray(scipy.signal.correlate(y, x, mode="full") / norm, dtype=np.float64)
    lags = np.asarray(scipy.signal.correlation_lags(y.size, x.size, mode="full"), dtype=np.int64)
    return c, lags, norm


def _pair(a: ArrayLike, b: ArrayLike, fs: float, demean: bool) -> tuple[FloatArray, FloatArray, float]:
    x = _as_1d(a, "a")
    y = _as_1d(b, "b")
    fs = positive(fs, "fs")
    if x.size != y.size:
        raise InvalidParameterError(f"a and b must have equal length, got {x.size} and {y.size}")
    if demean:
        x = x - x.mean()
        y = y - y.mean()
    for name, v in (("a", x), ("b", y)):
        if not np.any(v):
            state = "constant" if demean else "all zeros"
            raise InvalidParameterError(f"{name} is {state}: the cross-correlation is undefined")
    return x, y, fs


def cross_correlation(a: ArrayLike, b: ArrayLike, fs: float, *, demean: bool = True) -> CrossCorrelation:
    """The normalised cross-correlation of record ``b`` after record ``a`` at every integer lag.

    R(τ) = Σ_t a(t)·b(t + τ) / sqrt(Σ a² · Σ b²) (``scipy.signal.correlate``), the function whose
    extreme :func:`cross_correlation_delay` locates (the paper's Fig. 4 draws it).

    Args:
        a, b: records of equal length (n_times,), same unit.
        fs: sample rate [Hz].
        demean: remove each record's mean first.

    Returns:
        :class:`CrossCorrelation` ``(lag_s, coefficient)``.

    Raises:
        InvalidParameterError: records of different lengths, not finite, or constant.

    Example:
        >>> t = np.arange(1000) / 1000.0
        >>> a = np.exp(-(((t - 0.2) / 0.01) ** 2)); b = np.exp(-(((t - 0.215) / 0.01) ** 2))
        >>> lag_s, c = cross_correlation(a, b, 1000.0)
        >>> round(float(lag_s[np.argmax(c)]) * 1e3, 1)   # b is 15 ms late
        15.0
    """
    x, y, fs = _pair(a, b, fs, demean)
    c, lags, _ = _correlate(x, y)
    return CrossCorrelation(lags / fs, c)


def cross_correlation_delay(
    a: ArrayLike,
    b: ArrayLike,
    fs: float,
    *,
    max_delay_s: float | None = None,
    demean: bool = True,
) -> Delay:
    """Delay of record ``b`` after record ``a`` from the extreme of their cross-correlation.

    As in the paper (§7): the cross-correlation function has its extreme at the delay, a maximum
    or a minimum depending on whether the wave inverts on the way. The extreme of |R_ab| over the
    integer lags (``scipy.signal.correlate``) is refined to sub-sample precision by maximising the
    Fourier (band-limited) interpolation of the cross-correlation within ±1 sample of it.

    Args:
        a, b: records of equal length (n_times,), same unit.
        fs: sample rate [Hz].
        max_delay_s: search |delay| ≤ this [s] (default: half the record).
        demean: remove each record's mean first.

    Returns:
        :class:`Delay` ``(delay_s, inverted, coefficient)``.

    Example:
        >>> t = np.arange(1000) / 1000.0
        >>> a = np.exp(-(((t - 0.2) / 0.01) ** 2)); b = -np.exp(-(((t - 0.215) / 0.01) ** 2))
        >>> d, inverted, c = cross_correlation_delay(a, b, 1000.0)
        >>> round(d * 1e3, 2), inverted, round(c, 2)
        (15.0, True, -1.0)
    """
    x, y, fs = _pair(a, b, fs, demean)
    c, lags, norm = _correlate(x, y)
    max_lag = (
        x.size // 2 if max_delay_s is None else math.floor(positive(max_delay_s, "max_delay_s") * fs + 1e-9)
    )
    sel = np.abs(lags) <= max_lag
    c_sel, lag_sel = c[sel], lags[sel]
    k = int(np.argmax(np.abs(c_sel)))
    sign = 1.0 if c_sel[k] >= 0.0 else -1.0
    lag0 = float(lag_sel[k])
    # Sub-sample refinement: the linear cross-correlation of the zero-padded records is a
    # trigonometric polynomial in the lag; maximise it (sign-corrected) within one sample.
    nfft = scipy.fft.next_fast_len(2 * x.size, real=True)
    spec = scipy.fft.rfft(y, nfft) * np.conj(scipy.fft.rfft(x, nfft)) / norm
    weights = np.full(spec.size, 2.0)
    weights[0] = 1.0
    if nfft % 2 == 0:
        weights[-1] = 1.0
    omega = 2.0 * np.pi * np.arange(spec.size) / nfft

    def corr_at(lag: float) -> float:
        return float(np.sum(weights * np.real(spec * np.exp(1j * omega * lag))) / nfft)

    res = scipy.optimize.minimize_scalar(
        lambda lag: -sign * corr_at(lag),
        bounds=(lag0 - 1.0, lag0 + 1.0),
        method="bounded",
        options={"xatol": 1e-6},
    )
    lag_best, peak = float(res.x), corr_at(float(res.x))
    if sign * peak < sign * float(c_sel[k]):  # never worse than the sample maximum
        lag_best, peak = lag0, float(c_sel[k])
    coefficient = float(np.clip(peak, -1.0, 1.0))
    return Delay(lag_best / fs, sign < 0.0, coefficient)


@dataclass(frozen=True, eq=False)
class Arrivals:
    """First arrivals of the hammer hit at each channel (see :func:`arrival_times`).

    Attributes:
        time_s: (n_channels,) arrival time from the first sample (plus ``t0``) [s]; NaN where the
            front never reached the threshold.
        delay_s: (n_channels,) ``time_s - time_s[reference]`` [s]: the delay after the hit channel.
        noise_rms: (n_channels,) RMS of each channel in the pre-trigger part [unit] (0 if none).
        noise_floor: (n_channels,) ``noise_factor * noise_rms``: the lowest threshold allowed
        [unit]. reference: index of the reference (hit) channel.
        front_fraction: the fraction used.
        pretrigger_samples: number of samples used for the noise estimate.

    Example:
        >>> t = np.arange(2000) / 10000.0   # 0.2 s at 10 kHz
        >>> quiet = np.zeros(100)           # 10 ms before the hit: the noise estimate
        >>> hit = np.sin(2 * np.pi * 50 * t[:1900])
        >>> late = np.sin(2 * np.pi * 50 * np.maximum(t[:1900] - 0.01, 0.0))
        >>> x = np.stack([np.r_[quiet, hit], np.r_[quiet, late]], axis=1)
        >>> a = arrival_times(x, 10000.0)
        >>> a.reference, round(float(a.time_s[0]) * 1e3, 1), round(float(a.delay_s[1]) * 1e3, 2)
        (0, 10.0, 10.15)
    """

    time_s: FloatArray
    delay_s: FloatArray
    noise_rms: FloatArray
    noise_floor: FloatArray
    reference: int
    front_fraction: float
    pretrigger_samples: int


def arrival_times(
    records: ArrayLike,
    fs: float,
    *,
    reference: int = 0,
    front_fraction: float = 0.05,
    pretrigger_s: float | None = None,
    noise_floor: float | ArrayLike | None = None,
    noise_factor: float = 5.0,
    t0: float = 0.0,
) -> Arrivals:
    """First arrival of the hammer hit at each channel, with the kernel's definition.

    Definition (docs/physics.md §5): the arrival at channel s is the first time |x_s| reaches
    ``front_fraction`` times the peak |x_ref| seen so far at the reference (hit) channel. Between
    the samples k−1 (below) and k (reached) the time is interpolated linearly:
    t = t_{k−1} + (thr_k − |x_s,k−1|) / (|x_s,k| − |x_s,k−1|) / fs, with thr_k the threshold at k.

    Noise floor (measured records): a threshold below the sensor noise is meaningless (noise would
    "arrive" at once). The noise RMS σ_s of each channel is estimated from the pre-trigger part
    (the samples before the hit) after removing its mean (the sensor offset, which is then removed
    from the whole channel), and the threshold of channel s becomes
    max(front_fraction · peak_ref_so_far, noise_factor · σ_s). The pre-trigger part is the first
    ``pretrigger_s`` seconds if given; otherwise the first 80 % of the samples before the reference
    first departs from its first value by 10 % of its range, provided they are at least 8 and quiet
    (standard deviation ≤ :data:`PRETRIGGER_QUIET` = 1 % of the reference's peak); else there is
    no floor: the noiseless simulated case, where the definition is exactly the kernel's. (A record
    with noise above 1 % of its peak needs ``pretrigger_s`` or ``noise_floor``.) ``noise_floor``
    (absolute, per channel or scalar) overrides the estimate. No channel can arrive before the
    reference does (the hit).

    Args:
        records: (n_times, n_channels) records, e.g. displacement or acceleration, one unit.
        fs: sample rate [Hz].
        reference: index of the hit channel.
        front_fraction: fraction of the reference's running peak (0 < f < 1).
        pretrigger_s: pre-trigger length [s].
        noise_floor: absolute minimum thresholds [unit].
        noise_factor: multiple of the noise RMS below which nothing counts.
        t0: time of the first sample [s].

    Returns:
        :class:`Arrivals`.

    Example:
        >>> t = np.arange(2000) / 10000.0
        >>> late = np.maximum(t - 0.01, 0.0)
        >>> x = np.stack([np.sin(2 * np.pi * 50 * t), np.sin(2 * np.pi * 50 * late)], axis=1)
        >>> a = arrival_times(x, 10000.0)
        >>> round(float(a.delay_s[1]) * 1e3, 2)  # 10 ms + the time to reach 5 % of the peak
        10.15
    """
    x = _as_series(records, "records")
    if x.ndim == 1:
        x = x[:, np.newaxis]
    fs = positive(fs, "fs")
    n, n_ch = x.shape
    if not -n_ch <= reference < n_ch:
        raise InvalidParameterError(f"reference {reference} out of range: {n_ch} channels")
    reference = reference % n_ch
    ff = float(front_fraction)
    if not 0.0 < ff < 1.0:
        raise InvalidParameterError(f"front_fraction must be in (0, 1), got {front_fraction!r}")
    nf = positive(noise_factor, "noise_factor")

    ref_abs = np.abs(x[:, reference])
    if ref_abs.max() == 0.0:
        raise InvalidParameterError("the reference channel is all zeros: no hit to time")
    if pretrigger_s is not None:
        if not math.isfinite(float(pretrigger_s)) or float(pretrigger_s) < 0.0:
            raise InvalidParameterError(f"pretrigger_s must be >= 0, got {pretrigger_s!r}")
        n_pre = min(round(float(pretrigger_s) * fs), n - 1)
    else:
        # the hit: where the reference first departs from its first value by 10 % of its range
        dev = np.abs(x[:, reference] - x[0, reference])
        k10 = int(np.argmax(dev >= 0.1 * dev.max())) if dev.max() > 0.0 else 0
        n_pre = int(0.8 * k10)
        if n_pre >= 8:
            cand = x[:n_pre, reference]
            quiet = float(np.std(cand)) <= PRETRIGGER_QUIET * float(
                np.max(np.abs(x[:, reference] - cand.mean()))
            )
            n_pre = n_pre if quiet else 0
        else:
            n_pre = 0
    if n_pre > 0:
        pre = x[:n_pre]
        x = x - pre.mean(axis=0)
        noise_rms = np.sqrt(np.mean((x[:n_pre]) ** 2, axis=0))
    else:
        noise_rms = np.zeros(n_ch)
    floors = nf * noise_rms
    if noise_floor is not None:
        try:
            given = np.broadcast_to(np.asarray(noise_floor, dtype=np.float64), (n_ch,))
        except ValueError as exc:
            raise InvalidParameterError(f"noise_floor must be a scalar or have {n_ch} values: {exc}") from exc
        if np.any(~np.isfinite(given)) or np.any(given < 0.0):
            raise InvalidParameterError("noise_floor must be finite and >= 0")
        floors = given.astype(np.float64).copy()

    mag = np.abs(x)
    run_peak = np.maximum.accumulate(mag[:, reference])
    times = np.full(n_ch, np.nan)

    def first_crossing(s: int, start: int) -> float:
        thr = np.maximum(ff * run_peak, floors[s])
        hit = (mag[:, s] >= thr) & (thr > 0.0)
        hit[:start] = False
        if not np.any(hit):
            return math.nan
        k = int(np.argmax(hit))
        if k == 0:
            return float(t0)
        lo, hi = mag[k - 1, s], mag[k, s]
        frac = (thr[k] - lo) / (hi - lo) if hi > lo else 1.0
        frac = min(max(frac, 0.0), 1.0)
        return float(t0 + (k - 1 + frac) / fs)

    times[reference] = first_crossing(reference, 0)
    if math.isnan(times[reference]):
        raise InvalidParameterError("the reference channel never rises above its noise floor")
    k_hit = max(0, math.floor((times[reference] - t0) * fs))
    for s in range(n_ch):
        if s != reference:
            times[s] = first_crossing(s, k_hit)
    return Arrivals(
        time_s=times,
        delay_s=times - times[reference],
        noise_rms=noise_rms,
        noise_floor=floors,
        reference=reference,
        front_fraction=ff,
        pretrigger_samples=n_pre,
    )
