"""One chunk of a sweep computed: :func:`run_chunk`, one batched kernel call per chunk for each analysis."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..dispersion import order_damping, order_stiffness
from ..errors import InvalidParameterError
from .config import TYRE_FIELDS, SweepSpec, _omega_max


def run_chunk(spec: SweepSpec, chunk: int, threads: int | None = None) -> dict[str, np.ndarray]:
    """Compute one chunk: each output variable as an array of the chunk's region shape.

    Uniform tyres whose varied fields are plain numbers go to the kernel as arrays (no Python
    object per run), and ``modes`` and ``critical_speed`` come from the closed forms of
    :mod:`tyre_ring.dispersion` for the whole chunk at once.
    """
    from ..simulate import TyreBatch

    start, stop = spec.chunk_bounds(chunk)
    region = (stop - start, *spec.shape[1:])
    columns = spec.columns(start, stop)
    opts = spec.options
    out: dict[str, np.ndarray] = {}
    if spec.analysis == "hammer":
        if columns:
            batch = TyreBatch.from_tyre(spec.base, **columns)
        else:
            batch = TyreBatch.from_tyres(list(spec.tyres(start, stop)))
        half_delay, front_speed = _hammer(batch, opts, threads, spec.omega_max())
        out["half_delay_ms"] = 1e3 * half_delay.reshape(region)
        out["front_speed_kmh"] = 3.6 * front_speed.reshape(region)
    elif spec.analysis == "rolling":
        from .rolling import run_rolling

        shape = (*region, spec.grid["speed_kmh"].size)
        out = {
            name: values.reshape(shape) for name, values in run_rolling(spec, start, stop, threads).items()
        }
    elif spec.analysis in ("critical_speed", "modes"):
        closed = _closed_form_parameters(spec, columns, int(np.prod(region)))
        if spec.analysis == "critical_speed":
            out["critical_speed_kmh"] = 3.6 * _critical_speeds(spec, closed, start, stop).reshape(region)
        else:
            orders = list(opts["orders"])
            f, z = _modes(spec, closed, start, stop, orders)
            out["frequency_hz"] = f.reshape(*region, len(orders))
            out["damping_ratio"] = z.reshape(*region, len(orders))
    else:
        from ..rolling import speed_sweep

        tyres = list(spec.tyres(start, stop))
        speeds = spec.grid["speed_kmh"] / 3.6
        shape = (*region, speeds.size)
        results = [speed_sweep(t, speeds, depth=float(opts["depth_m"])) for t in tyres]
        out["standing_wave"] = np.array([r.standing_wave for r in results]).reshape(shape)
        out["dominant_order"] = np.array([r.dominant_order for r in results]).reshape(shape)
        out["amplitude_m"] = np.array([r.amplitude for r in results]).reshape(shape)
        out["critical_speed_kmh"] = np.array(
            [[3.6 * r.critical_speed] * speeds.size for r in results]
        ).reshape(shape)
    return out


def hammer_integrator(
    batch: Any, opts: Mapping[str, Any], omega_max: float | None = None
) -> tuple[str, float | None, str]:
    """The integrator, step (s; None: the kernel's default) and front detection of a hammer
    analysis of ``batch``.

    ``integrator = "auto"`` is ``exact`` on uniform tyres at a step of 1/ω_max, its detector in
    continuous time (the threshold crossings found inside each step from the closed form, so nothing
    finer is needed), and symplectic Euler at its default step on any other tyre. ``omega_max``
    (rad/s) is the highest over the whole sweep when known, so that no result depends on the chunk
    that computes it; else the batch's own.
    """
    integrator = str(opts["integrator"])
    dt = opts["dt_s"]
    detection = "steps"
    if integrator == "auto":
        omega_max = omega_max if omega_max is not None else _omega_max(batch)
        integrator = "exact" if omega_max is not None else "symplectic_euler"
        if omega_max is not None:
            detection = "continuous"
            if dt is None:
                dt = 1.0 / omega_max
    return integrator, None if dt is None else float(dt), detection


def _hammer(
    batch: Any, opts: Mapping[str, Any], threads: int | None, omega_max: float | None = None
) -> tuple[FloatArray, FloatArray]:
    """Half delay (s) and front speed (m/s) of every tyre of the batch after an ideal hammer hit."""
    from ..simulate import Hammer, simulate_batch

    n = batch.base.n_elements
    integrator, dt, detection = hammer_integrator(batch, opts, omega_max)
    run = simulate_batch(
        batch,
        Hammer(impulse=float(opts["impulse_ns"])),
        duration=float(opts["duration_s"]),
        dt=dt,
        integrator=integrator,  # type: ignore[arg-type]
        sensors=[0, n // 4, n // 2, 3 * n // 4],
        record_every=10**9,
        threads=threads,
        record=["displacement"],
        front_detection=detection,  # type: ignore[arg-type]
    )
    return np.asarray(run.half_delay), np.asarray(run.front_speed)


def _closed_form_parameters(
    spec: SweepSpec, columns: Mapping[str, FloatArray] | None, size: int
) -> dict[str, FloatArray] | None:
    """Per-run arrays of the uniform parameters of the chunk (mass, s_f, d_f, s_n, d_n, s_b,
    diameter), or None where the closed forms do not apply (a non-uniform base, or runs that need a
    Tyre each)."""
    if columns is None or not spec.base.is_uniform:
        return None
    base = spec.base
    return {
        name: np.asarray(columns[name])
        if name in columns
        else np.full(size, float(np.ravel(getattr(base, name))[0]))
        for name in TYRE_FIELDS
    }


def _modes(
    spec: SweepSpec, p: Mapping[str, FloatArray] | None, start: int, stop: int, orders: list[int]
) -> tuple[FloatArray, FloatArray]:
    """Undamped eigenfrequency (Hz) and damping ratio of each order, (runs, orders)."""
    if p is None:
        from ..modal import modes

        tyres = list(spec.tyres(start, stop))
        f = np.empty((len(tyres), len(orders)))
        z = np.empty_like(f)
        for i, t in enumerate(tyres):
            m = modes(t)
            idx = [m.index_of(o) for o in orders]
            f[i], z[i] = m.frequency_hz[idx], m.damping_ratio[idx]
        return f, z
    n = spec.base.n_elements
    k = np.asarray(orders)
    if np.any(k > n // 2) or np.any(k < 0):
        raise InvalidParameterError(f"mode orders must lie in 0..{n // 2} for {n} elements, got {orders}")
    mass = p["mass"][:, None]
    stiffness = order_stiffness(p["s_f"][:, None], p["s_n"][:, None], k, n, p["s_b"][:, None])
    omega = np.sqrt(np.maximum(stiffness, 0.0) / mass)
    sigma = order_damping(p["d_f"][:, None], p["d_n"][:, None], k, n) / (2.0 * mass)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(omega > 0, sigma / omega, np.where(sigma > 0, np.inf, 0.0))
    return omega / (2.0 * math.pi), zeta


def _critical_speeds(
    spec: SweepSpec, p: Mapping[str, FloatArray] | None, start: int, stop: int
) -> FloatArray:
    """The critical speed of each run, m/s: the lowest wave speed πD f_n/n over the resolved orders."""
    from ..modal import critical_speed, resolved_orders

    if p is None:
        return np.array([critical_speed(t) for t in spec.tyres(start, stop)])
    k = np.asarray(list(resolved_orders(spec.base)))
    f, _ = _modes(spec, p, start, stop, k.tolist())
    return np.asarray(np.min(math.pi * p["diameter"][:, None] * f / k, axis=1))
