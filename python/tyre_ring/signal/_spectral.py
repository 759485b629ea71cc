"""Spectra and FRFs: the transient/stationary choice, amplitude spectrum and PSD, H1/H2 and coherence."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, TypeAlias

import numpy as np
import scipy.fft
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from tyre_ring.errors import InvalidParameterError

from .._checks import positive
from .._typing import ComplexArray, FloatArray
from ._peaks import Peaks, peaks
from ._validate import _as_series
from ._windows import WindowSpec, _window_array, exponential_window, force_window

SpectrumMethod: TypeAlias = Literal["auto", "transient", "welch"]

#: A record is a transient when its short-time RMS drops by at least this factor (20 dB) from the
#: loudest segment to the last one (see :func:`classify_record`).
TRANSIENT_DECAY_FACTOR = 10.0
_N_SEGMENTS = 16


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

    Example:
        >>> t = np.arange(4096) / 4096.0                                   # 1 s at 4096 Hz
        >>> x = np.exp(-2 * np.pi * 0.02 * 100 * t) * np.sin(2 * np.pi * 100 * t)   # 100 Hz, ζ = 2 %
        >>> s = spectrum(x, 4096.0)
        >>> s.method, s.n_channels, s.resolution_hz   # a decaying record: one FFT; 1/(1 s)
        ('transient', 1, 1.0)
        >>> p = s.peaks()
        >>> round(float(p.frequency_hz[0]), 1), round(float(p.damping_ratio[0]), 3)
        (100.0, 0.02)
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
    fs = positive(fs, "fs")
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

    Example:
        >>> fs = 1000.0
        >>> force = np.zeros(1000); force[0] = fs   # a unit impulse, 1 N·s
        >>> t = np.arange(1000) / fs
        >>> x = np.exp(-10 * t) * np.sin(2 * np.pi * 50 * t)
        >>> h = frf(force, np.stack([x, 2 * x], axis=1), fs)   # two channels, the second twice as big
        >>> h.h1.shape, h.method, h.n_averages
        ((1001, 2), 'transient', 1)
        >>> bool(np.allclose(h.h1[:, 1], 2 * h.h1[:, 0])), bool(np.allclose(h.coherence, 1.0))  # one hit
        (True, True)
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
        force: real force record(s) [N], any array of numbers (converted to float64).
        response: real response record(s) [U, e.g. m/s²].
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
    fs = positive(fs, "fs")
    try:
        if np.iscomplexobj(force) or np.iscomplexobj(response):
            # casting would drop the imaginary part with only a warning
            raise InvalidParameterError("force and response must be real (time records), got complex values")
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
