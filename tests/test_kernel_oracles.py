"""Oracles for the physics kernel: closed forms, an independent NumPy reference, symmetry, the detector.

Every expected value here comes from docs/physics.md (closed forms of §2, integrators of §4, the detector of
§5) through ``tests/reference.py``, written independently of the Rust kernel; no number is copied from the
kernel's output. No assertion is about time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import reference as ref
import tyre_ring as tr
from conftest import random_ring, scattered_ring

INTEGRATORS = ("euler", "symplectic_euler", "exact")
PROPERTY = settings(max_examples=15, deadline=None)


# ---- helpers -----------------------------------------------------------------------------------------
def relative_error(got: np.ndarray, want: np.ndarray) -> float:
    """max |got − want| over max |want| (shapes must agree)."""
    assert got.shape == want.shape, (got.shape, want.shape)
    return float(np.max(np.abs(got - want)) / np.max(np.abs(want)))


def full_run(
    tyre: tr.Tyre,
    excitation: tr.Hammer | tr.ModeShape | tr.InitialState,
    *,
    dt: float,
    n_steps: int,
    integrator: str,
    **options: Any,
) -> tr.Run:
    """A kernel run recording every element at every step (sensors = all, snapshots every step)."""
    n = tyre.n_elements
    run = tr.simulate(
        tyre,
        excitation,
        duration=n_steps * dt,
        dt=dt,
        integrator=integrator,
        sensors=list(range(n)),
        record_every=1,
        snapshot_every=1,
        **options,
    )
    assert run.n_steps == n_steps
    assert run.displacement.shape == (n_steps + 1, n)
    assert run.snapshots.shape == (n_steps + 1, n)
    return run


def reference_run(
    tyre: tr.Tyre,
    excitation: tr.Hammer | tr.ModeShape | tr.InitialState,
    *,
    dt: float,
    n_steps: int,
    integrator: str,
) -> ref.Trajectory:
    """The same run in the NumPy reference."""
    ring = ref.Ring.from_tyre(tyre)
    n = ring.n
    force = ref.no_force(n)
    if isinstance(excitation, tr.Hammer):
        x0, v0 = ref.hammer_start(ring, excitation.element, excitation.impulse, excitation.duration)
        force = ref.hammer_force(n, excitation.element, excitation.impulse, excitation.duration)
    elif isinstance(excitation, tr.ModeShape):
        x0 = ref.mode_shape(n, excitation.order, excitation.amplitude, excitation.phase)
        v0 = np.zeros(n)
    else:
        x0 = np.array(excitation.x)
        v0 = np.zeros(n) if excitation.v is None else np.array(excitation.v)
    return ref.simulate(ring, x0, v0, force, dt=dt, n_steps=n_steps, integrator=integrator)


def uniform_tyre(n: int = 24, *, damped: bool = True, s_b: float = 2.0e3) -> tr.Tyre:
    """A uniform ring near the preset's physics (m = 0.05 kg), optionally damped, with bending."""
    return tr.Tyre(
        n_elements=n,
        diameter=0.6,
        mass=0.05,
        s_f=1.2e4,
        d_f=1.0 if damped else 0.0,
        s_n=2.0e5,
        d_n=6.0 if damped else 0.0,
        s_b=s_b if damped else 0.0,
    )


def nonuniform_tyre(seed: int = 20240611, n: int = 20) -> tr.Tyre:
    """A non-uniform damped ring with bending: every per-element and per-link parameter scattered ±40 %."""
    return scattered_ring(seed, n, 0.4, mass=0.05, s_f=1.2e4, d_f=2.0, s_n=2.0e5, d_n=20.0, s_b=1.0e4)


def mirror(index: int, about: int, n: int) -> int:
    return (2 * about - index) % n


# ---- the reference itself ----------------------------------------------------------------------------
@pytest.mark.parametrize("n", [3, 4, 5, 9, 16])
def test_reference_force_law_equals_its_matrices(n: int) -> None:
    """The term-by-term force law of §1 and the assembled K, C agree; K is symmetric, PSD, rows sum to s_f."""
    rng = np.random.default_rng(n)
    ring = ref.Ring(
        diameter=0.6,
        mass=rng.uniform(0.03, 0.07, n),
        s_f=rng.uniform(1e4, 2e4, n),
        d_f=rng.uniform(0.0, 3.0, n),
        s_n=rng.uniform(1e5, 3e5, n),
        d_n=rng.uniform(0.0, 10.0, n),
        s_b=rng.uniform(0.0, 1e4),
    )
    x, v, f = rng.normal(size=(3, n))
    k, c = ref.stiffness_matrix(ring), ref.damping_matrix(ring)
    want = (-k @ x - c @ v + f) / ring.mass
    np.testing.assert_allclose(
        ref.acceleration(ring, x, v, f), want, rtol=1e-12, atol=1e-12 * np.abs(want).max()
    )
    assert np.array_equal(k, k.T) and np.array_equal(c, c.T)
    np.testing.assert_allclose(k.sum(axis=1), ring.s_f, rtol=1e-9, atol=1e-9 * ring.s_n.max())
    assert np.linalg.eigvalsh(k).min() > 0.0


