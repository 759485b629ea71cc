"""Identification of a tyre from its frequencies and hammer delay: synthetic truths and the paper."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tyre_ring as tr

TABLE_1_HZ = [82.2, 95.4, 114.6, 135.8, 160.2, 183.8, 208.3, 235.8, 260.4]
PAPER_PEAKS_HZ = [82, 114, 136, 160, 186, 216]


def closed_form_hz(a: float, b: float, orders: np.ndarray, n: int = 72) -> np.ndarray:
    return np.sqrt(a + 4 * b * np.sin(np.pi * orders / n) ** 2) / (2 * np.pi)


def test_the_preset_is_re_derived_from_table_1(preset: tr.Tyre) -> None:
    fit = tr.identify(
        TABLE_1_HZ,
        diameter=0.6,
        orders=list(range(1, 10)),
        mass=0.05,
        damping_ratios=[0.02] + [math.nan] * 7 + [0.02],
    )
    for name in ("mass", "s_f", "d_f", "s_n", "d_n"):
        assert fit.tyre.uniform_value(name) == pytest.approx(preset.uniform_value(name), rel=1e-6), name
    assert fit.orders == tuple(range(1, 10))
    assert np.all(np.abs(fit.residual_hz) < 2.0)
    assert all(math.isfinite(u) and u > 0 for u in fit.uncertainty)


@pytest.mark.parametrize("seed", range(4))
def test_known_orders_are_recovered_within_their_uncertainty(seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(1e5, 4e5), rng.uniform(2e6, 6e6)
    orders = np.array([1, 2, 3, 5, 6, 8, 9])
    f = closed_form_hz(a, b, orders) + rng.normal(0, 0.3, orders.size)
    fit = tr.identify(f, diameter=0.6, orders=list(orders))
    assert abs(fit.s_f_per_mass - a) < 4 * fit.uncertainty[0]
    assert abs(fit.s_n_per_mass - b) < 4 * fit.uncertainty[1]
    # 0.3 Hz of noise on peaks of 80-260 Hz: the stated uncertainty is a few tenths of a percent
    assert fit.uncertainty[1] < 0.005 * b
    assert fit.s_n_per_mass == pytest.approx(b, rel=0.01)


def test_unknown_orders_with_a_missing_mode_are_found_with_the_delay() -> None:
    truth = tr.Tyre.preset("pirelli-175-70-r13").replace(s_n=1.2 * tr.Tyre.preset("pirelli-175-70-r13").s_n)
    a = truth.s_f / truth.mass
    b = truth.s_n / truth.mass
    orders = np.array([1, 2, 4, 5, 6, 7])  # order 3 hidden by a node
    rng = np.random.default_rng(7)
    f = closed_form_hz(a, b, orders) + rng.normal(0, 0.3, orders.size)
    delay = tr.simulate(truth, tr.Hammer(), duration=0.04, sensors=[36]).half_delay
    fit = tr.identify(f, diameter=0.6, delay=delay)
    assert fit.orders == tuple(orders)
    # six peaks, two parameters: the stated uncertainty has 4 degrees of freedom, so allow 5 of it
    assert abs(fit.s_n_per_mass - b) < 5 * fit.uncertainty[1]
    assert fit.s_n_per_mass == pytest.approx(b, rel=0.01)
    assert fit.half_delay == pytest.approx(delay, abs=1e-3)
    # V_cr ∝ √(S_n/m) near the bottom of the dispersion: half the relative error of S_n and a margin
    assert fit.critical_speed == pytest.approx(tr.critical_speed(truth), rel=0.005)


def test_order_zero_the_breathing_mode_is_a_candidate() -> None:
    a, b = 2.3e5, 4.1e6
    orders = np.array([0, 1, 2, 3, 4])
    f = closed_form_hz(a, b, orders)
    fit = tr.identify(f, diameter=0.6)
    assert fit.orders == (0, 1, 2, 3, 4)
    assert fit.s_f_per_mass == pytest.approx(a, rel=1e-6)


def test_the_paper_peaks_with_the_delay() -> None:
    fit = tr.identify(PAPER_PEAKS_HZ, diameter=0.6, delay=15.5e-3)
    # the paper's own assignment: order 2 hidden, 1, 3..7 seen
    assert fit.orders == (1, 3, 4, 5, 6, 7)
    assert 185 < fit.critical_speed_kmh < 215
    assert abs(fit.half_delay - 15.5e-3) < 1.5e-3
    assert not fit.ambiguous


def test_the_paper_peaks_without_the_delay_are_ambiguous() -> None:
    fit = tr.identify(PAPER_PEAKS_HZ, diameter=0.6)
    assert fit.ambiguous
    assert "AMBIGUOUS" in fit.message and "delay" in fit.message
    speeds = [fit.critical_speed_kmh] + [c.critical_speed_kmh for c in fit.alternatives]
    assert max(speeds) > 1.5 * min(speeds)  # tyres with very different dangerous speeds fit alike
    assert any(c.orders == (1, 3, 4, 5, 6, 7) for c in fit.alternatives) or fit.orders == (1, 3, 4, 5, 6, 7)
    for c in fit.alternatives:
        assert c.rms_residual_hz <= 3.0


def test_json_of_the_identification() -> None:
    data = tr.identify(PAPER_PEAKS_HZ, diameter=0.6, delay=15.5e-3).to_json()
    for key in (
        "orders",
        "s_f_per_mass",
        "s_n_per_mass",
        "residual_hz",
        "critical_speed_kmh",
        "alternatives",
    ):
        assert key in data


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"frequencies_hz": []}, "empty"),
        ({"frequencies_hz": [82.0]}, "at least two"),
        ({"frequencies_hz": [82.0, -114.0]}, "positive"),
        ({"frequencies_hz": [82.0, math.nan]}, "positive and finite"),
        ({"frequencies_hz": ["a", "b"]}, "numbers"),
        ({"frequencies_hz": [114.0, 82.0], "orders": [1, 2]}, "increase with the order"),
        ({"frequencies_hz": [82.0, 114.0], "orders": [2, 1]}, "increase strictly"),
        ({"frequencies_hz": [82.0, 114.0], "orders": [1]}, "one per frequency"),
        ({"frequencies_hz": [82.0, 114.0], "orders": [1, 99]}, "0..36"),
        ({"frequencies_hz": [82.0, 82.0]}, "repeats"),
        ({"frequencies_hz": [82.0, 114.0], "delay": -1.0}, "delay"),
        ({"frequencies_hz": [82.0, 114.0], "diameter": 0.0}, "diameter"),
        ({"frequencies_hz": [82.0, 114.0], "damping_ratios": [0.02]}, "damping_ratios"),
        ({"frequencies_hz": [82.0, 114.0], "mass": -1.0}, "mass"),
    ],
)
def test_bad_inputs(kwargs: dict[str, object], match: str) -> None:
    args = {"diameter": 0.6, **kwargs}
    with pytest.raises(tr.InvalidParameterError, match=match):
        tr.identify(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize("reverse", [False, True])
def test_damping_ratios_stay_with_their_frequencies_in_any_listing(reverse: bool) -> None:
    # regression: the frequencies were sorted for the search and the damping ratios were not
    freqs = list(TABLE_1_HZ)
    zeta = [0.02] + [math.nan] * 7 + [0.04]
    if reverse:
        freqs, zeta = freqs[::-1], zeta[::-1]
    fit = tr.identify(freqs, diameter=0.6, damping_ratios=zeta, max_order=11)  # a small search: fast
    m = tr.modes(fit.tyre)
    lowest, highest = m.index_of(fit.orders[0]), m.index_of(fit.orders[-1])
    # two ratios, two damping parameters: the fit reproduces them exactly at the model's own ω_n
    assert m.damping_ratio[lowest] == pytest.approx(0.02, rel=1e-9)
    assert m.damping_ratio[highest] == pytest.approx(0.04, rel=1e-9)


def test_two_frequencies_fit_exactly_and_have_no_uncertainty() -> None:
    # two frequencies, two parameters: an exact fit and no degrees of freedom left for standard errors
    a, b = 2.3e5, 4.1e6
    orders = np.array([2, 5])
    fit = tr.identify(closed_form_hz(a, b, orders), diameter=0.6, orders=[2, 5])
    assert fit.s_f_per_mass == pytest.approx(a, rel=1e-9)
    assert fit.s_n_per_mass == pytest.approx(b, rel=1e-9)
    assert all(math.isnan(u) for u in fit.uncertainty)


def test_the_default_mass_is_3_6_kg_spread_over_the_elements() -> None:
    fit = tr.identify(TABLE_1_HZ[:4], diameter=0.6, n_elements=36, orders=[1, 2, 3, 4])
    m = 3.6 / 36
    assert fit.tyre.uniform_value("mass") == pytest.approx(m, rel=1e-12)
    assert fit.tyre.uniform_value("s_f") == pytest.approx(fit.s_f_per_mass * m, rel=1e-12)
    assert fit.tyre.uniform_value("s_n") == pytest.approx(fit.s_n_per_mass * m, rel=1e-12)


def test_identified_damping_ratios_reproduce_the_measured_ones() -> None:
    # two known ratios fix D_f and D_n exactly; the reported ζ_n = c_n/(2 m ω_n) of every order
    # follows from the closed forms of the identified tyre
    zeta = [0.02] + [math.nan] * 7 + [0.03]
    fit = tr.identify(TABLE_1_HZ, diameter=0.6, orders=list(range(1, 10)), mass=0.05, damping_ratios=zeta)
    assert fit.damping_ratios[0] == pytest.approx(0.02, rel=1e-9)
    assert fit.damping_ratios[-1] == pytest.approx(0.03, rel=1e-9)
    t = fit.tyre
    n = np.arange(1, 10)
    s2 = np.sin(np.pi * n / 72) ** 2
    c = t.uniform_value("d_f") + 4 * t.uniform_value("d_n") * s2
    k = t.uniform_value("s_f") + 4 * t.uniform_value("s_n") * s2
    assert np.allclose(fit.damping_ratios, c / (2 * np.sqrt(0.05 * k)), rtol=1e-12)


def test_orders_up_to_half_the_elements_are_accepted() -> None:
    orders = np.array([1, 36])  # N/2 is the highest distinct order of a 72-element ring
    fit = tr.identify(closed_form_hz(2.3e5, 4.1e6, orders), diameter=0.6, orders=[1, 36])
    assert fit.orders == (1, 36)
    with pytest.raises(tr.InvalidParameterError, match=r"0\.\.36"):
        tr.identify([80.0, 900.0], diameter=0.6, orders=[1, 37])


def test_a_matching_delay_fits_and_scores_rank_by_the_stated_formula() -> None:
    fit = tr.identify(PAPER_PEAKS_HZ, diameter=0.6, delay=15.5e-3, tolerance_hz=10.0, delay_tolerance=5e-3)
    assert "no assignment fits" not in fit.message
    assert fit.alternatives, "with wide tolerances other assignments fit the paper's peaks"
    scores = [c.score for c in fit.alternatives]
    assert scores == sorted(scores)
    for c in fit.alternatives:
        expected = math.hypot(c.rms_residual_hz / 10.0, (c.half_delay - 15.5e-3) / 5e-3)
        assert c.score == pytest.approx(expected, rel=1e-12)


def test_the_batched_frequency_fits_are_the_single_ones() -> None:
    """The assignment search's Gauss-Newton fits of many assignments at once (peaks._fit_all) reach
    scipy's bounded optimum of each (peaks._fit), and an assignment whose optimum lies on a bound is
    handed to the bounded fit."""
    from tyre_ring.dispersion import order_frequency_hz
    from tyre_ring.identify.peaks import _fit, _fit_all, _screen

    rng = np.random.default_rng(5)
    freqs = order_frequency_hz(3.1e5, 5.4e6, np.arange(1, 7), 72) + rng.normal(0.0, 0.3, 6)
    assignments = _screen(freqs, 72, 18, keep=64)
    # falling frequencies against rising orders: the optimum has S_n/m on its bound 0
    assignments.append((1, 2, 3, 4, 5, 6))
    falling = freqs[::-1].copy()
    for (a, b, residual, err), assignment in zip(_fit_all(freqs, assignments, 72), assignments, strict=True):
        a0, b0, residual0, err0 = _fit(freqs, assignment, 72)
        # the same optimum: to far below its own standard error (the valley may be flat along a)
        assert abs(a - a0) <= 1e-4 * err0[0] and abs(b - b0) <= 1e-4 * err0[1], assignment
        assert residual @ residual == pytest.approx(residual0 @ residual0, rel=1e-12)
        assert err == pytest.approx(err0, rel=1e-5)
    ((a, b, _, _),) = _fit_all(falling, [(1, 2, 3, 4, 5, 6)], 72)
    a0, b0, _, _ = _fit(falling, (1, 2, 3, 4, 5, 6), 72)
    assert (a, b) == (a0, b0) and b < 1e-3 * a
