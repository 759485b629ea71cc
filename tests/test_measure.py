"""Tests of tyre_ring.measure (virtual measurement) against an analytic stand-in for a Run.

The stand-in is a sum of damped ring modes cos(n θ) hit at element 0 (exact x, v, a); the real
kernel's Run has the same attributes, so these tests hold for it too.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from tyre_ring.errors import InvalidParameterError
from tyre_ring.io import read_records, write_records
from tyre_ring.measure import hammer_force, virtual_measurement
from tyre_ring.signal import analyze_records, arrival_times, spectrum

N_ELEMENTS = 72
SENSORS = (0, 18, 36, 54)
MODES = {1: 82.0, 2: 114.0, 3: 136.0, 4: 160.0}  # order: Hz (the paper's measured peaks)
ZETA = 0.01


@dataclass(frozen=True)
class StandInHammer:
    element: int = 0
    impulse: float = 0.01
    duration: float = 0.0


def damped_xva(t: np.ndarray, f_hz: float, zeta: float) -> tuple[np.ndarray, ...]:
    """x = e^{-σt} sin(ω_d t) and its exact first and second derivatives."""
    w = 2 * np.pi * f_hz
    s, wd = zeta * w, w * np.sqrt(1 - zeta**2)
    e = np.exp(-s * t)
    x = e * np.sin(wd * t)
    v = e * (wd * np.cos(wd * t) - s * np.sin(wd * t))
    a = e * ((s**2 - wd**2) * np.sin(wd * t) - 2 * s * wd * np.cos(wd * t))
    return x, v, a


def make_run(
    duration: float = 0.25,
    dt: float = 1e-5,
    modes: dict[int, float] | None = None,
    hammer: StandInHammer | None = None,
) -> SimpleNamespace:
    modes = MODES if modes is None else modes
    t = np.arange(round(duration / dt) + 1) * dt
    theta = 2 * np.pi * np.asarray(SENSORS) / N_ELEMENTS
    x = np.zeros((t.size, len(SENSORS)))
    v, a = x.copy(), x.copy()
    for n, f in modes.items():
        shape = np.cos(n * theta)
        xn, vn, an = damped_xva(t, f, ZETA)
        x += np.outer(xn, shape) * 1e-3
        v += np.outer(vn, shape) * 1e-3
        a += np.outer(an, shape) * 1e-3
    return SimpleNamespace(
        t=t,
        dt=dt,
        displacement=x,
        velocity=v,
        acceleration=a,
        sensors=np.asarray(SENSORS),
        tyre=SimpleNamespace(n_elements=N_ELEMENTS, diameter=0.6),
        excitation=StandInHammer() if hammer is None else hammer,
    )


@pytest.fixture(scope="module")
def run() -> SimpleNamespace:
    return make_run()


def test_records_names_units_rate_and_samples(run: SimpleNamespace) -> None:
    fs = 4096.0
    rec = virtual_measurement(run, fs)
    assert rec.names == ("element 0", "element 18", "element 36", "element 54", "hammer force")
    assert rec.units == ("m/s^2",) * 4 + ("N",)
    assert rec.fs_hz == pytest.approx(fs) and rec["element 18"].node == 18
    data = rec.stack()
    t = rec.abscissa
    assert t[0] == 0.0 and t[-1] <= run.t[-1]
    # in-band content passes the zero-phase anti-alias filter unchanged (160 Hz << 1600 Hz)
    exact = np.stack([np.interp(t, run.t, run.acceleration[:, j]) for j in range(4)], axis=1)
    inner = (t > 0.02) & (t < t[-1] - 0.02)  # away from the filter's end effects
    scale = np.abs(exact).max()
    assert np.max(np.abs(data[inner, :4] - exact[inner])) < 1e-3 * scale


def test_ideal_impulse_force_is_one_sample_of_the_impulse(run: SimpleNamespace) -> None:
    fs = 2048.0
    force = virtual_measurement(run, fs)["hammer force"].values
    assert np.count_nonzero(force) == 1 and force[0] == pytest.approx(0.01 * fs)
    assert np.sum(force) / fs == pytest.approx(0.01)


def test_half_sine_force_has_the_impulse_and_shape() -> None:
    run = make_run(hammer=StandInHammer(impulse=0.02, duration=2e-3))
    fs = 20480.0
    rec = virtual_measurement(run, fs)
    force = rec["hammer force"].values
    assert np.sum(force) / fs == pytest.approx(0.02, rel=1e-3)
    t = rec.abscissa
    exact = hammer_force(t, 0.02, 2e-3)
    assert np.max(np.abs(force - exact)) < 0.05 * exact.max()  # filtered at 8 kHz: close
    raw = virtual_measurement(run, fs, anti_alias=False)["hammer force"].values
    np.testing.assert_allclose(raw, exact, atol=1e-12)


def test_anti_alias_filter_removes_what_would_alias() -> None:
    fs = 2048.0
    t = np.arange(200_001) * 1e-5  # 2 s at 100 kHz
    acc = (np.sin(2 * np.pi * 100.0 * t) + np.sin(2 * np.pi * 1800.0 * t))[:, np.newaxis]
    run = SimpleNamespace(t=t, acceleration=acc, sensors=[5], excitation=None)
    # 1800 Hz aliases to 248 Hz at 2048 Hz
    filtered = virtual_measurement(run, fs)
    aliased = virtual_measurement(run, fs, anti_alias=False)
    s_f = spectrum(filtered.stack()[:, 0], fs, method="welch")
    s_a = spectrum(aliased.stack()[:, 0], fs, method="welch")
    k248 = np.abs(s_f.frequency_hz - 248.0) < 2.0
    k100 = np.abs(s_f.frequency_hz - 100.0) < 2.0
    assert s_a.amplitude[k248].max() > 0.9 * s_a.amplitude[k100].max()  # the alias is there
    assert s_f.amplitude[k248].max() < 1e-3 * s_f.amplitude[k100].max()  # and filtered away


def test_noise_is_seeded_and_of_the_given_rms(run: SimpleNamespace) -> None:
    fs = 4096.0
    a = virtual_measurement(run, fs, noise=0.05, seed=1, pretrigger_s=0.05)
    b = virtual_measurement(run, fs, noise=0.05, seed=1, pretrigger_s=0.05)
    c = virtual_measurement(run, fs, noise=0.05, seed=np.random.default_rng(2), pretrigger_s=0.05)
    np.testing.assert_array_equal(a.stack(), b.stack())
    assert not np.array_equal(a.stack(), c.stack())
    t = a.abscissa
    assert np.count_nonzero(t < 0.0) == round(0.05 * fs) and t[round(0.05 * fs)] == 0.0
    pre = t < -0.01  # before the zero-phase filter's pre-ringing of the hit (~1 / cut-off)
    np.testing.assert_allclose(np.std(a.stack()[pre, :4], axis=0), 0.05, rtol=0.1)
    quiet = virtual_measurement(run, fs, pretrigger_s=0.05)
    peak = np.abs(run.acceleration).max()
    assert np.max(np.abs(quiet.stack()[pre, :4])) < 1e-6 * peak
    assert np.max(np.abs(quiet.stack()[t < 0.0, :4])) < 1.5e-2 * peak  # the pre-ringing is small
    # the noise floor makes the first arrivals of the noisy record meaningful; the zero-phase
    # filter's pre-ringing leads the hit by a few ms, the causal one does not
    arr = arrival_times(a.stack()[:, :4], fs, t0=float(t[0]))
    assert arr.pretrigger_samples > 0 and -4 / 1600 < arr.time_s[0] < 1e-3
    causal = virtual_measurement(run, fs, noise=0.05, seed=1, pretrigger_s=0.05, anti_alias="causal")
    arr_c = arrival_times(causal.stack()[:, :4], fs, t0=float(t[0]))
    assert 0.0 <= arr_c.time_s[0] < 1e-3
    clean_causal = virtual_measurement(run, fs, pretrigger_s=0.05, anti_alias="causal")
    assert np.max(np.abs(clean_causal.stack()[t < 0.0, :4])) < 1e-12 * peak  # nothing before


def test_other_quantities_and_no_force() -> None:
    run = make_run()
    rec = virtual_measurement(run, 2048.0, quantity="displacement", include_force=False)
    assert rec.units == ("m",) * 4 and "hammer force" not in rec.names
    modal = make_run()
    modal.excitation = SimpleNamespace(order=2, amplitude=1e-3)  # not a hammer: no force record
    assert len(virtual_measurement(modal, 2048.0)) == 4


def test_virtual_measurement_analyses_like_the_paper(run: SimpleNamespace, tmp_path: Path) -> None:
    rec = virtual_measurement(run, 4096.0, noise=1e-3, seed=0)
    path = tmp_path / "hammer.uff"
    write_records(path, rec, binary=True)
    out = analyze_records(read_records(path))
    assert out["force_channel"] == "hammer force" and len(out["channels"]) == 4
    # every mode shows at the hit point (cos 0 = 1)
    found = np.asarray(out["peaks_hz"][0])
    assert out["spectrum_method"] == "transient" and out["resolution_hz"] == pytest.approx(4.0, rel=0.01)
    for f in MODES.values():  # within a fifth of the resolution of this 0.25 s record
        assert np.min(np.abs(found - f)) < 0.2 * out["resolution_hz"]
    # element 18 (90°) sits at a node of orders 1 and 3: those peaks almost disappear there
    nodes = {(round(d["frequency_hz"]), d["channel"]) for d in out["near_nodes"]}
    assert (82, "element 18") in nodes and (136, "element 18") in nodes
    assert (114, "element 18") not in nodes


def test_bad_arguments() -> None:
    run = make_run(duration=0.01)
    with pytest.raises(InvalidParameterError, match="exceeds"):
        virtual_measurement(run, 2e5)
    with pytest.raises(InvalidParameterError):
        virtual_measurement(run, 2048.0, noise=-1.0)
    with pytest.raises(InvalidParameterError):
        virtual_measurement(run, 2048.0, quantity="jerk")
    with pytest.raises(InvalidParameterError, match="anti_alias"):
        virtual_measurement(run, 2048.0, anti_alias="brickwall")
    with pytest.raises(InvalidParameterError, match="not a simulated run"):
        virtual_measurement(object(), 2048.0)
    modal = make_run(duration=0.01)
    modal.excitation = None
    with pytest.raises(InvalidParameterError, match="pretrigger"):
        virtual_measurement(modal, 2048.0, pretrigger_s=0.01)
    uneven = make_run(duration=0.01)
    uneven.t = uneven.t**1.01
    with pytest.raises(InvalidParameterError, match="uniformly"):
        virtual_measurement(uneven, 2048.0)
