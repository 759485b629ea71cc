"""The rotating ring (docs/rotating.md): rest limit, Bryan's effect, the Hamiltonian, forward/backward
splitting and the ground-frame Doppler shift, rolling against the stationary ring, bad input."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

import tyre_ring as tr
from tyre_ring.cli import main
from tyre_ring.rotating import DEFAULT_BELT_MASS_FRACTION, comparison_table

PRESET = tr.Tyre.preset("pirelli-175-70-r13")
PROPERTY = settings(max_examples=12, deadline=None)


@pytest.fixture(scope="module")
def rt() -> tr.RotatingTyre:
    return tr.RotatingTyre.from_tyre(PRESET)


def test_rest_limit_is_continuous(rt: tr.RotatingTyre) -> None:
    still = rt.modes(0.0, orders=range(1, 7))
    np.testing.assert_allclose(still.forward_hz, still.backward_hz, rtol=1e-9)
    errors = []
    for v in (1.0, 0.1, 0.01, 0.001):
        m = rt.modes(v, orders=range(1, 7))
        err = np.abs(np.concatenate([m.forward_hz - still.forward_hz, m.backward_hz - still.backward_hz]))
        errors.append(err.max())
    assert all(b < a for a, b in itertools.pairwise(errors))
    assert errors[-1] < 1e-3 * errors[0] * 1.01  # linear in the speed


def test_radial_only_at_rest_is_the_string_of_the_paper() -> None:
    radial = tr.RotatingTyre.from_tyre(PRESET, radial_only=True)
    fine = PRESET.with_elements(4096)  # the continuum the lattice discretises
    m = tr.modes(fine)
    expect = [m.damped_frequency_hz[m.index_of(n)] for n in range(1, 10)]
    got = radial.modes(0.0, orders=range(1, 10)).forward_hz[:, 0]
    np.testing.assert_allclose(got, expect, rtol=1e-5)


def test_preset_like_ring_matches_the_presets_frequencies(rt: tr.RotatingTyre) -> None:
    m = tr.modes(PRESET)
    expect = np.array([m.frequency_hz[m.index_of(n)] for n in range(1, 10)])
    got = rt.modes(0.0, orders=range(1, 10)).forward_hz[:, 0]
    assert np.max(np.abs(got / expect - 1)) < 0.05


@pytest.mark.parametrize("foundation", [False, True])
def test_bryan_precession(foundation: bool) -> None:
    ring = tr.RotatingTyre(
        membrane_stiffness=1e11,  # inextensible
        bending_stiffness=50.0,
        pretension=5e3 if foundation else 0.0,
        radial_stiffness=6e5 if foundation else 0.0,
        tangential_stiffness=3e5 if foundation else 0.0,
        radial_damping=0.0,
        tangential_damping=0.0,
        belt_damping=0.0,
    )
    speed = 1.0  # Ω = 3.3 rad/s, small against every frequency
    m = ring.modes(speed, orders=range(2, 6))
    n = m.order
    rate = (m.forward_hz[:, 0] - m.backward_hz[:, 0]) * 2 * math.pi / (2 * n)  # of the standing pattern
    bryan = -2 * m.spin / (n**2 + 1)  # against the rotation, relative to the ring
    np.testing.assert_allclose(rate, bryan, rtol=0.03)
    assert rate[0] == pytest.approx(-0.4 * m.spin, rel=0.03)


@pytest.mark.parametrize("integrator", ["midpoint", "exact"])
def test_hamiltonian_is_conserved_without_damping(rt: tr.RotatingTyre, integrator: str) -> None:
    ring = rt.replace(radial_damping=0.0, tangential_damping=0.0, belt_damping=0.0)
    run = ring.simulate(
        tr.Hammer(element=0, impulse=0.05), 0.05, speed=200 / 3.6, integrator=integrator, record_every=25
    )
    h = run.hamiltonian
    assert h[0] > 0
    assert np.max(np.abs(h / h[0] - 1)) < 1e-9
    # the ring did move (and energy sloshed between radial and tangential motion)
    assert np.ptp(run.radial[:, 0]) > 0 and np.ptp(run.tangential[:, 10]) > 0
    # with damping it decays
    damped = rt.simulate(tr.Hammer(impulse=0.05), 0.05, speed=200 / 3.6, record_every=25)
    assert damped.hamiltonian[-1] < 0.5 * damped.hamiltonian[0]


def _peak_hz(signal: np.ndarray, dt: float, near: float) -> float:
    """The frequency of the spectral peak nearest ``near`` (Hz), refined by a parabola."""
    x = signal * np.hanning(signal.size)
    spec = np.abs(np.fft.rfft(x, 16 * signal.size))
    f = np.fft.rfftfreq(16 * signal.size, dt)
    window = np.abs(f - near) < 8.0
    i = np.flatnonzero(window)[np.argmax(spec[window])]
    a, b, c = np.log(spec[i - 1 : i + 2])
    return float(f[i] + 0.5 * (a - c) / (a - 2 * b + c) * (f[1] - f[0]))


def test_splitting_and_ground_frame_doppler(rt: tr.RotatingTyre) -> None:
    ring = rt.replace(radial_damping=0.0, tangential_damping=0.0, belt_damping=0.0)
    speed, n = 100 / 3.6, 3
    m = ring.modes(speed, orders=[n])
    fwd, bwd = m.forward_hz[0, 0], m.backward_hz[0, 0]
    assert bwd > fwd  # Coriolis: the backward wave is faster in the rotating frame
    # a standing radial shape of order 3 splits into both waves; a point on the belt sees fwd and bwd,
    # a point fixed on the ground sees them Doppler-shifted by ±nΩ: the time-stepped ground-frame
    # spectrum checks the modes' ground_*_hz (an independent computation, not their definition)
    run = ring.simulate(tr.ModeShape(order=n, amplitude=1e-3), 0.5, speed=speed, dt=2e-5, record_every=5)
    dt = run.t[1] - run.t[0]
    on_belt = run.radial[:, 0]
    on_ground = run.radial_at_ground(0.0)
    assert _peak_hz(on_belt, dt, fwd) == pytest.approx(fwd, abs=0.3)
    assert _peak_hz(on_belt, dt, bwd) == pytest.approx(bwd, abs=0.3)
    ground_fwd, ground_bwd = m.ground_forward_hz[0, 0], m.ground_backward_hz[0, 0]
    assert ground_fwd - fwd == pytest.approx(bwd - ground_bwd, rel=1e-12)  # the same shift both ways
    assert ground_fwd - fwd == pytest.approx(n * speed / PRESET.radius / (2 * math.pi), rel=1e-9)  # nV/R
    assert _peak_hz(on_ground, dt, ground_fwd) == pytest.approx(ground_fwd, abs=0.3)
    assert _peak_hz(on_ground, dt, ground_bwd) == pytest.approx(ground_bwd, abs=0.3)


def test_standing_speed_is_where_the_backward_wave_stops_in_the_ground_frame() -> None:
    ring = tr.RotatingTyre(
        centrifugal_tension_share=0.0, radial_damping=0.0, tangential_damping=0.0, belt_damping=0.0
    )
    for n in (3, 5, 8):
        v = ring.standing_speed(n)
        m = ring.modes(v, orders=[n])
        assert abs(m.ground_backward_hz[0, 0]) < 1e-6 * m.backward_hz[0, 0]


def test_comparison_with_the_stationary_ring() -> None:
    c = comparison_table(PRESET)
    orders = np.array(c["orders"])
    # radial only, no centrifugal tension: the stationary ring's speeds up to the centripetal term,
    # V_rot/V_stat = n/√(n² + 1) against the continuum
    fine = PRESET.with_elements(4096)
    m = tr.modes(fine)
    stat = np.array([m.wave_speed[m.index_of(n)] for n in orders])
    np.testing.assert_allclose(c["radial_only"], stat * orders / np.sqrt(orders**2 + 1), rtol=1e-5)
    # the full ring without centrifugal tension keeps the paper's critical speed within a few %
    full0 = c["rotating"][0.0]
    assert min(full0) == pytest.approx(tr.critical_speed(PRESET), rel=0.05)
    # the belt's share of the centrifugal tension raises it, ~1/√(1 − α) for the nearly inextensible belt
    assert min(c["rotating"][0.5]) == pytest.approx(min(full0) / math.sqrt(0.5), rel=0.05)
    # with all of it the standing speed moves to the belt's membrane wave speed √(EA/μ)
    rt = tr.RotatingTyre.from_tyre(PRESET)
    assert min(c["rotating"][1.0]) == pytest.approx(
        math.sqrt(rt.membrane_stiffness / rt.mass_per_length), rel=0.02
    )


def test_inextensible_ring_with_full_centrifugal_tension_never_stands() -> None:
    ring = tr.RotatingTyre(membrane_stiffness=1e13, centrifugal_tension_share=1.0)
    assert ring.critical_speed() > 1e4


def test_steady_wave_matches_time_stepping() -> None:
    ring = tr.RotatingTyre(centrifugal_tension_share=0.0, max_order=24, radial_damping=150.0)
    speed = 120 / 3.6
    wave = ring.steady_wave(speed)
    assert not wave.standing_wave
    assert wave.radial[np.argmin(np.abs(wave.alpha))] == pytest.approx(-wave.depth, rel=0.3)
    run = ring.simulate(
        tr.MovingLoad(speed=speed, mode="force", load=wave.load, load_ramp=0.02),
        0.3,
        n_points=180,
        record_every=50,
    )
    got = run.radial_at_ground(0.0)[-1]
    centre = wave.radial[np.argmin(np.abs(wave.alpha))]
    assert got == pytest.approx(centre, rel=0.02)


def test_steady_wave_above_the_critical_speed() -> None:
    ring = tr.RotatingTyre(centrifugal_tension_share=0.0)
    wave = ring.steady_wave(250 / 3.6)
    assert wave.standing_wave
    assert 2 <= wave.dominant_order <= 9
    # the default tyre (belt mass fraction 0.2, critical at 208 km/h) stands at 250 km/h, not at 150
    default = tr.RotatingTyre()
    assert default.steady_wave(250 / 3.6).standing_wave
    assert not default.steady_wave(150 / 3.6).standing_wave
    # with the whole moving mass on the belt (the static share) nothing stands at road speeds
    belt_only = tr.RotatingTyre(belt_mass_fraction=1.0)
    assert belt_only.critical_speed() * 3.6 > 1700
    assert not belt_only.steady_wave(300 / 3.6).standing_wave


# ---- the centrifugal share as a tyre's parameter (docs/rotating.md, "The centrifugal share") ------
def test_default_tyre_is_critical_at_road_speeds() -> None:
    ring = tr.RotatingTyre()
    assert ring.belt_mass_fraction is None and ring.centrifugal_tension_share is None
    assert ring.centrifugal_share == pytest.approx(
        DEFAULT_BELT_MASS_FRACTION * ring.static_centrifugal_share, rel=1e-15
    )
    assert ring.static_centrifugal_share == pytest.approx(0.9885, abs=1e-4)
    assert 180 < ring.critical_speed() * 3.6 < 300
    # every order counts, the paper's orders 1..9 are the upper value beside it
    assert ring.critical_speed() <= ring.paper_critical_speed()
    assert ring.critical_speed() == min(ring.standing_speed(n) for n in range(1, ring.max_order + 1))
    assert ring.paper_critical_speed() == ring.critical_speed(range(1, 10))
    # the preset's ring: the command's 230 km/h is above its critical speed
    assert tr.RotatingTyre.from_tyre(PRESET).critical_speed() * 3.6 < 230


def test_the_paper_picture_alpha_zero() -> None:
    ring = tr.RotatingTyre(centrifugal_tension_share=0.0)
    assert ring.paper_critical_speed() * 3.6 == pytest.approx(199.8, abs=0.1)
    # the Fourier ring resolves every order: without bending the infimum is the string's √(T₀/μ)
    fine = ring.replace(max_order=1500)
    string = math.sqrt(ring.pretension / ring.mass_per_length)
    assert string * 3.6 == pytest.approx(185.7, abs=0.05)
    assert 1 < fine.critical_speed() / string < 1.002


@seed(23)
@PROPERTY
@given(share=st.floats(0.0, 0.95))
def test_critical_speed_scales_as_one_over_root_of_one_minus_the_share(share: float) -> None:
    still = tr.RotatingTyre(centrifugal_tension_share=0.0).critical_speed()
    ring = tr.RotatingTyre(centrifugal_tension_share=share)
    assert ring.critical_speed() / still == pytest.approx(1 / math.sqrt(1 - share), rel=0.01)


def test_half_the_share_is_root_two() -> None:
    still = tr.RotatingTyre(centrifugal_tension_share=0.0)
    half = tr.RotatingTyre(centrifugal_tension_share=0.5)
    assert half.critical_speed() / still.critical_speed() == pytest.approx(math.sqrt(2), rel=0.01)
    assert half.paper_critical_speed() / still.paper_critical_speed() == pytest.approx(math.sqrt(2), rel=0.01)


def test_undamped_foundation_carrying_it_all_is_stable_to_500_kmh() -> None:
    ring = tr.RotatingTyre(
        centrifugal_tension_share=0.0, radial_damping=0.0, tangential_damping=0.0, belt_damping=0.0
    )
    for speed_kmh in (300.0, 444.0, 500.0):
        assert ring.modes(speed_kmh / 3.6, orders=range(ring.max_order + 1)).stable.all(), speed_kmh


def test_belt_mass_fraction_and_the_direct_share() -> None:
    ring = tr.RotatingTyre(belt_mass_fraction=0.5)
    assert ring.centrifugal_share == pytest.approx(0.5 * ring.static_centrifugal_share)
    direct = ring.replace(centrifugal_tension_share=0.3)  # one knob replaces the other
    assert direct.belt_mass_fraction is None and direct.centrifugal_share == 0.3
    back = direct.replace(belt_mass_fraction=0.1)
    assert back.centrifugal_tension_share is None
    assert back.centrifugal_share == pytest.approx(0.1 * back.static_centrifugal_share)
    with pytest.raises(tr.InvalidParameterError, match="not both"):
        tr.RotatingTyre(belt_mass_fraction=0.5, centrifugal_tension_share=0.3)
    from_tyre = tr.RotatingTyre.from_tyre(PRESET, belt_mass_fraction=0.5)
    assert from_tyre.belt_mass_fraction == 0.5


def test_cli_modes_rotating_critical_speeds(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["modes", "--rotating", "--speed-kmh", "230", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["critical_speed_kmh"] < 230 < data["paper_critical_speed_kmh"] + 10
    assert data["belt_mass_fraction"] == pytest.approx(DEFAULT_BELT_MASS_FRACTION)
    assert data["centrifugal_tension_share"] == pytest.approx(
        DEFAULT_BELT_MASS_FRACTION * data["static_centrifugal_share"]
    )
    assert data["stationary_paper_critical_speed_kmh"] == pytest.approx(199.9, abs=0.2)
    assert data["stationary_critical_speed_kmh"] < data["critical_speed_kmh"]
    argv = ["modes", "--rotating", "--speed-kmh", "230", "--json", "--belt-mass-fraction", "0.5"]
    assert main(argv) == 0
    half = json.loads(capsys.readouterr().out)
    assert half["critical_speed_kmh"] > data["critical_speed_kmh"]
    assert main([*argv[:-2], "--centrifugal-share", "0"]) == 0
    zero = json.loads(capsys.readouterr().out)
    assert zero["belt_mass_fraction"] is None
    assert zero["critical_speed_kmh"] == pytest.approx(zero["stationary_critical_speed_kmh"])
    # the two knobs exclude each other; the radial ring has neither
    with pytest.raises(SystemExit):
        main([*argv, "--centrifugal-share", "0.3"])
    assert main(["modes", "--belt-mass-fraction", "0.5"]) == 2
    assert main(["modes", "--rotating", "--belt-mass-fraction", "1.5"]) == 1
    capsys.readouterr()


def test_figure_is_agg_safe() -> None:
    import matplotlib

    matplotlib.use("Agg")
    from tyre_ring.plot import plot_rotating_comparison  # the figure lives with the others, in plot/

    fig = plot_rotating_comparison(PRESET, speeds_kmh=[0, 100, 250])
    assert len(fig.axes) == 2
    assert "plot_rotating_comparison" not in tr.rotating.__all__  # the analysis draws nothing


def test_cli_modes_rotating(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["modes", "--rotating", "--speed-kmh", "100", "--orders", "1-6", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["orders"] == [1, 2, 3, 4, 5, 6]
    f, b = np.array(data["forward_hz"]), np.array(data["backward_hz"])
    shift = np.arange(1, 7) * (100 / 3.6 / 0.3) / (2 * math.pi)
    np.testing.assert_allclose(data["ground_forward_hz"], f + shift)
    np.testing.assert_allclose(data["ground_backward_hz"], b - shift)
    assert main(["modes", "--rotating", "--speed-kmh", "50"]) == 0
    assert "forward" in capsys.readouterr().out
    assert main(["modes", "--rotating", "--speed-kmh", "-1"]) == 1  # the model refuses it


@pytest.mark.parametrize(
    "changes",
    [
        {"diameter": 0.0},
        {"mass_per_length": -1.0},
        {"radial_stiffness": float("nan")},
        {"membrane_stiffness": -5.0},
        {"centrifugal_tension_share": 1.5},
        {"centrifugal_tension_share": -0.1},
        {"belt_mass_fraction": 1.01},
        {"belt_mass_fraction": float("nan")},
        {"belt_mass_fraction": True},
        {"max_order": 0},
        {"max_order": 2.5},
        {"radial_only": "yes"},
        {
            "pretension": 0.0,
            "membrane_stiffness": 0.0,
            "radial_stiffness": 0.0,
            "tangential_stiffness": 0.0,
        },
    ],
)
def test_bad_parameters_are_refused(changes: dict[str, object]) -> None:
    with pytest.raises(tr.InvalidParameterError):
        tr.RotatingTyre(**changes)  # type: ignore[arg-type]


def test_bad_calls_are_refused() -> None:
    ring = tr.RotatingTyre()
    bad = [
        lambda: ring.modes(-1.0),
        lambda: ring.modes(float("nan")),
        lambda: ring.modes(10.0, orders=[99]),
        lambda: ring.simulate(tr.Hammer(), 0.01, integrator="euler"),
        lambda: ring.simulate(tr.Hammer(), -1.0),
        lambda: ring.simulate(tr.Hammer(), 0.01, dt=0.0),
        lambda: ring.simulate(tr.Hammer(element=500), 0.01),
        lambda: ring.simulate(tr.MovingLoad(speed=30.0), 0.01),  # prescribed contact
        lambda: ring.steady_wave(0.0),
        lambda: tr.RotatingTyre.from_tyre(PRESET, tangential_ratio=-1.0),
    ]
    for call in bad:
        with pytest.raises(tr.InvalidParameterError):
            call()


# ---- rolling for real: time-stepped in the ground frame (docs/rotating.md, "Rolling for real") -----
def test_rolling_for_real_settles_on_the_steady_wave_behind_the_contact() -> None:
    ring = tr.RotatingTyre()  # critical at 208 km/h
    above = ring.rolling(250 / 3.6)
    assert above.steady.standing_wave
    assert above.settled_within < 2e-3  # the time-stepped ring is on the frequency-domain steady wave
    a = above.alpha
    behind, ahead = (a < -0.3) & (a > -2.0), (a > 0.3) & (a < 2.0)
    assert np.ptp(above.radial[behind]) > 3 * np.ptp(above.radial[ahead])  # the wave trails the contact
    below = ring.rolling(150 / 3.6, duration=0.3)
    assert not below.steady.standing_wave and below.settled_within < 2e-3
    assert np.ptp(below.radial[behind]) < 1.5 * np.ptp(below.radial[ahead])
    with pytest.raises(tr.InvalidParameterError):
        ring.rolling(0.0)
    with pytest.raises(tr.InvalidParameterError):
        ring.rolling(60.0, duration=-1.0)


def test_share_for_a_critical_speed_is_exact() -> None:
    ring = tr.RotatingTyre()
    still = ring.replace(centrifugal_tension_share=0.0).paper_critical_speed()
    for kmh in (250.0, 300.0, 350.0):
        share = ring.share_for_critical_speed(kmh / 3.6)
        assert ring.replace(centrifugal_tension_share=share).paper_critical_speed() == pytest.approx(
            kmh / 3.6, rel=1e-9
        )
        assert share == pytest.approx(1 - (still / (kmh / 3.6)) ** 2, abs=0.01)  # the closed form
    with pytest.raises(tr.InvalidParameterError, match="not a critical speed"):
        ring.share_for_critical_speed(150 / 3.6)  # below α = 0's
