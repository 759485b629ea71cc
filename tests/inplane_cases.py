"""Hammer tests of tyres that are not the radial ring: the in-plane flexible ring (radial and tangential
motion, membrane EA, bending EI), measured like the paper's tyre, for identification tests.

The records come from the ring's exact point FRF (:func:`tyre_ring.inplane.point_frf`, continuous in
angle) convolved with the sampled half-sine force over a record eight times longer than kept (the ring
has rung out there: no wrap-around), then cut to the record length, with sensor noise. The FRF export
is :func:`tyre_ring.measure.frf_export` of several such hits with independent noise, as an analyser
averages them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

import tyre_ring as tr
from tyre_ring import inplane
from tyre_ring.measure import hammer_force

#: The issue's tyre: the package's in-plane ring with bending, at rest, no centrifugal share.
ISSUE_RING = dict(bending_stiffness=2.0, max_order=70, centrifugal_tension_share=0.0, diameter=0.632)


def issue_ring(**changes: object) -> tr.RotatingTyre:
    return tr.RotatingTyre(**{**ISSUE_RING, **changes})  # type: ignore[arg-type]


def draw_ring(rng: np.random.Generator) -> tr.RotatingTyre:
    """An in-plane ring of issue 22's ranges (D 0.55-0.70 m, EA 2e6-2e7 N, EI 0-5 N·m², k_r 4e5-9e5,
    k_t 2e5-5e5 N/m², T₀ 3.5-7 kN, ζ 1-3 % of the radial branch near order 3)."""
    diameter = float(rng.uniform(0.55, 0.70))
    mu = 1.91
    k_r = float(rng.uniform(4e5, 9e5))
    zeta = float(rng.uniform(0.01, 0.03))
    ring = tr.RotatingTyre(
        diameter=diameter,
        mass_per_length=mu,
        pretension=float(rng.uniform(3.5e3, 7e3)),
        membrane_stiffness=float(np.exp(rng.uniform(np.log(2e6), np.log(2e7)))),
        bending_stiffness=float(rng.uniform(0.0, 5.0)),
        radial_stiffness=k_r,
        tangential_stiffness=float(rng.uniform(2e5, 5e5)),
        centrifugal_tension_share=0.0,
        max_order=70,
    )
    omega = 2 * np.pi * float(inplane.radial_branch_hz(ring, [3])[0])
    c = 2.0 * zeta * mu * omega
    return ring.replace(radial_damping=c, tangential_damping=c, belt_damping=0.0)


def radial_branch_critical_speed(ring: tr.RotatingTyre, orders: Sequence[int] = range(1, 10)) -> float:
    """The stationary picture's critical speed, m/s: min over n of 2π f_n R / n of the radial branch."""
    n = np.asarray(list(orders))
    return float(np.min(2 * np.pi * inplane.radial_branch_hz(ring, n) * ring.radius / n))


def records(
    ring: tr.RotatingTyre,
    sensor_angles_deg: Sequence[float],
    *,
    hit_angle_deg: float = 0.0,
    fs: float = 8192.0,
    duration: float = 0.5,
    pulse_s: float = 3e-4,
    impulse: float = 1e-2,
    noise: float = 0.003,
    seed: int = 0,
    pretrigger_s: float = 0.01,
) -> tr.io.Records:
    """One hit's time records: accelerometers ``"accelerometer <k>"`` (node k + 1) and ``"hammer force"``
    (node 0), noise of ``noise`` times the peak acceleration, the hit ``pretrigger_s`` after the start."""
    n = round(duration * fs)
    n_pre = round(pretrigger_s * fs)
    m = 8 * n
    t = np.arange(m) / fs
    force = hammer_force(t, impulse, pulse_s)
    f_hz = np.fft.rfftfreq(m, 1.0 / fs)
    angles = np.radians(np.asarray(sensor_angles_deg, dtype=np.float64) - hit_angle_deg)
    h = inplane.point_frf(ring, f_hz, angles, "accelerance")
    acc = np.fft.irfft(h * np.fft.rfft(force)[:, None], n=m, axis=0)[: n - n_pre]
    acc = np.concatenate([np.zeros((n_pre, angles.size)), acc])
    force = np.concatenate([np.zeros(n_pre), force[: n - n_pre]])
    rng = np.random.default_rng(seed)
    acc = acc + rng.normal(0.0, noise * float(np.abs(acc).max()), size=acc.shape)
    time = (np.arange(n) - n_pre) / fs
    recs = [
        tr.io.Record(f"accelerometer {k + 1}", time, acc[:, k], unit="m/s^2", node=k + 1)
        for k in range(angles.size)
    ]
    recs.append(tr.io.Record("hammer force", time, force, unit="N", node=0))
    return tr.io.Records(recs, source="in-plane ring (virtual)")


def frf_export(
    ring: tr.RotatingTyre, sensor_angles_deg: Sequence[float], *, n_hits: int = 5, seed: int = 0, **kw: object
) -> tr.io.Records:
    """The analyser's export of ``n_hits`` hits: averaged H1 and coherence per accelerometer."""
    hits = [records(ring, sensor_angles_deg, seed=seed + k, **kw) for k in range(n_hits)]  # type: ignore[arg-type]
    return tr.measure.frf_export(hits)


def append_geometry(path: Path, nodes: Sequence[int], angles_deg: Sequence[float], radius: float) -> None:
    """Add a UFF dataset 15 (node coordinates on a circle in the x-z plane) to a UFF file."""
    lines = ["    -1", "    15"]
    for node, a in zip(nodes, np.radians(np.asarray(angles_deg, dtype=np.float64)), strict=True):
        x, z = radius * np.cos(a), radius * np.sin(a)
        lines.append(f"{node:10d}{0:10d}{0:10d}{8:10d}{x:13.5E}{0.0:13.5E}{z:13.5E}")
    lines.append("    -1")
    with path.open("a", encoding="ascii") as fh:
        fh.write("\n".join(lines) + "\n")


def noise_export(rng: np.random.Generator, n_bins: int = 801, df_hz: float = 2.0) -> tr.io.Records:
    """An "FRF export" of pure complex Gaussian noise at sensors 0, 9, 18, 36 (hit at 0): no tyre in it."""
    f = np.arange(n_bins) * df_hz
    noise = rng.normal(size=(4, f.size)) + 1j * rng.normal(size=(4, f.size))
    recs = [
        tr.io.Record(f"acc {k}", f, noise[j], kind="frf", unit="(m/s^2)/N", abscissa_unit="Hz", node=k,
                     reference="hammer", reference_node=0)
        for j, k in enumerate((0, 9, 18, 36))
    ]  # fmt: skip
    return tr.io.Records(recs)
