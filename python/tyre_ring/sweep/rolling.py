"""The sweep's time-stepped rolling analysis: every tyre of a chunk at every speed of the grid under a
moving load, all in one :func:`~tyre_ring.simulate_batch` call (the lane kernel), measured in the
load's frame at the end of the run.

Each run ramps the depth on (``load_ramp_s``) and the speed up (``speed_ramp_s``), then rolls until
``duration_s``. Snapshots one ``settle_window_s`` apart (rounded to whole steps) give the ring's state
at the end and one window before; "the end" is the last snapshot, at the last whole window, so up to
one window before ``duration_s`` where the run is not a whole number of windows. Each snapshot is
turned into the load frame's order coefficients, x(α) = Re Σ_k C_k e^{ikα}
(α from the contact centre, positive ahead, as :func:`tyre_ring.steady_wave`'s profile), exactly: the
ring's DFT times e^{ikφ}, φ the contact angle of the snapshot. From them, with the definitions of
:mod:`tyre_ring.rolling` (docs/physics.md §6):

- ``peak_deflection_m``: the largest inward displacement over the patch (|α| ≤ its half angle), m;
- ``amplitude_behind_m``: the largest |x| behind the patch beyond three decay lengths of the static
  bowl (the resolved orders, tapered): the standing wave the road leaves in the ground's frame, m;
- ``ringing_order``, ``amplitude_m``: the resolved order k ≥ 2 of largest |C_k|, and that amplitude;
- ``standing_wave``: a resolved order k ≥ 2 driven above its own wave speed and answering with at
  least 2 % of the depth. Above its wave speed an order answers out of phase with the load
  (Re H_k < 0), so the run tells it from its own phase, Re(C_k P_k) < 0 for the footprint's P_k,
  without the closed form; on a uniform tyre this is :func:`~tyre_ring.steady_wave`'s criterion
  (under a patch, ``mode`` "prescribed" or "penalty", the footprint of the same patch stands for
  the shape of its contact forces);
- ``settle_change``: |C(end) − C(end − window)| / |C(end)| over the resolved orders; ``settled`` is
  a change of at most ``settle_tolerance``.

The load: ``mode`` (the footprint, "force", by default; or the patch), ``depth_m``, and for the
footprint ``load_n`` (N; None: the force whose static deflection is the depth, uniform tyres). A
non-uniform tyre's response turns with the ring, so it never settles in the load's frame:
``settle_change`` says how far it is from stationary.

The step: ``dt_s``, or the smallest default step (``Ring.default_dt``) of any tyre of the grid at its
highest speed, so that no run's result depends on the chunk that computes it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..dispersion import footprint_coefficients, order_weights
from ..errors import InvalidParameterError
from ..modal import resolved_orders
from ..model import Tyre
from ..rolling import MIN_RELATIVE_AMPLITUDE, _away_angles, _taper
from ..simulate import MovingLoad, TyreBatch, simulate_batch
from .config import SweepSpec

#: Points over the patch at which the peak deflection is looked for (band-limited, from C_k).
PATCH_POINTS = 65

_STEPS: dict[str, float] = {}


def rolling_load(opts: Mapping[str, Any], speed: float, force: float | None = None) -> MovingLoad:
    """The moving load of a rolling run at ``speed`` (m/s) with the analysis's options; ``force``
    (N), where known, is the footprint's (else ``load_n``, or the one for the depth).

    Example:
        >>> from tyre_ring.sweep import ANALYSES
        >>> load = rolling_load(ANALYSES["rolling"]["options"], 230 / 3.6)
        >>> load.mode, load.depth, load.speed_ramp   # the footprint, m, s
        ('force', 0.005, 0.05)
    """
    return MovingLoad(
        speed=speed,
        depth=float(opts["depth_m"]),
        mode=opts["mode"],
        load=force if force is not None or opts["load_n"] is None else float(opts["load_n"]),
        load_ramp=float(opts["load_ramp_s"]),
        speed_ramp=float(opts["speed_ramp_s"]),
    )


def rolling_step(spec: SweepSpec) -> float:
    """The time step of every run of the sweep, s: ``dt_s``, or the smallest default step of the
    grid's tyres at its highest speed. Where the tyres are uniform and set by columns, the smallest
    over the grid's corners (each varied field at its least and its largest value, 2^d tyres): no
    single corner is the worst for every step rule (a larger diameter lengthens the load's passage of
    an element; more damping raises explicit Euler's limit while lightly damped and lowers it past
    critical damping, so its least is at an end of each range), every tyre otherwise. Kept per sweep
    fingerprint."""
    if spec.options["dt_s"] is not None:
        return float(spec.options["dt_s"])
    key = spec.fingerprint()
    if key not in _STEPS:
        integrator = spec.options["integrator"]
        load = rolling_load(spec.options, float(np.max(spec.grid["speed_kmh"])) / 3.6)
        if spec.dims and spec.columns(0, 1) is not None and spec.base.is_uniform:
            ends = {name: np.unique([spec.grid[name].min(), spec.grid[name].max()]) for name in spec.dims}
            corners = SweepSpec(spec.base, ends, spec.analysis, spec.options, 1, spec.config)
            tyres = list(corners.tyres(0, ends[spec.dims[0]].size))
        else:
            tyres = list(spec.tyres(0, spec.shape[0] if spec.dims else 1))
        _STEPS[key] = min(t.ring.default_dt(integrator, load._to_core(t)) for t in tyres)
    return _STEPS[key]


def check_rolling_step(spec: SweepSpec) -> float:
    """:func:`rolling_step`, refused where the settle window is shorter than two steps (the last two
    snapshots would not be a window apart): run before a store is made.

    Example:
        >>> from tyre_ring.sweep import parse_config
        >>> grid = {"speed_kmh": [150, 230]}
        >>> spec = parse_config({"sweep": {"analysis": "rolling"}, "grid": grid,
        ...                      "options": {"dt_s": 1e-4, "settle_window_s": 1.5e-4}})
        >>> from tyre_ring import InvalidParameterError
        >>> try:
        ...     check_rolling_step(spec)
        ... except InvalidParameterError as e:
        ...     print(str(e).split(":")[0])
        option settle_window_s = 0.00015 s is shorter than two steps of 0.0001 s
    """
    dt = rolling_step(spec)
    window = float(spec.options["settle_window_s"])
    if window < 2 * dt:
        raise InvalidParameterError(
            f"option settle_window_s = {window:g} s is shorter than two steps of {dt:g} s: give a "
            "longer window or a shorter dt_s"
        )
    return dt


def load_frame_orders(run: Any, snapshot: int) -> np.ndarray:
    """The load frame's order coefficients C_k (k = 0..N/2) of every run of a moving-load batch at
    one snapshot, (runs, N/2+1) complex: x(α) = Re Σ_k C_k e^{ikα}.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> load = tr.MovingLoad(speed=150 / 3.6, mode="force")
        >>> run = tr.simulate_batch([tyre], load, duration=0.5, dt=1e-5, snapshot_every=50_000)
        >>> c = load_frame_orders(run, -1)[0]
        >>> wave = tr.steady_wave(tyre, 150 / 3.6)   # the frequency domain's coefficients
        >>> bool(np.abs(c - wave._coefficients).max() < 0.01 * np.abs(wave._coefficients).max())
        True
    """
    x = np.asarray(run.snapshots[:, snapshot, :])
    phi = np.asarray(run.snapshot_load_angle[:, snapshot])
    n = x.shape[-1]
    k, w = order_weights(n)
    return np.asarray(w / n * np.fft.rfft(x, axis=-1) * np.exp(1j * np.multiply.outer(phi, k)))


def _mean_tyre(tyre: Tyre) -> Tyre:
    """The uniform tyre of ``tyre``'s mean parameters (the tyre itself if uniform): where a length
    scale of the ring (the static bowl's decay) is wanted of a non-uniform one."""
    if tyre.is_uniform:
        return tyre
    varied = {name: float(np.mean(getattr(tyre, name))) for name in ("mass", "s_f", "d_f", "s_n", "d_n")}
    return tyre.replace(**varied)


def _profiles(coeff: np.ndarray, k: np.ndarray, alpha: FloatArray) -> FloatArray:
    """x(α) = Re Σ_k C_k e^{ikα} of each row of ``coeff`` at the angles ``alpha``, (rows, angles).
    (An einsum, not a matrix product: a threaded BLAS on a loaded machine takes ten times longer
    for products this small.)"""
    return np.asarray(np.real(np.einsum("rk,ak->ra", coeff, np.exp(1j * np.multiply.outer(alpha, k)))))


def run_rolling(spec: SweepSpec, start: int, stop: int, threads: int | None) -> dict[str, np.ndarray]:
    """Every tyre of rows start..stop at every speed of the grid (speed innermost): one kernel call,
    then the load frame's figures, each a flat array of tyres × speeds.

    Example:
        >>> from tyre_ring.sweep import parse_config
        >>> spec = parse_config({"sweep": {"analysis": "rolling"}, "grid": {"speed_kmh": [150, 230]}})
        >>> out = run_rolling(spec, 0, 1, threads=1)   # the paper's tyre at 150 and 230 km/h
        >>> out["standing_wave"].tolist(), out["ringing_order"].tolist(), out["settled"].tolist()
        ([False, True], [2, 4], [True, True])
        >>> (1e3 * out["amplitude_behind_m"]).round(1).tolist()   # mm behind the contact
        [0.0, 10.3]
    """
    opts = spec.options
    speeds = spec.grid["speed_kmh"] / 3.6
    dt = check_rolling_step(spec)
    duration = float(opts["duration_s"])
    every = max(1, round(float(opts["settle_window_s"]) / dt))
    columns = spec.columns(start, stop)
    each: list[Tyre]
    if columns:
        rows = TyreBatch.from_tyre(spec.base, **columns)
        each = [rows[i] for i in range(len(rows))]
        repeated = {name: np.repeat(values, speeds.size) for name, values in columns.items()}
        per_run = TyreBatch.from_tyre(spec.base, **repeated)
    else:
        each = list(spec.tyres(start, stop))
        per_run = TyreBatch.from_tyres([t for t in each for _ in speeds])
    n = each[0].n_elements
    # the footprint's force for the depth once a tyre (the same number at every speed)
    forces = [rolling_load(opts, 1.0).force_for(t) if opts["mode"] == "force" else None for t in each]
    loads = [rolling_load(opts, float(v), f) for f in forces for v in speeds]
    run = simulate_batch(
        per_run,
        loads,
        duration=duration,
        dt=dt,
        integrator=opts["integrator"],
        sensors=[0],
        record_every=10**9,
        snapshot_every=every,
        threads=threads,
        record=["displacement"],
    )
    if run.snapshots.shape[1] < 2:
        raise InvalidParameterError("a rolling run needs two snapshots: duration_s >= 2 settle windows")
    end = load_frame_orders(run, -1)
    before = load_frame_orders(run, -2)
    k, _ = order_weights(n)
    top = resolved_orders(each[0])[-1]
    if top < 2:
        raise InvalidParameterError(f"a ring of {n} elements resolves no order >= 2")
    depth = float(opts["depth_m"])
    behind = np.empty(len(loads))
    half = np.empty(len(loads))
    peak = np.empty(len(loads))
    taper = _taper(k, top)
    for i, tyre in enumerate(each):
        first = i * speeds.size
        runs = slice(first, first + speeds.size)
        half[runs] = loads[first].patch_half_angle(tyre.radius)
        patch = np.linspace(-1.0, 1.0, PATCH_POINTS) * half[first]
        peak[runs] = -_profiles(end[runs], k, patch).min(axis=1)
        behind_angles = -_away_angles(_mean_tyre(tyre), loads[first])
        behind[runs] = np.abs(_profiles(end[runs] * taper, k, behind_angles)).max(axis=1)
    resolved = (k >= 2) & (k <= top)
    mag = np.abs(end)
    ringing = k[resolved][np.argmax(mag[:, resolved], axis=1)]
    shape = np.stack([footprint_coefficients(n, h, k) for h in half])
    supercritical = resolved[None, :] & (np.real(end * shape) < 0)
    standing = np.any(supercritical & (mag >= MIN_RELATIVE_AMPLITUDE * depth), axis=1)
    change = np.linalg.norm((end - before) * taper, axis=1)
    scale = np.linalg.norm(end * taper, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        settle_change = np.where(scale > 0, change / scale, math.inf)
    return {
        "peak_deflection_m": peak,
        "amplitude_behind_m": behind,
        "amplitude_m": mag[np.arange(len(loads)), ringing],
        "ringing_order": ringing.astype(np.int64),
        "standing_wave": standing,
        "settle_change": settle_change,
        "settled": settle_change <= float(opts["settle_tolerance"]),
    }
