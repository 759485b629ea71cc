"""The lane kernel (several tyres per SIMD lane group) gives the bits of the straightforward path."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring import _core
from tyre_ring.errors import DivergenceError, InvalidParameterError

PRESET = tr.Tyre.preset("pirelli-175-70-r13")
KEYS = ("displacement", "velocity", "acceleration", "snapshots", "arrival_time", "front_speed", "half_delay")


def run(tyres: list[tr.Tyre], excitations: list[Any], kernel: str, **kw: Any) -> _core.BatchOutput:
    options: dict[str, Any] = {
        "duration": 0.004,
        "dt": 2e-5,
        "integrator": "symplectic_euler",
        "sensors": None,
        "record_every": 3,
        "snapshot_every": 50,
        "front_fraction": 0.05,
        "allow_unstable": False,
        "threads": 2,
        **kw,
    }
    cores = [e._to_core(tyres[0]) for e in excitations]
    return _core.simulate_batch([t.ring for t in tyres], cores, kernel=kernel, **options)


def same_bits(a: _core.BatchOutput, b: _core.BatchOutput) -> None:
    for key in KEYS:
        x, y = np.asarray(getattr(a, key)), np.asarray(getattr(b, key))
        assert x.shape == y.shape, key
        assert x.tobytes() == y.tobytes(), key


def batch(size: int, s_b: float = 0.0) -> list[tr.Tyre]:
    return [
        PRESET.replace(s_n=PRESET.s_n * (0.8 + 0.4 * k / size), d_f=PRESET.d_f * (1 + k), s_b=s_b * (k % 2))
        for k in range(size)
    ]


@pytest.mark.parametrize("integrator", ["symplectic_euler", "euler"])
@pytest.mark.parametrize("size", [1, 5, 8, 19])
def test_lanes_give_the_scalar_bits(integrator: str, size: int) -> None:
    tyres = batch(size, s_b=30.0)
    hit = [tr.Hammer(element=3, duration=1e-4)]
    dt = 2e-5 if integrator == "symplectic_euler" else 2e-6
    lanes = run(tyres, hit, "lanes", integrator=integrator, dt=dt)
    same_bits(lanes, run(tyres, hit, "scalar", integrator=integrator, dt=dt))
    same_bits(lanes, run(tyres, hit, "auto", integrator=integrator, dt=dt, threads=1))


def test_lanes_with_one_excitation_per_tyre() -> None:
    tyres = batch(11)
    exc: list[Any] = [
        tr.Hammer(element=k % 5, impulse=1e-2 * (k + 1), duration=(k % 2) * 1e-4) for k in range(6)
    ]
    exc += [tr.ModeShape(order=k + 1) for k in range(3)]
    exc += [tr.InitialState(x=np.sin(np.arange(72) * 0.1) * 1e-3), tr.Hammer()]
    cores = [e._to_core(t) for e, t in zip(exc, tyres, strict=True)]
    common: dict[str, Any] = {
        "duration": 0.003,
        "dt": 2e-5,
        "integrator": "symplectic_euler",
        "sensors": [0, 7, 40],
        "record_every": 1,
        "snapshot_every": 17,
        "front_fraction": 0.05,
        "allow_unstable": False,
        "threads": 2,
    }
    rings = [t.ring for t in tyres]
    same_bits(
        _core.simulate_batch(rings, cores, kernel="lanes", **common),
        _core.simulate_batch(rings, cores, kernel="scalar", **common),
    )


def test_record_leaves_out_what_is_not_asked_and_keeps_the_rest() -> None:
    tyres = tr.TyreBatch.from_tyres(batch(6))
    full = tr.simulate_batch(tyres, tr.Hammer(), duration=0.002)
    part = tr.simulate_batch(tyres, tr.Hammer(), duration=0.002, record=("displacement", "acceleration"))
    assert part.velocity.shape == (6, 0, 4)
    assert part.displacement.tobytes() == full.displacement.tobytes()
    assert part.acceleration.tobytes() == full.acceleration.tobytes()
    assert np.array_equal(part.half_delay, full.half_delay, equal_nan=True)
    one = tr.simulate(PRESET, tr.Hammer(), duration=0.002, record="velocity")
    assert one.displacement.shape == (0, 4) and one.velocity.shape == (101, 4)
    with pytest.raises(InvalidParameterError, match="cannot record 'jerk'"):
        tr.simulate(PRESET, tr.Hammer(), duration=0.002, record=("jerk",))


def test_unknown_kernel_is_refused() -> None:
    with pytest.raises(InvalidParameterError, match="unknown kernel"):
        run(batch(2), [tr.Hammer()], "fastest")


def test_a_lane_that_blows_up_is_reported_as_the_scalar_path_does() -> None:
    tyres = batch(9)
    dt = 3e-4  # far above the explicit Euler limit of every tyre
    messages = []
    for kernel in ("lanes", "scalar"):
        with pytest.raises(DivergenceError) as info:
            run(tyres, [tr.Hammer()], kernel, integrator="euler", dt=dt, duration=1.0, allow_unstable=True)
        messages.append(str(info.value))
    assert messages[0] == messages[1]


def test_isa_is_named() -> None:
    assert _core.kernel_isa() in ("baseline", "avx2", "avx512f")


@pytest.mark.parametrize("integrator", ["symplectic_euler", "exact"])
def test_a_short_run_on_the_calling_thread_gives_the_watched_runs_bits(integrator: str) -> None:
    # without a progress callback a short run steps on the calling thread; with one, on a worker
    # watched for Ctrl-C: the same kernel, so the same bits
    tyres, hits = [PRESET], [tr.Hammer()]
    calls: list[tuple[int, int]] = []
    inline = run(tyres, hits, "auto", integrator=integrator, threads=None)
    watched = run(
        tyres, hits, "auto", integrator=integrator, threads=None, progress=lambda d, t: calls.append((d, t))
    )
    same_bits(inline, watched)
    for key in ("t", "snapshot_t", "load_angle", "contact_force", "snapshot_load_angle"):
        assert np.asarray(getattr(inline, key)).tobytes() == np.asarray(getattr(watched, key)).tobytes(), key


def test_the_time_series_are_views_of_one_buffer() -> None:
    # one allocation for every time series (so that a repeated run reuses its memory): each array is
    # a C-contiguous, writeable view with its own shape, and they do not overlap
    out = run([PRESET, PRESET], [tr.Hammer()], "scalar")
    names = ("t", "displacement", "velocity", "acceleration", "snapshot_t", "snapshots")
    arrays = [np.asarray(getattr(out, k)) for k in names]
    assert all(a.flags.c_contiguous and a.flags.writeable for a in arrays)
    assert all(a.base is not None and a.base is arrays[0].base for a in arrays)
    spans = sorted((a.__array_interface__["data"][0], a.nbytes) for a in arrays)
    assert all(start + size <= nxt for (start, size), (nxt, _) in itertools.pairwise(spans))
    assert arrays[1].shape == (2, len(arrays[0]), 4) and arrays[5].shape[:2] == (2, len(arrays[4]))