def test_reference_exact_equals_closed_form() -> None:
    """The expm integrator of the reference against the damped closed form of one mode."""
    tyre = uniform_tyre(16)
    ring = ref.Ring.from_tyre(tyre)
    order, amplitude = 3, 1e-3
    s = ref.mode_stiffness(1.2e4, 2.0e5, tyre.s_b, order, 16)
    c = ref.mode_damping(1.0, 6.0, order, 16)
    dt = 2.0 * math.pi / math.sqrt(s / 0.05) / 30.0
    x0 = ref.mode_shape(16, order, amplitude, 0.4)
    traj = ref.simulate(ring, x0, np.zeros(16), ref.no_force(16), dt=dt, n_steps=200, integrator="exact")
    q, _, _ = ref.free_oscillator(0.05, s, c, traj.t)
    assert np.max(np.abs(traj.x - np.outer(q, x0))) < 1e-11 * amplitude


# ---- the exact integrator against the closed form of a mode (§2) -------------------------------------
@pytest.mark.parametrize("damped", [False, True], ids=["undamped", "damped"])
@pytest.mark.parametrize("order", [0, 1, 5, 12])
@pytest.mark.parametrize("periods_per_step", [1.0 / 40.0, 3.37], ids=["fine", "several-periods"])
def test_exact_follows_the_closed_form_of_a_mode(damped: bool, order: int, periods_per_step: float) -> None:
    """x_i = A q(t) cos(nθ_i − φ), q the mode's free oscillator, to rounding; also at dt = 3.37 periods."""
    n = 24
    tyre = uniform_tyre(n, damped=damped)
    arrays = tyre.element_arrays()
    m = 0.05
    s = ref.mode_stiffness(1.2e4, 2.0e5, tyre.s_b, order, n)
    c = ref.mode_damping(float(arrays["d_f"][0]), float(arrays["d_n"][0]), order, n)
    omega = math.sqrt(s / m)
    dt = periods_per_step * 2.0 * math.pi / omega
    n_steps = 400 if periods_per_step < 1.0 else 40
    amplitude, phase = 1e-3, 0.3
    run = full_run(tyre, tr.ModeShape(order, amplitude, phase), dt=dt, n_steps=n_steps, integrator="exact")
    q, qd, qdd = ref.free_oscillator(m, s, c, run.t)
    shape = ref.mode_shape(n, order, amplitude, phase)
    tol = 1e-12
    assert np.max(np.abs(run.displacement - np.outer(q, shape))) < tol * amplitude
    assert np.max(np.abs(run.velocity - np.outer(qd, shape))) < tol * amplitude * omega
    assert np.max(np.abs(run.acceleration - np.outer(qdd, shape))) < tol * amplitude * omega**2
    np.testing.assert_array_equal(run.snapshots, run.displacement)


# ---- first-order convergence of the explicit integrators (§4) ----------------------------------------
@pytest.mark.parametrize("integrator", ["euler", "symplectic_euler"])
def test_explicit_integrators_converge_at_first_order(integrator: str) -> None:
    """Max error against `exact` on a damped ring with bending halves when dt halves (ratio ≈ 2)."""
    n = 24
    tyre = uniform_tyre(n, damped=True).replace(d_f=2.0, d_n=10.0)
    x0 = ref.mode_shape(n, 2, 1e-3, 0.1) + ref.mode_shape(n, 5, 5e-4, 0.7)
    v0 = ref.mode_shape(n, 3, 0.1, 0.2)
    excitation = tr.InitialState(x0, v0)
    duration = 0.01
    errors = []
    for dt in (4e-6, 2e-6, 1e-6):
        steps = round(duration / dt)
        got = full_run(tyre, excitation, dt=dt, n_steps=steps, integrator=integrator)
        exact = full_run(tyre, excitation, dt=dt, n_steps=steps, integrator="exact")
        errors.append(relative_error(got.displacement, exact.displacement))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert errors[2] < 1e-2, errors
    for ratio in ratios:
        assert 1.8 < ratio < 2.2, (errors, ratios)


