"""First arrivals under noise, mode peaks clear of the noise floor, and bad-hit flags (issue 13, items 3,
4 and 7): virtual measurements of held-out tyres against the kernel's own noiseless numbers."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring.errors import InvalidParameterError
from tyre_ring.measure import virtual_measurement
from tyre_ring.signal import (
    frf,
    frf_noise_floor,
    front_arrivals,
    hit_quality,
    mode_peaks,
    record_noise_rms,
)

SENSORS = [0, 9, 18, 36]
MASS = 0.05


def held_out_tyre(
    diameter: float, s_f: float, s_n: float, s_b: float = 0.0, zeta: float = 0.02, n: int = 72
) -> tr.Tyre:
    """A uniform tyre from its stiffnesses per mass [1/s²], with damping ratio ζ at orders 1 and 8
    (mass- plus stiffness-proportional)."""
    w1 = math.sqrt(float(tr.dispersion.order_stiffness(s_f, s_n, 1, n, s_b)))
    w8 = math.sqrt(float(tr.dispersion.order_stiffness(s_f, s_n, 8, n, s_b)))
    alpha, beta = 2 * zeta * w1 * w8 / (w1 + w8), 2 * zeta / (w1 + w8)
    return tr.Tyre(
        n_elements=n,
        diameter=diameter,
        mass=MASS,
        s_f=s_f * MASS,
        s_n=s_n * MASS,
        s_b=s_b * MASS,
        d_f=(alpha + beta * s_f) * MASS,
        d_n=beta * s_n * MASS,
    )


def measured(
    tyre: tr.Tyre,
    *,
    pulse_s: float,
    duration: float,
    fs: float,
    noise: float,
    seed: int,
    pretrigger_s: float = 0.01,
    anti_alias: bool | str = True,
    sensors: list[int] = SENSORS,
) -> tuple[tr.Run, tr.io.Records]:
    run = tr.simulate(
        tyre,
        tr.Hammer(element=0, impulse=0.01, duration=pulse_s),
        duration=duration,
        sensors=sensors,
        integrator="exact",
        dt=min(1.0 / (16.0 * fs), pulse_s / 20.0),
    )
    rec = virtual_measurement(
        run,
        fs,
        noise=noise * float(np.abs(run.acceleration).max()),
        seed=seed,
        pretrigger_s=pretrigger_s,
        anti_alias=anti_alias,
    )
    return run, rec


# the issue's tyre and two more over the stated family (with bending, stiff and soft belts)
CASES = [
    # (D, S_f/m, S_n/m, S_b/m, zeta, pulse, fs, noise, anti-alias)
    (0.632, 3.1e5, 5.4e6, 0.0, 0.02, 3e-4, 8192.0, 0.002, True),
    (0.58, 1.7e5, 7.0e6, 3.5e5, 0.035, 4e-4, 4096.0, 0.01, True),
    (0.68, 3.6e5, 4.3e6, 0.0, 0.03, 2.2e-4, 8192.0, 0.01, "causal"),
]


@pytest.mark.parametrize("case", CASES)
def test_front_arrivals_within_3_percent_of_the_kernels_noiseless_arrival(case: tuple) -> None:
    d, s_f, s_n, s_b, zeta, pulse, fs, noise, aa = case
    run, rec = measured(
        held_out_tyre(d, s_f, s_n, s_b, zeta),
        pulse_s=pulse,
        duration=0.07,
        fs=fs,
        noise=noise,
        seed=3,
        anti_alias=aa,
    )
    x = rec.select(kind="time").stack()[:, :4]
    fa = front_arrivals(
        x,
        rec.fs_hz,
        elements=SENSORS,
        t0=float(rec[0].abscissa[0]),
        pretrigger_s=0.01,
        anti_alias="causal" if aa == "causal" else "zero-phase",
    )
    assert fa.method == "ring-fit"
    truth = run.arrival_time[1:]
    # the kernel's arrival after the hit, on the records' axis (the hit at t = 0) and after the
    # fitted hit's start
    np.testing.assert_allclose(fa.time_s[1:], truth, rtol=0.03)
    np.testing.assert_allclose(fa.delay_s[3], truth[2], rtol=0.03)
    assert np.all(np.isfinite(fa.uncertainty_s)) and np.all(fa.uncertainty_s[1:] > 0.0)
    # the fitted ring is the measured one (the belt's speed sets the arrival)
    assert fa.model is not None
    assert fa.model.s_n_per_mass == pytest.approx(s_n, rel=0.05)


def test_a_stiff_bending_ring_is_timed_within_3_percent_noiseless_and_noisy() -> None:
    """Issue 13's bending shortfall: a start grid without bending led the fit of this ring (S_b/m
    4.5e5 s⁻², 16 kHz, sensors 0/18/36/54) into a bending-free basin (S_f/m ~3x, S_b/m 0) that read
    the opposite point 6 % early even without noise. Every order of the ring lies inside the records'
    band (order 36 at ~850 Hz, the fit's band at 4.5 kHz): the records hold the bending, and the fit
    must find it."""
    sensors = [0, 18, 36, 54]
    d_f = 2.0 * 0.01 * math.sqrt(3.32e5)  # ζ 1 % at order 0, little stiffness damping
    tyre = tr.Tyre(
        diameter=0.69,
        mass=MASS,
        s_f=MASS * 3.32e5,
        s_n=MASS * 5.26e6,
        s_b=MASS * 4.49e5,
        d_f=MASS * d_f,
        d_n=MASS * 0.02 * d_f,
    )
    for noise in (0.0, 0.009):
        run, rec = measured(
            tyre, pulse_s=2.1e-4, duration=0.06, fs=16384.0, noise=noise, seed=1, sensors=sensors
        )
        x = rec.select(kind="time").stack()
        fa = front_arrivals(x[:, :4], rec.fs_hz, elements=sensors, t0=-0.01, pretrigger_s=0.01, force=x[:, 4])
        truth = run.arrival_time[2]
        assert fa.delay_s[2] == pytest.approx(truth, rel=0.03)
        assert abs(fa.delay_s[2] - truth) <= 2.0 * fa.uncertainty_s[2]
        assert fa.model is not None
        assert fa.model.s_b_per_mass == pytest.approx(4.49e5, rel=0.1)


def test_threshold_on_acceleration_is_late_and_the_fit_is_not() -> None:
    """The issue's finding, kept as an oracle: a threshold on the noisy acceleration reads the
    opposite point's arrival late by more than 10 %."""
    run, rec = measured(
        held_out_tyre(0.632, 3.1e5, 5.4e6), pulse_s=3e-4, duration=0.07, fs=8192.0, noise=0.002, seed=1
    )
    x = rec.stack()[:, :4]
    late = tr.signal.arrival_times(x, rec.fs_hz, t0=-0.01, pretrigger_s=0.01)
    assert late.time_s[3] > 1.1 * run.arrival_time[3]


def test_stated_uncertainty_covers_the_error_over_noise_realisations() -> None:
    tyre = held_out_tyre(0.6, 2.5e5, 6.0e6, zeta=0.02)
    covered, errors = 0, []
    for seed in range(6):
        run, rec = measured(tyre, pulse_s=3e-4, duration=0.06, fs=4096.0, noise=0.01, seed=seed)
        fa = front_arrivals(rec.stack()[:, :4], rec.fs_hz, elements=SENSORS, t0=-0.01, pretrigger_s=0.01)
        err = abs(fa.time_s[3] - run.arrival_time[3])
        errors.append(err / run.arrival_time[3])
        covered += err <= 2.0 * fa.time_uncertainty_s[3]
    assert max(errors) < 0.03
    assert covered >= 5, f"2-sigma coverage {covered}/6"


def test_integrate_fallback_on_a_clean_record_and_its_limits() -> None:
    run, rec = measured(
        held_out_tyre(0.632, 3.1e5, 5.4e6), pulse_s=3e-4, duration=0.05, fs=8192.0, noise=0.0, seed=0
    )
    fa = front_arrivals(rec.stack()[:, :4], rec.fs_hz, t0=-0.01, pretrigger_s=0.01)
    assert fa.method == "integrate" and fa.model is None
    np.testing.assert_allclose(fa.time_s[1:], run.arrival_time[1:], rtol=0.03)


def test_front_arrivals_bad_input() -> None:
    x = np.random.default_rng(0).normal(size=(2000, 4))
    with pytest.raises(InvalidParameterError, match="elements"):
        front_arrivals(x, 8192.0, method="ring-fit")
    with pytest.raises(InvalidParameterError, match="4 channels"):
        front_arrivals(x, 8192.0, elements=[0, 9, 18])
    with pytest.raises(InvalidParameterError, match="front_fraction"):
        front_arrivals(x, 8192.0, front_fraction=1.5)
    with pytest.raises(InvalidParameterError, match="anti_alias"):
        front_arrivals(x, 8192.0, elements=SENSORS, anti_alias="brickwall")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="constant"):
        front_arrivals(np.zeros((2000, 2)), 8192.0)
    with pytest.raises(InvalidParameterError, match="too short"):
        front_arrivals(x[:100], 8192.0, elements=SENSORS)
    with pytest.raises(InvalidParameterError, match="away from the hit"):
        front_arrivals(x, 8192.0, elements=[0, 0, 0, 0])
    with pytest.raises(InvalidParameterError, match="reference"):
        front_arrivals(x, 8192.0, reference=7)
    with pytest.raises(InvalidParameterError):
        front_arrivals(np.full((2000, 2), np.nan), 8192.0)


