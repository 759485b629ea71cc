"""The figures of ``tyre-ring bench``: each a kernel run timed next to its references in the same
process (the NumPy and C ones from :mod:`tyre_ring.bench.references`, when found, and the kernel's own
scalar path), returned as a JSON-ready dict. Each takes its :class:`Size`.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from .. import _core
from .._typing import FloatArray
from ..model import Tyre
from ..simulate import Hammer, MovingLoad, TyreBatch, simulate
from .references import References

__all__ = [
    "ISAS",
    "PEERS",
    "SIZES",
    "STEP_S",
    "Size",
    "figure_batch",
    "figure_exact",
    "figure_hammer",
    "figure_isas",
    "figure_moving_load",
    "figure_peers",
    "figure_ring",
    "figure_rolling_sweep",
    "figure_sweep",
]


#: Time step of every figure, s: 20 µs, the preset's default step (well inside its stability limit).
STEP_S = 2e-5


@dataclass(frozen=True)
class Size:
    """How much work one figure and its references do: the timing repeats, tyres of the batch, time
    steps of the figure and of its NumPy and scalar-path references, and the (rows, cols) grid of a
    hammer analysis or a sweep. A count a figure does not use stays 0.

    Example:
        >>> full, quick = SIZES["batch"]   # each figure's sizes: the full run and ``--quick``
        >>> quick.tyres, quick.steps < full.steps, quick.grid
        (16, True, (0, 0))
    """

    repeats: int
    tyres: int = 0
    steps: int = 0
    numpy_steps: int = 0
    scalar_steps: int = 0
    grid: tuple[int, int] = (0, 0)


#: (full, quick) sizes of each figure and of its references.
SIZES: dict[str, tuple[Size, Size]] = {
    "batch": (
        Size(tyres=1024, steps=20_000, numpy_steps=300, scalar_steps=2_000, repeats=3),
        Size(tyres=16, steps=200, numpy_steps=20, scalar_steps=50, repeats=1),
    ),
    "ring": (Size(steps=25_000, numpy_steps=2_000, repeats=5), Size(steps=200, numpy_steps=20, repeats=1)),
    "exact": (
        Size(tyres=64, steps=5_000, numpy_steps=500, scalar_steps=500, repeats=3),
        Size(tyres=4, steps=100, numpy_steps=10, scalar_steps=20, repeats=1),
    ),
    "hammer": (Size(grid=(16, 16), repeats=3), Size(grid=(2, 4), repeats=1)),
    "sweep": (Size(grid=(40, 50), repeats=3), Size(grid=(2, 4), repeats=1)),
    # (pressures, speeds) of a rolling sweep, its steps at the sweep's step (1e-5 s on this grid;
    # 50,000: the default 0.5 s)
    "rolling_sweep": (
        Size(grid=(8, 16), steps=50_000, repeats=5),
        Size(grid=(2, 4), steps=2_000, repeats=1),
    ),
    "moving_load": (
        Size(tyres=64, steps=5_000, numpy_steps=500, scalar_steps=500, repeats=3),
        Size(tyres=4, steps=100, numpy_steps=10, scalar_steps=20, repeats=1),
    ),
    # 5,000 steps: the kernel call's fixed cost (checks, the stability limit of each tyre) stays near 2 %
    "c_reference": (Size(tyres=1024, steps=5_000, repeats=3), Size(tyres=16, steps=50, repeats=1)),
}


@dataclass(frozen=True)
class Timing:
    wall: float
    cpu: float


def _time(run: Callable[[], object], repeats: int) -> tuple[Timing, object]:
    """Best wall and best CPU time of `repeats` runs, and the last result."""
    best_wall = best_cpu = math.inf
    out: object = None
    for _ in range(max(1, repeats)):
        out = None  # free the last result first: memory figures count one run
        w0, c0 = time.perf_counter(), time.process_time()
        out = run()
        best_cpu = min(best_cpu, time.process_time() - c0)
        best_wall = min(best_wall, time.perf_counter() - w0)
    return Timing(best_wall, best_cpu), out


def _rate(element_steps: float, t: Timing) -> dict[str, float]:
    return {
        "element_steps": element_steps,
        "wall_s": t.wall,
        "cpu_s": t.cpu,
        "rate": element_steps / t.wall,
        "cpu_rate": element_steps / max(t.cpu, 1e-9),
    }


def _batch(tyre: Tyre, size: int) -> TyreBatch:
    return TyreBatch.from_tyre(tyre, s_n=tyre.s_n * np.linspace(0.9, 1.1, size))


def _core_run(
    rings: _core.RingBatch | list[_core.Ring],
    excitations: list[_core.Excitation],
    steps: int,
    *,
    integrator: _core._Integrator = "symplectic_euler",
    sensors: list[int] | None = None,
    record: list[_core._Quantity] | None = None,
    threads: int | None = 1,
    kernel: _core._Kernel = "auto",
) -> _core.BatchOutput:
    return _core.simulate_batch(
        rings,
        excitations,
        duration=steps * STEP_S,
        dt=STEP_S,
        integrator=integrator,
        sensors=sensors,
        record_every=1,
        snapshot_every=None,
        front_fraction=0.05,
        allow_unstable=False,
        threads=threads,
        record=record,
        kernel=kernel,
    )


def _coefficients(batch: TyreBatch) -> dict[str, FloatArray]:
    """Per-tyre scalar coefficients as (B, 1) columns (uniform tyres)."""
    tyres = [batch[k] for k in range(len(batch))]

    def column(name: str) -> FloatArray:
        return np.array([float(np.ravel(getattr(t, name))[0]) for t in tyres]).reshape(-1, 1)

    return {name: column(name) for name in ("mass", "s_f", "d_f", "s_n", "d_n")}


def _max_rel(a: FloatArray, b: FloatArray) -> float:
    scale = float(np.max(np.abs(b))) or 1.0
    return float(np.max(np.abs(a - b))) / scale


def _numpy_reference(
    refs: References, run: Callable[[ModuleType], FloatArray], work: float, kernel: FloatArray
) -> dict[str, Any]:
    """A figure's NumPy reference: its rate and its largest difference from the kernel's values
    ``kernel`` (``run`` returns the same values, by NumPy), or why it is omitted."""
    module = refs.module
    if module is None:
        return {"omitted": refs.why}
    t, values = _time(lambda: run(module), 1)
    assert isinstance(values, np.ndarray)
    return {**_rate(work, t), "max_rel_diff": _max_rel(values, kernel)}


def figure_batch(tyre: Tyre, s: Size, refs: References) -> dict[str, Any]:
    """Batched symplectic Euler on ``s.tyres`` variants of ``tyre`` (the lane kernel, one thread),
    against NumPy and the scalar path, on two threads, recording x, v and a, and its memory.

    Example:
        >>> from tyre_ring.bench import SIZES, find_references
        >>> tyre, refs = Tyre.preset("pirelli-175-70-r13"), find_references()
        >>> fig = figure_batch(tyre, SIZES["batch"][1], refs)
        >>> refs_of = fig["references"]
        >>> refs_of["rust_scalar"]["bit_identical"], refs_of["numpy"]["max_rel_diff"] < 1e-9
        (True, True)
    """
    b, steps, n = s.tyres, s.steps, tyre.n_elements
    batch = _batch(tyre, b)
    rings = batch.rings()
    exc = [Hammer()._to_core(tyre)]
    rec: list[_core._Quantity] = ["displacement"]
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    one, out = _time(lambda: _core_run(rings, exc, steps, sensors=[0], record=rec), s.repeats)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    assert isinstance(out, _core.BatchOutput)
    recorded = sum(int(getattr(out, q).nbytes) for q in ("displacement", "velocity", "acceleration"))
    others = sum(
        int(getattr(out, q).nbytes) for q in ("t", "load_angle", "contact_force", "arrival_time", "snapshots")
    )
    two, _ = _time(lambda: _core_run(rings, exc, steps, sensors=[0], record=rec, threads=2), s.repeats)
    all_three, out3 = _time(lambda: _core_run(rings, exc, steps, sensors=[0]), 1)
    assert isinstance(out3, _core.BatchOutput)
    np.testing.assert_array_equal(out3.displacement, out.displacement)
    del out3
    ss = s.scalar_steps
    scalar, outs = _time(
        lambda: _core_run(rings, exc, ss, sensors=[0], record=rec, kernel="scalar"), s.repeats
    )
    assert isinstance(outs, _core.BatchOutput)
    same = bool(np.array_equal(outs.displacement, out.displacement[:, : ss + 1]))
    c = _coefficients(batch)
    ns = s.numpy_steps
    x0 = np.zeros((b, n))
    v0 = np.zeros((b, n))
    v0[:, 0] = Hammer().impulse / c["mass"][:, 0]
    numpy = _numpy_reference(
        refs,
        lambda m: m.numpy_symplectic(c, x0.copy(), v0.copy(), ns, STEP_S, [0])[:, :, 0].T,
        b * n * ns,
        out.displacement[:, : ns + 1, 0],
    )
    work = b * n * steps
    fig = {
        "what": (
            f"simulate_batch: {b} tyres, N = {n}, {steps} steps of symplectic_euler (dt = {STEP_S} s, "
            f"hammer), sensor 0, record=('displacement',), 1 thread, kernel 'auto' "
            f"(lanes, {_core.kernel_isa()})"
        ),
        **_rate(work, one),
        "references": {
            "numpy": numpy,
            "rust_scalar": {**_rate(b * n * ss, scalar), "bit_identical": same},
        },
        "two_threads": _rate(work, two),
        "record_all_three": _rate(work, all_three),
        "memory": {
            "recorded_bytes": recorded,
            "other_output_bytes": others,
            "peak_rss_growth_bytes": max(0, rss1 - rss0),
            "state_bytes_per_thread": 3 * (n + 4) * 8 * 8,
        },
    }
    return fig


def figure_ring(tyre: Tyre, s: Size, refs: References) -> dict[str, Any]:
    """One ring through ``simulate()`` from Python end to end, the kernel call alone, Python's share,
    and the NumPy single-ring reference.

    Example:
        >>> from tyre_ring.bench import SIZES, find_references
        >>> tyre, refs = Tyre.preset("pirelli-175-70-r13"), find_references()
        >>> fig = figure_ring(tyre, SIZES["ring"][1], refs)
        >>> 0 <= fig["python_share"] < 1, fig["references"]["numpy"]["max_rel_diff"] < 1e-9
        (True, True)
    """
    steps, n = s.steps, tyre.n_elements
    hammer = Hammer()
    end, _ = _time(lambda: simulate(tyre, hammer, duration=steps * STEP_S, dt=STEP_S), s.repeats)
    rings, exc = [tyre.ring], [hammer._to_core(tyre)]
    kernel, out = _time(lambda: _core_run(rings, exc, steps), s.repeats)
    assert isinstance(out, _core.BatchOutput)
    # Python's share: what simulate() costs beyond the binding's call, per call (measured on one
    # step, where it is all there is), over the whole call (this short run keeps the kernel on the
    # calling thread, so thread time cannot split them)
    calls = 50
    one, _ = _time(
        lambda: [simulate(tyre, hammer, duration=STEP_S, dt=STEP_S) for _ in range(calls)], s.repeats
    )
    bare, _ = _time(lambda: [_core_run(rings, exc, 1) for _ in range(calls)], s.repeats)
    share = max(0.0, one.cpu - bare.cpu) / calls / end.cpu
    c = _coefficients(TyreBatch.from_tyres([tyre]))
    ns = s.numpy_steps
    sensors = [0, n // 4, n // 2, 3 * n // 4]
    v0 = np.zeros(n)
    v0[0] = hammer.impulse / float(c["mass"][0, 0])
    numpy = _numpy_reference(
        refs,
        lambda m: m.numpy_single_ring(c, np.zeros(n), v0.copy(), ns, STEP_S, sensors)[2],
        n * ns,
        out.acceleration[0, : ns + 1],
    )
    work = n * steps
    return {
        "what": (
            f"simulate(): the preset, N = {n}, {steps} steps of symplectic_euler, ideal hammer, "
            "the four default sensors, x, v and a recorded every step, from Python end to end"
        ),
        **_rate(work, end),
        "kernel": _rate(work, kernel),
        "python_share": share,
        "python_share_how": (
            "CPU time of simulate() beyond the binding's call (both on one step) / simulate()'s"
        ),
        "references": {
            "numpy": numpy,
            "rust_scalar": {"note": "one ring runs the scalar path itself: ratio 1 by construction"},
        },
    }


def figure_exact(tyre: Tyre, s: Size, refs: References) -> dict[str, Any]:
    """``exact`` on a batch (the batched modal kernel) against NumPy's modal propagator, the
    ring-by-ring path and symplectic Euler on the same batch.

    Example:
        >>> from tyre_ring.bench import SIZES, find_references
        >>> tyre, refs = Tyre.preset("pirelli-175-70-r13"), find_references()
        >>> fig = figure_exact(tyre, SIZES["exact"][1], refs)
        >>> fig["references"]["rust_scalar"]["equal"], fig["references"]["numpy"]["max_rel_diff"] < 1e-9
        (True, True)
    """
    b, steps, n = s.tyres, s.steps, tyre.n_elements
    batch = _batch(tyre, b)
    rings, exc = batch.rings(), [Hammer()._to_core(tyre)]
    t, out = _time(lambda: _core_run(rings, exc, steps, integrator="exact", sensors=[0]), s.repeats)
    assert isinstance(out, _core.BatchOutput)
    c = _coefficients(batch)
    ns = s.numpy_steps
    v0 = np.zeros((b, n))
    v0[:, 0] = Hammer().impulse / c["mass"][:, 0]
    numpy = _numpy_reference(
        refs,
        lambda m: m.numpy_exact(c, v0, ns, STEP_S, [0])[:, :, 0].T,
        b * n * ns,
        out.displacement[:, : ns + 1, 0],
    )
    ss = s.scalar_steps
    scalar, outs = _time(
        lambda: _core_run(rings, exc, ss, integrator="exact", sensors=[0], kernel="scalar"), s.repeats
    )
    assert isinstance(outs, _core.BatchOutput)
    same = bool(np.array_equal(outs.displacement, out.displacement[:, : ss + 1]))
    # symplectic Euler on the same tyres, steps, sensor and records, just after
    symp, _ = _time(lambda: _core_run(rings, exc, steps, sensors=[0]), s.repeats)
    work = b * n * steps
    return {
        "what": (
            f"simulate_batch: {b} tyres, N = {n}, {steps} steps of exact (dt = {STEP_S} s, hammer), "
            "sensor 0, x, v and a recorded, 1 thread, kernel 'auto' (the batched modal kernel)"
        ),
        **_rate(work, t),
        "symplectic_euler_same_run": _rate(work, symp),
        "references": {
            "numpy": numpy,
            "rust_scalar": {**_rate(b * n * ss, scalar), "equal": same},
        },
    }


def _hammer_grid(tyre: Tyre, rows: int, cols: int) -> TyreBatch:
    """The tyres of a hammer sweep: S_n/m and S_f/m over examples/hammer-million.toml's ranges."""
    sn, sf = np.meshgrid(np.linspace(2e6, 8e6, rows), np.linspace(1e5, 4e5, cols), indexing="ij")
    return TyreBatch.from_tyre(tyre, s_n=sn.ravel() * tyre.mass, s_f=sf.ravel() * tyre.mass)


