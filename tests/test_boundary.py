"""The Python/Rust boundary: typed output, exceptions that carry their facts, names refused with the
choices, a batch built from arrays on the Rust side, and Run as a view of BatchRun[k]."""

from __future__ import annotations

import ast
import pickle
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring import _core
from tyre_ring.simulate.excitations import _names

PRESET = tr.Tyre.preset("pirelli-175-70-r13")
STUB = Path(tr.__file__).with_name("_core.pyi")


# ---------------------------------------------------------------- exceptions with their facts


def test_a_too_large_step_carries_dt_limit_and_integrator() -> None:
    limit = PRESET.stability_limit("euler")
    dt = 1.5 * limit
    with pytest.raises(tr.UnstableStepError) as info:
        tr.simulate(PRESET, tr.Hammer(), duration=0.001, dt=dt, integrator="euler")
    e = info.value
    assert (e.dt, e.limit, e.integrator) == (dt, limit, "euler")
    # the facts survive pickling (a Dask worker sends its exceptions back)
    back = pickle.loads(pickle.dumps(e))
    assert (back.dt, back.limit, back.integrator, str(back)) == (e.dt, e.limit, e.integrator, str(e))


def test_a_blow_up_carries_its_step_and_time() -> None:
    t = PRESET.replace(d_f=0.0, d_n=0.0)
    dt = 1.5 * t.stability_limit("symplectic_euler")
    with pytest.raises(tr.DivergenceError) as info:
        tr.simulate(t, tr.Hammer(), duration=1.0, dt=dt, allow_unstable=True)
    e = info.value
    assert e.step > 0 and e.time == pytest.approx(e.step * dt, rel=1e-12)
    assert f"step {e.step} " in str(e)


def test_an_impossible_request_is_a_memory_error_with_its_size() -> None:
    assert issubclass(tr.TooLargeError, MemoryError) and issubclass(tr.TooLargeError, tr.TyreRingError)
    assert "TooLargeError" in tr.__all__
    with pytest.raises(MemoryError) as info:
        tr.simulate(PRESET, tr.Hammer(), duration=2000.0, dt=1e-6, snapshot_every=1)
    e = info.value
    assert isinstance(e, tr.TooLargeError)
    # 2e9 + 1 snapshots of 72 float64 displacements at least
    assert e.bytes_needed > (2_000_000_000 * 72 * 8) and e.bytes_needed > e.bytes_available


# ---------------------------------------------------------------- names are enums


def unchecked(value: object) -> Any:
    """A value mypy would refuse at the boundary, to see what the kernel says at run time."""
    return value


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: PRESET.ring.stability_limit(unchecked("leapfrog")), "'euler', 'symplectic_euler', 'exact'"),
        (lambda: tr.simulate(PRESET, tr.Hammer(), integrator=unchecked(3)), "unknown integrator 3"),
        (
            lambda: tr.simulate(PRESET, tr.Hammer(), duration=1e-3, record=unchecked(["jerk"])),
            "cannot record 'jerk': choose among 'displacement', 'velocity', 'acceleration'",
        ),
        (
            lambda: _core.Excitation.moving_load(10.0, 1e-3, 0.0, 0.0, 0.0, unchecked("glue")),
            "unknown contact 'glue': choose one of 'prescribed', 'penalty', 'force'",
        ),
        (lambda: tr.MovingLoad(speed=10.0, mode=unchecked("glue")), "'prescribed', 'penalty', 'force'"),
    ],
)
def test_an_unknown_name_is_refused_with_the_choices(call: Callable[[], object], match: str) -> None:
    with pytest.raises(tr.InvalidParameterError, match=match):
        call()


