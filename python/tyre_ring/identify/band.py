"""The fitted band: where the ring explains the data, grown peak by peak, and the peaks it does not explain.

A real tyre is not the radial ring: above some order its modes leave the ring's dispersion (the
lattice's, the belt's membrane branch, the air cavity near 200 Hz, the side walls), and a fit over the
whole measured band bends the ring's parameters to reach them. So the band is chosen:

1. It starts round the lowest :data:`INITIAL_PEAKS` measured peaks.
2. A peak is *explained* when the fitted model's FRF matches the measured one round it, over
   ±:data:`PEAK_WINDOW` of its frequency, every channel of every hit: the residual is at most
   :data:`PEAK_RESIDUAL_LIMIT` of the measured FRF there, or within the noise (its mean square at
   most :data:`PEAK_NOISE_LIMIT` times the bins' variance, from the records' noise or the export's
   coherence).
3. If a peak of the starting band is not explained, the lowest peak is left out and the band starts
   above it (an in-plane tyre's rim translation, order 1, lies off the radial ring's order 0/1 pair);
   at most :data:`MAX_LOW_DROPS` times.
4. The band then grows by one peak at a time, each fit started from the last, while every peak in it
   stays explained; the first peak that breaks it ends the band, and it and those above are listed as
   not explained.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .._typing import FloatArray
from .model import FitParams, _model
from .prepare import bin_sigma
from .solve import _Fit, _Problem

#: The band starts round this many of the lowest peaks.
INITIAL_PEAKS = 5
#: A peak's residual is taken over ± this fraction of its frequency ...
PEAK_WINDOW = 0.02
#: ... and the peak is explained when that residual is at most this fraction of the measured FRF there
PEAK_RESIDUAL_LIMIT = 0.35
#: ... or its mean square at most this many times the noise variance of the bins (a weak peak)
PEAK_NOISE_LIMIT = 4.0
#: At most this many of the lowest peaks are left out to find a starting band the ring explains.
MAX_LOW_DROPS = 2
#: A band's top lies this fraction of the way from its last peak to the next one.
TOP_BETWEEN = 0.5
#: Above the last measured peak the band ends this factor above it.
TOP_ABOVE_LAST = 1.05


def peak_residuals(problem: _Problem, p: FitParams, peak_hz: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Each peak's relative FRF residual round it and its mean square over the noise variance (NaN
    where no band holds the peak or the noise is unknown), see the module docstring."""
    num = np.zeros(peak_hz.size)
    den = np.zeros(peak_hz.size)
    chi2 = np.zeros(peak_hz.size)
    count = np.zeros(peak_hz.size)
    noise_known = True
    for hit, band in zip(problem.hits, problem.bands, strict=True):
        f = hit.frequency_hz[band]
        if f.size == 0:
            continue
        r = np.abs(hit.h1[band] - _model(p, hit, band, problem.n_elements)) ** 2
        m = np.abs(hit.h1[band]) ** 2
        sigma = bin_sigma(hit)
        noise_known = noise_known and sigma is not None
        var = sigma[band] ** 2 if sigma is not None else None
        step = 1.01 * float(f[1] - f[0]) if f.size > 1 else 0.0
        # (n_peaks, n_bins): the bins round each peak, all peaks at once over the channels' sums
        near = (
            np.abs(f[np.newaxis, :] - peak_hz[:, np.newaxis])
            <= np.maximum(PEAK_WINDOW * peak_hz, step)[:, np.newaxis]
        )
        num += _window_sums(near, r.sum(axis=1))
        den += _window_sums(near, m.sum(axis=1))
        if var is not None:
            chi2 += _window_sums(near, (r / np.maximum(var, 1e-300)).sum(axis=1))
            count += near.sum(axis=1) * r.shape[1]
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(den > 0, np.sqrt(num / den), np.nan)
        over_noise = np.where((count > 0) & noise_known, chi2 / np.maximum(count, 1.0), np.nan)
    return rel, over_noise


def _window_sums(near: npt.NDArray[np.bool_], x: FloatArray) -> FloatArray:
    """Each peak's sum of ``x`` over its own bins (``near``: peaks × bins): a selection, not a 0/1
    product, so that a bin that is not finite spoils only the peaks whose windows hold it."""
    return np.asarray(np.where(near, x[np.newaxis, :], 0.0).sum(axis=1), dtype=np.float64)


def band_top(peak_hz: FloatArray, last: int, limit: float) -> float:
    """The top of a band whose highest peak is ``peak_hz[last]``: between it and the next, or a little
    above it when it is the last; never above ``limit``."""
    if last + 1 < peak_hz.size:
        top = peak_hz[last] + TOP_BETWEEN * (peak_hz[last + 1] - peak_hz[last])
    else:
        top = TOP_ABOVE_LAST * peak_hz[last]
    return float(min(top, limit))


