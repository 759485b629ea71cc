"""Rolling: the moving load, steady waves, the critical speed, bending, pressure."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring import _core, rolling
from tyre_ring.simulate.excitations import ContactMode

KMH = 1 / 3.6


def order_content(run: tr.Run, snapshot: int = -1) -> np.ndarray:
    """Complex modal coefficients C_k (k = 0..N/2) of a snapshot in the load's frame."""
    n = run.tyre.n_elements
    k = np.arange(n // 2 + 1)
    w = np.where((k == 0) | (2 * k == n), 1.0, 2.0)
    theta = 2 * np.pi * np.arange(n) / n
    phi = run.snapshot_load_angle[snapshot]
    return (
        (np.exp(-1j * np.multiply.outer(k, theta)) @ run.snapshots[snapshot]) / n * w * np.exp(1j * k * phi)
    )


@pytest.mark.parametrize("speed_kmh", [150, 230, 300])
def test_time_stepped_load_settles_on_the_frequency_domain_profile(preset: tr.Tyre, speed_kmh: float) -> None:
    load = tr.MovingLoad(speed=speed_kmh * KMH, mode="force")
    run = tr.simulate(preset, load, duration=1.2, snapshot_every=1000, record_every=10**6)
    wave = tr.steady_wave(preset, speed_kmh * KMH)
    alpha, x = rolling.load_frame_profile(run)
    y = wave.evaluate(alpha)
    assert np.corrcoef(x, y)[0, 1] > 0.999
    assert np.abs(x).max() == pytest.approx(np.abs(y).max(), rel=0.01)
    # order by order, the resolved orders agree
    c = order_content(run)
    np.testing.assert_allclose(np.abs(c[:10]), np.abs(wave._coefficients[:10]), rtol=0.02, atol=2e-5)


def test_no_standing_wave_below_the_critical_speed_and_one_above(preset: tr.Tyre) -> None:
    vcr = tr.critical_speed(preset)
    speeds = np.arange(100, 321, 5) * KMH
    sweep = tr.speed_sweep(preset, speeds)
    assert not sweep.standing_wave[speeds < vcr].any()
    assert sweep.standing_wave[speeds > vcr * 1.02].all()
    assert vcr <= sweep.onset_speed <= vcr + 5 * KMH


def test_the_paper_230_kmh_looks_like_the_4th_mode_and_waves_get_sparser(preset: tr.Tyre) -> None:
    orders = {v: tr.steady_wave(preset, v * KMH).dominant_order for v in (200, 230, 260, 300)}
    assert orders[230] == 4
    assert orders[200] > orders[230] > orders[300]
    assert orders[230] >= orders[260] >= orders[300]
    waves = [tr.steady_wave(preset, v * KMH) for v in (200, 230, 300)]
    assert waves[0].wavelength < waves[1].wavelength < waves[2].wavelength


def test_the_dominant_order_is_the_one_whose_wave_speed_is_nearest(preset: tr.Tyre) -> None:
    table = {r.order: r.wave_speed_kmh for r in tr.wave_speed_table(preset, range(2, 10))}
    for order in (3, 4, 5, 6):
        wave = tr.steady_wave(preset, table[order] * KMH)
        assert wave.standing_wave and wave.dominant_order == order


def test_the_lattice_artefact_stays_out_of_the_verdict(preset: tr.Tyre) -> None:
    # a one-element footprint at 150 km/h drives short lattice waves (orders beyond N/8), whose
    # discrete wave speeds lie below the continuum's: a 72-mass artefact, not a standing wave
    m = tr.modes(preset)
    slow_lattice_orders = m.order[(m.order > 9) & (m.wave_speed < 150 * KMH)]
    assert slow_lattice_orders.size > 0
    point = tr.steady_wave(preset, 150 * KMH, patch_length=2.2 * preset.spacing)
    short = point.order_amplitude[10:].max()
    assert short > 0.05 * point.order_amplitude[:10].max()
    assert not point.standing_wave
    assert point.dominant_order <= 9


def test_critical_speed_converges_with_n(preset: tr.Tyre) -> None:
    speeds = [tr.critical_speed(preset.with_elements(n)) for n in (72, 144, 288, 576)]
    steps = np.abs(np.diff(speeds))
    assert steps[0] > steps[1] > steps[2]
    assert steps[2] < 0.005 * speeds[-1]
    # without bending the infimum is the string's c, reached only by ever shorter waves: at 8 elements a
    # wavelength the lattice gives c·sin(π/8)/(π/8)
    c = preset.continuum()["wave_speed"]
    assert speeds[-1] == pytest.approx(c * math.sin(math.pi / 8) / (math.pi / 8), rel=2e-3)


def test_bending_gives_a_true_minimum_that_the_lattice_converges_to(preset: tr.Tyre) -> None:
    c = preset.continuum()
    ei = 2.0  # N·m²: the minimum's wavelength 2π(EI/k)^¼ ≈ 0.29 m is well resolved on 72 elements
    bent = tr.Tyre.from_continuum(
        diameter=0.6,
        n_elements=576,
        mass_per_length=c["mass_per_length"],
        tension=c["tension"],
        foundation_stiffness=c["foundation_stiffness"],
        bending_stiffness=ei,
    )
    formula = math.sqrt((c["tension"] + 2 * math.sqrt(ei * c["foundation_stiffness"])) / c["mass_per_length"])
    assert rolling.continuum_critical_speed(bent) == pytest.approx(formula, rel=1e-12)
    # on a ring the orders are discrete: the lowest wave speed sits at the order nearest the minimum
    assert tr.critical_speed(bent) == pytest.approx(formula, rel=0.01)
    assert tr.critical_speed(bent.with_elements(72)) == pytest.approx(formula, rel=0.03)
    wavelength = 2 * math.pi * (ei / c["foundation_stiffness"]) ** 0.25
    m = tr.modes(bent)
    best = m.order[1:40][np.argmin(m.wave_speed[1:40])]
    assert math.pi * 0.6 / best == pytest.approx(wavelength, rel=0.1)


def test_lower_pressure_lowers_the_critical_speed_and_lengthens_the_delay(preset: tr.Tyre) -> None:
    results = []
    for pressure in (1.5e5, 2e5, 2.5e5):
        tyre = preset.at_pressure(pressure)
        delay = tr.simulate(tyre, tr.Hammer(), duration=0.04, sensors=[36]).half_delay
        results.append((tr.critical_speed(tyre), delay))
    assert results[0][0] < results[1][0] < results[2][0]
    assert results[0][1] > results[1][1] > results[2][1]
    assert preset.at_pressure(2e5) == preset.replace(name=preset.at_pressure(2e5).name)
    # tension proportional to pressure: c ∝ √p
    c = [preset.at_pressure(p).continuum()["wave_speed"] for p in (1e5, 4e5)]
    assert c[1] / c[0] == pytest.approx(2.0, rel=1e-12)
    assert 0.05 < preset.belt_width() < 0.15


def test_prescribed_patch_and_penalty_contact_in_the_time_domain(preset: tr.Tyre) -> None:
    run = tr.simulate(preset, tr.MovingLoad(speed=100 * KMH), duration=0.3, snapshot_every=500)
    alpha, x = rolling.load_frame_profile(run)
    r, d = preset.radius, 0.005
    facing = np.cos(alpha) > 0
    road = (r - d) / np.cos(alpha[facing]) - r
    patch = road < 0
    assert patch.sum() >= 3
    np.testing.assert_allclose(x[facing][patch], road[patch], rtol=1e-12)
    contact = tr.simulate(
        preset,
        tr.MovingLoad(speed=100 * KMH, mode="penalty", contact_stiffness=2e5, contact_damping=2.0),
        duration=0.3,
        sensors=[0],
    )
    assert np.all(contact.contact_force >= 0)
    assert contact.contact_force[-1] > 0
    assert np.isnan(run.contact_force).all()


def test_a_batch_of_speeds_in_one_call(preset: tr.Tyre) -> None:
    speeds = np.array([150, 230]) * KMH
    loads = [tr.MovingLoad(speed=v, mode="force") for v in speeds]
    batch = tr.simulate_batch([preset, preset], loads, duration=0.8, snapshot_every=4000, record_every=10**6)
    for k, v in enumerate(speeds):
        c = order_content(batch[k])
        wave = tr.steady_wave(preset, v)
        assert np.abs(c[4]) == pytest.approx(np.abs(wave._coefficients[4]), rel=0.05)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": 0.0}, "speed"),
        ({"speed": -10.0}, "speed"),
        ({"speed": 10.0, "depth": -0.01}, "depth"),
        ({"speed": 10.0, "patch_length": 0.0}, "patch_length"),
        ({"speed": 10.0, "depth": 0.01, "patch_length": 0.1}, "not both"),
        ({"speed": 10.0, "mode": "glue"}, "mode"),
        ({"speed": 10.0, "load": -5.0}, "load"),
    ],
)
def test_bad_moving_loads(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(tr.InvalidParameterError, match=match):
        tr.MovingLoad(**kwargs)  # type: ignore[arg-type]


def test_bad_moving_loads_against_the_tyre(preset: tr.Tyre) -> None:
    with pytest.raises(tr.InvalidParameterError, match="radius"):
        tr.simulate(preset, tr.MovingLoad(speed=10.0, depth=0.5), duration=0.01)
    with pytest.raises(tr.InvalidParameterError, match="shorter than the diameter"):
        tr.simulate(preset, tr.MovingLoad(speed=10.0, patch_length=0.7), duration=0.01)
    with pytest.raises(tr.UnstableStepError, match="stability limit"):
        tr.simulate(
            preset, tr.MovingLoad(speed=10.0, mode="penalty", contact_stiffness=1e10), duration=0.01, dt=2e-5
        )
    with pytest.raises(tr.InvalidParameterError, match="uniform"):
        tr.steady_wave(preset.replace(mass=np.linspace(0.04, 0.06, 72)), 50.0)
    with pytest.raises(tr.InvalidParameterError, match="speeds"):
        tr.speed_sweep(preset, [100.0, -1.0])


# ---- quantitative: conservation, the paper's prescribed patch, the sweep ---------------------------
def test_contact_force_balances_the_foundation_over_a_steady_window(preset: tr.Tyre) -> None:
    """Summing §1's equation of motion over the ring, the neighbour and bending terms cancel:
    Σ m ẍ_i = −S_f Σ x_i − D_f Σ ẋ_i − Σ F_i cos ψ_i, with F_i the road's normal force on element i
    (PHYSICS §6's flat road, ψ_i the element's angle from the contact). Over a window the inertia and
    damping terms telescope to boundary terms (symplectic Euler: v' = v + dt·a, x' = x + dt·v'), so
    the mean radial road force equals the mean of −S_f Σ x_i to those terms alone."""
    n, radius, depth, speed = preset.n_elements, preset.radius, 0.005, 100 * KMH
    stiffness, damping = 2e5, 2.0
    load = tr.MovingLoad(
        speed=speed, depth=depth, mode="penalty", contact_stiffness=stiffness, contact_damping=damping
    )
    run = tr.simulate(preset, load, duration=0.4, sensors=list(range(n)))
    x, v, phi = run.displacement, run.velocity, run.load_angle
    # the road's normal force on each element, from the flat road's geometry and the penalty law
    psi = 2 * np.pi * np.arange(n)[None, :] / n - phi[:, None]
    cos, sin = np.cos(psi), np.sin(psi)
    penetration = (radius + x) * cos - (radius - depth)
    rate = v * cos + (radius + x) * sin * speed / radius
    normal = np.where(
        (cos > 0) & (penetration > 0), np.maximum(stiffness * penetration + damping * rate, 0), 0
    )
    steady = np.flatnonzero(run.t >= 0.1)  # after the load (10 ms) and speed (50 ms) ramps
    k0, k1 = steady[0], steady[-1]
    total = run.contact_force
    np.testing.assert_allclose(total[steady], normal[steady].sum(axis=1), rtol=1e-12)
    radial = (normal * cos).sum(axis=1)
    window = slice(k0, k1)
    mean_radial = radial[window].mean()
    mean_springs = -(preset.s_f * x[window].sum(axis=1)).mean()
    count, dt = k1 - k0, run.dt
    dx, dv = x[k1].sum() - x[k0].sum(), v[k1].sum() - v[k0].sum()
    boundary = -(preset.d_f * (dx / dt - dv) + preset.mass * dv / dt) / count
    assert mean_radial == pytest.approx(mean_springs + boundary, rel=1e-9)
    assert abs(boundary) < 1e-3 * total[window].mean()  # the damping's (and inertia's) share: < 0.1 %
    # the recorded normal force is not the radial sum: the patch's elements push obliquely
    obliquity = (total[window].mean() - mean_radial) / total[window].mean()
    half_angle = load.patch_half_angle(radius)
    assert 0 < obliquity < 1 - math.cos(half_angle)


@pytest.mark.parametrize("speed_kmh", [150, 230])
def test_the_paper_prescribed_patch_time_stepped(preset: tr.Tyre, speed_kmh: float) -> None:
    """The paper's own contact (the patch follows the road exactly), time-stepped: at 230 km/h the
    4th order stands behind the contact, at 150 km/h no order does (the paper's Fig. 6 and its text)."""
    run = tr.simulate(
        preset, tr.MovingLoad(speed=speed_kmh * KMH), duration=0.8, snapshot_every=250, record_every=10**6
    )
    coefficients = np.array([order_content(run, j) for j in np.flatnonzero(run.snapshot_t > 0.5)])
    mean = coefficients.mean(axis=0)
    resolved = np.abs(mean[2:10])  # the orders the lattice resolves, beyond the rim's (k = 1)
    dominant = 2 + int(np.argmax(resolved))
    others = np.delete(resolved, dominant - 2)
    # the resolved profile behind the contact (α < 0: the load moves toward +θ) and ahead of it
    alpha = np.linspace(-np.pi, np.pi, 721)
    profile = np.real(np.exp(1j * np.outer(alpha, np.arange(10))) @ mean[:10])
    behind = np.abs(profile[alpha < -0.6]).max()
    ahead = np.abs(profile[alpha > 0.6]).max()
    if speed_kmh == 230:
        assert dominant == 4
        assert resolved[dominant - 2] > 3 * others.max()  # one order resonates
        assert behind > 1.5 * ahead  # and its wave trails the contact
        spread = np.abs(coefficients[:, dominant] - mean[dominant]).max() / abs(mean[dominant])
        assert spread < 0.01  # it stands still in the load's frame
        nearest = min(tr.wave_speed_table(preset, range(2, 10)), key=lambda r: abs(r.wave_speed_kmh - 230))
        assert nearest.order == 4  # the eigenmode whose wave speed is nearest (§6)
    else:
        assert np.all(np.diff(np.abs(mean[1:10])) < 0)  # the bowl's spectrum: no order stands out
        assert behind == pytest.approx(ahead, rel=0.2)  # and nothing trails the contact


def test_the_sweeps_steady_wave_analysis_equals_direct_calls(tmp_path, preset: tr.Tyre) -> None:
    from tyre_ring import sweep

    config = {
        "sweep": {"analysis": "steady_wave", "chunk_size": 4},
        "grid": {"pressure_mpa": [0.15, 0.25], "speed_kmh": [150.0, 200.0, 230.0, 280.0]},
        "options": {"depth_m": 0.004},
    }
    sweep.run_sweep(sweep.parse_config(config), tmp_path / "sw.zarr", progress=False)
    ds = sweep.open_results(tmp_path / "sw.zarr")
    assert ds["standing_wave"].dims == ("pressure_mpa", "speed_kmh")
    assert ds["amplitude_m"].attrs["units"] == "m" and ds["critical_speed_kmh"].attrs["units"] == "km/h"
    for i, pressure in enumerate((0.15, 0.25)):
        tyre = preset.at_pressure(pressure * 1e6)
        for j, speed in enumerate((150.0, 200.0, 230.0, 280.0)):
            wave = tr.steady_wave(tyre, speed * KMH, depth=0.004)
            assert bool(ds["standing_wave"][i, j]) is wave.standing_wave
            assert int(ds["dominant_order"][i, j]) == wave.dominant_order
            assert float(ds["amplitude_m"][i, j]) == pytest.approx(wave.amplitude, rel=1e-12)
            assert float(ds["critical_speed_kmh"][i, j]) == pytest.approx(
                3.6 * wave.critical_speed, rel=1e-12
            )


@pytest.mark.parametrize("mode", ["prescribed", "force"])
def test_moving_loads_on_the_lane_kernel_give_the_scalar_bits(mode: ContactMode) -> None:
    """A batch of moving loads (speeds differing, ramps on and off) on the lane kernel, on one and
    two threads, against each tyre stepped alone: every output the same to the bit."""
    base = tr.Tyre.preset("pirelli-175-70-r13")
    tyres = tr.TyreBatch.from_tyre(base, s_n=base.s_n * np.linspace(0.8, 1.2, 11))
    loads = [
        tr.MovingLoad(speed=(60.0 + 15.0 * k) / 3.6, mode=mode, speed_ramp=0.004 * (k % 2), load_ramp=0.002)
        for k in range(11)
    ]
    exc = [m._to_core(base) for m in loads]

    def run(kernel: _core._Kernel, threads: int) -> _core.BatchOutput:
        return _core.simulate_batch(
            tyres.rings(),
            exc,
            duration=0.01,
            dt=2e-5,
            integrator="symplectic_euler",
            sensors=[0, 5, 40],
            record_every=2,
            snapshot_every=50,
            front_fraction=0.05,
            allow_unstable=False,
            threads=threads,
            kernel=kernel,
        )

    scalar = run("scalar", 1)
    assert np.abs(scalar.displacement).max() > 1e-4  # the load pressed the tread in
    names = ("displacement", "velocity", "acceleration", "snapshots", "load_angle", "snapshot_load_angle")
    for threads in (1, 2):
        lanes = run("lanes", threads)
        for name in names:
            np.testing.assert_array_equal(getattr(lanes, name), getattr(scalar, name), err_msg=name)
