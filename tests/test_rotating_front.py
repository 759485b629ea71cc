"""Which front (issue 23, item 6): the in-plane ring's hammer hit timed as the flexural front the paper
timed, the membrane precursor as its own arrival (docs/rotating.md, "Which front").

Oracles: the kernel's branch split sums back to the whole run; with a very stiff membrane the flexural
half delay is the radial-only ring's (the string) and the radial model's; the membrane precursor comes
near half the circumference over √(EA/μ); the radial model's 5 % rule on the whole w catches the
precursor, which is the reason for all this.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring.errors import InvalidParameterError
from tyre_ring.rotating import RotatingRun, RotatingTyre
from tyre_ring.rotating_front import FLEXURAL_MIN_ANGLE, HammerFronts

PRESET = "pirelli-175-70-r13"
#: The documented tolerance of the flexural half delay against the string and the radial model
#: (docs/rotating.md, "Which front"): the order-space high-pass moves the string's own front by 2 %.
TOLERANCE = 0.03


@cache
def hammer(membrane_stiffness: float = 5e6, radial_only: bool = False, speed: float = 0.0) -> RotatingRun:
    if radial_only:
        ring = RotatingTyre.from_tyre(tr.Tyre.preset(PRESET), radial_only=True)
    else:
        ring = RotatingTyre(membrane_stiffness=membrane_stiffness)
    return ring.simulate(tr.Hammer(element=0), 0.025, speed=speed, record_every=1, branches=True)


def test_the_branches_sum_to_the_whole_run() -> None:
    for run in (hammer(), hammer(5e8), hammer(speed=100 / 3.6)):
        assert run.radial_flexural is not None and run.radial_extensional is not None
        whole = run.radial_flexural + run.radial_extensional
        scale = float(np.abs(run.radial).max())
        np.testing.assert_allclose(whole, run.radial, rtol=0, atol=1e-12 * scale)
        # and neither part is trivial: the extensional branch carries a share of the radial motion
        assert 1e-3 * scale < float(np.abs(run.radial_extensional).max()) < 0.5 * scale


def test_the_radial_only_ring_is_all_flexural() -> None:
    run = hammer(radial_only=True)
    assert run.radial_extensional is not None
    assert np.array_equal(run.radial_flexural, run.radial)
    assert not run.radial_extensional.any()
    fronts = run.hammer_fronts()
    assert np.isnan(fronts.membrane_arrival).all() and math.isnan(fronts.membrane_half_delay)


def test_a_stiff_membrane_gives_the_strings_front_and_the_radial_models() -> None:
    stiff = hammer(5e8).hammer_fronts().flexural_half_delay
    string = hammer(radial_only=True).hammer_fronts().flexural_half_delay
    lattice = tr.simulate(tr.Tyre.preset(PRESET), tr.Hammer())
    assert abs(stiff / string - 1) < TOLERANCE, (stiff, string)
    assert abs(stiff / lattice.half_delay - 1) < TOLERANCE, (stiff, lattice.half_delay)
    # the paper timed 14–17 ms: the default ring's flexural front is there, about 200 km/h
    default = hammer().hammer_fronts()
    assert 14e-3 <= default.flexural_half_delay <= 17e-3
    assert abs(default.flexural_front_speed / lattice.half_delay_speed - 1) < TOLERANCE
    # and the membrane's stiffness hardly moves it (the flexural branch is the tension wave)
    assert abs(default.flexural_half_delay / stiff - 1) < 0.01


def test_the_membrane_precursor_comes_at_the_membrane_wave_speed() -> None:
    for ea in (5e6, 5e7):
        f = hammer(ea).hammer_fronts()
        travel = math.pi * 0.3 / math.sqrt(ea / 1.91)  # half the circumference over √(EA/μ)
        assert math.isclose(f.membrane_wave_speed, math.sqrt(ea / 1.91))
        # a little later than the wave speed says: the 1 % threshold and the dispersion at low order
        assert travel < f.membrane_half_delay < 1.4 * travel, (ea, f.membrane_half_delay, travel)
        assert f.membrane_half_delay < 0.1 * f.flexural_half_delay


def test_the_radial_models_rule_on_the_whole_displacement_catches_the_precursor() -> None:
    # the 5 % rule on w itself (as the radial model times a hit): within 2 ms at the opposite point
    naive = hammer().hammer_fronts(membrane_fraction=0.05).membrane_half_delay
    assert naive < 2e-3
    # without the high-pass the flexural branch is caught early too: the hoop-stiff ring's global motion
    unfiltered = hammer().hammer_fronts(global_order=0.0).flexural_half_delay
    assert unfiltered < 0.7 * hammer().hammer_fronts().flexural_half_delay


def test_the_flexural_arrivals_grow_with_the_distance_and_are_symmetric() -> None:
    run = hammer()
    f = run.hammer_fronts()
    assert isinstance(f, HammerFronts)
    apart = np.minimum(f.sensor_angle, 2 * math.pi - f.sensor_angle)
    far = apart >= FLEXURAL_MIN_ANGLE
    assert np.isnan(f.flexural_arrival[~far]).all() and np.isfinite(f.flexural_arrival[far]).all()
    # at rest the hit at point 0 is symmetric: point j and point n − j arrive together
    n = run.theta.size
    for j in np.flatnonzero(far):
        mirror = (n - j) % n
        assert math.isclose(f.flexural_arrival[j], f.flexural_arrival[mirror], rel_tol=1e-6)
    # one side of the hit: the farther the sensor, the later each front (the hit point itself at once)
    side = f.sensor_angle <= math.pi
    assert np.all(np.diff(f.flexural_arrival[far & side]) > 0)
    # the precursor runs at nearly √(EA/μ) between 60° and 150° (arc distance against arrival)
    mid = side & (f.sensor_angle >= math.pi / 3) & (f.sensor_angle <= 5 * math.pi / 6)
    speed = np.polyfit(f.membrane_arrival[mid], f.arc_distance[mid], 1)[0]
    assert 0.8 < speed / f.membrane_wave_speed < 1.0, speed


def test_spin_splits_the_fronts() -> None:
    # at 100 km/h Coriolis makes the two fronts differ: the ring's sensors are not mirror images
    f = hammer(speed=100 / 3.6).hammer_fronts(sensors=[27, 47])
    assert np.isfinite(f.flexural_arrival).all()
    assert not math.isclose(f.flexural_arrival[0], f.flexural_arrival[1], rel_tol=1e-3)


def test_bad_input_is_refused() -> None:
    ring = RotatingTyre()
    plain = ring.simulate(tr.Hammer(), 0.002, record_every=1)
    assert plain.radial_flexural is None
    with pytest.raises(InvalidParameterError, match="branches=True"):
        plain.hammer_fronts()
    with pytest.raises(InvalidParameterError, match="free motion"):
        ring.simulate(tr.MovingLoad(speed=20.0, mode="force"), 0.002, branches=True)
    with pytest.raises(InvalidParameterError, match="branches"):
        ring.simulate(tr.Hammer(), 0.002, branches=1)  # type: ignore[arg-type]
    run = hammer()
    for kwargs in (
        {"front_fraction": 0.0},
        {"membrane_fraction": 1.5},
        {"global_order": -1.0},
        {"sensors": [500]},
        {"sensors": []},
    ):
        with pytest.raises(InvalidParameterError):
            run.hammer_fronts(**kwargs)  # type: ignore[arg-type]
    coarse = ring.simulate(tr.Hammer(), 0.002, record_every=1, n_points=36, branches=True)
    with pytest.raises(InvalidParameterError, match="2·max_order"):
        coarse.hammer_fronts()
    moved = ring.simulate(tr.ModeShape(order=3), 0.002, record_every=1, branches=True)
    assert moved.radial_flexural is not None and moved.hit_point is None
    with pytest.raises(InvalidParameterError, match="hammer run"):
        moved.hammer_fronts()