def test_mode_peaks_finds_the_orders_and_nothing_below_the_lowest_mode_or_in_the_noise() -> None:
    """The issue's tyre: 0.3 s at 8192 Hz with 0.2 % noise. Orders 1-8 are found (order 0 merges with
    order 1 at this resolution), nothing below order 0 and nothing above the ring's highest mode."""
    tyre = held_out_tyre(0.632, 3.1e5, 5.4e6)
    _, rec = measured(tyre, pulse_s=3e-4, duration=0.3, fs=8192.0, noise=0.002, seed=0, pretrigger_s=0.0)
    x = rec.stack()
    fs = rec.fs_hz
    h = frf(x[:, 4], x[:, :4], fs)
    floor = frf_noise_floor(x[:, 4], record_noise_rms(x[:, :4], fs), fs)
    mp = mode_peaks(h.frequency_hz, h.h1, noise_floor=floor, resolution_hz=h.resolution_hz, fmax_hz=fs / 2.56)
    model = tr.modes(tyre).damped_frequency_hz
    for order in range(1, 9):
        assert np.min(np.abs(mp.frequency_hz - model[order])) <= 1.5 * h.resolution_hz, order
    assert np.all(mp.frequency_hz >= model[0] - 1.5 * h.resolution_hz)
    assert np.all(mp.frequency_hz <= model.max() + 1.5 * h.resolution_hz)
    assert np.all((mp.confidence > 0.0) & (mp.confidence <= 1.0))
    assert mp.indicator.shape == mp.floor.shape == h.frequency_hz.shape


