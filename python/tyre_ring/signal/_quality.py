"""Is a hammer record good to analyse? Clipped or double hits, and the records' noise level."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.ndimage
from numpy.typing import ArrayLike

from tyre_ring.errors import InvalidParameterError

from .._checks import positive
from .._typing import FloatArray
from ._spectral import frf, spectrum
from ._validate import _as_1d, _as_series

__all__ = ["HitQuality", "frf_noise_floor", "hit_quality", "record_noise_rms", "spectrum_noise_floor"]

#: A channel is clipped when at least this many consecutive samples sit at its extreme value.
CLIP_SAMPLES = 3
#: ... within this relative tolerance of it (an ADC's rail is one code; a smooth peak has one sample
#: there, or two at most when it falls between them).
CLIP_TOLERANCE = 1e-4
#: A second pulse of the force's sign reaching this fraction of the peak after the first has ended is
#: a double hit (the hammer bounced).
DOUBLE_HIT_FRACTION = 0.2


@dataclass(frozen=True)
class HitQuality:
    """Verdict on a hammer hit (see :func:`hit_quality`).

    Attributes:
        clipped: the force record is clipped (flat at its extreme).
        double_hit: the hammer struck twice.
        peak: the force's extreme [unit of the force], signed.
        duration_s: the duration of the half-sine with the same width at half height (1.5 × that
            width) [s].
        clipped_channels: indices of the response channels that are clipped.
        second_hit_s: time of the second hit after the first [s] (NaN without one).
        message: a sentence for a person.

    Example:
        >>> t = np.arange(2000) / 10000.0
        >>> half_sine = np.where((t >= 0.01) & (t <= 0.0106), np.sin(np.pi * (t - 0.01) / 6e-4), 0.0)
        >>> q = hit_quality(100.0 * half_sine, 10000.0)   # a clean 0.6 ms hit of 100 N
        >>> q.ok, q.peak, round(q.duration_s * 1e3, 2), q.message
        (True, 100.0, 0.6, 'a clean hit: peak 100, duration 0.6 ms')
    """

    clipped: bool
    double_hit: bool
    peak: float
    duration_s: float
    clipped_channels: tuple[int, ...]
    second_hit_s: float
    message: str

    @property
    def ok(self) -> bool:
        """True when nothing is wrong with the hit or the responses."""
        return not (self.clipped or self.double_hit or self.clipped_channels)


def _clipped(x: FloatArray) -> bool:
    """At least CLIP_SAMPLES consecutive samples at the channel's positive or negative extreme."""
    for extreme in (float(x.max()), float(x.min())):
        if extreme == 0.0:
            continue
        at = np.abs(x - extreme) <= CLIP_TOLERANCE * abs(extreme)
        if not np.any(at):
            continue
        run = np.diff(np.flatnonzero(np.diff(np.concatenate([[0], at.astype(np.int8), [0]]))))[::2]
        if run.size and int(run.max()) >= CLIP_SAMPLES:
            return True
    return False


