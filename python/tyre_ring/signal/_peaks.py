"""Peaks of a spectrum or FRF magnitude, with sub-bin frequency and half-power damping."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import scipy.ndimage
import scipy.signal
import scipy.stats
from numpy.typing import ArrayLike, NDArray

from tyre_ring.errors import InvalidParameterError

from .._checks import positive
from .._typing import FloatArray
from ._validate import _as_1d


@dataclass(frozen=True, eq=False)
class Peaks:
    """Peaks of a spectrum or FRF magnitude, sorted by frequency.

    Attributes:
        frequency_hz: (n_peaks,) sub-bin (parabolic on the dB curve) peak frequencies [Hz].
        amplitude: (n_peaks,) interpolated peak heights, in the unit of the values.
        damping_ratio: (n_peaks,) half-power damping ratio ζ = (f₂ − f₁) / (2 f) [-], NaN where it
            is not measurable (the curve does not fall to the half-power level before the next peak
            or the band edge, or the half-power band is narrower than two resolution cells).
        index: (n_peaks,) bin index of each peak.
        prominence_db: (n_peaks,) prominence of each peak [dB].

    Example:
        >>> f = np.linspace(0.0, 200.0, 2001)   # Hz, 0.1 Hz bins
        >>> r = lambda f0, z: np.abs(1 / (f0**2 - f**2 + 2j * z * f0 * f))   # a resonance at f0, ζ = z
        >>> p = peaks(f, r(80.0, 0.02) + r(150.0, 0.01))
        >>> len(p), p.frequency_hz.round(1).tolist(), p.damping_ratio.round(3).tolist()
        (2, [80.0, 150.0], [0.02, 0.01])
    """

    frequency_hz: FloatArray
    amplitude: FloatArray
    damping_ratio: FloatArray
    index: NDArray[np.int64]
    prominence_db: FloatArray

    def __len__(self) -> int:
        return int(self.frequency_hz.size)


def _half_power_crossing(v: FloatArray, f: FloatArray, k: int, level: float, step: int) -> float:
    """Frequency where ``v`` first falls to ``level`` going from bin k in direction ``step``;
    NaN if the curve rises again (another peak) or the band ends first."""
    j = k
    while True:
        nxt = j + step
        if nxt < 0 or nxt >= v.size:
            return math.nan
        if v[nxt] <= level:
            # linear interpolation between j (above) and nxt (at or below)
            frac = (v[j] - level) / (v[j] - v[nxt]) if v[j] != v[nxt] else 0.0
            return float(f[j] + frac * (f[nxt] - f[j]))
        if v[nxt] > v[j]:
            return math.nan
        j = nxt


def peaks(
    frequency_hz: ArrayLike,
    values: ArrayLike,
    *,
    prominence_db: float = 10.0,
    min_height_db: float = -60.0,
    min_distance_hz: float | None = None,
    fmin_hz: float | None = None,
    fmax_hz: float | None = None,
    max_peaks: int | None = None,
    quantity: Literal["amplitude", "power"] = "amplitude",
    resolution_hz: float | None = None,
    added_decay_rate: float = 0.0,
) -> Peaks:
    """Pick the peaks of a spectrum (or FRF magnitude), with sub-bin frequency and half-power
    damping.

    Peaks are found by ``scipy.signal.find_peaks`` on the level in dB (20 log10 for amplitudes,
    10 log10 for power-like values such as a PSD: pass ``quantity="power"``), so the default
    prominence (10 dB: the peak stands a factor ~3 in amplitude above the valleys that separate it
    from higher ground) is independent of the scale. Peaks more than 60 dB below the highest are
    ignored. The frequency and height are refined by a parabola through the three top bins of the dB
    curve. The damping ratio comes from the half-power points (amplitude / √2, power / 2), linearly
    interpolated: ζ = (f₂ − f₁) / (2 f_peak) − added_decay_rate / (2π f_peak).

    Args:
        frequency_hz: (n,) increasing, uniformly spaced frequencies [Hz].
        values: (n,) real or complex values (the magnitude is used), e.g.
            :attr:`Spectrum.amplitude`.
        prominence_db: minimum prominence [dB].
        min_height_db: ignore peaks lower than this relative to the highest value [dB].
        min_distance_hz: minimum spacing of peaks [Hz] (default: none).
        fmin_hz, fmax_hz: search band [Hz].
        max_peaks: keep only the most prominent ones.
        quantity: ``"amplitude"`` or ``"power"`` (sets dB and half-power conventions).
        resolution_hz: physical resolution [Hz] (default: the bin spacing); half-power bands
            narrower than twice this give NaN damping.
        added_decay_rate: decay rate added by an exponential window [1/s], removed from ζ.

    Returns:
        :class:`Peaks`.

    Example:
        >>> f = np.linspace(0.0, 200.0, 2001)
        >>> h = np.abs(1.0 / (100.0**2 - f**2 + 2j * 0.02 * 100.0 * f))
        >>> p = peaks(f, h)
        >>> round(float(p.frequency_hz[0]), 1), round(float(p.damping_ratio[0]), 3)
        (100.0, 0.02)
    """
    f = _as_1d(frequency_hz, "frequency_hz", min_len=3)
    v = np.abs(_as_1d(values, "values", complex_ok=True, min_len=3)).astype(np.float64)
    if v.size != f.size:
        raise InvalidParameterError(f"frequency_hz has {f.size} values but values has {v.size}")
    df = np.diff(f)
    if np.any(df <= 0.0):
        raise InvalidParameterError("frequency_hz must be strictly increasing")
    spacing = float(np.mean(df))
    if np.max(np.abs(df - spacing)) > 1e-6 * max(spacing, abs(float(f[-1]))):
        raise InvalidParameterError("frequency_hz must be uniformly spaced")
    if quantity not in ("amplitude", "power"):
        raise InvalidParameterError(f"quantity must be 'amplitude' or 'power', got {quantity!r}")
    scale = 20.0 if quantity == "amplitude" else 10.0
    half_level = 1.0 / math.sqrt(2.0) if quantity == "amplitude" else 0.5
    resolution = spacing if resolution_hz is None else positive(resolution_hz, "resolution_hz")

    empty = Peaks(
        frequency_hz=np.zeros(0),
        amplitude=np.zeros(0),
        damping_ratio=np.zeros(0),
        index=np.zeros(0, dtype=np.int64),
        prominence_db=np.zeros(0),
    )
    vmax = float(v.max())
    if vmax <= 0.0:
        return empty
    nonzero = v[v > 0.0]
    floor = float(nonzero.min()) * 1e-3
    level = scale * np.log10(np.maximum(v, floor))
    kwargs: dict[str, Any] = {
        "prominence": float(prominence_db),
        "height": scale * math.log10(vmax) + float(min_height_db),
    }
    if min_distance_hz is not None:
        kwargs["distance"] = max(1, round(positive(min_distance_hz, "min_distance_hz") / spacing))
    # A zero-padded spectrum (bins finer than the resolution) resolves the window's sidelobes, e.g.
    # the leakage of a hammer record that has not rung out, and the ripple of noise as narrow peaks
    # one resolution cell apart with deep nulls between them: structure finer than the resolution.
    # Peaks are found on the upper envelope over ±1/2 cell (which fills those nulls), then placed on
    # the highest bin of the curve itself under each envelope peak.
    cell = math.floor(resolution / spacing + 1e-9)
    half = cell // 2
    search = scipy.ndimage.maximum_filter1d(level, size=2 * half + 1, mode="nearest") if half else level
    idx, props = scipy.signal.find_peaks(search, **kwargs)
    prom = np.asarray(props["prominences"], dtype=np.float64)
    if half and idx.size:
        starts = np.maximum(idx - half, 0)
        idx = np.array(
            [a + int(np.argmax(level[a : k + half + 1])) for a, k in zip(starts, idx, strict=True)]
        )
        idx = np.clip(idx, 1, v.size - 2)
        idx, first = np.unique(idx, return_index=True)
        prom = prom[first]
    keep = np.ones(idx.size, dtype=bool)
    if fmin_hz is not None:
        keep &= f[idx] >= float(fmin_hz)
    if fmax_hz is not None:
        keep &= f[idx] <= float(fmax_hz)
    idx, prom = idx[keep], prom[keep]
    if max_peaks is not None and idx.size > max_peaks:
        best = np.sort(np.argsort(prom)[::-1][: int(max_peaks)])
        idx, prom = idx[best], prom[best]

    freqs = np.empty(idx.size)
    amps = np.empty(idx.size)
    zetas = np.empty(idx.size)
    for i, k in enumerate(idx):
        a, b, c = level[k - 1], level[k], level[k + 1]
        den = a - 2.0 * b + c
        delta = 0.5 * (a - c) / den if den < 0.0 else 0.0
        delta = float(np.clip(delta, -0.5, 0.5))
        freqs[i] = f[k] + delta * spacing
        peak_level = b - 0.25 * (a - c) * delta
        amps[i] = 10.0 ** (peak_level / scale)
        target = amps[i] * half_level
        f1 = _half_power_crossing(v, f, int(k), target, -1)
        f2 = _half_power_crossing(v, f, int(k), target, +1)
        bw = f2 - f1
        if not math.isfinite(bw) or bw < 2.0 * resolution or freqs[i] <= 0.0:
            zetas[i] = math.nan
        else:
            zetas[i] = bw / (2.0 * freqs[i]) - float(added_decay_rate) / (2.0 * math.pi * freqs[i])
    return Peaks(
        frequency_hz=freqs,
        amplitude=amps,
        damping_ratio=zetas,
        index=idx.astype(np.int64),
        prominence_db=prom,
    )


def seen_in_channels(
    found: Sequence[Peaks],
    listed_hz: ArrayLike,
    same_hz: float,
    min_channels: int,
    usable: Sequence[NDArray[np.bool_]] | None = None,
) -> list[tuple[int, int]]:
    """Modes that the channels' own peaks show and a pooled indicator missed: two modes closer than
    the pooled curve's peaks resolve (the weaker one's peak is a shoulder of the stronger one's), of
    which the weaker dominates the channels near a node of the stronger.

    The peaks of every channel (``found``) farther than ``same_hz`` from each ``listed_hz`` are
    grouped, by frequency, into runs no wider than ``same_hz``; a run holding peaks of at least
    ``min_channels`` channels is a mode (one channel's peak alone may be its noise). Each comes as
    ``(channel, peak index)`` of the run's most prominent peak, by frequency. ``usable`` (one mask
    per channel) leaves out the peaks where it is false (those too close to a channel's noise).

    Example:
        >>> f = np.linspace(0.0, 150.0, 1501)
        >>> r = lambda f0: 1 / (f0**2 - f**2 + 2j * 0.02 * f0 * f)
        >>> # order 0 and order 1, 5 Hz apart; the order 1 has a node at the middle two sensors
        >>> h = [np.abs(r(76.8) + w * r(81.9)) for w in (3.0, 0.0, 0.0, -3.0)]
        >>> found = [peaks(f, c, prominence_db=3.0) for c in h]
        >>> [p.frequency_hz.round(1).tolist() for p in found]
        [[82.0], [76.8], [76.8], [81.7]]
        >>> missed = seen_in_channels(found, [81.9], 3.0, 2)   # the pooled curve lists 81.9 Hz only
        >>> [(c, round(float(found[c].frequency_hz[i]), 1)) for c, i in missed]
        [(1, 76.8)]
    """
    listed = np.atleast_1d(np.asarray(listed_hz, dtype=np.float64))
    entries = sorted(
        (float(p.frequency_hz[i]), c, i)
        for c, p in enumerate(found)
        for i in range(len(p))
        if (usable is None or usable[c][i])
        and (listed.size == 0 or float(np.min(np.abs(listed - p.frequency_hz[i]))) > same_hz)
    )
    out: list[tuple[int, int]] = []
    start = 0
    while start < len(entries):
        end = start
        while end + 1 < len(entries) and entries[end + 1][0] - entries[start][0] <= same_hz:
            end += 1
        run = entries[start : end + 1]
        if len({c for _, c, _ in run}) >= min_channels:
            _, c, i = max(run, key=lambda e: float(found[e[1]].prominence_db[e[2]]))
            out.append((c, i))
        start = end + 1
    return out


@dataclass(frozen=True, eq=False)
class ModePeaks:
    """Peaks of a mode indicator that stand clear of the noise (see :func:`mode_peaks`).

    Attributes:
        frequency_hz: (n_modes,) peak frequencies [Hz], increasing.
        confidence: (n_modes,) in (0, 1]: min(1 − floor/peak, 1 − valley/peak) on the indicator's
            amplitude (times the mean coherence at the peak when given): the share of the peak that is
            neither noise nor the ground it stands on. 0.5 is a peak 6 dB clear of both, 0.9 20 dB.
        damping_ratio: (n_modes,) half-power damping ratio of the indicator's peak, NaN where not
            measurable (see :func:`peaks`).
        amplitude: (n_modes,) the indicator at the peaks.
        prominence_db: (n_modes,) prominence over the neighbouring valleys [dB].
        snr_db: (n_modes,) height over the noise floor [dB].
        frequency_axis_hz: (n,) the frequencies of ``indicator`` and ``floor`` [Hz].
        indicator: (n,) the mode indicator: the root sum of squares of |H| over the channels (for one
            reference the first singular value of the FRF matrix, i.e. the CMIF), or that singular
            value for several references.
        floor: (n,) the indicator's noise floor (given, from the coherence, or estimated).

    Example:
        >>> f = np.linspace(0.0, 500.0, 5001)
        >>> h = 1.0 / (100.0**2 - f**2 + 2j * 0.02 * 100.0 * f)   # one mode, 100 Hz, ζ = 2 %
        >>> rng = np.random.default_rng(0)
        >>> mp = mode_peaks(f, h + 1e-6 * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)))
        >>> len(mp), round(float(mp.frequency_hz[0])), round(float(mp.damping_ratio[0]), 3)
        (1, 100, 0.02)
        >>> mp.indicator.shape == mp.floor.shape == f.shape, bool(mp.snr_db[0] > 30)   # dB over the noise
        (True, True)
    """

    frequency_hz: FloatArray
    confidence: FloatArray
    damping_ratio: FloatArray
    amplitude: FloatArray
    prominence_db: FloatArray
    snr_db: FloatArray
    frequency_axis_hz: FloatArray
    indicator: FloatArray
    floor: FloatArray

    def __len__(self) -> int:
        return int(self.frequency_hz.size)


def _indicator(values: NDArray[Any]) -> FloatArray:
    """Root sum of squares over channels for (n, n_ch); first singular value over (n, n_out, n_ref)."""
    if values.ndim == 1:
        return np.asarray(np.abs(values), dtype=np.float64)
    if values.ndim == 2:
        return np.asarray(np.sqrt(np.sum(np.abs(values) ** 2, axis=1)), dtype=np.float64)
    return np.asarray(np.linalg.svd(values, compute_uv=False)[:, 0], dtype=np.float64)


def _estimated_floor(indicator: FloatArray, n_channels: int) -> float:
    """The spectrum's own floor, a crude fallback: its 2nd percentile over the band, raised to the RMS
    of noise whose indicator is chi-distributed with 2·n_channels degrees of freedom (the root sum of
    squares of complex Gaussian noise). Too high where a real line (a driving point's mass line) fills
    the band: pass the noise's floor (:func:`frf_noise_floor`) for a reliable one."""
    low = float(np.percentile(indicator[indicator > 0.0], 2.0)) if np.any(indicator > 0.0) else 0.0
    dof = 2 * max(n_channels, 1)
    # ratio of the RMS to the 2nd percentile of a chi variable with dof degrees of freedom
    ratio = math.sqrt(dof) / math.sqrt(float(scipy.stats.chi2.ppf(0.02, dof)))
    return low * ratio


def mode_peaks(
    frequency_hz: ArrayLike,
    frfs: ArrayLike,
    *,
    coherence: ArrayLike | None = None,
    noise_floor: float | ArrayLike | None = None,
    margin_db: float = 6.0,
    min_prominence_db: float = 3.0,
    min_channels: int = 2,
    channel_margin_db: float = 8.0,
    resolution_hz: float | None = None,
    fmin_hz: float | None = None,
    fmax_hz: float | None = None,
) -> ModePeaks:
    """The modes of a set of FRFs (or response spectra): peaks of a mode indicator consolidated over the
    channels that stand clear of the noise floor, each with a confidence.

    The indicator is the root sum of squares of |H| over the channels (for a single reference the
    CMIF: the first singular value of the FRF column); for a (n, n_out, n_ref) FRF matrix it is the
    first singular value. Its noise floor is ``noise_floor`` if given (the indicator of the noise, e.g.
    of the records' noise by :func:`frf_noise_floor`; scalar, (n,), or (n, n_channels) per channel),
    else from the ``coherence`` (per channel
    |H|·√((1 − γ²)/γ²), root sum of squares), else the spectrum's own floor (its 5th percentile,
    corrected to the mean of chi-distributed noise). A peak of :func:`peaks` (on the indicator) is a
    mode when it stands ``margin_db`` over the floor (the root sum of squares of noise over 4 channels
    reaches 6 dB over its RMS at about one bin in 10⁴) and its prominence exceeds both
    ``min_prominence_db`` and, where the ground g it stands on lies well above the floor n (g ≥ 2n),
    twice the ripple noise makes on it (2 · 8.7 · n/g dB): the ripple of noise on the driving point's
    mass line above the modes is not a mode. With several channels, a mode closer to a stronger one
    than the indicator's peaks resolve (a shoulder of it) is listed from the channels' own peaks
    (:func:`seen_in_channels`): peaks of ``min_channels`` channels, each passing those tests on its
    channel's floor (``channel_margin_db``), farther than 1.5 resolution cells from every listed
    mode (orders 0 and 1 of a tyre hit at element 0, 5 Hz apart: the sensors at order 1's nodes see
    order 0 alone); its confidence, damping and prominence are its most prominent channel peak's.

    Args:
        frequency_hz: (n,) uniformly spaced frequencies [Hz].
        frfs: (n,), (n, n_channels) or (n, n_out, n_ref) FRFs or spectra (complex or magnitudes).
        coherence: (n,) or (n, n_channels) coherence (from averaged hits), optional.
        noise_floor: the noise floor [unit of frfs]: scalar or (n,) for the indicator, or
            (n, n_channels) per channel.
        margin_db: minimum height of the indicator over its floor [dB].
        min_prominence_db: minimum prominence [dB].
        min_channels: with several channels, a mode must stand ``channel_margin_db`` over the floor
            in at least this many of them (one channel's noise reaches 8 dB over its RMS at ~0.2 %
            of the bins; a mode near a node of one sensor still shows in the others).
        channel_margin_db: the per-channel height for ``min_channels`` [dB].
        resolution_hz: physical resolution [Hz] (zero-padded spectra: the FFT's 1/T).
        fmin_hz, fmax_hz: search band [Hz].

    Returns:
        :class:`ModePeaks`.

    Example:
        >>> f = np.linspace(0.0, 500.0, 5001)
        >>> h = sum(1.0 / (f0**2 - f**2 + 2j * 0.02 * f0 * f) for f0 in (100.0, 230.0))
        >>> rng = np.random.default_rng(0)
        >>> noisy = h + 1e-6 * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size))
        >>> mp = mode_peaks(f, noisy)
        >>> [round(v) for v in mp.frequency_hz], bool(np.all(mp.confidence > 0.8))
        ([100, 230], True)
    """
    f = _as_1d(frequency_hz, "frequency_hz", min_len=3)
    try:
        values = np.asarray(frfs)
        values = values.astype(np.complex128 if np.iscomplexobj(values) else np.float64, copy=False)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"frfs is not an array of numbers: {exc}") from exc
    if values.ndim not in (1, 2, 3) or values.shape[0] != f.size:
        raise InvalidParameterError(
            f"frfs must have shape ({f.size},), ({f.size}, n_channels) or ({f.size}, n_out, n_ref), "
            f"got {values.shape}"
        )
    if not np.all(np.isfinite(values)):
        raise InvalidParameterError("frfs contains NaN or infinite values")
    n_channels = 1 if values.ndim == 1 else int(np.prod(values.shape[1:]))
    indicator = _indicator(values)
    band = np.ones(f.size, dtype=bool)
    if fmin_hz is not None:
        band &= f >= float(fmin_hz)
    if fmax_hz is not None:
        band &= f <= float(fmax_hz)
    if not np.any(band):
        raise InvalidParameterError(f"no frequencies in the band {fmin_hz}..{fmax_hz} Hz")
    gamma: FloatArray | None = None
    channel_floor: FloatArray | None = None
    if coherence is not None:
        gamma = np.asarray(coherence, dtype=np.float64)
        if gamma.shape[0] != f.size or not np.all(np.isfinite(gamma)):
            raise InvalidParameterError(f"coherence must be finite with {f.size} rows, got {gamma.shape}")
        gamma = np.clip(gamma, 0.0, 1.0)
    if noise_floor is not None:
        try:
            given = np.asarray(noise_floor, dtype=np.float64)
            if given.ndim == 2 and values.ndim == 2 and given.shape == values.shape:
                channel_floor = given
                given = np.sqrt(np.sum(given**2, axis=1))
            floor = np.broadcast_to(given, f.shape).copy()
        except ValueError as exc:
            raise InvalidParameterError(
                f"noise_floor must be a scalar or have {f.size} values: {exc}"
            ) from exc
        if np.any(~np.isfinite(floor)) or np.any(floor < 0.0):
            raise InvalidParameterError("noise_floor must be finite and >= 0")
    elif gamma is not None and values.ndim <= 2:
        g2 = gamma if gamma.ndim == values.ndim else gamma.reshape(f.size, -1)
        mag = np.abs(values).reshape(f.size, -1)
        ratio = np.sqrt(np.maximum(1.0 - g2, 0.0) / np.maximum(g2, 1e-12))
        channel_floor = mag * ratio
        floor = np.sqrt(np.sum(channel_floor**2, axis=1))
    else:
        floor = np.full(f.size, _estimated_floor(indicator[band], n_channels))

    found = peaks(
        f,
        indicator,
        prominence_db=min_prominence_db,
        min_height_db=-300.0,
        fmin_hz=fmin_hz,
        fmax_hz=fmax_hz,
        resolution_hz=resolution_hz,
    )
    tiny = np.finfo(np.float64).tiny
    # the ground a peak stands on (its amplitude less its prominence): where that is a real line well
    # above the noise (the driving point's mass line above the modes), noise of RMS n ripples it by
    # about ±8.7·n/g dB, and a peak must stand twice that above it
    snr_db, ripple_db = _over_floor(found.amplitude, found.prominence_db, floor[found.index])
    keep = (snr_db >= margin_db) & (found.prominence_db >= np.maximum(min_prominence_db, ripple_db))
    several = values.ndim == 2 and values.shape[1] >= 2 and min_channels > 1
    if several:
        # a mode shows in several channels; one channel's line (the driving point's mass line) with
        # its noise ripple does not
        per = channel_floor if channel_floor is not None else np.outer(floor, np.ones(values.shape[1]))
        if channel_floor is None:
            per = per / math.sqrt(values.shape[1])
        mag = np.abs(values[found.index])
        with np.errstate(divide="ignore"):
            channel_snr = 20.0 * np.log10(np.maximum(mag, tiny) / np.maximum(per[found.index], tiny))
        clear = np.sum(channel_snr >= channel_margin_db, axis=1)
        keep &= clear >= min(int(min_channels), values.shape[1])
    confidence = _confidence(snr_db, found.prominence_db)
    mean_coherence = None if gamma is None else gamma.reshape(f.size, -1).mean(axis=1)
    if mean_coherence is not None:
        confidence = confidence * mean_coherence[found.index]
    columns = [
        found.frequency_hz[keep],
        confidence[keep],
        found.damping_ratio[keep],
        found.amplitude[keep],
        found.prominence_db[keep],
        snr_db[keep],
    ]
    if several:
        # two modes closer than the indicator's peaks resolve: the weaker one shows as a peak of the
        # channels near a node of the stronger one (orders 0 and 1 of a ring hit at element 0 are
        # 5 Hz apart; the quarter points see order 0 alone)
        clear, usable = [], []
        for c in range(values.shape[1]):
            p = peaks(
                f,
                np.abs(values[:, c]),
                prominence_db=min_prominence_db,
                min_height_db=-300.0,
                fmin_hz=fmin_hz,
                fmax_hz=fmax_hz,
                resolution_hz=resolution_hz,
            )
            c_snr, c_ripple = _over_floor(p.amplitude, p.prominence_db, per[p.index, c])
            clear.append(p)
            usable.append(
                (c_snr >= channel_margin_db) & (p.prominence_db >= np.maximum(min_prominence_db, c_ripple))
            )
        width = 1.5 * (float(np.mean(np.diff(f))) if resolution_hz is None else float(resolution_hz))
        least = min(int(min_channels), values.shape[1])
        for c, i in seen_in_channels(clear, columns[0], width, least, usable):
            p = clear[c]
            k = int(p.index[i])
            level = 20.0 * math.log10(max(float(indicator[k]), tiny) / max(float(floor[k]), tiny))
            if level < margin_db:
                continue
            c_snr, _ = _over_floor(p.amplitude[i : i + 1], p.prominence_db[i : i + 1], per[k : k + 1, c])
            conf = float(_confidence(c_snr, p.prominence_db[i : i + 1])[0])
            if mean_coherence is not None:
                conf *= float(mean_coherence[k])
            row = (p.frequency_hz[i], conf, p.damping_ratio[i], indicator[k], p.prominence_db[i], level)
            columns = [np.append(col, value) for col, value in zip(columns, row, strict=True)]
        order = np.argsort(columns[0], kind="stable")
        columns = [np.asarray(col, dtype=np.float64)[order] for col in columns]
    frequency, confidence, damping, amplitude, prominence, snr = columns
    return ModePeaks(
        frequency_hz=frequency,
        confidence=confidence,
        damping_ratio=damping,
        amplitude=amplitude,
        prominence_db=prominence,
        snr_db=snr,
        frequency_axis_hz=f,
        indicator=indicator,
        floor=floor,
    )


def _confidence(snr_db: FloatArray, prominence_db: FloatArray) -> FloatArray:
    """min(1 − floor/peak, 1 − valley/peak), from the dB over each."""
    return np.asarray(
        np.minimum(1.0 - 10.0 ** (-snr_db / 20.0), 1.0 - 10.0 ** (-prominence_db / 20.0)), dtype=np.float64
    )


def _over_floor(
    amplitude: FloatArray, prominence_db: FloatArray, floor: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Peaks' height over the noise floor [dB], and the prominence that noise's ripple on the ground
    they stand on reaches [dB] (2 · 8.7 · n/g where the ground g lies well above the floor n, g ≥ 2n)."""
    tiny = np.finfo(np.float64).tiny
    snr = 20.0 * np.log10(np.maximum(amplitude, tiny) / np.maximum(floor, tiny))
    ground = amplitude * 10.0 ** (-prominence_db / 20.0)
    ratio = floor / np.maximum(ground, tiny)
    return snr, np.where(ratio <= 0.5, 2.0 * 20.0 / math.log(10.0) * ratio, 0.0)