def test_mode_peaks_of_a_clean_analytic_frf_and_of_pure_noise() -> None:
    f = np.linspace(0.0, 600.0, 6001)
    modes = (95.0, 140.0, 210.0)
    h = np.stack(
        [
            sum(np.cos(k * a) / (f0**2 - f**2 + 2j * 0.02 * f0 * f) for k, f0 in enumerate(modes))
            for a in (0.0, 0.8)
        ],
        axis=1,
    )
    rng = np.random.default_rng(2)
    sigma = 1e-7
    noisy = h + sigma * (rng.normal(size=h.shape) + 1j * rng.normal(size=h.shape))
    mp = mode_peaks(f, noisy, noise_floor=np.full(h.shape, sigma * math.sqrt(2.0)))
    np.testing.assert_allclose(mp.frequency_hz, modes, atol=0.5)
    np.testing.assert_allclose(mp.damping_ratio, 0.02, rtol=0.2)
    only_noise = sigma * (rng.normal(size=h.shape) + 1j * rng.normal(size=h.shape))
    assert len(mode_peaks(f, only_noise, noise_floor=np.full(h.shape, sigma * math.sqrt(2.0)))) == 0


def test_mode_peaks_bad_input() -> None:
    f = np.linspace(0.0, 100.0, 101)
    with pytest.raises(InvalidParameterError, match="shape"):
        mode_peaks(f, np.ones((50, 2)))
    with pytest.raises(InvalidParameterError, match="NaN"):
        mode_peaks(f, np.full(101, np.nan))
    with pytest.raises(InvalidParameterError, match="noise_floor"):
        mode_peaks(f, np.ones(101), noise_floor=-1.0)
    with pytest.raises(InvalidParameterError, match="band"):
        mode_peaks(f, np.ones(101), fmin_hz=200.0)


def _half_sine(t: np.ndarray, start: float, duration: float) -> np.ndarray:
    inside = (t >= start) & (t <= start + duration)
    return np.where(inside, np.sin(np.pi * (t - start) / duration), 0.0)


def test_hit_quality_flags_double_and_clipped_hits_and_passes_a_clean_one() -> None:
    fs = 8192.0
    t = np.arange(4096) / fs
    clean = 50.0 * _half_sine(t, 0.01, 4e-4)
    q = hit_quality(clean, fs)
    assert q.ok and not q.clipped and not q.double_hit
    assert q.peak == pytest.approx(50.0, rel=0.15)  # the highest sample
    assert q.duration_s == pytest.approx(4e-4, rel=0.25)
    double = clean + 20.0 * _half_sine(t, 0.013, 4e-4)
    qd = hit_quality(double, fs)
    assert qd.double_hit and not qd.ok and "double" in qd.message
    assert qd.second_hit_s == pytest.approx(3e-3, abs=2.0 / fs)
    assert hit_quality(np.minimum(50.0 * _half_sine(t, 0.01, 2e-3), 40.0), fs).clipped
    response = np.stack(
        [np.sin(2 * np.pi * 100 * t), np.clip(3.0 * np.sin(2 * np.pi * 100 * t), -2.0, 2.0)], axis=1
    )
    assert hit_quality(clean, fs, responses=response).clipped_channels == (1,)