def _fronts_only(
    rings: _core.RingBatch | list[_core.Ring],
    excitations: list[_core.Excitation],
    n: int,
    duration: float,
    dt: float,
    integrator: _core._Integrator,
    detection: _core._FrontDetection,
) -> _core.BatchOutput:
    """The kernel call of a hammer analysis: the wave front at the four default sensors, nothing
    recorded per step, one thread."""
    return _core.simulate_batch(
        rings,
        excitations,
        duration=duration,
        dt=dt,
        integrator=integrator,
        sensors=[0, n // 4, n // 2, 3 * n // 4],
        record_every=10**9,
        snapshot_every=None,
        front_fraction=0.05,
        allow_unstable=False,
        threads=1,
        record=["displacement"],
        kernel="auto",
        front_detection=detection,
    )


def figure_hammer(tyre: Tyre, s: Size) -> dict[str, Any]:
    """A hammer analysis (half delay and front speed only) by the sweep's default (exact at 1/ω_max)
    against exact and symplectic Euler at the explicit step, on the same tyres.

    Example:
        >>> from tyre_ring.bench import SIZES
        >>> fig = figure_hammer(Tyre.preset("pirelli-175-70-r13"), SIZES["hammer"][1])
        >>> fig["tyres"], max(fig["max_rel_diff_vs_fine_exact"].values()) < 1e-3
        (8, True)
    """
    from ..sweep import ANALYSES, hammer_integrator

    batch = _hammer_grid(tyre, *s.grid)
    opts = ANALYSES["hammer"]["options"]
    integrator, dt, _ = hammer_integrator(batch, opts)
    assert integrator == "exact" and dt is not None
    rings, exc, n = batch.rings(), [Hammer()._to_core(tyre)], tyre.n_elements
    duration = float(opts["duration_s"])

    def run(
        integrator: _core._Integrator, step: float, detection: _core._FrontDetection = "steps"
    ) -> _core.BatchOutput:
        return _fronts_only(rings, exc, n, duration, step, integrator, detection)

    coarse, c = _time(lambda: run("exact", dt, "continuous"), s.repeats)
    fine, f = _time(lambda: run("exact", STEP_S), s.repeats)
    symp, e = _time(lambda: run("symplectic_euler", STEP_S), s.repeats)
    assert isinstance(c, _core.BatchOutput) and isinstance(f, _core.BatchOutput)
    assert isinstance(e, _core.BatchOutput)

    def worst(a: FloatArray, b: FloatArray) -> float:
        return float(np.nanmax(np.abs(a / b - 1.0)))

    return {
        "what": (
            f"hammer analysis of {len(batch)} tyres (S_n/m, S_f/m over the hammer-million ranges), "
            f"{duration} s, front speed and half delay only, 1 thread: exact at dt = 1/omega_max "
            f"(max {dt:.3g} s; the sweep's default) against exact and symplectic_euler at {STEP_S} s"
        ),
        "tyres": len(batch),
        "coarse_exact": {"dt": dt, "wall_s": coarse.wall, "cpu_s": coarse.cpu},
        "fine_exact": {"dt": STEP_S, "wall_s": fine.wall, "cpu_s": fine.cpu},
        "fine_symplectic": {"dt": STEP_S, "wall_s": symp.wall, "cpu_s": symp.cpu},
        "less_work_than_fine_symplectic": symp.cpu / coarse.cpu,
        "less_work_than_fine_exact": fine.cpu / coarse.cpu,
        "max_rel_diff_vs_fine_exact": {
            "half_delay": worst(c.half_delay, f.half_delay),
            "front_speed": worst(c.front_speed, f.front_speed),
        },
        "max_rel_diff_vs_fine_symplectic": {
            "half_delay": worst(c.half_delay, e.half_delay),
            "front_speed": worst(c.front_speed, e.front_speed),
        },
    }


def figure_sweep(s: Size) -> dict[str, Any]:
    """One chunk of a hammer sweep end to end (grid to arrays, kernel, results) against the kernel
    call alone on the same tyres, one thread.

    Example:
        >>> from tyre_ring.bench import SIZES
        >>> fig = figure_sweep(SIZES["sweep"][1])
        >>> fig["runs"], fig["end_to_end_vs_kernel"] > 0
        (8, True)
    """
    from ..sweep import hammer_integrator, parse_config, run_chunk

    rows, cols = s.grid
    config = {
        "sweep": {"analysis": "hammer", "chunk_size": rows * cols},
        "grid": {
            "s_n_per_mass": {"start": 2.0e6, "stop": 8.0e6, "num": rows},
            "s_f_per_mass": {"start": 1.0e5, "stop": 4.0e5, "num": cols},
        },
    }
    spec = parse_config(config)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    end, _ = _time(lambda: run_chunk(spec, 0, threads=1), s.repeats)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    columns = spec.columns(0, spec.shape[0])
    assert columns
    batch = TyreBatch.from_tyre(spec.base, **columns)
    integrator, dt, detection = hammer_integrator(batch, spec.options, spec.omega_max())
    rings, n = batch.rings(), spec.base.n_elements
    exc = [Hammer(impulse=float(spec.options["impulse_ns"]))._to_core(spec.base)]
    duration = float(spec.options["duration_s"])
    kernel, _ = _time(
        lambda: _fronts_only(rings, exc, n, duration, dt, integrator, detection),  # type: ignore[arg-type]
        s.repeats,
    )
    runs = spec.n_runs
    return {
        "what": (
            f"sweep.run_chunk: a hammer sweep chunk of {runs} runs ({rows} x {cols} of "
            f"S_n/m, S_f/m), {integrator} at dt = {dt:.3g} s, 1 thread, end to end, against the kernel "
            "call alone on the same tyres"
        ),
        "runs": runs,
        "end_to_end": {"runs_per_s": runs / end.wall, "wall_s": end.wall, "cpu_s": end.cpu},
        "kernel": {"runs_per_s": runs / kernel.wall, "wall_s": kernel.wall, "cpu_s": kernel.cpu},
        # CPU time: a shared machine distorts it least (both sides run on one thread)
        "end_to_end_vs_kernel": kernel.cpu / end.cpu,
        "peak_rss_growth_bytes": max(0, rss1 - rss0),
    }


def figure_rolling_sweep(s: Size) -> dict[str, Any]:
    """A time-stepped rolling sweep (pressure x speed, the footprint, the sweep's own step and
    defaults) end to end through :func:`tyre_ring.sweep.run_sweep` (the checks, every chunk's kernel
    call, the load frame's figures, the Zarr store written with its checksums), one thread, against the
    sweep's kernel call alone (``kernel_call_alone``) and a hammer on the same tyres, steps and records
    (``hammer_same_batch``), the three interleaved, best of each.

    Example:
        >>> from tyre_ring.bench import SIZES
        >>> fig = figure_rolling_sweep(SIZES["rolling_sweep"][1])
        >>> fig["runs"], fig["element_steps"] == 8 * 72 * 2_000, fig["vs_hammer_batch"] > 0
        (8, True, True)
    """
    from ..simulate import simulate_batch
    from ..sweep import parse_config, run_sweep
    from ..sweep.rolling import rolling_load, rolling_step

    rows, cols = s.grid
    # the defaults (settle window, ramps) on a full run; a quick run's short ones leave room to settle
    quick = s.steps < 50_000
    options: dict[str, Any] = (
        {"settle_window_s": 0.002, "load_ramp_s": 0.002, "speed_ramp_s": 0.005} if quick else {}
    )
    grid = {
        "pressure_mpa": {"start": 0.15, "stop": 0.25, "num": rows},
        "speed_kmh": {"start": 100, "stop": 300, "num": cols},
    }
    sweep = {"analysis": "rolling"}  # the default chunk size: the grid in one chunk
    dt = rolling_step(parse_config({"sweep": sweep, "grid": grid, "options": options}))
    spec = parse_config({"sweep": sweep, "grid": grid, "options": {**options, "duration_s": s.steps * dt}})
    n, runs = spec.base.n_elements, spec.n_runs
    tyres = TyreBatch.from_tyres([t for t in spec.tyres(0, spec.shape[0]) for _ in range(cols)])
    loads = [rolling_load(spec.options, float(v) / 3.6) for _ in range(rows) for v in spec.grid["speed_kmh"]]
    every = max(1, round(float(spec.options["settle_window_s"]) / dt))  # the sweep's snapshots

    def alone(excitation: Any, snapshot_every: int | None) -> Callable[[], object]:
        return lambda: simulate_batch(
            tyres,
            excitation,
            duration=s.steps * dt,
            dt=dt,
            sensors=[0],
            record_every=10**9,
            snapshot_every=snapshot_every,
            record=["displacement"],
            threads=1,
        )

    # the three interleaved, best of each: on a shared machine the load drifts between repeats
    with tempfile.TemporaryDirectory() as folder:
        stores = iter(range(max(1, s.repeats)))
        sides = {
            "end": lambda: run_sweep(
                spec, Path(folder) / f"rolling-{next(stores)}.zarr", threads=1, progress=False
            ),
            "kernel": alone(loads, every),
            "hammer": alone(Hammer(), None),
        }
        times: dict[str, list[Timing]] = {name: [] for name in sides}
        for _ in range(max(1, s.repeats)):
            for name, side in sides.items():
                times[name].append(_time(side, 1)[0])
    end, kernel, hammer = (
        Timing(min(t.wall for t in times[name]), min(t.cpu for t in times[name]))
        for name in ("end", "kernel", "hammer")
    )
    work = runs * n * s.steps
    return {
        "what": (
            f"sweep.run_sweep: a rolling sweep of {runs} runs ({rows} pressures 0.15-0.25 MPa x {cols} "
            f"speeds 100-300 km/h), the footprint, symplectic_euler at dt = {dt:.3g} s, {s.steps} steps, "
            f"{spec.n_chunks} chunk(s), 1 thread, end to end (store writes included); kernel_call_alone: "
            "its simulate_batch call alone; hammer_same_batch: a hammer on the same tyres, steps and "
            "records; the three interleaved, best of each"
        ),
        "runs": runs,
        "chunks": spec.n_chunks,
        **_rate(work, end),
        "kernel_call_alone": _rate(work, kernel),
        "hammer_same_batch": _rate(work, hammer),
        # CPU time: a shared machine distorts it least (every side runs on one thread)
        "vs_hammer_batch": float(hammer.cpu / max(end.cpu, 1e-9)),
        "vs_kernel_call_alone": float(kernel.cpu / max(end.cpu, 1e-9)),
    }


def figure_moving_load(tyre: Tyre, s: Size, refs: References) -> dict[str, Any]:
    """Prescribed moving loads of 100-300 km/h (symplectic Euler, the lane kernel) against NumPy,
    the scalar path, and a hammer on the same batch just after (``hammer_same_batch``: the rate a
    batch of lanes reaches without a contact); the same with a force footprint (``footprint``).

    Example:
        >>> from tyre_ring.bench import SIZES, find_references
        >>> tyre, refs = Tyre.preset("pirelli-175-70-r13"), find_references()
        >>> fig = figure_moving_load(tyre, SIZES["moving_load"][1], refs)
        >>> fig["references"]["numpy"]["max_rel_diff"] < 1e-9
        True
        >>> fig["references"]["rust_scalar"]["bit_identical"], fig["footprint"]["bit_identical"]
        (True, True)
    """
    b, steps, n = s.tyres, s.steps, tyre.n_elements
    speeds = np.linspace(100.0, 300.0, b) / 3.6
    ramps = (0.01, 0.05)
    loads = [MovingLoad(speed=float(sp), load_ramp=ramps[0], speed_ramp=ramps[1]) for sp in speeds]
    rings = [tyre.ring] * b
    record: list[_core._Quantity] = ["displacement"]

    def run(exc: list[_core.Excitation], steps: int, kernel: _core._Kernel = "auto") -> tuple[Timing, Any]:
        def once() -> _core.BatchOutput:
            return _core_run(rings, exc, steps, sensors=[0], record=record, kernel=kernel)

        return _time(once, s.repeats)

    exc = [m._to_core(tyre) for m in loads]
    t, out = run(exc, steps)
    ss = s.scalar_steps
    scalar, out_scalar = run(exc, ss, "scalar")
    hammer, _ = run([Hammer(element=0)._to_core(tyre)], steps)
    footprints = [MovingLoad(speed=float(sp), mode="force")._to_core(tyre) for sp in speeds]
    t_force, out_force = run(footprints, steps)
    _, out_force_scalar = run(footprints, ss, "scalar")
    c = _coefficients(TyreBatch.from_tyres([tyre] * b))
    c["n"] = np.array([[n]], dtype=np.float64)
    ns = s.numpy_steps
    depth = loads[0].depth_for(tyre.radius)
    numpy = _numpy_reference(
        refs,
        lambda m: m.numpy_moving_load(c, tyre.radius, speeds, depth, ramps, ns, STEP_S, [0])[:, :, 0].T,
        b * n * ns,
        out.displacement[:, : ns + 1, 0],
    )

    def same(a: Any, ref: Any) -> bool:
        return bool(np.array_equal(a.displacement[:, : ss + 1], ref.displacement))

    work = b * n * steps
    return {
        "what": (
            f"simulate_batch: {b} tyres under prescribed moving loads of 100-300 km/h, N = {n}, "
            f"{steps} steps of symplectic_euler, sensor 0, displacement recorded, 1 thread, kernel 'auto' "
            "(the lane kernel); hammer_same_batch: a hammer on the same tyres, steps and records, just after"
        ),
        **_rate(work, t),
        "hammer_same_batch": _rate(work, hammer),
        "footprint": {**_rate(work, t_force), "bit_identical": same(out_force, out_force_scalar)},
        "references": {
            "numpy": numpy,
            "rust_scalar": {**_rate(b * n * ss, scalar), "bit_identical": same(out, out_scalar)},
        },
    }


#: The kernel's instruction sets from the lowest, by ``tyre_ring._core.kernel_isa``'s names, and what
#: Numba is told to compile for when one below the best is measured (``NUMBA_CPU_NAME``).
ISAS = {"baseline": "x86-64", "avx2": "x86-64-v3", "avx512f": "x86-64-v4"}


def figure_peers(tyre: Tyre, s: Size, refs: References) -> dict[str, Any]:
    """The lane kernel on the instruction set it runs with (``TYRE_RING_ISA``) next to its compiled
    peers of that instruction set, one thread each, on the batch figure's tyres: the C loops
    (``straight``, ``interleaved``) and the Numba ones (``numba_per_ring``, ``numba_soa``). A peer
    that cannot run is ``{"omitted": why}``.

    Example:
        >>> from tyre_ring.bench import SIZES, find_references
        >>> tyre, refs = Tyre.preset("pirelli-175-70-r13"), find_references()
        >>> fig = figure_peers(tyre, SIZES["c_reference"][1], refs)
        >>> [fig[p].get("bit_identical", "omitted" in fig[p]) for p in PEERS]
        [True, True, True, True]
    """
    b, steps, n = s.tyres, s.steps, tyre.n_elements
    batch = _batch(tyre, b)
    c = _coefficients(batch)
    v0 = np.zeros((b, n))
    v0[:, 0] = Hammer().impulse / c["mass"][:, 0]
    rings, exc = batch.rings(), [Hammer()._to_core(tyre)]
    rec: list[_core._Quantity] = ["displacement"]
    work = b * n * steps
    isa = _core.kernel_isa()
    runners: dict[str, tuple[Callable[[str], FloatArray] | None, str]] = {}
    if refs.module is None:
        runners = {"c": (None, refs.why), "numba": (None, refs.why)}
    else:
        module = refs.module
        lib, c_how = module.c_reference(isa)
        loops, numba_how = module.numba_peer()
        runners["c"] = (
            None if lib is None else lambda loop: module.c_run(lib, loop, c, v0, steps, STEP_S),
            c_how,
        )
        runners["numba"] = (
            None if loops is None else lambda loop: module.numba_run(loops, loop, c, v0, steps, STEP_S),
            numba_how,
        )

    def kernel_run() -> FloatArray:
        values: FloatArray = _core_run(rings, exc, steps, sensors=[0], record=rec).displacement[:, :, 0]
        return values

    runs: dict[str, Callable[[], FloatArray]] = {"kernel": kernel_run}
    fig: dict[str, Any] = {"isa": isa, "how": {family: how for family, (_, how) in runners.items()}}
    for peer, (family, loop) in PEERS.items():
        peer_run, how = runners[family]
        if peer_run is None:
            fig[peer] = {"omitted": how}
        else:
            runs[peer] = functools.partial(peer_run, loop)
    # in rounds, each loop once a round, the best of each kept: a load that comes and goes on a
    # shared machine then touches every loop alike
    # (only the kernel's records are kept: each peer's are compared with them as they come)
    timings = {name: Timing(math.inf, math.inf) for name in runs}
    kernel_values: FloatArray | None = None
    identical = dict.fromkeys(runs, True)
    for _ in range(max(1, s.repeats)):
        for name, run in runs.items():
            t, out = _time(run, 1)
            assert isinstance(out, np.ndarray)
            kernel_values = out if kernel_values is None else kernel_values
            identical[name] &= bool(np.array_equal(out, kernel_values))
            timings[name] = Timing(min(t.wall, timings[name].wall), min(t.cpu, timings[name].cpu))
            del out
    fig["kernel"] = _rate(work, timings["kernel"])
    for peer in [name for name in runs if name != "kernel"]:
        fig[peer] = {**_rate(work, timings[peer]), "bit_identical": identical[peer]}
        fig[f"kernel_vs_{peer}"] = fig["kernel"]["cpu_rate"] / fig[peer]["cpu_rate"]
    return fig


#: The peers of :func:`figure_peers`: (family, loop).
PEERS = {
    "c_straight": ("c", "ring_straight"),
    "c_interleaved": ("c", "ring_interleaved"),
    "numba_per_ring": ("numba", "per_ring"),
    "numba_soa": ("numba", "soa"),
}


def figure_isas(tyre: Tyre, s: Size, refs: References, isas: list[str]) -> dict[str, Any]:
    """:func:`figure_peers` for each instruction set of ``isas``, each in a process of its own (Numba
    picks its target CPU when imported): the kernel with ``TYRE_RING_ISA``, C built for it, Numba
    with ``NUMBA_CPU_NAME`` below the best one. Keyed by instruction set, beside ``what``.

    Example:
        >>> from tyre_ring.bench import find_references
        >>> tyre, isa = Tyre.preset("pirelli-175-70-r13"), _core.kernel_isa()
        >>> peers = figure_isas(tyre, Size(tyres=8, steps=10, repeats=1), find_references(), [isa])
        >>> peers[isa]["isa"] == isa, "what" in peers
        (True, True)
    """
    with tempfile.TemporaryDirectory() as tmp:
        path = tyre.save(Path(tmp) / "tyre.json")
        ask = {
            "tyre": str(path),
            "size": dataclasses.asdict(s),
            "references": None if refs.where is None else str(refs.where),
        }
        figs: dict[str, Any] = {}
        for isa in isas:
            # one thread means one: BLAS's idle workers spin in the process's CPU time (seen in the
            # profile as blas_thread_server) unless told there are none
            env = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", **os.environ, "TYRE_RING_ISA": isa}
            if isa != isas[-1]:
                env["NUMBA_CPU_NAME"] = ISAS[isa]
            done = subprocess.run(
                [sys.executable, "-c", "from tyre_ring.bench.figures import _peers_child; _peers_child()"],
                input=json.dumps(ask),
                capture_output=True,
                text=True,
                env=env,
                check=False,
            )
            if done.returncode != 0:
                figs[isa] = {"omitted": f"the measurement failed: {done.stderr.strip()[-300:]}"}
            else:
                figs[isa] = json.loads(done.stdout)
    return {
        "what": (
            f"{s.tyres} tyres, N = {tyre.n_elements}, {s.steps} steps of symplectic Euler, element 0 "
            "recorded every step, one thread, per instruction set in a process of its own: 'kernel' is "
            "simulate_batch (TYRE_RING_ISA), 'c_straight' and 'c_interleaved' benches/c/ring_ref.c "
            "built for that set (one tyre after another; eight tyres per row like the lane kernel), "
            "'numba_per_ring' and 'numba_soa' the njit loops of benches/references.py (one tyre after "
            "another; state (N, B), the inner loop over tyres)"
        ),
        **figs,
    }


def _peers_child() -> None:
    """:func:`figure_isas`'s child: the request as JSON on stdin, the figure as JSON on stdout."""
    from .references import find_references

    ask = json.loads(sys.stdin.read())
    refs = find_references(None if ask["references"] is None else Path(ask["references"]))
    size = Size(**{**ask["size"], "grid": tuple(ask["size"]["grid"])})
    print(json.dumps(figure_peers(Tyre.load(ask["tyre"]), size, refs)))
