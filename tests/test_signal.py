"""Tests of tyre_ring.signal: synthetic signals with known answers, and real measured data."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.signal
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import DATA, UFF_SAMPLES
from tyre_ring.cli_analyze import analyze_records
from tyre_ring.errors import InvalidParameterError
from tyre_ring.io import Record, Records, read_records
from tyre_ring.signal import (
    arrival_times,
    classify_record,
    cross_correlation,
    cross_correlation_delay,
    exponential_window,
    force_window,
    frf,
    near_nodes,
    peaks,
    spectrum,
)

STEEL = DATA / "steel-frame-ambient" / "measurement_1.npy"
UFF_DIR = UFF_SAMPLES
needs_steel = pytest.mark.skipif(
    not STEEL.is_file(), reason=f"real data not found: {STEEL} (tests/conftest.py DATA)"
)
needs_uff = pytest.mark.skipif(
    not (UFF_DIR / "meas_point_1.txt").is_file(),
    reason=f"the UFF samples are not at {UFF_DIR} (tests/data/uff-samples)",
)


def damped(t: np.ndarray, f_hz: float, zeta: float, t0: float = 0.0) -> np.ndarray:
    """Impulse-response displacement shape of a damped oscillator starting at t0 (0 before)."""
    w = 2 * np.pi * f_hz
    s = zeta * w
    tau = np.maximum(t - t0, 0.0)
    return np.where(t >= t0, np.exp(-s * tau) * np.sin(w * np.sqrt(1 - zeta**2) * tau), 0.0)


def band_limited_noise(n: int, seed: int, fmax: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    spec = np.fft.rfft(rng.normal(size=n))
    f = np.fft.rfftfreq(n)
    spec[f > fmax] = 0.0
    return spec, f


def shifted(spec: np.ndarray, f: np.ndarray, n: int, delay_samples: float) -> np.ndarray:
    """Exact band-limited (circular) delay by a fractional number of samples."""
    return np.fft.irfft(spec * np.exp(-2j * np.pi * f * delay_samples), n)


# ----------------------------------------------------------------------------------------------
# spectrum
# ----------------------------------------------------------------------------------------------
def test_transient_spectrum_amplitude_and_frequency_of_a_sinusoid() -> None:
    fs = 1024.0
    t = np.arange(2048) / fs
    s = spectrum(2.5 * np.sin(2 * np.pi * 64 * t), fs, method="transient")
    k = int(np.argmax(s.amplitude))
    assert s.frequency_hz[k] == pytest.approx(64.0)
    assert s.amplitude[k] == pytest.approx(2.5, rel=1e-9)
    assert s.method == "transient" and s.n_averages == 1
    assert s.resolution_hz == pytest.approx(0.5)
    assert s.n_fft >= 2 * 2048  # zero padded


def test_transient_psd_obeys_parseval() -> None:
    fs = 500.0
    x = np.random.default_rng(3).normal(size=1001)
    s = spectrum(x, fs, method="transient")
    df = s.frequency_hz[1] - s.frequency_hz[0]
    assert np.sum(s.psd) * df == pytest.approx(np.mean(x**2), rel=1e-10)


def test_welch_psd_of_white_noise_and_amplitude_of_a_sinusoid() -> None:
    fs = 1000.0
    rng = np.random.default_rng(7)
    n = 200_000
    sigma = 0.3
    s = spectrum(rng.normal(0.0, sigma, n), fs)
    assert s.method == "welch" and s.n_averages > 20
    inner = (s.frequency_hz > 10) & (s.frequency_hz < 490)
    assert np.mean(s.psd[inner]) == pytest.approx(2 * sigma**2 / fs, rel=0.03)
    t = np.arange(n) / fs
    nper = 4096
    f0 = 100 * fs / nper  # on a bin: no scalloping loss
    sw = spectrum(1.7 * np.sin(2 * np.pi * f0 * t), fs, method="welch", nperseg=nper)
    assert sw.amplitude.max() == pytest.approx(1.7, rel=1e-3)


def test_spectrum_is_per_channel_for_2d_input() -> None:
    fs = 1000.0
    t = np.arange(4000) / fs
    x = np.stack([damped(t, 50, 0.02), damped(t, 120, 0.02), damped(t, 200, 0.02)], axis=1)
    s = spectrum(x, fs)
    assert s.amplitude.shape == (s.frequency_hz.size, 3) and s.psd.shape == s.amplitude.shape
    for c, f0 in enumerate([50, 120, 200]):
        assert s.peaks(c).frequency_hz[0] == pytest.approx(f0, rel=1e-3)
        single = spectrum(x[:, c], fs)
        np.testing.assert_allclose(single.amplitude, s.amplitude[:, c])


def test_auto_method_follows_the_record() -> None:
    fs = 2048.0
    t = np.arange(8192) / fs
    hammer = damped(t, 100, 0.01) + 1e-4 * np.random.default_rng(0).normal(size=t.size)
    ambient = np.random.default_rng(1).normal(size=t.size)
    assert classify_record(hammer) == "transient"
    assert classify_record(ambient) == "stationary"
    assert spectrum(hammer, fs).method == "transient"
    assert spectrum(ambient, fs).method == "welch"
    # a stationary sinusoid in noise is not a transient
    assert classify_record(np.sin(2 * np.pi * 30 * t) + 0.1 * ambient) == "stationary"


def test_exponential_window_value_and_damping_correction() -> None:
    w, rate = exponential_window(1001, 1000.0, 0.01)
    assert w[0] == 1.0 and w[-1] == pytest.approx(0.01)
    assert rate == pytest.approx(math.log(100.0), rel=1e-12)  # over 1 s
    # a lightly damped record that does not decay within the record: leakage without the window
    fs, f0, zeta = 1000.0, 80.0, 0.005
    t = np.arange(1000) / fs  # 1 s, the decay time 1/σ is 0.4 s: the record ends at 8 %
    x = damped(t, f0, zeta)
    s = spectrum(x, fs, method="transient", exp_window_end=0.001)
    assert s.added_decay_rate == pytest.approx(math.log(1000.0) / 0.999, rel=1e-9)  # (n-1)/fs
    p = s.peaks()
    assert p.frequency_hz[0] == pytest.approx(f0, rel=1e-3)
    assert p.damping_ratio[0] == pytest.approx(zeta, rel=0.1)


def test_spectrum_rejects_bad_input() -> None:
    with pytest.raises(InvalidParameterError):
        spectrum(np.zeros((3, 3, 3)), 100.0)
    with pytest.raises(InvalidParameterError):
        spectrum(np.array([1.0, np.nan, 2.0]), 100.0)
    with pytest.raises(InvalidParameterError):
        spectrum(np.ones(10), -1.0)
    with pytest.raises(InvalidParameterError):
        spectrum(np.ones(10), 10.0, method="fft")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError):
        spectrum(np.ones(100), 10.0, method="welch", nperseg=1000)


# ----------------------------------------------------------------------------------------------
# peaks and damping
# ----------------------------------------------------------------------------------------------
@settings(max_examples=25, deadline=None)
@given(
    f0=st.floats(min_value=20.0, max_value=400.0),
    zeta=st.floats(min_value=0.005, max_value=0.05),
)
def test_half_power_damping_within_10_percent(f0: float, zeta: float) -> None:
    fs = 2048.0
    sigma = zeta * 2 * np.pi * f0
    t = np.arange(int(10.0 / sigma * fs)) / fs  # the record holds 10 decay times
    p = spectrum(damped(t, f0, zeta), fs).peaks()
    assert len(p) == 1
    assert p.frequency_hz[0] == pytest.approx(f0, rel=5e-3)
    assert p.damping_ratio[0] == pytest.approx(zeta, rel=0.10)


@settings(max_examples=25, deadline=None)
@given(frac=st.floats(min_value=-0.5, max_value=0.5))
def test_sub_bin_frequency_of_a_sinusoid(frac: float) -> None:
    fs, n = 1000.0, 4096
    f0 = (400 + frac) * fs / n
    x = np.sin(2 * np.pi * f0 * np.arange(n) / fs)
    s = spectrum(x, fs, method="transient")  # default zero padding to 2n
    p = s.peaks()
    top = int(np.argmax(p.amplitude))
    assert abs(p.frequency_hz[top] - f0) < 0.02 * fs / n  # 2 % of the resolution fs/n
    s1 = spectrum(x, fs, method="transient", n_fft=n)  # no padding: coarser interpolation
    p1 = s1.peaks()
    assert abs(p1.frequency_hz[int(np.argmax(p1.amplitude))] - f0) < 0.2 * fs / n


def test_peaks_of_an_analytic_frf_and_nan_damping_where_unmeasurable() -> None:
    f = np.linspace(0.0, 300.0, 3001)

    def h(fn: float, z: float) -> np.ndarray:
        return 1.0 / (fn**2 - f**2 + 2j * z * fn * f)

    p = peaks(f, h(100, 0.02) + h(200, 0.01))  # complex input: its magnitude is used
    np.testing.assert_allclose(p.frequency_hz, [100 * np.sqrt(1 - 2 * 0.02**2), 200], rtol=1e-3)
    np.testing.assert_allclose(p.damping_ratio, [0.02, 0.01], rtol=0.05)
    # two close modes: the valley between them stays above the half-power level
    p2 = peaks(f, h(100, 0.05) + h(108, 0.05), prominence_db=0.1)
    assert len(p2) == 2 and np.all(np.isnan(p2.damping_ratio))
    # a half-power band narrower than two resolution cells: not measurable
    p3 = peaks(f, h(100, 0.02), resolution_hz=5.0)
    assert np.isnan(p3.damping_ratio[0])
    # power-like values use the half-power level 1/2
    pp = peaks(f, np.abs(h(100, 0.02)) ** 2, quantity="power")
    assert pp.damping_ratio[0] == pytest.approx(0.02, rel=0.05)


def test_peaks_defaults_ignore_noise_and_respect_band_and_count() -> None:
    f = np.linspace(0, 500, 5001)
    rng = np.random.default_rng(5)
    v = 1.0 + 0.05 * rng.random(f.size)  # ripple of 0.4 dB: no peaks
    assert len(peaks(f, v)) == 0
    for f0 in (100.0, 250.0, 400.0):
        v = v + 30.0 / (1 + ((f - f0) / 2.0) ** 2)
    assert np.allclose(peaks(f, v).frequency_hz, [100, 250, 400], atol=0.05)
    assert np.allclose(peaks(f, v, fmin_hz=200, fmax_hz=300).frequency_hz, [250], atol=0.05)
    assert len(peaks(f, v, max_peaks=2)) == 2
    assert len(peaks(f, np.zeros(f.size))) == 0
    with pytest.raises(InvalidParameterError):
        peaks(f[::-1], v)
    with pytest.raises(InvalidParameterError):
        peaks(f, v[:-1])


# ----------------------------------------------------------------------------------------------
# FRF
# ----------------------------------------------------------------------------------------------
def _sdof_response(force: np.ndarray, fs: float, fn: float, zeta: float) -> np.ndarray:
    """Displacement of a unit-mass oscillator, by the exact FFT convolution of a long padding."""
    n = force.size
    m = 8 * n
    f = np.fft.rfftfreq(m, 1 / fs)
    w, wn = 2 * np.pi * f, 2 * np.pi * fn
    h = 1.0 / (wn**2 - w**2 + 2j * zeta * wn * w)
    return np.fft.irfft(np.fft.rfft(force, m) * h, m)[:n]


def test_frf_of_a_hammer_hit_matches_the_oscillator() -> None:
    fs, n = 2048.0, 8192
    t = np.arange(n) / fs
    force = np.where(t < 2e-3, np.sin(np.pi * t / 2e-3), 0.0) * 100.0
    x = _sdof_response(force, fs, 60.0, 0.03)
    res = frf(force, x, fs)
    assert res.method == "transient" and res.n_averages == 1
    w, wn = 2 * np.pi * res.frequency_hz, 2 * np.pi * 60.0
    exact = 1.0 / (wn**2 - w**2 + 2j * 0.03 * wn * w)
    band = (res.frequency_hz > 5) & (res.frequency_hz < 300)
    np.testing.assert_allclose(res.h1[band], exact[band], rtol=2e-3)
    np.testing.assert_allclose(res.h2[band], exact[band], rtol=2e-3)
    np.testing.assert_allclose(res.coherence[band], 1.0, atol=1e-9)  # one average


def test_frf_of_several_noisy_hits_h1_below_h2_and_coherence() -> None:
    fs, n, hits = 1024.0, 2048, 8
    rng = np.random.default_rng(11)
    t = np.arange(n) / fs
    f_hits = np.stack(
        [np.where(t < 3e-3, np.sin(np.pi * t / 3e-3), 0.0) * (1 + 0.2 * i) for i in range(hits)]
    )
    x_clean = np.stack([_sdof_response(f_hits[i], fs, 80.0, 0.02) for i in range(hits)])
    x = x_clean + 2e-7 * rng.normal(size=x_clean.shape)
    res = frf(f_hits, np.stack([x, 2 * x], axis=-1), fs, force_window_s=0.01)
    assert res.h1.shape == (res.frequency_hz.size, 2) and res.n_averages == hits
    ok = np.isfinite(res.h1[:, 0]) & np.isfinite(res.h2[:, 0])
    assert np.all(np.abs(res.h1[ok, 0]) <= np.abs(res.h2[ok, 0]) * (1 + 1e-9))
    k80 = int(np.argmin(np.abs(res.frequency_hz - 80.0)))
    assert res.coherence[k80, 0] > 0.99
    assert np.min(res.coherence[(res.frequency_hz > 300), 0]) < 0.9  # noise dominates
    np.testing.assert_allclose(res.h1[:, 1], 2 * res.h1[:, 0], rtol=1e-9)


def test_frf_welch_for_random_excitation() -> None:
    fs = 1000.0
    rng = np.random.default_rng(2)
    force = rng.normal(size=200_000)
    b, a = scipy.signal.iirpeak(120.0, 30.0, fs=fs)
    x = scipy.signal.lfilter(b, a, force)
    res = frf(force, x, fs)
    assert res.method == "welch" and res.n_averages > 20
    _, h_true = scipy.signal.freqz(b, a, worN=res.frequency_hz, fs=fs)
    p = peaks(res.frequency_hz, res.h1)
    top = int(np.argmax(p.amplitude))
    assert p.frequency_hz[top] == pytest.approx(120.0, abs=0.2)
    band = (res.frequency_hz > 60) & (res.frequency_hz < 200)
    np.testing.assert_allclose(np.abs(res.h1[band]), np.abs(h_true[band]), rtol=0.05)
    assert np.all(res.coherence[band] > 0.95)


def test_frf_rejects_bad_shapes() -> None:
    with pytest.raises(InvalidParameterError):
        frf(np.ones(10), np.ones(11), 10.0)
    with pytest.raises(InvalidParameterError):
        frf(np.zeros(10), np.ones(10), 10.0)
    with pytest.raises(InvalidParameterError):
        frf(np.ones((2, 3, 4)), np.ones((2, 3, 4)), 10.0)


def test_frf_refuses_complex_records_rather_than_dropping_the_imaginary_part() -> None:
    with pytest.raises(InvalidParameterError, match="real"):
        frf(np.ones(16) * (1 + 1j), np.ones(16), 10.0)
    with pytest.raises(InvalidParameterError, match="real"):
        frf(np.ones(16), np.ones(16) * 1j, 10.0)
    h = frf([1.0, 0.0, 0.0, 0.0], [[0.0], [1.0], [0.0], [0.0]], 4.0)  # nested lists are records too
    assert h.h1.shape == (5, 1)


def test_force_window_keeps_the_pulse_only() -> None:
    f = np.zeros(1000)
    f[100:105] = [1, 3, 5, 3, 1]
    f[600] = 0.5  # a later bounce / noise
    w = force_window(f, 1000.0, 0.01)
    assert w[102] == 1.0 and w[92] == 1.0 and w[112] == 1.0 and w[113] == 0.0 and w[600] == 0.0


# ----------------------------------------------------------------------------------------------
# cross-correlation delay
# ----------------------------------------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(delay=st.floats(min_value=-40.0, max_value=40.0), seed=st.integers(0, 1000))
def test_sub_sample_delay_of_band_limited_noise(delay: float, seed: int) -> None:
    n, fs = 2048, 1000.0
    spec, f = band_limited_noise(n, seed)
    a = np.fft.irfft(spec, n)
    b = shifted(spec, f, n, delay)
    d, inverted, coef = cross_correlation_delay(a, b, fs)
    assert abs(d * fs - delay) < 0.02
    assert not inverted and 0.9 < coef <= 1.0
    d_rev, _, _ = cross_correlation_delay(b, a, fs)
    assert d_rev == pytest.approx(-d, abs=0.02 / fs)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(n=st.integers(8, 300), seed=st.integers(0, 2**31 - 1))
def test_cross_correlation_is_the_normalised_definition(n: int, seed: int) -> None:
    # the oracle: numpy's direct sum of the demeaned records over their norms, lag k at index n-1+k
    rng = np.random.default_rng(seed)
    a, b, fs = rng.normal(size=n), rng.normal(size=n), 250.0
    lag_s, c = cross_correlation(a, b, fs)
    x, y = a - a.mean(), b - b.mean()
    direct = np.correlate(y, x, mode="full") / math.sqrt(np.dot(x, x) * np.dot(y, y))
    np.testing.assert_allclose(c, direct, atol=1e-12)
    np.testing.assert_array_equal(lag_s, np.arange(-(n - 1), n) / fs)
    assert np.all(np.abs(c) <= 1 + 1e-12)
    # the delay is within a sample of the function's extreme (searched over half the record)
    window = np.abs(lag_s) <= (n // 2) / fs
    extreme = lag_s[window][np.argmax(np.abs(c[window]))]
    assert abs(cross_correlation_delay(a, b, fs).delay_s - extreme) <= 1 / fs + 1e-12
    with pytest.raises(InvalidParameterError, match=r"^a is constant: "):
        cross_correlation(np.ones(n), b, fs)
    # the record that is, and what it is (without demeaning a constant record is fine, zeros are not)
    with pytest.raises(InvalidParameterError, match=r"^b is constant: "):
        cross_correlation(a, np.full(n, 3.0), fs)
    with pytest.raises(InvalidParameterError, match=r"^b is all zeros: "):
        cross_correlation(a, np.zeros(n), fs, demean=False)
    assert cross_correlation(a, np.full(n, 3.0), fs, demean=False).coefficient.size == 2 * n - 1
    with pytest.raises(InvalidParameterError, match="equal length"):
        cross_correlation(a, b[:-1], fs)


def test_delay_of_0_2_samples_and_inversion() -> None:
    n, fs = 2048, 2000.0
    spec, f = band_limited_noise(n, 42)
    a = np.fft.irfft(spec, n)
    b = -0.5 * shifted(spec, f, n, 0.2)
    res = cross_correlation_delay(a, b, fs)
    delay_s, inverted, coefficient = res  # unpacks as a 3-tuple
    assert delay_s * fs == pytest.approx(0.2, abs=0.01)
    assert inverted is True and coefficient == pytest.approx(-1.0, abs=1e-3)
    assert res.delay_s == delay_s


def test_delay_of_a_hammer_like_transient_and_search_window() -> None:
    fs = 5000.0
    t = np.arange(5000) / fs
    a = damped(t, 150, 0.05, t0=0.01)
    b = 0.3 * damped(t, 150, 0.05, t0=0.0253)
    d = cross_correlation_delay(a, b, fs, max_delay_s=0.02)
    assert d.delay_s == pytest.approx(0.0153, abs=0.02 / fs)
    with pytest.raises(InvalidParameterError):
        cross_correlation_delay(np.ones(10), np.arange(10.0), fs)  # constant after demeaning
    with pytest.raises(InvalidParameterError):
        cross_correlation_delay(np.ones(10), np.ones(9), fs)


# ----------------------------------------------------------------------------------------------
# arrival times
# ----------------------------------------------------------------------------------------------
def test_arrival_time_sub_sample_exact_for_a_ramp() -> None:
    fs = 1000.0
    t = np.arange(200) / fs
    ref = np.where(t <= 0.005, t / 0.005, np.exp(-(t - 0.005) / 0.01))  # peak 1 at 5 ms
    slope = 2.0  # per s
    d = 0.0503
    late = np.where(t > d, slope * (t - d), 0.0)
    arr = arrival_times(np.stack([ref, late], axis=1), fs, front_fraction=0.05)
    # threshold 0.05 * 1 (the running peak is 1 by then): 2 (t - d) = 0.05
    assert arr.time_s[1] == pytest.approx(d + 0.05 / slope, abs=1e-9)
    assert arr.delay_s[0] == 0.0
    assert arr.delay_s[1] == pytest.approx(arr.time_s[1] - arr.time_s[0])
    assert arr.noise_floor[1] == 0.0  # noiseless: exactly the kernel's definition


def test_arrival_times_of_delayed_waves_and_never_reached() -> None:
    fs = 20000.0
    t = np.arange(4000) / fs
    ref = damped(t, 100, 0.05)
    x = np.stack([ref, 0.5 * damped(t, 100, 0.05, 0.015), np.zeros_like(t)], axis=1)
    arr = arrival_times(x, fs, t0=-0.001)
    # 0.5 sin(ω τ) reaches 0.05 * peak-so-far (1 * e^-..) shortly after 15 ms
    assert 0.015 < arr.delay_s[1] < 0.0155
    assert np.isnan(arr.time_s[2]) and np.isnan(arr.delay_s[2])
    # the hit channel: between sample 0 (zero) and 1 it reaches 5 % of itself
    assert arr.time_s[0] == pytest.approx(-0.001 + 0.05 / fs, abs=1e-12)


def test_noise_floor_raises_the_threshold() -> None:
    fs = 10000.0
    rng = np.random.default_rng(4)
    t = np.arange(5000) / fs
    hit = 0.1
    sig = np.stack(
        [damped(t, 100, 0.02, hit), 0.8 * damped(t, 100, 0.02, hit + 0.012), np.zeros_like(t)],
        axis=1,
    )
    noise = 0.003 * rng.normal(size=sig.shape)
    x = sig + noise + 0.3  # and a sensor offset
    arr = arrival_times(x, fs)
    assert arr.pretrigger_samples > 500  # found the quiet part before the hit
    np.testing.assert_allclose(arr.noise_rms, 0.003, rtol=0.15)
    np.testing.assert_allclose(arr.noise_floor, 5 * arr.noise_rms)
    assert arr.time_s[0] == pytest.approx(hit, abs=0.002)
    assert arr.delay_s[1] == pytest.approx(0.012, abs=0.002)
    assert np.isnan(arr.time_s[2])  # pure noise never "arrives" above the floor
    # without the floor the noise channel "arrives" at once: the floor is what prevents it
    no_floor = arrival_times(x - 0.3, fs, pretrigger_s=0.0)
    assert no_floor.time_s[2] <= no_floor.time_s[0] + 0.001
    given_floor = arrival_times(x, fs, pretrigger_s=0.1, noise_floor=[0.02, 0.02, 1.0])
    assert np.isnan(given_floor.time_s[2]) and given_floor.pretrigger_samples == 1000


def test_arrival_times_rejects_bad_input() -> None:
    with pytest.raises(InvalidParameterError):
        arrival_times(np.zeros((10, 2)), 100.0)
    with pytest.raises(InvalidParameterError):
        arrival_times(np.ones((10, 2)), 100.0, front_fraction=1.5)
    with pytest.raises(InvalidParameterError):
        arrival_times(np.ones((10, 2)), 100.0, reference=2)


# ----------------------------------------------------------------------------------------------
# nodes
# ----------------------------------------------------------------------------------------------
def test_sensors_near_nodes_of_ring_modes() -> None:
    """Modes cos(n θ) of a ring hit at θ = 0; sensors at 0, 30, 90, 180 degrees."""
    fs = 2048.0
    t = np.arange(int(2 * fs)) / fs
    angles = np.deg2rad([0.0, 30.0, 90.0, 180.0])
    freqs = {1: 82.0, 2: 114.0, 3: 136.0, 4: 160.0}
    x = np.zeros((t.size, angles.size))
    for n, fn in freqs.items():
        shape = np.cos(n * angles)
        shape[np.abs(shape) < 1e-12] = 0.0
        x += np.outer(damped(t, fn, 0.01), shape)
    s = spectrum(x, fs)
    nm = near_nodes(s.frequency_hz, s.amplitude)
    assert np.allclose(nm.frequency_hz, sorted(freqs.values()), atol=0.2)
    found = {(round(fr), ch) for fr, ch in nm.pairs()}
    # cos(1·90°) = 0, cos(3·30°) = 0, cos(3·90°) = 0: exactly these are nodes
    assert found == {(82, 2), (136, 1), (136, 2)}
    assert nm.level_db.shape == (4, 4) and np.all(nm.level_db <= 0.0)


# ----------------------------------------------------------------------------------------------
# analyze_records
# ----------------------------------------------------------------------------------------------
def test_analyze_time_records_with_force() -> None:
    fs = 4096.0
    t = np.arange(4096) / fs
    resp = [damped(t, 90, 0.02, 0.0), -damped(t, 90, 0.02, 0.0151), damped(t, 90, 0.02, 0.008)]
    force = np.zeros_like(t)
    force[0] = 0.01 * fs
    recs = Records(
        [Record(f"element {i}", t, r, unit="m/s^2") for i, r in zip((0, 36, 18), resp, strict=True)]
        + [Record("hammer force", t, force, unit="N")]
    )
    out = analyze_records(recs)
    json.dumps(out, allow_nan=False)  # JSON-ready, no NaN
    assert out["fs_hz"] == pytest.approx(fs)
    assert out["channels"] == ["element 0", "element 36", "element 18"]
    assert out["force_channel"] == "hammer force"
    assert out["spectrum_method"] == "transient"
    assert len(out["peaks_hz"]) == 3
    assert all(p == pytest.approx([90.0], abs=0.2) for p in out["peaks_hz"])
    assert len(out["delays_ms"]) == 2
    assert out["delays_ms"][0] == pytest.approx(15.1, abs=0.05)
    assert out["delays_ms"][1] == pytest.approx(8.0, abs=0.05)
    assert out["inverted"] == [True, False]
    assert out["arrival_ms"][0] == 0.0 and 15.1 < out["arrival_ms"][1] < 15.5
    assert out["frf_peaks_hz"][0] == pytest.approx([90.0], abs=0.5)


def test_analyze_needs_a_sample_rate_for_sample_abscissa() -> None:
    x = np.sin(np.arange(100.0))
    recs = Records([Record("a", np.arange(100.0), x, abscissa_unit="sample")])
    with pytest.raises(InvalidParameterError, match="fs_hz"):
        analyze_records(recs)
    assert analyze_records(recs, fs_hz=100.0)["fs_hz"] == 100.0


def test_analyze_frequency_records_has_no_delays() -> None:
    f = np.linspace(0, 300, 601)
    h = 1.0 / (100.0**2 - f**2 + 2j * 0.02 * 100.0 * f)
    recs = Records([Record("H", f, h, kind="frf", abscissa_unit="Hz")])
    out = analyze_records(recs)
    json.dumps(out, allow_nan=False)
    assert out["kind"] == "frf" and out["delays_ms"] is None and out["fs_hz"] is None
    assert out["peaks_hz"][0] == pytest.approx([100.0], abs=0.1)


# ----------------------------------------------------------------------------------------------
# real data
# ----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def steel() -> np.ndarray:
    if not STEEL.is_file():
        pytest.skip(f"real data not found: {STEEL}")
    return np.asarray(np.load(STEEL), dtype=np.float64)


# The steel frame's modes as this analysis finds them in every channel (0.0625 Hz resolution)
STEEL_MODES_HZ = [2.10, 4.02, 6.68, 7.62, 9.67]


@needs_steel
def test_steel_frame_spectrum_peaks(steel: np.ndarray) -> None:
    s = spectrum(steel, 256.0)
    assert s.method == "welch"  # ambient record: averaged
    assert s.resolution_hz == pytest.approx(0.0625)
    for c in range(6):
        found = s.peaks(c).frequency_hz
        hits = [f0 for f0 in STEEL_MODES_HZ if np.min(np.abs(found - f0)) < s.resolution_hz]
        assert len(hits) >= 4, (c, found)
    # the lowest mode of the frame as every channel shows it
    pooled = spectrum(steel[:, :5], 256.0)
    nm = near_nodes(pooled.frequency_hz, pooled.amplitude)
    assert np.min(np.abs(nm.frequency_hz - 2.10)) < 0.0625


@needs_steel
@pytest.mark.parametrize("variant", ["first half", "second half", "decimated by 2"])
def test_steel_frame_peaks_stable_under_resolution(steel: np.ndarray, variant: str) -> None:
    fine = spectrum(steel, 256.0)
    if variant == "first half":
        coarse = spectrum(steel[: steel.shape[0] // 2], 256.0)
    elif variant == "second half":
        coarse = spectrum(steel[steel.shape[0] // 2 :], 256.0)
    else:
        coarse = spectrum(scipy.signal.decimate(steel, 2, axis=0), 128.0)
    bin_hz = coarse.frequency_hz[1] - coarse.frequency_hz[0]
    checked = 0
    for c in range(6):
        pf = fine.peaks(c)
        pc = coarse.peaks(c, prominence_db=15.0, fmax_hz=50.0)
        for f0 in pc.frequency_hz:
            assert np.min(np.abs(pf.frequency_hz - f0)) < bin_hz, (c, f0, pf.frequency_hz)
            checked += 1
    assert checked >= 20


@needs_uff
@pytest.mark.parametrize("point", [1, 2, 3])
def test_hammer_frf_peaks_and_stability(point: int) -> None:
    rec = read_records(UFF_DIR / f"meas_point_{point}.txt")[0]
    assert rec.kind == "frf" and rec.is_complex and len(rec) == 1001
    p = peaks(rec.abscissa, rec.values, fmin_hz=10.0)
    expected = [51.6, 142.0, 278.8, 460.3, 687.0, 958.6]
    np.testing.assert_allclose(p.frequency_hz, expected, atol=0.5)
    # the peaks are narrower than 2 Hz: half-power damping is not resolved at 1 Hz spacing
    assert np.all(np.isnan(p.damping_ratio))
    coarse = peaks(rec.abscissa[::2], rec.values[::2], fmin_hz=10.0)
    assert len(coarse) == len(p)
    assert np.all(np.abs(coarse.frequency_hz - p.frequency_hz) < 2.0)  # the coarser bin


@needs_uff
def test_analyze_real_frf_file() -> None:
    out = analyze_records(read_records(UFF_DIR / "meas_point_2.txt"))
    json.dumps(out, allow_nan=False)
    assert out["kind"] == "frf" and out["delays_ms"] is None
    assert out["peaks_hz"][0] == pytest.approx([51.6, 142.0, 278.8, 460.3, 687.0, 958.6], abs=0.5)


@needs_steel
def test_analyze_real_ambient_record(tmp_path: Path) -> None:
    out = analyze_records(read_records(STEEL, fs_hz=256.0))
    json.dumps(out, allow_nan=False)
    assert out["fs_hz"] == 256.0 and out["spectrum_method"] == "welch"
    assert len(out["channels"]) == 6 and len(out["delays_ms"]) == 5
    assert out["arrival_ms"] is None  # ambient: no hit to time
    assert any(abs(f - 2.10) < 0.07 for f in out["mode_peaks_hz"])


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scale=st.floats(min_value=1e-6, max_value=1e6), seed=st.integers(0, 100))
def test_peaks_and_delays_do_not_depend_on_scale(scale: float, seed: int) -> None:
    n, fs = 1024, 1000.0
    spec, f = band_limited_noise(n, seed, 0.2)
    a = np.fft.irfft(spec, n)
    b = shifted(spec, f, n, 7.3)
    d1 = cross_correlation_delay(a, b, fs)
    d2 = cross_correlation_delay(scale * a, scale * b, fs)
    assert d1.delay_s == pytest.approx(d2.delay_s, abs=1e-6 / fs)
    t = np.arange(4096) / fs
    rng = np.random.default_rng(seed)
    x = damped(t, 80, 0.02) + 0.5 * damped(t, 210, 0.01) + 1e-3 * rng.normal(size=t.size)
    s1 = spectrum(x, fs).peaks()
    s2 = spectrum(scale * x, fs).peaks()
    np.testing.assert_allclose(s1.frequency_hz, s2.frequency_hz, rtol=1e-9)
    np.testing.assert_allclose(s1.damping_ratio, s2.damping_ratio, rtol=1e-9)


@pytest.mark.parametrize(("prominence_db", "found"), [(9.7, False), (10.3, True)])
def test_peaks_default_prominence_is_10_db_of_amplitude(prominence_db: float, found: bool) -> None:
    # a bump standing `prominence_db` (20·log10 of the amplitude ratio) over a flat floor of 1
    f = np.linspace(0.0, 200.0, 2001)
    v = 1.0 + (10.0 ** (prominence_db / 20.0) - 1.0) * np.exp(-(((f - 100.0) / 2.0) ** 2))
    assert (len(peaks(f, v)) == 1) is found
    # the same bump as power (10·log10) stands half as many dB: never a peak at the default
    assert len(peaks(f, v, quantity="power")) == 0


def test_peaks_band_edges_are_inclusive_and_float32_grids_are_uniform() -> None:
    f = np.linspace(0.0, 200.0, 2001)
    v = 1.0 + 30.0 / (1 + ((f - 100.0) / 2.0) ** 2)
    assert len(peaks(f, v, fmin_hz=100.0, fmax_hz=100.0)) == 1
    # a grid stored in single precision (as in many measurement files) is uniform to its rounding
    f32 = np.linspace(0.0, 2000.0, 20001).astype(np.float32).astype(np.float64)
    v32 = 1.0 + 30.0 / (1 + ((f32 - 1000.0) / 2.0) ** 2)
    assert peaks(f32, v32).frequency_hz[0] == pytest.approx(1000.0, abs=0.01)
    bent = f.copy()
    bent[1000:] += 0.01  # one step 10 % wider
    with pytest.raises(InvalidParameterError, match="uniformly spaced"):
        peaks(bent, v)


def test_peaks_of_a_zero_padded_spectrum_sit_on_the_curve_maximum() -> None:
    # bins 10x finer than the stated resolution: the peak is found on the envelope and placed back on
    # the highest bin of the curve itself, not a bin beside it
    f = np.linspace(0.0, 200.0, 2001)
    h = np.abs(1.0 / (100.3**2 - f**2 + 2j * 0.02 * 100.3 * f))
    p = peaks(f, h, resolution_hz=1.0)
    assert p.frequency_hz[0] == pytest.approx(100.3 * math.sqrt(1 - 2 * 0.02**2), abs=0.02)
    assert p.damping_ratio[0] == pytest.approx(0.02, rel=0.05)


def test_peaks_min_distance_keeps_the_higher_of_two_close_peaks_and_empty_is_empty() -> None:
    f = np.linspace(0.0, 200.0, 2001)
    v = 1.0 + 30.0 / (1 + ((f - 100.0) / 0.5) ** 2) + 20.0 / (1 + ((f - 105.0) / 0.5) ** 2)
    assert np.allclose(peaks(f, v).frequency_hz, [100.0, 105.0], atol=0.05)
    assert np.allclose(peaks(f, v, min_distance_hz=10.0).frequency_hz, [100.0], atol=0.05)
    assert np.allclose(peaks(f, v, min_distance_hz=4.0).frequency_hz, [100.0, 105.0], atol=0.05)
    none = peaks(f, np.zeros(f.size))
    sizes = {a.size for a in (none.frequency_hz, none.amplitude, none.damping_ratio, none.index)}
    assert sizes == {0} and none.prominence_db.size == 0