def test_hit_quality_of_a_virtual_measurement_is_clean() -> None:
    _, rec = measured(
        held_out_tyre(0.632, 3.1e5, 5.4e6), pulse_s=3e-4, duration=0.05, fs=8192.0, noise=0.002, seed=0
    )
    x = rec.stack()
    q = hit_quality(x[:, 4], rec.fs_hz, responses=x[:, :4])
    assert q.ok, q.message
    assert q.duration_s == pytest.approx(3e-4, rel=0.5)  # widened by the anti-alias filter


def test_hit_quality_bad_input() -> None:
    with pytest.raises(InvalidParameterError, match="constant"):
        hit_quality(np.zeros(100), 1000.0)
    with pytest.raises(InvalidParameterError):
        hit_quality(np.ones(100), -1.0)
    with pytest.raises(InvalidParameterError):
        record_noise_rms(np.ones(10), 1000.0)


def test_analyze_lists_only_modes_and_times_the_front_of_the_issues_hammer_file(tmp_path: Path) -> None:
    """Issue 13's new-user run, through a UFF file: only real modes (with confidences), per-channel
    peaks over the floor, the arrival at the opposite sensor within 3 % with its uncertainty."""
    from tyre_ring.cli_analyze import analyze_records
    from tyre_ring.io import write_records

    tyre = held_out_tyre(0.632, 3.1e5, 5.4e6)
    run, rec = measured(tyre, pulse_s=3e-4, duration=0.3, fs=8192.0, noise=0.002, seed=0, pretrigger_s=0.0)
    path = tmp_path / "hit.uff"
    write_records(path, rec)
    out = analyze_records(path)
    model = tr.modes(tyre).damped_frequency_hz
    found = np.array(out["mode_peaks_hz"])
    assert found.size >= 8 and len(out["mode_peak_confidence"]) == found.size
    assert np.all(found >= model[0] - 3.4) and np.all(found <= model.max() + 3.4)
    for channel in out["peaks_hz"]:
        assert all(model[0] - 3.4 <= f <= 8192.0 / 2.56 for f in channel)
        assert len(channel) < 20
    assert out["arrival_method"] == "ring-fit"
    assert out["arrival_ms"][3] == pytest.approx(run.arrival_time[3] * 1e3, rel=0.03)
    assert 0.0 < out["arrival_uncertainty_ms"][3] < 0.03 * out["arrival_ms"][3]
    assert out["hit_quality"]["ok"] and out["correlation_lag_ms"] == out["delays_ms"]


@pytest.mark.parametrize("anti_alias", ["zero-phase", "causal", "none"])
def test_the_ring_fits_jacobian_is_the_central_difference(anti_alias: str) -> None:
    """The front fit's exact Jacobian: the ring's partials (the five stiffnesses and dampings, the
    pulse, the time) and the gain projection's against central differences of the residual itself."""
    from tyre_ring.signal import _onset as onset

    fs = 8192.0
    factor = onset._analyser_factor(fs, anti_alias, onset._FIT_BAND * fs / onset._AA_RATIO)  # type: ignore[arg-type]
    # a bending ring, a hit of 2.5 samples: rows before, during and after the pulse
    q = np.array([3e5, 5e6, 2e5, 30.0, 0.5, 3e-4, 1e-3])
    t = np.arange(-20, 300) / fs
    distances = np.array([0.0, 9.0, 18.0, 36.0])
    rng = np.random.default_rng(3)

    def at(v: np.ndarray) -> np.ndarray:
        return onset._ring_response(v[:5], 72, float(v[5]), t - v[6], distances, "acceleration", factor)

    record = 1.3 * at(q) + 0.05 * np.abs(at(q)).max() * rng.standard_normal((t.size, distances.size))

    def residual(v: np.ndarray) -> np.ndarray:
        m = at(v)
        gains = np.einsum("tc,tc->c", m, record) / np.einsum("tc,tc->c", m, m)
        return record - gains * m

    model, partials = onset._ring_partials(q[:5], 72, float(q[5]), t - q[6], distances, factor)
    assert np.max(np.abs(model - at(q))) <= 1e-12 * np.abs(model).max()
    # the parameters' columns: the start moves the time argument (start = q[6])
    columns = np.concatenate([partials[..., :6], -partials[..., 6:]], axis=-1)
    for c in range(distances.size):
        exact = onset._gain_projected_jacobian(model[:, c], columns[:, c], record[:, c])
        for j in range(q.size):
            h = 1e-5 * q[j]
            up, down = q.copy(), q.copy()
            up[j] += h
            down[j] -= h
            numeric = (residual(up)[:, c] - residual(down)[:, c]) / (2.0 * h)
            assert np.max(np.abs(exact[:, j] - numeric)) <= 1e-6 * np.abs(numeric).max(), (c, j)