def band_bottom(peak_hz: FloatArray, first: int, below: float) -> float:
    """The bottom of a band whose lowest peak is ``peak_hz[first]``: ``below`` of the lowest peak, or
    midway from the left-out peak under it."""
    if first == 0:
        return float(below * peak_hz[0])
    return float(0.5 * (peak_hz[first - 1] + peak_hz[first]))


@dataclass(frozen=True)
class BandChoice:
    """The band the ring explains and what it leaves out.

    Attributes:
        first, last: indices of the lowest and highest measured peak in the band.
        bottom_hz, top_hz: the band, Hz.
        problem, fit: the fit in that band (unweighted, without the delay).
        residuals: each peak's relative residual at that fit (NaN outside the band), and its mean
            square over the noise variance.
        left_out_hz: the measured peaks outside the band (not explained, or below it).
        log: one line per band tried, for the message.
        admissible: (bottom_hz, top_hz, critical speed m/s) of every band the ring explained on the way,
            the chosen one last: the spread of their speeds is the answer's model-form uncertainty.
    """

    first: int
    last: int
    bottom_hz: float
    top_hz: float
    problem: _Problem
    fit: _Fit
    residuals: tuple[FloatArray, FloatArray]
    left_out_hz: tuple[float, ...]
    log: tuple[str, ...]
    admissible: tuple[tuple[float, float, float], ...] = ()


def explained(residuals: tuple[FloatArray, FloatArray], first: int, last: int) -> bool:
    """Every peak from ``first`` to ``last`` is explained."""
    rel, over_noise = (r[first : last + 1] for r in residuals)
    ok = (rel <= PEAK_RESIDUAL_LIMIT) | (over_noise <= PEAK_NOISE_LIMIT)
    return bool(np.all(np.isfinite(rel)) and np.all(ok))


def grow_band(
    peak_hz: FloatArray,
    limit_hz: float,
    below: float,
    fit_from_scratch: Callable[[float, float, int], tuple[_Problem, _Fit]],
    fit_from: Callable[[float, float, _Fit], tuple[_Problem, _Fit]],
    speed_of: Callable[[_Fit], float],
) -> tuple[BandChoice | None, tuple[str, ...]]:
    """The widest band the ring explains (module docstring), None when no starting band is explained,
    and one line per band tried.

    ``fit_from_scratch(bottom, top, first)`` fits a band from the starts of the peaks from ``first``;
    ``fit_from(bottom, top, fit)`` refits a band from a fit; ``speed_of(fit)`` is its critical speed.
    """
    log: list[str] = []
    n = peak_hz.size
    for first in range(min(MAX_LOW_DROPS, max(n - 2, 0)) + 1):
        last = min(first + INITIAL_PEAKS, n) - 1
        bottom = band_bottom(peak_hz, first, below)
        top = band_top(peak_hz, last, limit_hz)
        problem, fit = fit_from_scratch(bottom, top, first)
        res = peak_residuals(problem, fit.params, peak_hz)
        log.append(_line(peak_hz, first, last, res))
        if explained(res, first, last):
            break
    else:
        return None, tuple(log)
    admissible = [(bottom, top, speed_of(fit))]
    while last + 1 < n and peak_hz[last + 1] <= limit_hz:
        top_next = band_top(peak_hz, last + 1, limit_hz)
        problem_next, fit_next = fit_from(bottom, top_next, fit)
        res_next = peak_residuals(problem_next, fit_next.params, peak_hz)
        log.append(_line(peak_hz, first, last + 1, res_next))
        if not explained(res_next, first, last + 1):
            break
        last, top, problem, fit, res = last + 1, top_next, problem_next, fit_next, res_next
        admissible.append((bottom, top, speed_of(fit)))
    left = tuple(float(f) for k, f in enumerate(peak_hz) if k < first or k > last)
    choice = BandChoice(first, last, bottom, top, problem, fit, res, left, tuple(log), tuple(admissible))
    return choice, tuple(log)


def _line(peak_hz: FloatArray, first: int, last: int, residuals: tuple[FloatArray, FloatArray]) -> str:
    res = residuals[0]
    worst = (
        int(first + np.nanargmax(res[first : last + 1]))
        if np.any(np.isfinite(res[first : last + 1]))
        else first
    )
    return (
        f"{peak_hz[first]:.0f}-{peak_hz[last]:.0f} Hz ({last - first + 1} peaks): worst residual "
        f"{100 * float(res[worst]):.0f} % at {peak_hz[worst]:.1f} Hz"
    )
