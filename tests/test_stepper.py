"""The Stepper (a tyre held in the kernel and stepped on demand) against simulate, to the bit; its
refusals, its guard on a tyre change and its report of a blow-up."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tyre_ring as tr

PRESET = "pirelli-175-70-r13"


@pytest.fixture(scope="module")
def tyre() -> tr.Tyre:
    return tr.Tyre.preset(PRESET)


def _chunks(stepper: tr.Stepper, n: int) -> None:
    sizes = [1, 3, 50, 200]
    while n:
        k = min(n, sizes[stepper.steps % 4])
        stepper.step(k)
        n -= k


@pytest.mark.parametrize("integrator", ["symplectic_euler", "exact"])
def test_a_hit_steps_as_simulate_does_to_the_bit(tyre: tr.Tyre, integrator: str) -> None:
    run = tr.simulate(
        tyre, tr.Hammer(element=9), duration=0.03, integrator=integrator, sensors=range(72), record_every=1500
    )
    stepper = tr.Stepper(tyre, integrator, sensors=range(72))  # type: ignore[arg-type]
    assert stepper.dt == run.dt
    stepper.hit(9)
    _chunks(stepper, run.n_steps)
    x, v = stepper.state()
    assert np.array_equal(x, run.displacement[-1]) and np.array_equal(v, run.velocity[-1])
    assert np.array_equal(stepper.a, run.acceleration[-1])
    front = stepper.front
    assert front is not None and front.element == 9
    assert front.half_delay == run.half_delay and round(1e3 * front.half_delay, 1) == 16.9
    assert front.half_delay_speed == run.half_delay_speed
    assert np.array_equal(front.arrival_time, run.arrival_time, equal_nan=True)


def test_a_mode_and_a_rolling_load_step_as_simulate_does(tyre: tr.Tyre) -> None:
    run = tr.simulate(tyre, tr.ModeShape(order=3), duration=0.01, snapshot_every=500)
    stepper = tr.Stepper(tyre)
    stepper.start_mode(3)
    _chunks(stepper, run.n_steps)
    assert np.array_equal(stepper.x, run.snapshots[-1])
    load = tr.MovingLoad(speed=230 / 3.6, mode="force")
    run = tr.simulate(tyre, load, duration=0.02, snapshot_every=1000)
    stepper = tr.Stepper(tyre)
    stepper.set_load(230 / 3.6, mode="force")
    _chunks(stepper, run.n_steps)
    assert np.array_equal(stepper.x, run.snapshots[-1])
    road = stepper.road
    assert road is not None and road.angle == run.snapshot_load_angle[-1] and math.isnan(road.normal_force)
    # a speed change keeps the road where it stands
    stepper.set_load(150 / 3.6, mode="force", load_ramp=0.0, speed_ramp=0.0)
    assert stepper.road is not None and stepper.road.angle == road.angle
    stepper.clear_load()
    assert stepper.road is None


def test_the_state_is_a_copy_and_the_stepper_refuses_bad_input(tyre: tr.Tyre) -> None:
    stepper = tr.Stepper(tyre)
    stepper.start_mode(2)
    x = stepper.x
    x[:] = 1.0
    assert not np.array_equal(stepper.x, x)
    before = stepper.x
    for bad in (
        lambda: stepper.hit(72),
        lambda: stepper.hit(-1),
        lambda: stepper.hit(0, impulse=math.inf),
        lambda: stepper.start_mode(37),
        lambda: stepper.set_load(-3.0),
        lambda: stepper.step(-1),
        lambda: stepper.set_tyre(tyre.with_elements(36)),
        lambda: tr.Stepper(tyre, "leapfrog"),  # type: ignore[arg-type]
        lambda: tr.Stepper(tyre, dt=-1.0),
    ):
        with pytest.raises(tr.InvalidParameterError):
            bad()
    assert np.array_equal(stepper.x, before)
    with pytest.raises(tr.UnstableStepError):
        tr.Stepper(tyre, dt=1e-3)


def test_a_tyre_change_is_guarded_and_a_blow_up_is_reported(tyre: tr.Tyre) -> None:
    stepper = tr.Stepper(tyre)
    stepper.hit(0)
    stepper.step(100)
    stiff = tyre.replace(s_n=tyre.s_n * 1000)
    with pytest.raises(tr.UnstableStepError):
        stepper.set_tyre(stiff)
    assert stepper.tyre is tyre
    stepper.set_tyre(stiff, dt=tr.Stepper(stiff).dt)
    stepper.step(100)
    wild = tr.Stepper(tyre, dt=2 * tyre.stability_limit(), allow_unstable=True)
    wild.hit(0)
    with pytest.raises(tr.DivergenceError):
        for _ in range(100):
            wild.step(100)
    wild.reset()
    assert not np.any(wild.x) and wild.steps == 0 and wild.front is None
    wild.step(10)
