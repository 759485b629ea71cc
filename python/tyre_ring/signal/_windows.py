"""Windows of impact testing (exponential, force) and the window argument of the spectra."""

from __future__ import annotations

import math
from typing import Any, TypeAlias

import numpy as np
import scipy.signal
from numpy.typing import ArrayLike

from tyre_ring.errors import InvalidParameterError

from .._checks import positive
from .._typing import FloatArray
from ._validate import _as_1d

WindowSpec: TypeAlias = "str | tuple[Any, ...] | ArrayLike | None"


def exponential_window(n: int, fs: float, end_value: float) -> tuple[FloatArray, float]:
    """Exponential window of impact testing, ``w(t) = exp(-σ_w t)``, falling to ``end_value`` at the
    last sample.

    It forces a lightly damped response to decay within the record (no leakage) at the cost of an
    added decay rate σ_w [1/s]: a mode of frequency f then shows the damping ratio ζ + σ_w / (2π f),
    which :func:`peaks` removes again when given ``added_decay_rate=σ_w`` (:meth:`Spectrum.peaks`
    does it).

    Args:
        n: number of samples.
        fs: sample rate [Hz].
        end_value: window value at the last sample, 0 < end_value ≤ 1 (e.g. 0.01).

    Returns:
        (window of shape (n,), σ_w in 1/s).

    Example:
        >>> w, rate = exponential_window(1000, 1000.0, 0.01)
        >>> round(float(w[-1]), 6), round(rate, 3)
        (0.01, 4.61)
    """
    if n < 2:
        raise InvalidParameterError(f"exponential window needs n >= 2, got {n}")
    fs = positive(fs, "fs")
    end = float(end_value)
    if not (0.0 < end <= 1.0):
        raise InvalidParameterError(f"end_value must be in (0, 1], got {end_value!r}")
    if end == 1.0:
        return np.ones(n), 0.0
    tau_samples = -(n - 1) / math.log(end)
    w = np.exp(-np.arange(n) / tau_samples)
    return np.asarray(w, dtype=np.float64), fs / tau_samples


def force_window(force: ArrayLike, fs: float, width_s: float) -> FloatArray:
    """Force window of impact testing: 1 within ``width_s`` of the force peak, 0 elsewhere.

    It keeps the hammer pulse and removes the noise the force channel records before and after it.

    Args:
        force: force record (n_times,) [N].
        fs: sample rate [Hz].
        width_s: half-width of the kept span around the peak of |force| [s]; make it a few pulse
            durations.

    Returns:
        The window (n_times,), to multiply the force record with.

    Example:
        >>> f = np.zeros(100); f[10] = 1.0; f[50] = 0.01
        >>> w = force_window(f, 1000.0, 0.005)
        >>> int(w.sum()), float(w[50])
        (11, 0.0)
    """
    f = _as_1d(force, "force")
    fs = positive(fs, "fs")
    width = positive(width_s, "width_s")
    k = int(np.argmax(np.abs(f)))
    half = math.floor(width * fs + 1e-9)
    w = np.zeros(f.size)
    w[max(0, k - half) : k + half + 1] = 1.0
    return w


def _window_array(window: WindowSpec, n: int, default: str) -> tuple[FloatArray, str]:
    if window is None:
        window = default
    if isinstance(window, (str, tuple)):
        try:
            w = scipy.signal.get_window(window, n, fftbins=True)
        except Exception as exc:
            raise InvalidParameterError(f"unknown window {window!r}: {exc}") from exc
        return np.asarray(w, dtype=np.float64), str(window)
    w_arr = _as_1d(window, "window", min_len=1)
    if w_arr.size != n:
        raise InvalidParameterError(f"window has {w_arr.size} samples, the record has {n}")
    if not np.any(w_arr != 0.0):
        raise InvalidParameterError("window is all zeros")
    return w_arr.astype(np.float64), "custom"