def hit_quality(force: ArrayLike, fs: float, *, responses: ArrayLike | None = None) -> HitQuality:
    """Check a hammer hit: clipped force (or response channels), a double hit, its peak and duration.

    A record is clipped when :data:`CLIP_SAMPLES` (3) or more consecutive samples sit at its extreme
    within :data:`CLIP_TOLERANCE` (the converter's rail), which a smooth peak never does. A double hit
    is a second pulse of the force's sign, reaching :data:`DOUBLE_HIT_FRACTION` (20 %) of the peak,
    after the force of the first has fallen below 5 % of it and stayed there for at least the first's
    duration (the ringing of an anti-alias filter alternates in sign and dies within a few samples).

    Args:
        force: (n_times,) force record [N].
        fs: sample rate [Hz].
        responses: optional (n_times, n_channels) response records to check for clipping.

    Returns:
        :class:`HitQuality`.

    Example:
        >>> fs = 10000.0
        >>> t = np.arange(2000) / fs
        >>> pulse = lambda t0: np.where((t >= t0) & (t <= t0 + 6e-4), np.sin(np.pi * (t - t0) / 6e-4), 0.0)
        >>> q = hit_quality(100.0 * pulse(0.01) + 40.0 * pulse(0.02), fs)
        >>> q.double_hit, q.clipped, round(q.second_hit_s * 1e3, 1)
        (True, False, 10.0)
        >>> hit_quality(np.minimum(100.0 * pulse(0.01), 80.0), fs).clipped
        True
    """
    f = _as_1d(force, "force", min_len=4)
    fs = positive(fs, "fs")
    if np.ptp(f) == 0.0:
        raise InvalidParameterError("the force record is constant: no hit in it")
    # the baseline: the median of the record (a hammer record is mostly at rest)
    f = f - float(np.median(f))
    k = int(np.argmax(np.abs(f)))
    peak = float(f[k])
    g = f * math.copysign(1.0, peak)  # the hit positive
    top = abs(peak)
    lo = k
    while lo > 0 and g[lo - 1] >= 0.5 * top:
        lo -= 1
    hi = k
    while hi < g.size - 1 and g[hi + 1] >= 0.5 * top:
        hi += 1
    # the width at half height, interpolated at both ends
    left = lo - (g[lo] - 0.5 * top) / (g[lo] - g[lo - 1]) if lo > 0 and g[lo] > g[lo - 1] else float(lo)
    right = (
        hi + (g[hi] - 0.5 * top) / (g[hi] - g[hi + 1]) if hi < g.size - 1 and g[hi] > g[hi + 1] else float(hi)
    )
    duration = 1.5 * max(right - left, 1.0) / fs
    clipped = _clipped(f)

    # the first pulse ends where the force falls below 5 % and stays there for its duration
    quiet = np.abs(g) < 0.05 * top
    span = max(2, math.ceil(duration * fs))
    end = hi
    held = scipy.ndimage.minimum_filter1d(quiet.astype(np.int8), size=span, origin=-(span // 2))
    after = np.flatnonzero(held[hi:] == 1)
    second = math.nan
    if after.size:
        end = hi + int(after[0])
        later = np.flatnonzero(g[end:] >= DOUBLE_HIT_FRACTION * top)
        if later.size:
            j = end + int(later[0])
            j = j + int(np.argmax(g[j : j + span + 1]))
            second = (j - k) / fs
    double = math.isfinite(second)

    channels: tuple[int, ...] = ()
    if responses is not None:
        x = _as_series(responses, "responses", min_len=4)
        x = x[:, np.newaxis] if x.ndim == 1 else x
        channels = tuple(c for c in range(x.shape[1]) if np.ptp(x[:, c]) > 0.0 and _clipped(x[:, c]))
    problems = []
    if clipped:
        problems.append("the force is clipped (flat at its extreme): its spectrum and the FRFs are wrong")
    if double:
        problems.append(f"a double hit: a second pulse {second * 1e3:.2f} ms after the first")
    if channels:
        problems.append(f"response channel(s) {', '.join(map(str, channels))} clipped")
    message = (
        "; ".join(problems) + ": repeat the hit"
        if problems
        else f"a clean hit: peak {peak:.4g}, duration {duration * 1e3:.3g} ms"
    )
    return HitQuality(clipped, double, peak, float(duration), channels, second, message)


def record_noise_rms(records: ArrayLike, fs: float, *, pretrigger_s: float | None = None) -> FloatArray:
    """Noise RMS of each channel [unit of the records]: from the pre-trigger part (``pretrigger_s``, at
    least 32 samples), else from the band above 0.46 fs of the record's second half, where an
    analyser's anti-alias filter (at fs/2.56) has removed the signal and only the converter's white
    noise is left (its median power per bin, robust to a few lines; the second half leaves out the
    hit, whose unfiltered impulse would fill the band).

    Example:
        >>> rng = np.random.default_rng(0)
        >>> x = rng.normal(0.0, 0.5, size=(8192, 2))
        >>> [round(float(v), 1) for v in record_noise_rms(x, 1000.0)]
        [0.5, 0.5]
    """
    x = _as_series(records, "records", min_len=64)
    x = x[:, np.newaxis] if x.ndim == 1 else x
    fs = positive(fs, "fs")
    if pretrigger_s is not None:
        n_pre = round(float(pretrigger_s) * fs)
        if n_pre >= 32:
            pre = x[:n_pre]
            return np.asarray(np.std(pre, axis=0), dtype=np.float64)
    x = x[x.shape[0] // 2 :]
    n = x.shape[0]
    spec = np.fft.rfft(x - x.mean(axis=0), axis=0)
    freq = np.fft.rfftfreq(n, 1.0 / fs)
    high = (freq > 0.46 * fs) & (freq < 0.5 * fs)
    if np.count_nonzero(high) < 8:
        raise InvalidParameterError("the record is too short to estimate its noise above the band")
    # |X|² of white noise is exponential with mean n σ²: its median is n σ² ln 2
    power = np.median(np.abs(spec[high]) ** 2, axis=0)
    return np.asarray(np.sqrt(power / (n * math.log(2.0))), dtype=np.float64)


def frf_noise_floor(
    force: ArrayLike,
    noise_rms: ArrayLike,
    fs: float,
    n_times: int | None = None,
    *,
    smooth_bins: int = 25,
    seed: int = 0,
) -> FloatArray:
    """The floor that sensor noise of RMS ``noise_rms`` (per channel) puts under the H1 FRFs of
    :func:`frf` with this force: seeded white noise of that RMS through the same :func:`frf`, its
    power smoothed over ``smooth_bins`` bins. Returns (n_freq, n_channels), for
    :func:`mode_peaks`'s ``noise_floor``.

    Example:
        >>> fs, n = 1000.0, 1000
        >>> force = np.zeros(n); force[0] = fs   # a unit impulse, 1 N·s
        >>> floor = frf_noise_floor(force, [1e-3], fs)   # noise of 1e-3 (unit of the response) RMS
        >>> bool(np.isclose(floor.mean(), 1e-3 * np.sqrt(n) / fs, rtol=0.05))   # white: σ√n / fs per N·s
        True
    """
    fvec = _as_1d(force, "force", min_len=4)
    sigma = np.atleast_1d(np.asarray(noise_rms, dtype=np.float64))
    if sigma.ndim != 1 or not np.all(np.isfinite(sigma)) or np.any(sigma < 0.0):
        raise InvalidParameterError("noise_rms must be finite, >= 0, one value per channel")
    n = fvec.size if n_times is None else int(n_times)
    if n != fvec.size:
        raise InvalidParameterError(f"the force has {fvec.size} samples, n_times is {n}")
    rng = np.random.default_rng(seed)
    noise = rng.normal(size=(n, sigma.size)) * sigma
    h = frf(fvec, noise, positive(fs, "fs"))
    power = np.abs(h.h1.reshape(h.frequency_hz.size, -1)) ** 2
    smooth = scipy.ndimage.uniform_filter1d(power, size=max(1, int(smooth_bins)), axis=0, mode="nearest")
    return np.asarray(np.sqrt(smooth), dtype=np.float64)


def spectrum_noise_floor(
    noise_rms: ArrayLike, fs: float, n_times: int, *, smooth_bins: int = 25, seed: int = 0
) -> FloatArray:
    """The floor that sensor noise of RMS ``noise_rms`` (per channel) puts under the transient amplitude
    spectra of :func:`spectrum` of records of ``n_times`` samples: seeded white noise of that RMS
    through the same :func:`spectrum`, its power smoothed over ``smooth_bins`` bins. Returns
    (n_freq, n_channels).

    Example:
        >>> floor = spectrum_noise_floor([1.0, 2.0], 4096.0, 4096)
        >>> floor.shape, bool(np.allclose(floor.mean(axis=0), [2 / 64, 4 / 64], rtol=0.05))   # 2σ/√n
        ((4097, 2), True)
    """
    sigma = np.atleast_1d(np.asarray(noise_rms, dtype=np.float64))
    if sigma.ndim != 1 or not np.all(np.isfinite(sigma)) or np.any(sigma < 0.0):
        raise InvalidParameterError("noise_rms must be finite, >= 0, one value per channel")
    noise = np.random.default_rng(seed).normal(size=(int(n_times), sigma.size)) * sigma
    amp = spectrum(noise, positive(fs, "fs"), method="transient").amplitude.reshape(-1, sigma.size)
    smooth = scipy.ndimage.uniform_filter1d(amp**2, size=max(1, int(smooth_bins)), axis=0, mode="nearest")
    return np.asarray(np.sqrt(smooth), dtype=np.float64)