def test_the_stub_names_what_the_kernel_takes() -> None:
    """The stub's Literal aliases (stubtest skips private names) list the extension's own names."""
    aliases: dict[str, tuple[str, ...]] = {}
    for node in ast.parse(STUB.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            value = node.value
            if isinstance(value, ast.Subscript) and ast.unparse(value.value) == "Literal":
                aliases[node.target.id] = tuple(ast.literal_eval(ast.unparse(value.slice)))
    assert set(aliases) == {
        "_Integrator",
        "_Kernel",
        "_Quantity",
        "_Contact",
        "_RotatingIntegrator",
        "_FrontDetection",
    }
    for name, names in aliases.items():
        assert _names(getattr(_core, name)) == names, name
    assert _names(_core._Integrator) == tuple(_core.integrators())


def test_the_old_name_of_the_penalty_contact_still_works_with_a_warning() -> None:
    with pytest.warns(DeprecationWarning, match='mode="penalty"'):
        old = tr.MovingLoad(speed=20.0, mode=unchecked("contact"))
    assert old.mode == "penalty" and old == tr.MovingLoad(speed=20.0, mode="penalty")


# ---------------------------------------------------------------- the typed output


def test_the_output_is_one_typed_object_of_arrays() -> None:
    out = _core.simulate_batch(
        [PRESET.ring, PRESET.ring],
        [tr.Hammer()._to_core(PRESET)],
        duration=1e-3,
        dt=1e-5,
        integrator="symplectic_euler",
        sensors=[0, 5],
        record_every=10,
        snapshot_every=50,
        front_fraction=0.05,
        allow_unstable=False,
        threads=1,
        record=["velocity"],
    )
    assert isinstance(out, _core.BatchOutput) and len(out) == 2
    assert (out.dt, out.n_steps, out.integrator) == (1e-5, 100, "symplectic_euler")
    assert out.sensors.dtype == np.int64 and list(out.sensors) == [0, 5]
    assert out.t.shape == (11,) and out.velocity.shape == (2, 11, 2) and out.displacement.shape == (2, 0, 2)
    assert out.snapshots.shape == (2, 3, 72) and out.load_angle.shape == (2, 0)
    # the getters hand out the same arrays each time: made once, never copied
    assert out.velocity is out.velocity
    with pytest.raises(AttributeError):
        out.dt = 1.0  # type: ignore[misc]


def test_a_run_is_the_view_of_its_row_of_the_batch() -> None:
    batch = tr.TyreBatch.from_tyre(PRESET, s_n=PRESET.s_n * np.array([0.9, 1.0, 1.1]))
    loads = [tr.MovingLoad(speed=v, mode="penalty") for v in (20.0, 30.0, 40.0)]
    runs = tr.simulate_batch(batch, loads, duration=2e-3, snapshot_every=40)
    properties = [n for n in dir(_core.BatchOutput) if not n.startswith("_")]
    for k in (0, 2, -1):
        run = runs[k]
        assert run.tyre == batch[k] and run.excitation is loads[k]
        for name in properties:
            whole, row = getattr(runs, name), getattr(run, name)
            if name in ("t", "snapshot_t", "sensors", "dt", "n_steps", "integrator"):
                assert np.array_equal(row, whole), name
            else:
                assert np.asarray(row).tobytes() == np.asarray(whole[k]).tobytes(), name
        # a view: no copy of the batch's records
        assert np.shares_memory(run.displacement, runs.displacement)
    alone = tr.simulate(batch[1], loads[1], duration=2e-3, snapshot_every=40)
    assert alone.displacement.tobytes() == runs[1].displacement.tobytes()
    assert alone.contact_force.tobytes() == runs[1].contact_force.tobytes()


# ---------------------------------------------------------------- a batch built from arrays


def test_a_batch_from_arrays_gives_the_bits_of_one_ring_per_tyre() -> None:
    rng = np.random.default_rng(12)
    size, n = 6, 12  # few elements: the stability limit of a non-uniform ring is an eigenproblem
    small = PRESET.replace(n_elements=n)
    base = small.replace(d_n=PRESET.d_n * (1 + 0.1 * rng.random(n)))  # per-element, not varied
    batch = tr.TyreBatch.from_tyre(
        base,
        s_n=PRESET.s_n * rng.uniform(0.8, 1.2, size),
        mass=PRESET.mass * rng.uniform(0.9, 1.1, (size, n)),
        diameter=rng.uniform(0.55, 0.65, size),
        s_b=rng.uniform(0.0, 50.0, size),
    )
    rings = batch.rings()
    assert isinstance(rings, _core.RingBatch) and len(rings) == size
    one_per_tyre = tr.TyreBatch.from_tyres([batch[k] for k in range(size)])
    assert isinstance(one_per_tyre.rings(), list)
    options = {"duration": 2e-3, "dt": 1e-5, "sensors": [0, 3, 6], "snapshot_every": 25, "threads": 2}
    a = tr.simulate_batch(batch, tr.Hammer(duration=1e-4), **options)  # type: ignore[arg-type]
    b = tr.simulate_batch(one_per_tyre, tr.Hammer(duration=1e-4), **options)  # type: ignore[arg-type]
    for name in ("displacement", "velocity", "acceleration", "snapshots", "arrival_time", "stability_limit"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name


def test_a_ring_batch_refuses_bad_arrays_naming_the_field_or_tyre() -> None:
    ok, n = np.ones(3), 8
    per_element = np.full((3, n), 1e4)
    with pytest.raises(tr.InvalidParameterError, match=r"mass must have shape \(B,\) or \(B, N\)"):
        _core.RingBatch(n, ok, np.ones((3, 5)), ok, ok, per_element, ok, ok)
    with pytest.raises(tr.InvalidParameterError, match="disagree on its size"):
        _core.RingBatch(n, ok, np.ones(2), ok, ok, per_element, ok, ok)
    with pytest.raises(tr.InvalidParameterError, match="float64"):
        _core.RingBatch(n, ok, [1.0, 1.0, 1.0], ok, ok, per_element, ok, ok)  # type: ignore[arg-type]
    with pytest.raises(tr.InvalidParameterError, match="tyre 1 of the batch: mass"):
        _core.RingBatch(n, ok, np.array([1.0, -1.0, 1.0]), ok, ok, per_element, ok, np.zeros(3))


def test_the_command_gives_its_own_advice_from_the_facts(capsys: pytest.CaptureFixture[str]) -> None:
    from tyre_ring.cli import main

    assert main(["hammer", "--dt-s", "1e-3", "--duration-s", "0.01"]) == 1  # a failed run
    err = capsys.readouterr().err
    limit = PRESET.stability_limit("symplectic_euler")
    assert err.count("\n") == 1 and f"give --dt-s below {limit:.3e}" in err and "allow_unstable" not in err


def test_runs_and_batches_pickle_and_come_back_whole() -> None:
    # results go through pickle (multiprocessing, joblib, Dask): every field, the summary and the views
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    run = tr.simulate(tyre, tr.Hammer(), duration=0.01, snapshot_every=50)
    rolling = tr.simulate(tyre, tr.MovingLoad(speed=20.0, depth=0.005, mode="penalty"), duration=0.01)
    batch = tr.simulate_batch([tyre, tyre.replace(s_n=1.2 * tyre.s_n)], tr.Hammer(), duration=0.01)
    _, (fields,) = batch.output.__reduce__()
    assert len(fields) == 17
    for obj in (run, rolling, batch, batch[1]):
        back = pickle.loads(pickle.dumps(obj))
        assert type(back) is type(obj) and repr(back) == repr(obj)
        for name in fields:
            a, b = np.asarray(getattr(obj, name)), np.asarray(getattr(back, name))
            assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), name
    assert np.isfinite(pickle.loads(pickle.dumps(rolling)).contact_force).all()
    # a damaged state is refused with the missing field named
    restore, (state,) = batch.output.__reduce__()
    del state["half_delay"]
    with pytest.raises(tr.errors.InvalidParameterError, match="half_delay"):
        restore(state)
