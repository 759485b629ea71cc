"""Measurement analysis: spectra, FRFs, peaks and damping, cross-correlation delays, first arrivals.

This is the analysis the paper did with the LMS package on its hammer-test records (Semsey 1992,
§4-8):
the *spectrum analysis* (eigenfrequencies as amplitude peaks; a sensor near a node of a mode shows
that peak "almost disappearing"), the *time records* (the first arrival of the hammer hit at each
sensor) and the *cross-correlation function* (its extreme is at the delay; a minimum when the wave
inverts).

Conventions (see DESIGN.md): SI units, float64, time series of shape ``(n_times, n_channels)``;
frequencies in Hz, times in s. Bad input raises :class:`tyre_ring.errors.InvalidParameterError`.

Which spectrum for which record
-------------------------------
A hammer record is a decaying *transient*: its spectrum is that of the whole record (one FFT,
optionally zero padded, rectangular window by default, optionally an exponential window for records
that do not decay to the noise within the record). A long *stationary* (ambient, output-only) record
is analysed by
Welch averaging (Hann-windowed, 50 % overlapping segments). :func:`spectrum` with ``method="auto"``
(the default) chooses by the record itself (:func:`classify_record`): a record whose short-time RMS
falls by more than 20 dB from its loudest part to its end is a transient, anything else is
stationary. Pass ``method="transient"`` or ``method="welch"`` to choose yourself.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal, NamedTuple, TypeAlias

import numpy as np
import scipy.fft
import scipy.ndimage
import scipy.optimize
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from tyre_ring.errors import InvalidParameterError

__all__ = [
    "FRF",
    "PRETRIGGER_QUIET",
    "TRANSIENT_DECAY_FACTOR",
    "Arrivals",
    "Delay",
    "NodeMap",
    "Peaks",
    "Spectrum",
    "analyze_records",
    "arrival_times",
    "classify_record",
    "cross_correlation_delay",
    "exponential_window",
    "force_window",
    "frf",
    "near_nodes",
    "peaks",
    "spectrum",
]

FloatArray: TypeAlias = NDArray[np.float64]
ComplexArray: TypeAlias = NDArray[np.complex128]
WindowSpec: TypeAlias = "str | tuple[Any, ...] | ArrayLike | None"
SpectrumMethod: TypeAlias = Literal["auto", "transient", "welch"]

#: A record is a transient when its short-time RMS drops by at least this factor (20 dB) from the
#: loudest segment to the last one (see :func:`classify_record`).
TRANSIENT_DECAY_FACTOR = 10.0
_N_SEGMENTS = 16
#: An automatically found pre-trigger part counts as noise only if its standard deviation is at most
#: this fraction (1 %, -40 dB) of the reference channel's peak (see :func:`arrival_times`).
PRETRIGGER_QUIET = 0.01


# --------------------------------------------------------------------------------------------------
# input checking
# --------------------------------------------------------------------------------------------------
def _positive(value: float, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{name} must be a number, got {value!r}") from exc
    if not math.isfinite(v) or v <= 0.0:
        raise InvalidParameterError(f"{name} must be positive and finite, got {value!r}")
    return v


def _as_series(x: ArrayLike, name: str, *, min_len: int = 2) -> FloatArray:
    """A real, finite 1-D or 2-D (n_times, n_channels) float64 array."""
    try:
        arr = np.asarray(x)
    except Exception as exc:  # ragged nested lists and the like
        raise InvalidParameterError(f"{name} is not an array of numbers: {exc}") from exc
    if np.iscomplexobj(arr):
        raise InvalidParameterError(f"{name} must be real (a time record), got complex values")
    try:
        arr = arr.astype(np.float64, copy=False)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{name} is not an array of numbers: {exc}") from exc
    if arr.ndim not in (1, 2):
        raise InvalidParameterError(
            f"{name} must be 1-D (n_times,) or 2-D (n_times, n_channels), got shape {arr.shape}"
        )
    if arr.shape[0] < min_len:
        raise InvalidParameterError(
            f"{name} needs at least {min_len} samples along axis 0, got shape {arr.shape}"
        )
    if arr.ndim == 2 and arr.shape[1] == 0:
        raise InvalidParameterError(f"{name} has no channels (shape {arr.shape})")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError(f"{name} contains NaN or infinite values")
    return arr


def _as_1d(x: ArrayLike, name: str, *, complex_ok: bool = False, min_len: int = 2) -> NDArray[Any]:
    try:
        arr = np.asarray(x)
        if np.iscomplexobj(arr):
            if not complex_ok:
                raise InvalidParameterError(f"{name} must be real, got complex values")
            arr = arr.astype(np.complex128, copy=False)
        else:
            arr = arr.astype(np.float64, copy=False)
    except InvalidParameterError:
        raise
    except Exception as exc:
        raise InvalidParameterError(f"{name} is not an array of numbers: {exc}") from exc
    if arr.ndim != 1:
        raise InvalidParameterError(f"{name} must be 1-D, got shape {arr.shape}")
    if arr.size < min_len:
        raise InvalidParameterError(f"{name} needs at least {min_len} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError(f"{name} contains NaN or infinite values")
    return arr


def _json_float(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


# --------------------------------------------------------------------------------------------------
# windows
# --------------------------------------------------------------------------------------------------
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
    fs = _positive(fs, "fs")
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
    fs = _positive(fs, "fs")
    width = _positive(width_s, "width_s")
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


# --------------------------------------------------------------------------------------------------
# spectrum
# --------------------------------------------------------------------------------------------------
def classify_record(x: ArrayLike) -> Literal["transient", "stationary"]:
    """Say whether a record is a decaying transient (a hammer hit) or stationary (ambient).

    The record is cut into 16 segments; channels are normalised to equal energy and pooled. It is a
    transient if the RMS of the last segment is at least 20 dB (a factor
    :data:`TRANSIENT_DECAY_FACTOR` = 10) below that of the loudest segment, or if the loudest
    segment is one of the first two and the last is at least 6 dB below it (a hit that has not
    rung out within the record, like the paper's half-second records). Records shorter than 64
    samples are treated as transients (too short to average).

    Args:
        x: record (n_times,) or (n_times, n_channels), any unit.

    Example:
        >>> t = np.arange(4096) / 1024.0
        >>> classify_record(np.exp(-5 * t) * np.sin(2 * np.pi * 80 * t))
        'transient'
        >>> classify_record(np.random.default_rng(0).normal(size=4096))
        'stationary'
    """
    arr = _as_series(x, "record")
    a2 = arr.reshape(arr.shape[0], -1)
    n = a2.shape[0]
    if n < 4 * _N_SEGMENTS:
        return "transient"
    a2 = a2 - a2.mean(axis=0)
    energy = np.sum(a2**2, axis=0)
    live = energy > 0.0
    if not np.any(live):
        return "stationary"
    pooled = np.sum(a2[:, live] ** 2 / energy[live], axis=1)
    m = n // _N_SEGMENTS
    seg = pooled[: m * _N_SEGMENTS].reshape(_N_SEGMENTS, m).mean(axis=1)
    rms = np.sqrt(seg)
    if rms[-1] * TRANSIENT_DECAY_FACTOR <= rms.max():
        return "transient"
    if int(np.argmax(rms)) < 2 and rms[-1] * 2.0 <= rms.max():
        return "transient"  # starts with its loudest part and decays: a hit, not yet rung out
    return "stationary"


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A single-sided spectrum of one record or of several channels.

    Attributes:
        frequency_hz: (n_freq,) frequencies [Hz].
        amplitude: (n_freq,) or (n_freq, n_channels) linear amplitude spectrum in the record's unit,
            peak scaling: a sinusoid of amplitude A inside the record shows a peak of height A.
        psd: same shape, power spectral density [unit²/Hz] (``scipy.signal`` density scaling).
        method: ``"transient"`` (whole record, one FFT) or ``"welch"`` (averaged segments).
        window: description of the window used.
        n_fft: FFT length (≥ the record or segment length: zero padding).
        n_averages: number of averaged segments (1 for a transient).
        resolution_hz: physical frequency resolution, fs / (record or segment length) [Hz]; finer
            bins from zero padding do not make it finer.
        enbw_hz: equivalent noise bandwidth of the window [Hz].
        added_decay_rate: decay rate σ_w [1/s] that an exponential window added (0 if none).
    """

    frequency_hz: FloatArray
    amplitude: FloatArray
    psd: FloatArray
    method: str
    window: str
    n_fft: int
    n_averages: int
    resolution_hz: float
    enbw_hz: float
    added_decay_rate: float = 0.0

    @property
    def n_channels(self) -> int:
        """Number of channels (1 for a 1-D record)."""
        return 1 if self.amplitude.ndim == 1 else int(self.amplitude.shape[1])

    def channel(self, index: int) -> FloatArray:
        """Amplitude spectrum of one channel (n_freq,)."""
        if self.amplitude.ndim == 1:
            if index not in (0, -1):
                raise InvalidParameterError(f"channel {index} out of range: 1 channel")
            return self.amplitude
        if not -self.n_channels <= index < self.n_channels:
            raise InvalidParameterError(f"channel {index} out of range: {self.n_channels} channels")
        return np.asarray(self.amplitude[:, index])

    def peaks(self, channel: int = 0, **kwargs: Any) -> Peaks:
        """Peaks of one channel's amplitude spectrum, see :func:`peaks` (same keywords).

        The spectrum's resolution and the decay rate added by an exponential window are passed on,
        so the damping ratios are corrected for the window and NaN where the resolution is too
        coarse.

        Example:
            >>> t = np.arange(8192) / 1024.0
            >>> s = spectrum(np.exp(-3 * t) * np.sin(2 * np.pi * 100 * t), 1024.0)
            >>> round(float(s.peaks().frequency_hz[0]), 1)
            100.0
        """
        kwargs.setdefault("resolution_hz", self.resolution_hz)
        kwargs.setdefault("added_decay_rate", self.added_decay_rate)
        return peaks(self.frequency_hz, self.channel(channel), **kwargs)


def spectrum(
    x: ArrayLike,
    fs: float,
    *,
    method: SpectrumMethod = "auto",
    window: WindowSpec = None,
    n_fft: int | None = None,
    nperseg: int | None = None,
    exp_window_end: float | None = None,
) -> Spectrum:
    """Amplitude spectrum and PSD of a record, the right way for a hammer hit or an ambient record.

    Methods:
        ``"transient"``: the spectrum of the whole record (a hammer hit): one FFT, zero padded to
        ``n_fft`` (default: the next fast length ≥ 2 × the record, which interpolates the peaks),
        rectangular window by default (a transient that decays within the record needs none); with
        ``exp_window_end`` the exponential window of impact testing (see
        :func:`exponential_window`).
        No mean is removed (a force pulse has one).
        ``"welch"``: Welch averaging of Hann-windowed, 50 % overlapping segments of ``nperseg``
        samples (default: the largest power of two ≤ n/8, at least 256 and at most n), mean removed
        per segment: for long stationary (ambient) records.
        ``"auto"`` (default): :func:`classify_record` decides.

    Args:
        x: record (n_times,) or (n_times, n_channels), any unit U.
        fs: sample rate [Hz].
        method: see above.
        window: window name or scipy tuple (``scipy.signal.get_window``) or an array of the record's
            (transient) or segment's (welch) length; default boxcar (transient) or hann (welch).
        n_fft: FFT length (transient: ≥ the record length; welch: ≥ nperseg).
        nperseg: Welch segment length in samples.
        exp_window_end: transient only: value of the exponential window at the record's end.

    Returns:
        :class:`Spectrum` with ``amplitude`` in U and ``psd`` in U²/Hz.

    Example:
        >>> t = np.arange(2048) / 1024.0
        >>> s = spectrum(np.sin(2 * np.pi * 64 * t), 1024.0, method="transient")
        >>> k = int(np.argmax(s.amplitude))
        >>> float(s.frequency_hz[k]), round(float(s.amplitude[k]), 3)
        (64.0, 1.0)
    """
    arr = _as_series(x, "x")
    fs = _positive(fs, "fs")
    n = arr.shape[0]
    if method == "auto":
        chosen = "transient" if classify_record(arr) == "transient" else "welch"
    elif method in ("transient", "welch"):
        chosen = method
    else:
        raise InvalidParameterError(f"unknown spectrum method {method!r}: use 'auto', 'transient' or 'welch'")

    if chosen == "transient":
        if nperseg is not None:
            raise InvalidParameterError("nperseg applies to method='welch' only")
        w, wname = _window_array(window, n, "boxcar")
        decay = 0.0
        if exp_window_end is not None:
            ew, decay = exponential_window(n, fs, exp_window_end)
            w = w * ew
            wname = f"{wname} x exponential(end={float(exp_window_end):g})"
        nfft = scipy.fft.next_fast_len(2 * n, real=True) if n_fft is None else int(n_fft)
        if nfft < n:
            raise InvalidParameterError(f"n_fft={nfft} is shorter than the record ({n} samples)")
        freq, p_spec = scipy.signal.periodogram(
            arr, fs, window=w, nfft=nfft, detrend=False, scaling="spectrum", axis=0
        )
        n_avg = 1
        seg_len = n
    else:
        if exp_window_end is not None:
            raise InvalidParameterError("exp_window_end applies to method='transient' only")
        decay = 0.0
        if nperseg is None:
            seg_len = min(n, max(256, 2 ** math.floor(math.log2(max(n / 8.0, 1.0)))))
        else:
            seg_len = int(nperseg)
            if not 2 <= seg_len <= n:
                raise InvalidParameterError(f"nperseg must be in [2, {n}], got {nperseg}")
        w, wname = _window_array(window, seg_len, "hann")
        nfft = seg_len if n_fft is None else int(n_fft)
        if nfft < seg_len:
            raise InvalidParameterError(f"n_fft={nfft} is shorter than nperseg={seg_len}")
        noverlap = seg_len // 2
        freq, p_spec = scipy.signal.welch(
            arr,
            fs,
            window=w,
            nperseg=seg_len,
            noverlap=noverlap,
            nfft=nfft,
            detrend="constant",
            scaling="spectrum",
            axis=0,
        )
        n_avg = 1 + (n - seg_len) // (seg_len - noverlap)

    p_spec = np.asarray(p_spec, dtype=np.float64)
    # scipy doubles the one-sided power except at DC (and Nyquist for even n_fft): a sinusoid of
    # amplitude A has power A²/2 in its bin, so A = sqrt(2 P) there and sqrt(P) at DC/Nyquist.
    factor = np.full(freq.size, 2.0)
    factor[0] = 1.0
    if nfft % 2 == 0:
        factor[-1] = 1.0
    shape = (-1,) + (1,) * (p_spec.ndim - 1)
    amplitude = np.sqrt(factor.reshape(shape) * p_spec)
    s1, s2 = float(np.sum(w)), float(np.sum(w**2))
    if s1 == 0.0:
        raise InvalidParameterError("window sums to zero")
    enbw = fs * s2 / s1**2
    psd = p_spec / enbw
    return Spectrum(
        frequency_hz=np.asarray(freq, dtype=np.float64),
        amplitude=amplitude,
        psd=psd,
        method=chosen,
        window=wname,
        n_fft=nfft,
        n_averages=n_avg,
        resolution_hz=fs / seg_len,
        enbw_hz=enbw,
        added_decay_rate=decay,
    )


# --------------------------------------------------------------------------------------------------
# FRF
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class FRF:
    """Frequency response functions from force to response(s), with coherence.

    Attributes:
        frequency_hz: (n_freq,) [Hz].
        h1: (n_freq,) or (n_freq, n_channels) complex, H1 = G_fx / G_ff [response unit / N]
            (unbiased by response noise).
        h2: same shape, H2 = G_xx / G_xf (unbiased by force noise).
        coherence: same shape, real in [0, 1], |G_fx|² / (G_ff G_xx) = H1 / H2. With a single
            average (one hammer hit) it is 1 by construction: average several hits.
        method: ``"transient"`` (per hit, whole record) or ``"welch"`` (segments of a long record).
        n_averages: number of averages (hits or segments).
        resolution_hz: fs / (record or segment length) [Hz].
    """

    frequency_hz: FloatArray
    h1: ComplexArray
    h2: ComplexArray
    coherence: FloatArray
    method: str
    n_averages: int
    resolution_hz: float


def _safe_divide(num: NDArray[Any], den: NDArray[Any]) -> NDArray[Any]:
    out = np.full(np.broadcast_shapes(num.shape, den.shape), np.nan, dtype=np.result_type(num, den))
    mask = np.abs(den) > 0.0
    np.divide(num, den, out=out, where=mask)
    return out


def frf(
    force: ArrayLike,
    response: ArrayLike,
    fs: float,
    *,
    method: SpectrumMethod = "auto",
    force_window_s: float | None = None,
    exp_window_end: float | None = None,
    nperseg: int | None = None,
    n_fft: int | None = None,
) -> FRF:
    """H1 and H2 frequency response functions and the coherence, from force to response.

    Shapes: one hit: ``force`` (n_times,), ``response`` (n_times,) or (n_times, n_channels). Several
    hits (averaged): ``force`` (n_hits, n_times), ``response`` (n_hits, n_times) or
    (n_hits, n_times, n_channels). With ``method="transient"`` (hammer hits; the default when the
    force record is a transient, see :func:`classify_record`) each hit gives one whole-record
    spectrum (zero padded like :func:`spectrum`), the force optionally force-windowed
    (``force_window_s``, see
    :func:`force_window`) and both optionally exponentially windowed (same window on force and
    response, so H is unbiased except for the added damping). With ``method="welch"`` (random
    excitation in a long record) the auto and cross spectra are Welch averages over segments.

    Args:
        force: force record(s) [N].
        response: response record(s) [U, e.g. m/s²].
        fs: sample rate [Hz].
        method: ``"auto"``, ``"transient"`` or ``"welch"``.
        force_window_s: half-width of the force window around the force peak [s] (transient only).
        exp_window_end: exponential window end value (transient only).
        nperseg: Welch segment length.
        n_fft: FFT length.

    Returns:
        :class:`FRF` (H in U/N; NaN where the force spectrum is zero).

    Example:
        >>> fs = 1000.0; f = np.zeros(1000); f[0] = fs  # unit impulse (area 1 N·s)
        >>> t = np.arange(1000) / fs; x = np.exp(-10 * t) * np.sin(2 * np.pi * 50 * t)
        >>> h = frf(f, x, fs)
        >>> k = int(np.argmax(np.abs(h.h1))); round(float(h.frequency_hz[k]))
        50
    """
    fs = _positive(fs, "fs")
    try:
        f_arr = np.asarray(force, dtype=np.float64)
        x_arr = np.asarray(response, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"force and response must be real arrays: {exc}") from exc
    if f_arr.ndim == 1:
        f_arr = f_arr[np.newaxis, :]
        x_arr = x_arr[np.newaxis, ...]
    elif f_arr.ndim != 2:
        raise InvalidParameterError(f"force must be (n_times,) or (n_hits, n_times), got shape {f_arr.shape}")
    single_channel = x_arr.ndim == 2
    if single_channel:
        x_arr = x_arr[..., np.newaxis]
    if x_arr.ndim != 3 or x_arr.shape[:2] != f_arr.shape:
        raise InvalidParameterError(
            f"response shape {np.shape(response)} does not match force shape {np.shape(force)}"
        )
    if not (np.all(np.isfinite(f_arr)) and np.all(np.isfinite(x_arr))):
        raise InvalidParameterError("force or response contains NaN or infinite values")
    n_hits, n = f_arr.shape
    if n < 2:
        raise InvalidParameterError("force and response need at least 2 samples")
    if not np.any(f_arr != 0.0):
        raise InvalidParameterError("the force record is all zeros: no FRF can be computed")

    if method == "auto":
        chosen = "transient" if classify_record(f_arr[0]) == "transient" else "welch"
    elif method in ("transient", "welch"):
        chosen = method
    else:
        raise InvalidParameterError(f"unknown FRF method {method!r}: use 'auto', 'transient' or 'welch'")

    if chosen == "transient":
        nfft = scipy.fft.next_fast_len(2 * n, real=True) if n_fft is None else int(n_fft)
        if nfft < n:
            raise InvalidParameterError(f"n_fft={nfft} is shorter than the record ({n} samples)")
        w_exp = np.ones(n)
        if exp_window_end is not None:
            w_exp, _ = exponential_window(n, fs, exp_window_end)
        gff: NDArray[Any] = 0.0 * np.ones(nfft // 2 + 1)
        gxx: NDArray[Any] = np.zeros((nfft // 2 + 1, x_arr.shape[2]))
        gfx: NDArray[Any] = np.zeros((nfft // 2 + 1, x_arr.shape[2]), dtype=np.complex128)
        for i in range(n_hits):
            fi = f_arr[i] * w_exp
            if force_window_s is not None:
                fi = fi * force_window(f_arr[i], fs, force_window_s)
            xi = x_arr[i] * w_exp[:, np.newaxis]
            ff = scipy.fft.rfft(fi, nfft)
            xf = scipy.fft.rfft(xi, nfft, axis=0)
            gff = gff + np.abs(ff) ** 2
            gxx = gxx + np.abs(xf) ** 2
            gfx = gfx + np.conj(ff)[:, np.newaxis] * xf
        freq = scipy.fft.rfftfreq(nfft, 1.0 / fs)
        n_avg = n_hits
        resolution = fs / n
    else:
        if force_window_s is not None or exp_window_end is not None:
            raise InvalidParameterError("force_window_s and exp_window_end apply to method='transient' only")
        seg = min(n, max(256, 2 ** math.floor(math.log2(max(n / 8.0, 1.0)))))
        seg = seg if nperseg is None else int(nperseg)
        if not 2 <= seg <= n:
            raise InvalidParameterError(f"nperseg must be in [2, {n}], got {nperseg}")
        kw: dict[str, Any] = {"fs": fs, "nperseg": seg, "nfft": n_fft, "axis": -1}
        gff_l, gxx_l, gfx_l = [], [], []
        for i in range(n_hits):
            freq, pff = scipy.signal.welch(f_arr[i], **kw)
            _, pxx = scipy.signal.welch(x_arr[i].T, **kw)
            _, pfx = scipy.signal.csd(f_arr[i][np.newaxis, :], x_arr[i].T, **kw)
            gff_l.append(pff)
            gxx_l.append(pxx.T)
            gfx_l.append(pfx.T)
        gff = np.sum(gff_l, axis=0)
        gxx = np.sum(gxx_l, axis=0)
        gfx = np.sum(gfx_l, axis=0)
        n_avg = n_hits * (1 + (n - seg) // (seg - seg // 2))
        resolution = fs / seg

    gff_c = np.asarray(gff)[:, np.newaxis]
    h1 = _safe_divide(gfx, gff_c.astype(np.complex128))
    h2 = _safe_divide(gxx.astype(np.complex128), np.conj(gfx))
    coh = np.clip(np.real(_safe_divide(np.abs(gfx) ** 2, gff_c * gxx)), 0.0, 1.0)
    if single_channel:
        h1, h2, coh = h1[:, 0], h2[:, 0], coh[:, 0]
    return FRF(
        frequency_hz=np.asarray(freq, dtype=np.float64),
        h1=np.asarray(h1, dtype=np.complex128),
        h2=np.asarray(h2, dtype=np.complex128),
        coherence=np.asarray(coh, dtype=np.float64),
        method=chosen,
        n_averages=n_avg,
        resolution_hz=resolution,
    )


# --------------------------------------------------------------------------------------------------
# peaks and half-power damping
# --------------------------------------------------------------------------------------------------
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
    resolution = spacing if resolution_hz is None else _positive(resolution_hz, "resolution_hz")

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
    positive = v[v > 0.0]
    floor = float(positive.min()) * 1e-3
    level = scale * np.log10(np.maximum(v, floor))
    kwargs: dict[str, Any] = {
        "prominence": float(prominence_db),
        "height": scale * math.log10(vmax) + float(min_height_db),
    }
    if min_distance_hz is not None:
        kwargs["distance"] = max(1, round(_positive(min_distance_hz, "min_distance_hz") / spacing))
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


# --------------------------------------------------------------------------------------------------
# cross-correlation delay
# --------------------------------------------------------------------------------------------------
class Delay(NamedTuple):
    """Result of :func:`cross_correlation_delay`; unpacks as ``delay_s, inverted, coefficient``.

    Attributes:
        delay_s: delay of b after a [s], positive when b arrives later (sub-sample).
        inverted: True when the extreme of the cross-correlation is a minimum (the wave inverted).
        coefficient: normalised cross-correlation at the extreme, in [-1, 1] (negative if inverted).
    """

    delay_s: float
    inverted: bool
    coefficient: float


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
    x = _as_1d(a, "a")
    y = _as_1d(b, "b")
    fs = _positive(fs, "fs")
    if x.size != y.size:
        raise InvalidParameterError(f"a and b must have equal length, got {x.size} and {y.size}")
    if demean:
        x = x - x.mean()
        y = y - y.mean()
    norm = math.sqrt(float(np.dot(x, x)) * float(np.dot(y, y)))
    if norm == 0.0:
        raise InvalidParameterError("a or b is constant: the cross-correlation is undefined")
    c = scipy.signal.correlate(y, x, mode="full") / norm
    lags = scipy.signal.correlation_lags(y.size, x.size, mode="full")
    max_lag = (
        x.size // 2 if max_delay_s is None else math.floor(_positive(max_delay_s, "max_delay_s") * fs + 1e-9)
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


# --------------------------------------------------------------------------------------------------
# first arrivals
# --------------------------------------------------------------------------------------------------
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

    Definition (PHYSICS.md §5): the arrival at channel s is the first time |x_s| reaches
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
    fs = _positive(fs, "fs")
    n, n_ch = x.shape
    if not -n_ch <= reference < n_ch:
        raise InvalidParameterError(f"reference {reference} out of range: {n_ch} channels")
    reference = reference % n_ch
    ff = float(front_fraction)
    if not 0.0 < ff < 1.0:
        raise InvalidParameterError(f"front_fraction must be in (0, 1), got {front_fraction!r}")
    nf = _positive(noise_factor, "noise_factor")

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


# --------------------------------------------------------------------------------------------------
# nodes
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class NodeMap:
    """Which channel sits near a node of which mode (see :func:`near_nodes`).

    Attributes:
        frequency_hz: (n_modes,) mode (peak) frequencies [Hz].
        level_db: (n_modes, n_channels) each channel's level at each mode relative to its own
            strongest mode [dB] (≤ 0).
        drop_db: (n_modes, n_channels) how far the channel's level lies below the median of the
            other channels at that mode [dB].
        near_node: (n_modes, n_channels) bool, ``drop_db >= threshold``.
    """

    frequency_hz: FloatArray
    level_db: FloatArray
    drop_db: FloatArray
    near_node: NDArray[np.bool_]

    def pairs(self) -> list[tuple[float, int]]:
        """``(frequency_hz, channel)`` of every channel near a node of a mode."""
        m, c = np.nonzero(self.near_node)
        return [(float(self.frequency_hz[i]), int(j)) for i, j in zip(m, c, strict=True)]


def near_nodes(
    frequency_hz: ArrayLike,
    amplitude: ArrayLike,
    *,
    mode_frequencies_hz: Sequence[float] | ArrayLike | None = None,
    drop_db: float = 15.0,
    prominence_db: float = 10.0,
) -> NodeMap:
    """Find the sensors that sit near a node of a mode: the peak that "almost disappears" in one
    channel's spectrum relative to the others (the paper, §5, Fig. 3).

    Each channel's amplitude at each mode frequency (the largest value within ±1 bin) is expressed
    in dB relative to that channel's strongest mode (removing sensor gain and distance from the
    hit); a channel is near a node of a mode when that level lies ``drop_db`` or more below the
    median of the other channels at the same mode. The mode frequencies default to the peaks of the
    pooled spectrum (each channel normalised by its median, then the maximum over channels), so a
    mode that vanishes in one channel is still found in the others.

    Args:
        frequency_hz: (n_freq,) [Hz].
        amplitude: (n_freq, n_channels) amplitude spectra (≥ 2 channels), e.g.
            :attr:`Spectrum.amplitude`.
        mode_frequencies_hz: the mode frequencies to test [Hz] (default: found).
        drop_db: threshold [dB] (15 dB: below ~18 % of the others' amplitude).
        prominence_db: peak prominence for finding the modes [dB].

    Returns:
        :class:`NodeMap`.

    Example:
        >>> f = np.linspace(0, 200, 401)
        >>> r = lambda f0: np.abs(1 / (f0**2 - f**2 + 2j * 0.02 * f0 * f))
        >>> amp = np.stack([r(80) + r(120), r(80) + 0.01 * r(120), r(80) + r(120)], axis=1)
        >>> [(round(fr), ch) for fr, ch in near_nodes(f, amp).pairs()]
        [(120, 1)]
    """
    f = _as_1d(frequency_hz, "frequency_hz", min_len=3)
    try:
        a = np.abs(np.asarray(amplitude)).astype(np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"amplitude is not an array of numbers: {exc}") from exc
    if a.ndim != 2 or a.shape[0] != f.size or a.shape[1] < 2:
        raise InvalidParameterError(
            f"amplitude must be (n_freq={f.size}, n_channels>=2), got shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise InvalidParameterError("amplitude contains NaN or infinite values")
    tiny = max(float(a.max()), 1e-300) * 1e-15
    a = np.maximum(a, tiny)
    if mode_frequencies_hz is None:
        pooled = np.max(a / np.median(a, axis=0), axis=1)
        modes = peaks(f, pooled, prominence_db=prominence_db).frequency_hz
    else:
        modes = np.atleast_1d(np.asarray(mode_frequencies_hz, dtype=np.float64))
    n_ch = a.shape[1]
    lev = np.zeros((modes.size, n_ch))
    for i, fm in enumerate(modes):
        k = int(np.argmin(np.abs(f - fm)))
        lo, hi = max(0, k - 1), min(f.size, k + 2)
        lev[i] = 20.0 * np.log10(a[lo:hi].max(axis=0))
    if modes.size:
        lev = lev - lev.max(axis=0)
    drop = np.zeros_like(lev)
    for c in range(n_ch):
        others = np.delete(lev, c, axis=1)
        drop[:, c] = np.median(others, axis=1) - lev[:, c]
    return NodeMap(
        frequency_hz=modes.astype(np.float64),
        level_db=lev,
        drop_db=drop,
        near_node=drop >= float(drop_db),
    )


# --------------------------------------------------------------------------------------------------
# analyze: the `tyre-ring analyze` command's JSON
# --------------------------------------------------------------------------------------------------
_POWER_KINDS = {"psd", "auto_spectrum", "esd", "cross_spectrum"}


def _is_force(name: str, unit: str) -> bool:
    lname = name.lower()
    return unit.strip() in ("N", "lbf", "kN") or "force" in lname or "hammer" in lname


def _peaks_json(p: Peaks) -> dict[str, list[float | None]]:
    return {
        "peaks_hz": [_json_float(v) for v in p.frequency_hz],
        "peak_amplitudes": [_json_float(v) for v in p.amplitude],
        "damping_ratios": [_json_float(v) for v in p.damping_ratio],
    }


def analyze_records(records: Any, fs_hz: float | None = None) -> dict[str, Any]:
    """Spectra, peaks, damping, delays and arrivals of measured records, as a JSON-ready dict.

    This is the ``tyre-ring analyze FILE [--fs-hz F] [--json]`` command. ``records`` is a
    :class:`tyre_ring.io.Records` (from :func:`tyre_ring.io.read_records`) or a path to read.

    Time records (all of one length and step): channels that carry a force (unit N, or "force" or
    "hammer" in the name) are set aside as the force; each response channel gets a spectrum
    (:func:`spectrum`, method by the record) and its peaks; ``delays_ms`` holds the
    cross-correlation
    delay of each response channel after the first (``len = n_channels - 1``), with ``inverted`` and
    ``correlation``; ``arrival_ms`` the first arrivals (:func:`arrival_times`, reference = first
    channel) relative to the first channel; ``mode_peaks_hz`` the peaks of the pooled spectrum and
    ``near_nodes`` the channels near a node of a mode; with one force channel also ``frf_peaks_hz``
    (peaks of |H1| per channel). ``fs_hz`` overrides the file's sample rate (needed when the file
    has none, e.g. a bare .npy array).

    Frequency records (FRF, PSD, spectra, ...): the peaks of each record's magnitude (power
    conventions for PSD and auto spectra); ``delays_ms`` and ``arrival_ms`` are ``None``.

    Keys: ``source, kind, fs_hz, n_samples, channels, units, force_channel, spectrum_method,
    resolution_hz, peaks_hz, peak_amplitudes, damping_ratios, delays_ms, inverted, correlation,
    arrival_ms, mode_peaks_hz, near_nodes, frf_peaks_hz, notes``. Lists hold one entry per
    channel; NaN becomes ``None``.

    Example:
        >>> from tyre_ring.io import Records
        >>> t = np.arange(4096) / 2048.0
        >>> x = np.exp(-4 * t) * np.sin(2 * np.pi * 100 * t)
        >>> out = analyze_records(Records.from_array(np.stack([x, x], axis=1), 2048.0))
        >>> [round(v) for v in out["peaks_hz"][0]], out["delays_ms"]
        ([100], [0.0])
    """
    from tyre_ring.io import Records, read_records

    if not isinstance(records, Records):
        records = read_records(records)
    if len(records) == 0:
        raise InvalidParameterError("no records to analyse")
    kinds = set(records.kinds)
    notes: list[str] = []
    out: dict[str, Any] = {
        "source": records.source,
        "kind": None,
        "fs_hz": None,
        "n_samples": None,
        "channels": [],
        "units": [],
        "force_channel": None,
        "spectrum_method": None,
        "resolution_hz": None,
        "peaks_hz": [],
        "peak_amplitudes": [],
        "damping_ratios": [],
        "delays_ms": None,
        "inverted": None,
        "correlation": None,
        "arrival_ms": None,
        "mode_peaks_hz": [],
        "near_nodes": [],
        "frf_peaks_hz": None,
        "notes": notes,
    }
    if kinds == {"time"}:
        out["kind"] = "time"
        if fs_hz is not None:
            fs = _positive(fs_hz, "fs_hz")
            file_fs = records.fs_hz_or_none()
            if file_fs is not None and abs(file_fs - fs) > 1e-6 * fs:
                notes.append(f"fs_hz={fs:g} overrides the file's sample rate {file_fs:g} Hz")
        else:
            file_fs = records.fs_hz_or_none()
            if file_fs is None:
                raise InvalidParameterError(
                    "the records carry no sample rate (abscissa in samples): give fs_hz"
                )
            fs = file_fs
        data = records.stack()
        names = list(records.names)
        units = list(records.units)
        force_idx = [i for i, (nm, u) in enumerate(zip(names, units, strict=True)) if _is_force(nm, u)]
        resp_idx = [i for i in range(len(names)) if i not in force_idx]
        if not resp_idx:
            raise InvalidParameterError("the records hold only force channels: nothing to analyse")
        if len(force_idx) > 1:
            notes.append("several force channels: FRFs not computed")
        resp = data[:, resp_idx]
        out["fs_hz"] = fs
        out["n_samples"] = int(data.shape[0])
        out["channels"] = [names[i] for i in resp_idx]
        out["units"] = [units[i] for i in resp_idx]
        out["force_channel"] = names[force_idx[0]] if len(force_idx) == 1 else None
        spec = spectrum(resp, fs)
        out["spectrum_method"] = spec.method
        out["resolution_hz"] = spec.resolution_hz
        for c in range(len(resp_idx)):
            for key, val in _peaks_json(spec.peaks(c)).items():
                out[key].append(val)
        delays: list[float | None] = []
        inv: list[bool | None] = []
        corr: list[float | None] = []
        for c in range(1, len(resp_idx)):
            if np.ptp(resp[:, 0]) == 0.0 or np.ptp(resp[:, c]) == 0.0:
                delays.append(None)
                inv.append(None)
                corr.append(None)
                continue
            d = cross_correlation_delay(resp[:, 0], resp[:, c], fs)
            delays.append(d.delay_s * 1e3)
            inv.append(d.inverted)
            corr.append(d.coefficient)
        out["delays_ms"], out["inverted"], out["correlation"] = delays, inv, corr
        if spec.method == "transient" and np.any(resp[:, 0] != 0.0):
            t0 = float(records[resp_idx[0]].abscissa[0]) if records.fs_hz_or_none() else 0.0
            arr = arrival_times(resp, fs, t0=t0)
            out["arrival_ms"] = [_json_float(v * 1e3) for v in arr.delay_s]
        else:
            notes.append("arrival times are defined for hammer (transient) records only")
        if len(resp_idx) >= 2:
            nm = near_nodes(spec.frequency_hz, spec.amplitude)
            out["mode_peaks_hz"] = [float(v) for v in nm.frequency_hz]
            out["near_nodes"] = [{"frequency_hz": fr, "channel": out["channels"][c]} for fr, c in nm.pairs()]
        else:
            out["mode_peaks_hz"] = list(out["peaks_hz"][0])
        if len(force_idx) == 1:
            h = frf(data[:, force_idx[0]], resp, fs)
            out["frf_peaks_hz"] = []
            for c in range(len(resp_idx)):
                hc = h.h1[:, c]
                ok = np.isfinite(hc)
                if not np.all(ok):
                    hc = np.where(ok, hc, 0.0)
                out["frf_peaks_hz"].append(
                    [float(v) for v in peaks(h.frequency_hz, hc, resolution_hz=h.resolution_hz).frequency_hz]
                )
        return out

    if "time" in kinds:
        raise InvalidParameterError(
            "the records mix time and frequency records: analyse them separately "
            "(records.select(kind='time') and the rest)"
        )
    out["kind"] = records.kinds[0] if len(kinds) == 1 else "mixed"
    if fs_hz is not None:
        notes.append("fs_hz is ignored for frequency records")
    out["channels"] = list(records.names)
    out["units"] = list(records.units)
    for rec in records:
        quantity: Literal["amplitude", "power"] = "power" if rec.kind in _POWER_KINDS else "amplitude"
        try:
            p = peaks(rec.abscissa, rec.values, quantity=quantity)
        except InvalidParameterError as exc:
            notes.append(f"{rec.name}: no peaks ({exc})")
            p = peaks(np.arange(3.0), np.zeros(3))
        for key, val in _peaks_json(p).items():
            out[key].append(val)
    if len(records) >= 2:
        try:
            stacked = records.stack()
            nm = near_nodes(records[0].abscissa, np.abs(stacked))
            out["mode_peaks_hz"] = [float(v) for v in nm.frequency_hz]
            out["near_nodes"] = [{"frequency_hz": fr, "channel": out["channels"][c]} for fr, c in nm.pairs()]
        except InvalidParameterError as exc:
            notes.append(f"node analysis skipped: {exc}")
    elif out["peaks_hz"]:
        out["mode_peaks_hz"] = [v for v in out["peaks_hz"][0] if v is not None]
    return out
