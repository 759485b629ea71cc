"""An independent, plainly written NumPy reference of the ring model, for the kernel oracles.

Written from docs/physics.md alone (§1 the force law, §2 the closed forms, §4 the integrators, §5 the hammer
and the wave-front detector), without looking at how the Rust kernel does it. Slow and simple on purpose:
dense matrices, Python loops over time steps, ``scipy.linalg.expm`` for the exact integrator.

Conventions (docs/physics.md §1): element i at θ_i = 2πi/N, x_i radial and positive outward, link i joins
elements i and i+1 (mod N), arc spacing Δ = πD/N. A trajectory holds the full state at every step
k = 0..n_steps, t_k = k·dt; the acceleration at t_k is a(t_k, x_k, v_k) including f(t_k)/m.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt
import scipy.linalg

FloatArray: TypeAlias = npt.NDArray[np.float64]
Force: TypeAlias = Callable[[float], FloatArray]

INTEGRATORS = ("euler", "symplectic_euler", "exact")


# ---- the ring ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Ring:
    """Per-element mass, s_f, d_f; per-link s_n, d_n (link i joins i and i+1); bending s_b; diameter."""

    diameter: float
    mass: FloatArray
    s_f: FloatArray
    d_f: FloatArray
    s_n: FloatArray
    d_n: FloatArray
    s_b: float

    @property
    def n(self) -> int:
        return int(self.mass.shape[0])

    @property
    def spacing(self) -> float:
        return math.pi * self.diameter / self.n

    @classmethod
    def from_tyre(cls, tyre: Any) -> Ring:
        """The parameters of a ``tyre_ring.Tyre`` (only its plain parameter arrays are read)."""
        a = tyre.element_arrays()
        return cls(
            diameter=float(tyre.diameter),
            mass=np.array(a["mass"], dtype=np.float64),
            s_f=np.array(a["s_f"], dtype=np.float64),
            d_f=np.array(a["d_f"], dtype=np.float64),
            s_n=np.array(a["s_n"], dtype=np.float64),
            d_n=np.array(a["d_n"], dtype=np.float64),
            s_b=float(tyre.s_b),
        )


def acceleration(ring: Ring, x: FloatArray, v: FloatArray, f: FloatArray) -> FloatArray:
    """ẍ of docs/physics.md §1, written term by term with index shifts (x_{i+1} is np.roll(x, -1))."""
    x_next, x_prev = np.roll(x, -1), np.roll(x, 1)
    v_next, v_prev = np.roll(v, -1), np.roll(v, 1)
    s_n_prev, d_n_prev = np.roll(ring.s_n, 1), np.roll(ring.d_n, 1)  # link i-1
    fourth = np.roll(x, 2) - 4.0 * x_prev + 6.0 * x - 4.0 * x_next + np.roll(x, -2)
    force = (
        -ring.s_f * x
        - ring.d_f * v
        - ring.s_n * (x - x_next)
        - s_n_prev * (x - x_prev)
        - ring.d_n * (v - v_next)
        - d_n_prev * (v - v_prev)
        - ring.s_b * fourth
        + f
    )
    out: FloatArray = force / ring.mass
    return out


def _assembled(to_rim: FloatArray, link: FloatArray, bending: float = 0.0) -> FloatArray:
    """The matrix of springs (or dampers) ``to_rim`` at each element, ``link`` between elements i and
    i+1 and the bending stencil, assembled link by link."""
    n = to_rim.shape[0]
    m = np.zeros((n, n))
    for i in range(n):
        m[i, i] += to_rim[i]
        j = (i + 1) % n
        m[i, i] += link[i]
        m[j, j] += link[i]
        m[i, j] -= link[i]
        m[j, i] -= link[i]
        if bending:
            for offset, weight in ((-2, 1.0), (-1, -4.0), (0, 6.0), (1, -4.0), (2, 1.0)):
                m[i, (i + offset) % n] += bending * weight
    return m


def stiffness_matrix(ring: Ring) -> FloatArray:
    """K with force = −K x (without the dampers)."""
    return _assembled(ring.s_f, ring.s_n, ring.s_b)


def damping_matrix(ring: Ring) -> FloatArray:
    """C with force = −C v."""
    return _assembled(ring.d_f, ring.d_n)


def energy(ring: Ring, x: FloatArray, v: FloatArray) -> FloatArray:
    """Kinetic plus strain energy ½vᵀMv + ½xᵀKx of each row of x, v (shape (n_times, N))."""
    k = stiffness_matrix(ring)
    kinetic = 0.5 * np.sum(ring.mass * v * v, axis=-1)
    strain = 0.5 * np.einsum("ti,ij,tj->t", x, k, x)
    out: FloatArray = kinetic + strain
    return out


def state_matrix(ring: Ring) -> FloatArray:
    """A of ż = A z + B f with z = (x, v)."""
    n = ring.n
    inv_m = np.diag(1.0 / ring.mass)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -inv_m @ stiffness_matrix(ring)
    a[n:, n:] = -inv_m @ damping_matrix(ring)
    return a


# ---- excitations -------------------------------------------------------------------------------------
def no_force(n: int) -> Force:
    def force(t: float) -> FloatArray:
        return np.zeros(n)

    return force


def hammer_force(n: int, element: int, impulse: float, duration: float) -> Force:
    """The half-sine (πJ/2τ)·sin(πt/τ) on 0 ≤ t ≤ τ at one element (zero for τ = 0: that is an impulse)."""

    def force(t: float) -> FloatArray:
        f = np.zeros(n)
        if duration > 0.0 and 0.0 <= t <= duration:
            f[element] = math.pi * impulse / (2.0 * duration) * math.sin(math.pi * t / duration)
        return f

    return force


def hammer_start(ring: Ring, element: int, impulse: float, duration: float) -> tuple[FloatArray, FloatArray]:
    """Initial (x, v): at rest, except the ideal impulse (τ = 0) gives v_j = J/m_j at t = 0."""
    x = np.zeros(ring.n)
    v = np.zeros(ring.n)
    if duration == 0.0:
        v[element] = impulse / ring.mass[element]
    return x, v


def mode_shape(n: int, order: int, amplitude: float, phase: float = 0.0) -> FloatArray:
    """x_i = A cos(order·θ_i − phase)."""
    theta = 2.0 * math.pi * np.arange(n) / n
    out: FloatArray = amplitude * np.cos(order * theta - phase)
    return out


# ---- integrators (docs/physics.md §4) ---------------------------------------------------------------------
@dataclass(frozen=True)
class Trajectory:
    """Full state at every step: t (n+1,), x, v, a (n+1, N)."""

    t: FloatArray
    x: FloatArray
    v: FloatArray
    a: FloatArray


def zoh_propagator(ring: Ring, dt: float) -> tuple[FloatArray, FloatArray]:
    """(Φ, Γ) of z_{k+1} = Φ z_k + Γ f_k, from expm of the augmented matrix [[A, B], [0, 0]]·dt."""
    n = ring.n
    aug = np.zeros((3 * n, 3 * n))
    aug[: 2 * n, : 2 * n] = state_matrix(ring)
    aug[n : 2 * n, 2 * n :] = np.diag(1.0 / ring.mass)
    e = scipy.linalg.expm(aug * dt)
    return e[: 2 * n, : 2 * n], e[: 2 * n, 2 * n :]


def simulate(
    ring: Ring,
    x0: FloatArray,
    v0: FloatArray,
    force: Force,
    *,
    dt: float,
    n_steps: int,
    integrator: str,
) -> Trajectory:
    """Step the ring n_steps times from (x0, v0) under the external force f(t)."""
    if integrator not in INTEGRATORS:
        raise ValueError(f"unknown integrator {integrator!r}")
    n = ring.n
    t: FloatArray = np.arange(n_steps + 1, dtype=np.float64) * dt
    xs = np.empty((n_steps + 1, n))
    vs = np.empty((n_steps + 1, n))
    acc = np.empty((n_steps + 1, n))
    x = np.array(x0, dtype=np.float64)
    v = np.array(v0, dtype=np.float64)
    phi = gamma = np.zeros((0, 0))
    if integrator == "exact":
        phi, gamma = zoh_propagator(ring, dt)
    for k in range(n_steps + 1):
        f = force(float(t[k]))
        a = acceleration(ring, x, v, f)
        xs[k], vs[k], acc[k] = x, v, a
        if k == n_steps:
            break
        if integrator == "euler":
            x, v = x + dt * v, v + dt * a
        elif integrator == "symplectic_euler":
            v = v + dt * a
            x = x + dt * v
        else:
            z = phi @ np.concatenate([x, v]) + gamma @ f
            x, v = z[:n].copy(), z[n:].copy()
    return Trajectory(t=t, x=xs, v=vs, a=acc)


def one_step_matrix(ring: Ring, dt: float, integrator: str) -> FloatArray:
    """The matrix G of z_{k+1} = G z_k for the free ring (its spectral radius decides stability)."""
    n = ring.n
    a = state_matrix(ring)
    eye = np.eye(2 * n)
    if integrator == "euler":
        g: FloatArray = eye + dt * a
        return g
    if integrator == "symplectic_euler":
        # v' = v + dt (A_xx x + A_vv v), then x' = x + dt v'.
        kx, cv = a[n:, :n], a[n:, n:]
        vrow = np.hstack([dt * kx, np.eye(n) + dt * cv])
        xrow = np.hstack([np.eye(n), np.zeros((n, n))]) + dt * vrow
        out: FloatArray = np.vstack([xrow, vrow])
        return out
    phi, _ = zoh_propagator(ring, dt)
    return phi


# ---- closed forms of the uniform ring (docs/physics.md §2) ------------------------------------------------
def mode_stiffness(s_f: float, s_n: float, s_b: float, order: int, n: int) -> float:
    s2 = math.sin(math.pi * order / n) ** 2
    return s_f + 4.0 * s_n * s2 + 16.0 * s_b * s2 * s2


def mode_damping(d_f: float, d_n: float, order: int, n: int) -> float:
    return d_f + 4.0 * d_n * math.sin(math.pi * order / n) ** 2


def free_oscillator(
    mass: float, stiffness: float, damping: float, t: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """q, q̇, q̈ of m q̈ + c q̇ + s q = 0 with q(0) = 1, q̇(0) = 0 (any damping ratio)."""
    sigma = damping / (2.0 * mass)
    w2 = stiffness / mass
    wd2 = w2 - sigma * sigma
    decay = np.exp(-sigma * t)
    if wd2 > 0.0:
        wd = math.sqrt(wd2)
        q = decay * (np.cos(wd * t) + (sigma / wd) * np.sin(wd * t))
        qd = -decay * (w2 / wd) * np.sin(wd * t)
    elif wd2 < 0.0:
        r = math.sqrt(-wd2)
        q = decay * (np.cosh(r * t) + (sigma / r) * np.sinh(r * t))
        qd = -decay * (w2 / r) * np.sinh(r * t)
    else:
        q = decay * (1.0 + sigma * t)
        qd = -decay * w2 * t
    qdd = -(stiffness * q + damping * qd) / mass
    return q, qd, qdd


# ---- the wave-front detector (docs/physics.md §5) ---------------------------------------------------------
def arc_distance(a: int, b: int, n: int) -> int:
    d = abs(a - b) % n
    return min(d, n - d)


def arrival_time(x_sensor: FloatArray, x_hit: FloatArray, t: FloatArray, fraction: float) -> float:
    """First time |x_s| reaches fraction·(peak |x_hit| so far, > 0), interpolated linearly between steps."""
    peak = np.maximum.accumulate(np.abs(x_hit))
    y = np.abs(x_sensor)
    threshold = fraction * peak
    reached = np.nonzero((peak > 0.0) & (y >= threshold))[0]
    if reached.size == 0:
        return math.nan
    k = int(reached[0])
    if k == 0:
        return max(float(t[0]), 0.0)
    t0, t1 = float(t[k - 1]), float(t[k])
    rise = float(y[k] - y[k - 1])
    if rise <= 0.0:
        return max(t1, 0.0)
    when = t0 + (t1 - t0) * float(threshold[k] - y[k - 1]) / rise
    return max(min(max(when, t0), t1), 0.0)


@dataclass(frozen=True)
class Fronts:
    arrival_time: FloatArray
    front_speed: float
    half_delay: float


def detect_fronts(
    x_full: FloatArray,
    t: FloatArray,
    *,
    hit: int,
    sensors: list[int],
    spacing: float,
    fraction: float = 0.05,
) -> Fronts:
    """Arrival at each sensor, front speed and half delay, from full-ring displacements x_full (n_times, N).

    Front speed: slope of the least-squares line of arc distance against arrival time over the sensors with
    0 < distance (and an arrival); if that leaves fewer than two distinct distances, a sensor on the hit
    element joins in (with no such sensor the speed is NaN: §5 defines it over the sensors). Half delay: the
    arrival at element hit + N/2 (even N), whether or not it is a sensor."""
    n = x_full.shape[1]
    x_hit = x_full[:, hit]
    arrivals = np.array([arrival_time(x_full[:, s], x_hit, t, fraction) for s in sensors])
    dist = np.array([arc_distance(s, hit, n) for s in sensors])
    use = (dist > 0) & np.isfinite(arrivals)
    if len(set(dist[use])) < 2:
        use = np.isfinite(arrivals)
    d_used = list(dist[use].astype(float))
    t_used = list(arrivals[use])
    speed = math.nan
    if len(set(d_used)) >= 2:
        tt = np.array(t_used)
        dd = np.array(d_used) * spacing
        spread = float(np.sum((tt - tt.mean()) ** 2))
        if spread > 0.0:
            speed = float(np.sum((tt - tt.mean()) * (dd - dd.mean())) / spread)
    half = math.nan
    if n % 2 == 0:
        half = arrival_time(x_full[:, (hit + n // 2) % n], x_hit, t, fraction)
    return Fronts(arrival_time=arrivals, front_speed=speed, half_delay=half)


# ---- stability (docs/physics.md §4) -----------------------------------------------------------------------
def spectral_radius(ring: Ring, dt: float, integrator: str) -> float:
    """Largest |eigenvalue| of the free one-step matrix: the step is stable when it is at most 1."""
    return float(np.max(np.abs(np.linalg.eigvals(one_step_matrix(ring, dt, integrator)))))