# ---- the kernel against the NumPy reference on a non-uniform ring ------------------------------------
EXCITATIONS: dict[str, tr.Hammer | tr.ModeShape | tr.InitialState] = {
    "half-sine-hammer": tr.Hammer(element=3, impulse=1e-2, duration=1e-3),
    "ideal-hammer": tr.Hammer(element=7, impulse=-2e-2, duration=0.0),
    "initial-state": tr.InitialState(
        np.random.default_rng(5).normal(0.0, 1e-3, 20), np.random.default_rng(6).normal(0.0, 0.1, 20)
    ),
    "mode-shape": tr.ModeShape(3, 1e-3, 0.2),
}


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("name", list(EXCITATIONS))
def test_kernel_equals_reference_on_a_nonuniform_ring(integrator: str, name: str) -> None:
    """Displacement, velocity, acceleration (with f(t_k)/m) and snapshots of every element at every step."""
    tyre = nonuniform_tyre()
    excitation = EXCITATIONS[name]
    dt, n_steps = 2e-5, 1500
    assert ref.spectral_radius(ref.Ring.from_tyre(tyre), dt, integrator) < 1.0  # a stable step
    run = full_run(tyre, excitation, dt=dt, n_steps=n_steps, integrator=integrator)
    want = reference_run(tyre, excitation, dt=dt, n_steps=n_steps, integrator=integrator)
    np.testing.assert_allclose(run.t, want.t, rtol=1e-15, atol=0.0)
    for got, expected in (
        (run.displacement, want.x),
        (run.velocity, want.v),
        (run.acceleration, want.a),
        (run.snapshots, want.x),
    ):
        assert relative_error(got, expected) < 1e-10
    if isinstance(excitation, tr.Hammer):
        fronts = ref.detect_fronts(
            want.x, want.t, hit=excitation.element, sensors=list(range(20)), spacing=tyre.spacing
        )
        np.testing.assert_allclose(run.arrival_time, fronts.arrival_time, rtol=0.0, atol=1e-6 * dt)
        assert run.front_speed == pytest.approx(fronts.front_speed, rel=1e-8)
        assert run.half_delay == pytest.approx(fronts.half_delay, rel=0.0, abs=1e-6 * dt)
    else:
        assert np.all(np.isnan(run.arrival_time))


# ---- stability limits (§4) ---------------------------------------------------------------------------
@pytest.mark.parametrize("integrator", ["euler", "symplectic_euler"])
@pytest.mark.parametrize("kind", ["uniform", "nonuniform"])
def test_stability_limit_is_where_the_one_step_matrix_reaches_unit_radius(integrator: str, kind: str) -> None:
    """Tyre.stability_limit against the spectral radius of the reference's free one-step matrix."""
    tyre = uniform_tyre(24) if kind == "uniform" else nonuniform_tyre()
    ring = ref.Ring.from_tyre(tyre)
    limit = tyre.stability_limit(integrator)
    assert 0.0 < limit < math.inf
    assert ref.spectral_radius(ring, 0.995 * limit, integrator) <= 1.0 + 1e-12
    assert ref.spectral_radius(ring, 1.005 * limit, integrator) > 1.0
    assert tyre.stability_limit("exact") == math.inf


def test_symplectic_limit_of_the_undamped_uniform_ring_is_two_over_omega_max() -> None:
    n = 24
    tyre = uniform_tyre(n, damped=False)
    omega_max = max(math.sqrt(ref.mode_stiffness(1.2e4, 2.0e5, 0.0, k, n) / 0.05) for k in range(n // 2 + 1))
    assert tyre.stability_limit("symplectic_euler") == pytest.approx(2.0 / omega_max, rel=1e-12)


# ---- symmetry ------------------------------------------------------------------------------------------
def hammer_on_uniform_ring(integrator: str, hit: int, duration: float, n: int = 24) -> tr.Run:
    tyre = uniform_tyre(n)
    return full_run(
        tyre,
        tr.Hammer(element=hit, impulse=1e-2, duration=duration),
        dt=5e-6,
        n_steps=1600,
        integrator=integrator,
    )


@pytest.mark.parametrize("integrator", ["euler", "symplectic_euler"])
@pytest.mark.parametrize("hit", [0, 7])
@pytest.mark.parametrize("duration", [0.0, 5e-4])
def test_mirror_states_stay_mirror_to_the_bit(integrator: str, hit: int, duration: float) -> None:
    """Uniform ring, hammer at `hit`: x, v and arrival at hit ± d are bit-identical; the two fronts
    reach the neighbours of the opposite point together, before the opposite point itself."""
    n = 24
    run = hammer_on_uniform_ring(integrator, hit, duration, n)
    flip = [mirror(i, hit, n) for i in range(n)]
    for values in (run.displacement, run.velocity, run.snapshots):
        assert np.array_equal(values, values[:, flip])
    assert np.array_equal(run.arrival_time, run.arrival_time[flip])
    opposite = (hit + n // 2) % n
    left, right = (opposite - 1) % n, (opposite + 1) % n
    assert run.arrival_time[left] == run.arrival_time[right]
    assert run.arrival_time[left] < run.arrival_time[opposite] == run.half_delay
    assert np.all(np.isfinite(run.arrival_time))


@pytest.mark.parametrize("integrator", ["euler", "symplectic_euler"])
def test_recorded_acceleration_of_mirror_sensors_is_bit_identical(integrator: str) -> None:
    """KERNEL FINDING (fails): x and v stay mirror to the bit, but the recorded acceleration of the
    explicit integrators is evaluated with the general per-element force law (Ring::element_force,
    x_i − x_{i+1} and x_i − x_{i−1} as separate terms) rather than the mirror-symmetric uniform form, so
    mirror accelerometers differ in the last bits (~1e-16 relative) from step 1 on (elements 1 and 23)."""
    n = 24
    run = hammer_on_uniform_ring(integrator, 0, 0.0, n)
    flip = [mirror(i, 0, n) for i in range(n)]
    assert np.array_equal(run.acceleration, run.acceleration[:, flip])


@pytest.mark.parametrize("integrator", ["euler", "symplectic_euler"])
@pytest.mark.parametrize("hit", [0, 7])
def test_recorded_acceleration_of_mirror_sensors_agrees_to_rounding(integrator: str, hit: int) -> None:
    n = 24
    run = hammer_on_uniform_ring(integrator, hit, 5e-4, n)
    flip = [mirror(i, hit, n) for i in range(n)]
    assert relative_error(run.acceleration[:, flip], run.acceleration) < 1e-14


@pytest.mark.parametrize("hit", [0, 7])
def test_exact_integrator_keeps_mirror_states_to_rounding(hit: int) -> None:
    n = 24
    run = hammer_on_uniform_ring("exact", hit, 5e-4, n)
    flip = [mirror(i, hit, n) for i in range(n)]
    for values in (run.displacement, run.velocity, run.acceleration):
        assert relative_error(values[:, flip], values) < 1e-13
    np.testing.assert_allclose(run.arrival_time[flip], run.arrival_time, rtol=0.0, atol=1e-9 * run.dt)
    opposite = (hit + n // 2) % n
    assert run.arrival_time[opposite - 1] == pytest.approx(
        run.arrival_time[(opposite + 1) % n], abs=1e-9 * run.dt
    )


def test_mirror_sensors_agree_on_the_preset() -> None:
    """The paper's tyre hit at element 5: sensors 23|59 and 18|64 are mirror pairs about it."""
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    run = tr.simulate(tyre, tr.Hammer(element=5), duration=0.03, sensors=[5, 23, 41, 64, 59, 18])
    assert np.array_equal(run.displacement[:, 1], run.displacement[:, 4])
    assert np.array_equal(run.displacement[:, 3], run.displacement[:, 5])
    assert run.arrival_time[1] == run.arrival_time[4] and run.arrival_time[3] == run.arrival_time[5]
    assert run.arrival_time[3] < run.arrival_time[1] < run.arrival_time[2] == run.half_delay


# ---- the wave-front detector (§5) on the kernel's own snapshots ---------------------------------------
DETECTOR_CASES = [
    # (integrator, hit, pulse duration, fraction, sensors as offsets from the hit; None = the default)
    ("symplectic_euler", 0, 0.0, 0.05, None),
    ("symplectic_euler", 5, 5e-4, 0.05, "all"),
    ("exact", 11, 0.0, 0.1, [0, 3]),
    ("euler", 2, 1e-3, 0.02, [4, -4, 0]),
    ("exact", 3, 5e-4, 0.05, [1, 2, 6, 12, -5]),
]


@pytest.mark.parametrize(("integrator", "hit", "pulse", "fraction", "offsets"), DETECTOR_CASES)
@pytest.mark.parametrize("kind", ["uniform", "nonuniform"])
def test_reference_detector_on_kernel_snapshots_gives_the_kernel_fronts(
    integrator: str, hit: int, pulse: float, fraction: float, offsets: Sequence[int] | str | None, kind: str
) -> None:
    n = 24 if kind == "uniform" else 20
    tyre = uniform_tyre(n) if kind == "uniform" else nonuniform_tyre(n=n)
    sensors: list[int] | None
    if offsets is None:
        sensors = None
    elif offsets == "all":
        sensors = list(range(n))
    else:
        sensors = [(hit + int(d)) % n for d in offsets]
    dt = 5e-6 if integrator != "euler" else 2e-5 if kind == "nonuniform" else 5e-6
    assert ref.spectral_radius(ref.Ring.from_tyre(tyre), dt, integrator) < 1.0
    run = tr.simulate(
        tyre,
        tr.Hammer(element=hit, impulse=1e-2, duration=pulse),
        duration=0.01,
        dt=dt,
        integrator=integrator,
        sensors=sensors,
        snapshot_every=1,
        front_fraction=fraction,
    )
    used = [int(s) for s in run.sensors]
    if sensors is None:
        assert used == [0, n // 4, n // 2, 3 * n // 4]
    fronts = ref.detect_fronts(
        run.snapshots, run.snapshot_t, hit=hit, sensors=used, spacing=tyre.spacing, fraction=fraction
    )
    assert np.all(np.isfinite(fronts.arrival_time)) and math.isfinite(fronts.half_delay)
    np.testing.assert_allclose(run.arrival_time, fronts.arrival_time, rtol=0.0, atol=1e-6 * dt)
    assert run.half_delay == pytest.approx(fronts.half_delay, rel=0.0, abs=1e-6 * dt)
    assert math.isfinite(fronts.front_speed)
    assert run.front_speed == pytest.approx(fronts.front_speed, rel=1e-8)


def test_front_speed_needs_two_distinct_sensor_distances() -> None:
    """One sensor off the hit point and no sensor on it: no line to fit, NaN in both detectors."""
    tyre = uniform_tyre(24)
    run = tr.simulate(tyre, tr.Hammer(element=5), duration=0.006, dt=5e-6, sensors=[8], snapshot_every=1)
    fronts = ref.detect_fronts(run.snapshots, run.snapshot_t, hit=5, sensors=[8], spacing=tyre.spacing)
    assert math.isfinite(run.arrival_time[0])
    assert run.arrival_time[0] == pytest.approx(fronts.arrival_time[0], abs=1e-6 * run.dt)
    assert math.isnan(run.front_speed) and math.isnan(fronts.front_speed)


def test_arrival_times_use_every_step_not_only_the_records() -> None:
    tyre = uniform_tyre(24)
    hammer = tr.Hammer(element=4, duration=5e-4)
    every = tr.simulate(tyre, hammer, duration=0.01, dt=5e-6, sensors=[4, 8, 10, 16])
    sparse = tr.simulate(tyre, hammer, duration=0.01, dt=5e-6, sensors=[4, 8, 10, 16], record_every=7)
    assert np.array_equal(every.arrival_time, sparse.arrival_time)
    assert every.half_delay == sparse.half_delay and every.front_speed == sparse.front_speed
    np.testing.assert_array_equal(sparse.t, every.t[::7])
    np.testing.assert_array_equal(sparse.displacement, every.displacement[::7])


# ---- batches and threads -------------------------------------------------------------------------------
RUN_FIELDS = ("t", "displacement", "velocity", "acceleration", "snapshot_t", "snapshots", "arrival_time")


def assert_same_run(a: tr.Run, b: tr.Run) -> None:
    for name in RUN_FIELDS:
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    for name in ("front_speed", "half_delay", "dt", "n_steps"):
        x, y = getattr(a, name), getattr(b, name)
        assert x == y or (math.isnan(x) and math.isnan(y)), name


def safe_dt(tyres: Sequence[tr.Tyre], integrator: str) -> float:
    """A step well inside every tyre's stability limit, at most 10 µs."""
    return min(1e-5, *(0.5 * t.stability_limit(integrator) for t in tyres))


def batch_tyres() -> list[tr.Tyre]:
    base = uniform_tyre(20)
    return [base, base.replace(s_n=3.0e5), nonuniform_tyre(n=20), base.replace(d_n=1.0, s_b=0.0)]


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_batch_equals_single_runs(integrator: str) -> None:
    tyres = batch_tyres()
    hammer = tr.Hammer(element=2, duration=5e-4)
    dt = safe_dt(tyres, integrator)
    options: dict[str, Any] = {"duration": 0.006, "dt": dt, "integrator": integrator, "snapshot_every": 10}
    batch = tr.simulate_batch(tyres, hammer, **options)
    assert len(batch) == len(tyres)
    for k, tyre in enumerate(tyres):
        assert_same_run(batch[k], tr.simulate(tyre, hammer, **options))


def test_batch_default_step_is_the_smallest_of_the_single_defaults() -> None:
    tyres = batch_tyres()
    batch = tr.simulate_batch(tyres, tr.Hammer(), duration=0.002)
    assert batch.dt == min(tr.simulate(t, tr.Hammer(), duration=0.002).dt for t in tyres)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_thread_count_does_not_change_a_bit(integrator: str) -> None:
    base = uniform_tyre(20)
    tyres = [base.replace(s_n=s) for s in np.linspace(1.5e5, 3.0e5, 7)] + [nonuniform_tyre(n=20)]
    dt = safe_dt(tyres, integrator)
    options: dict[str, Any] = {"duration": 0.005, "dt": dt, "integrator": integrator, "snapshot_every": 25}
    one = tr.simulate_batch(tyres, tr.Hammer(element=1), threads=1, **options)
    for threads in (2, None):
        other = tr.simulate_batch(tyres, tr.Hammer(element=1), threads=threads, **options)
        for k in range(len(tyres)):
            assert_same_run(one[k], other[k])


def test_tyre_batch_from_tyre_equals_a_list_of_tyres() -> None:
    base = nonuniform_tyre(n=20)
    s_n = np.linspace(1.5e5, 2.5e5, 3)
    d_f = np.random.default_rng(3).uniform(0.5, 3.0, (3, 20))
    grid = tr.TyreBatch.from_tyre(base, s_n=s_n, d_f=d_f, s_b=np.array([0.0, 1e3, 5e3]))
    listed = [base.replace(s_n=float(s_n[k]), d_f=d_f[k], s_b=[0.0, 1e3, 5e3][k]) for k in range(3)]
    options: dict[str, Any] = {"duration": 0.004, "dt": 1e-5, "integrator": "symplectic_euler"}
    a = tr.simulate_batch(grid, tr.Hammer(duration=3e-4), **options)
    b = tr.simulate_batch(listed, tr.Hammer(duration=3e-4), **options)
    for k in range(3):
        assert_same_run(a[k], b[k])


# ---- properties over random uniform rings (hypothesis) -------------------------------------------------
@st.composite
def uniform_rings(draw: st.DrawFn, *, damped: bool, max_zeta: float = 0.2) -> tr.Tyre:
    """Uniform rings with N even, preset-like stiffness per mass and (if damped) light damping."""
    n = 2 * draw(st.integers(4, 24))
    mass = draw(st.floats(0.01, 0.2))
    s_f = mass * draw(st.floats(1e4, 1e6))
    s_n = mass * draw(st.floats(5e5, 1e7))
    s_b = mass * draw(st.sampled_from([0.0, 1e3, 1e5]))
    d_f = d_n = 0.0
    if damped:
        # ζ at order 0 and at N/2 below max_zeta
        d_f = draw(st.floats(0.0, max_zeta)) * 2.0 * math.sqrt(s_f * mass)
        d_n = draw(st.floats(0.0, max_zeta)) * 2.0 * math.sqrt((s_f + 4.0 * s_n) * mass) / 4.0
    return tr.Tyre(n_elements=n, diameter=0.6, mass=mass, s_f=s_f, d_f=d_f, s_n=s_n, d_n=d_n, s_b=s_b)


@PROPERTY
@given(tyre=uniform_rings(damped=True), seed=st.integers(0, 2**32 - 1), steps_per_period=st.floats(0.3, 40.0))
def test_exact_energy_never_increases_on_a_damped_ring(
    tyre: tr.Tyre, seed: int, steps_per_period: float
) -> None:
    """½vᵀMv + ½xᵀKx from the `exact` run is non-increasing step by step, for fine and coarse steps."""
    n = tyre.n_elements
    ring = ref.Ring.from_tyre(tyre)
    rng = np.random.default_rng(seed)
    excitation = tr.InitialState(rng.normal(0.0, 1e-3, n), rng.normal(0.0, 0.1, n))
    omega0 = math.sqrt(float(ring.s_f[0]) / float(ring.mass[0]))
    dt = 2.0 * math.pi / omega0 / steps_per_period
    run = full_run(tyre, excitation, dt=dt, n_steps=200, integrator="exact")
    e = ref.energy(ring, run.displacement, run.velocity)
    assert np.all(np.diff(e) <= 1e-12 * e[0])
    if ring.d_f[0] > 1e-3 * math.sqrt(float(ring.s_f[0] * ring.mass[0])):  # ζ_0 > 0.0005
        assert e[-1] < e[0]


@PROPERTY
@given(tyre=uniform_rings(damped=True, max_zeta=0.05), factor=st.floats(1.3, 3.0))
def test_half_delay_falls_when_the_link_stiffness_rises(tyre: tr.Tyre, factor: float) -> None:
    n = tyre.n_elements
    c_elements = math.sqrt(tyre.uniform_value("s_n") / tyre.uniform_value("mass"))  # elements per second
    duration = 4.0 * (n / 2) / c_elements
    soft = tr.simulate(tyre, tr.Hammer(), duration=duration)
    stiff = tr.simulate(tyre.replace(s_n=factor * tyre.uniform_value("s_n")), tr.Hammer(), duration=duration)
    # on a strongly dispersive or damped ring the front can arrive weaker than the detector's 5 % of
    # the hit peak: no arrival (NaN) is then the right answer, and the property says nothing
    assume(math.isfinite(soft.half_delay) and math.isfinite(stiff.half_delay))
    assert stiff.half_delay < soft.half_delay


def zero_crossings(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    k = np.nonzero(np.sign(y[:-1]) * np.sign(y[1:]) < 0)[0]
    out: np.ndarray = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    return out


@PROPERTY
@given(tyre=uniform_rings(damped=True, max_zeta=0.05), data=st.data())
def test_mode_frequency_measured_from_a_mode_shape_run_is_the_closed_form(
    tyre: tr.Tyre, data: st.DataObject
) -> None:
    """Zero crossings of e^{−σt}cos(ω_d t + ψ) are π/ω_d apart: measure ω_d of an `exact` ModeShape run."""
    n = tyre.n_elements
    order = data.draw(st.integers(0, n // 2), label="order")
    m = tyre.uniform_value("mass")
    s = ref.mode_stiffness(tyre.uniform_value("s_f"), tyre.uniform_value("s_n"), tyre.s_b, order, n)
    c = ref.mode_damping(tyre.uniform_value("d_f"), tyre.uniform_value("d_n"), order, n)
    omega_d = math.sqrt(s / m - (c / (2.0 * m)) ** 2)
    dt = 2.0 * math.pi / omega_d / 64.0
    run = tr.simulate(
        tyre, tr.ModeShape(order), duration=12 * 64 * dt, dt=dt, integrator="exact", sensors=[0]
    )
    crossings = zero_crossings(run.displacement[:, 0], run.t)
    assert len(crossings) >= 22
    measured = math.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0])
    assert measured == pytest.approx(omega_d, rel=1e-5)


@PROPERTY
@given(tyre=uniform_rings(damped=False), data=st.data())
def test_symplectic_euler_rotates_a_mode_at_its_discrete_frequency(
    tyre: tr.Tyre, data: st.DataObject
) -> None:
    """Undamped symplectic Euler: x_{k+1} + x_{k−1} = (2 − ω²dt²) x_k, so a mode's samples satisfy the
    recurrence of cos(ω̃ dt) = 1 − ω²dt²/2; fit it from the run and compare."""
    n = tyre.n_elements
    order = data.draw(st.integers(0, n // 2), label="order")
    s = ref.mode_stiffness(tyre.uniform_value("s_f"), tyre.uniform_value("s_n"), tyre.s_b, order, n)
    omega = math.sqrt(s / tyre.uniform_value("mass"))
    limit = tyre.stability_limit("symplectic_euler")
    dt = data.draw(st.floats(0.05, 0.95), label="fraction of the limit") * limit
    run = tr.simulate(tyre, tr.ModeShape(order), duration=300 * dt, dt=dt, sensors=[0])
    x = run.displacement[:, 0]
    fitted = float(np.dot(x[1:-1], x[2:] + x[:-2]) / (2.0 * np.dot(x[1:-1], x[1:-1])))
    assert fitted == pytest.approx(1.0 - 0.5 * (omega * dt) ** 2, abs=1e-9)


# ---- the paper's numbers on the preset (§3) -----------------------------------------------------------
def test_preset_hammer_half_delay_and_front_speed_match_the_paper() -> None:
    """Hammer on the Pirelli 175/70 R13 preset: half delay ≈ 17 ms (paper: 14–17 ms measured), front speed
    ≈ 195 km/h, V_w = πD/2T ≈ 200 km/h (paper); the NumPy reference run gives the same figures."""
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    run = tr.simulate(tyre, tr.Hammer(), duration=0.03, snapshot_every=1)
    assert 0.0155 < run.half_delay < 0.0180
    assert 180.0 < 3.6 * run.front_speed < 210.0
    assert 190.0 < 3.6 * math.pi * tyre.diameter / (2.0 * run.half_delay) < 215.0
    own = reference_run(tyre, tr.Hammer(), dt=run.dt, n_steps=run.n_steps, integrator=run.integrator)
    fronts = ref.detect_fronts(own.x, own.t, hit=0, sensors=[0, 18, 36, 54], spacing=tyre.spacing)
    assert run.half_delay == pytest.approx(fronts.half_delay, rel=1e-9)
    assert run.front_speed == pytest.approx(fronts.front_speed, rel=1e-9)


def test_preset_half_delay_does_not_depend_on_integrator_or_step() -> None:
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    base = tr.simulate(tyre, tr.Hammer(), duration=0.03).half_delay
    for integrator, dt in (("exact", 1e-5), ("symplectic_euler", 2e-6), ("exact", 2e-6)):
        other = tr.simulate(tyre, tr.Hammer(), duration=0.03, dt=dt, integrator=integrator).half_delay
        assert other == pytest.approx(base, abs=1e-4)


def test_preset_half_delay_moves_little_for_fractions_up_to_0_08() -> None:
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    delays = [
        tr.simulate(tyre, tr.Hammer(), duration=0.03, front_fraction=f).half_delay for f in (0.02, 0.05, 0.08)
    ]
    assert delays[0] < delays[1] < delays[2]
    assert delays[2] - delays[0] < 1.5e-3


def test_preset_first_front_is_missed_above_a_fraction_of_about_0_085() -> None:
    """The definition of the arrival holds for fractions 0.02-0.08 (docs/physics.md §5), not up to 0.1 as
    first assumed: on the preset the first front reaches only ~8.5 % of the hit peak at the opposite point,
    so a fraction above that skips it and catches a later wave (~19 ms).
    Independent of the kernel: the NumPy reference run and detector give the same."""
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    ring = ref.Ring.from_tyre(tyre)
    x0, v0 = ref.hammer_start(ring, 0, 1e-2, 0.0)
    own = ref.simulate(ring, x0, v0, ref.no_force(72), dt=2e-5, n_steps=1500, integrator="exact")
    delays = {}
    for f in (0.02, 0.1):
        kernel = tr.simulate(tyre, tr.Hammer(), duration=0.03, dt=2e-5, front_fraction=f).half_delay
        mine = ref.detect_fronts(
            own.x, own.t, hit=0, sensors=[0], spacing=tyre.spacing, fraction=f
        ).half_delay
        assert kernel == pytest.approx(mine, abs=1e-4)
        delays[f] = kernel
    assert delays[0.1] - delays[0.02] > 2e-3  # the first front is missed at 0.1
    for f in (0.09, 0.1):
        late = tr.simulate(tyre, tr.Hammer(), duration=0.03, front_fraction=f).half_delay
        assert late > 18.5e-3


#: production-size cases: (integrator, ring, simulated time). The non-uniform ring runs with the exact
#: integrator only: the explicit ones spend seconds in their default-step set-up on a non-uniform N = 72
#: ring (a kernel cost reported in issue 18); explicit Euler's 2 µs default step makes 10 ms 5000 steps.
PRODUCTION = {
    "symplectic-preset-with-bending": ("symplectic_euler", "preset", 0.05),
    "euler-preset-with-bending": ("euler", "preset", 0.01),
    "exact-nonuniform": ("exact", "random", 0.05),
}


@pytest.mark.parametrize("case", list(PRODUCTION))
def test_kernel_equals_reference_at_production_size(case: str) -> None:
    """The paper's N = 72 and a production run (the CLI's 50 ms hammer hit at the kernel's own default
    step, thousands of steps), every element at every step, against the NumPy reference."""
    integrator, ring, duration = PRODUCTION[case]
    preset = tr.Tyre.preset("pirelli-175-70-r13")
    tyre = preset.replace(s_b=40.0) if ring == "preset" else random_ring(72, n=72)
    hammer = tr.Hammer(element=11, impulse=1e-2, duration=2e-4)
    run = tr.simulate(
        tyre, hammer, duration=duration, integrator=integrator, sensors=list(range(72)), snapshot_every=97
    )
    assert run.n_steps >= 5000
    want = reference_run(tyre, hammer, dt=run.dt, n_steps=run.n_steps, integrator=integrator)
    for got, expected in ((run.displacement, want.x), (run.velocity, want.v), (run.acceleration, want.a)):
        assert relative_error(got, expected) < 1e-9
    assert relative_error(run.snapshots, want.x[::97]) < 1e-9
    fronts = ref.detect_fronts(want.x, want.t, hit=11, sensors=list(range(72)), spacing=tyre.spacing)
    np.testing.assert_allclose(run.arrival_time, fronts.arrival_time, rtol=0.0, atol=1e-6 * run.dt)
    assert run.half_delay == pytest.approx(fronts.half_delay, rel=0.0, abs=1e-6 * run.dt, nan_ok=True)
