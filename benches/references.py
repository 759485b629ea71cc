"""The references of ``tyre-ring bench``: the kernel's equations once more, in NumPy and in C.

They are not part of the wheel (the package must not carry a second copy of its physics): they ship
in the sdist and live in a source checkout, and the bench finds them with ``tyre-ring bench
--references DIR`` (this folder) or, without the flag, in the checkout beside the package
(docs/performance.md). Each figure of the bench runs next to them in the same process.

- NumPy: symplectic Euler of uniform rings vectorised over the batch, one ring as ``simulate()``
  runs it, the exact integrator in modal coordinates, and the prescribed moving load
  (docs/physics.md §1, §4, §6), each in the kernel's order of operations.
- C: ``c/ring_ref.c``, built once with the kernel's floating-point flags and loaded with ctypes.
"""

from __future__ import annotations

import ctypes
import hashlib
import math
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from tyre_ring.dispersion import order_damping, order_stiffness

FloatArray = npt.NDArray[np.float64]


# ---------------------------------------------------------------- NumPy references of the same equations


def numpy_symplectic(
    c: dict[str, FloatArray],
    x: FloatArray,
    v: FloatArray,
    steps: int,
    dt: float,
    sensors: list[int],
    after_step: Callable[[float], None] | None = None,
) -> FloatArray:
    """Symplectic Euler of uniform rings (B, N) with NumPy; the displacement of the sensors at every step.

    The kernel's equations (docs/physics.md §1, §4) in the kernel's order of operations, so on uniform
    rings without bending the result is the kernel's to the bit. ``after_step(t)``, if given, may
    change x and v in place after each step (a constraint), t the time reached.
    """
    neg_s_f, d_f, s_n, d_n = -c["s_f"], c["d_f"], c["s_n"], c["d_n"]
    inv_m = 1.0 / c["mass"]
    out = np.empty((steps + 1, x.shape[0], len(sensors)))
    for k in range(steps + 1):
        out[k] = x[:, sensors]
        if k == steps:
            break
        near_x = np.roll(x, 1, axis=1) + np.roll(x, -1, axis=1)
        near_v = np.roll(v, 1, axis=1) + np.roll(v, -1, axis=1)
        f = neg_s_f * x - d_f * v - s_n * (2.0 * x - near_x) - d_n * (2.0 * v - near_v)
        a = f * inv_m
        v += dt * a
        x += dt * v
        if after_step is not None:
            after_step((k + 1) * dt)
    return out


def numpy_single_ring(
    c: dict[str, FloatArray], x: FloatArray, v: FloatArray, steps: int, dt: float, sensors: list[int]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One ring as the kernel runs it from :func:`simulate`: x, v and a of every sensor at every step."""
    neg_s_f, d_f, s_n, d_n = -c["s_f"][0, 0], c["d_f"][0, 0], c["s_n"][0, 0], c["d_n"][0, 0]
    inv_m = 1.0 / c["mass"][0, 0]
    shape = (steps + 1, len(sensors))
    xs, vs, acc = np.empty(shape), np.empty(shape), np.empty(shape)
    for k in range(steps + 1):
        near_x = np.roll(x, 1) + np.roll(x, -1)
        near_v = np.roll(v, 1) + np.roll(v, -1)
        a = (neg_s_f * x - d_f * v - s_n * (2.0 * x - near_x) - d_n * (2.0 * v - near_v)) * inv_m
        xs[k], vs[k], acc[k] = x[sensors], v[sensors], a[sensors]
        if k == steps:
            break
        v += dt * a
        x += dt * v
    return xs, vs, acc


def _fourier_basis(n: int) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    """Orthonormal real Fourier basis (N, N) and the order of each column."""
    theta = 2.0 * np.pi * np.arange(n) / n
    cols: list[FloatArray] = [np.full(n, 1.0 / math.sqrt(n))]
    orders = [0]
    for k in range(1, (n - 1) // 2 + 1):
        cols += [math.sqrt(2.0 / n) * np.cos(k * theta), math.sqrt(2.0 / n) * np.sin(k * theta)]
        orders += [k, k]
    if n % 2 == 0:
        cols.append(np.cos(np.pi * np.arange(n)) / math.sqrt(n))
        orders.append(n // 2)
    return np.stack(cols, axis=1), np.array(orders)


def numpy_exact(
    c: dict[str, FloatArray], v0: FloatArray, steps: int, dt: float, sensors: list[int]
) -> FloatArray:
    """The exact integrator with NumPy: modal coordinates, one 2×2 propagator per order and tyre."""
    n = v0.shape[1]
    basis, orders = _fourier_basis(n)
    m = c["mass"]
    w2 = order_stiffness(c["s_f"], c["s_n"], orders, n) / m  # (B, N)
    sigma = order_damping(c["d_f"], c["d_n"], orders, n) / (2.0 * m)
    wd = np.sqrt(np.maximum(w2 - sigma**2, 1e-300))
    e = np.exp(-sigma * dt)
    cs, sn = e * np.cos(wd * dt), e * np.sin(wd * dt) / wd
    p00, p01, p10, p11 = cs + sigma * sn, sn, -w2 * sn, cs - sigma * sn
    q = np.zeros_like(v0)
    p = v0 @ basis
    rows = basis[sensors].T  # (N, n_sensors)
    out = np.empty((steps + 1, v0.shape[0], len(sensors)))
    for k in range(steps + 1):
        out[k] = q @ rows
        if k == steps:
            break
        q, p = p00 * q + p01 * p, p10 * q + p11 * p
    return out


def numpy_moving_load(
    c: dict[str, FloatArray],
    radius: float,
    speeds: FloatArray,
    depth: float,
    ramps: tuple[float, float],
    steps: int,
    dt: float,
    sensors: list[int],
) -> FloatArray:
    """Symplectic Euler with the prescribed moving load (docs/physics.md §6) of the kernel, with NumPy."""
    b = speeds.shape[0]
    n = int(c["n"][0, 0])
    load_ramp, speed_ramp = ramps
    theta = 2.0 * np.pi * np.arange(n) / n
    omega_final = (speeds / radius).reshape(-1, 1)
    x = np.zeros((b, n))
    v = np.zeros((b, n))

    def constrain(t: float) -> None:
        u = t / speed_ramp
        if u >= 1.0:
            ri, r1 = 0.5 + (u - 1.0), 1.0
        else:
            ri = 0.5 * u * u + (math.cos(2 * math.pi * u) - 1.0) / (4 * math.pi**2)
            r1 = u - math.sin(2 * math.pi * u) / (2 * math.pi)
        angle, omega = omega_final * speed_ramp * ri, omega_final * r1
        w = min(t / load_ramp, 1.0)
        d = depth * (w - math.sin(2 * math.pi * w) / (2 * math.pi))
        rate = depth * (1.0 - math.cos(2 * math.pi * w)) / load_ramp if w < 1.0 else 0.0
        if d <= 0.0:
            return
        psi = theta - angle
        cos, sin = np.cos(psi), np.sin(psi)
        with np.errstate(divide="ignore", invalid="ignore"):
            xr = (radius - d) / cos - radius
            vr = -rate / cos - (radius - d) * sin / (cos * cos) * omega
        inside = (cos > 0.0) & (xr < 0.0)
        x[inside] = xr[inside]
        v[inside] = vr[inside]

    return numpy_symplectic(c, x, v, steps, dt, sensors, after_step=constrain)


# ---------------------------------------------------------------- a compiled reference (C)

#: The C loops of the same equations, beside this file.
C_SOURCE = Path(__file__).resolve().parent / "c" / "ring_ref.c"
#: no fused multiply-add, as in the kernel: both loops then give the kernel's bits, checked below
C_FLAGS = ("-O3", "-march=native", "-ffp-contract=off", "-shared", "-fPIC")


def c_reference() -> tuple[ctypes.CDLL | None, str]:
    """Build the C reference once (cached in the temp dir by source and flags) and load it.

    Returns (library, how it was built) or (None, why there is none).
    """
    if not C_SOURCE.is_file():
        return None, f"no C source at {C_SOURCE}"
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if compiler is None:
        return None, "no C compiler found (cc, gcc, clang or $CC)"
    source = C_SOURCE.read_bytes()
    key = hashlib.sha256(source + " ".join((compiler, *C_FLAGS)).encode()).hexdigest()[:16]
    target = Path(tempfile.gettempdir()) / f"tyre-ring-cref-{key}" / "ring_ref.so"
    how = f"{compiler} {' '.join(C_FLAGS)}"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        partial = target.with_suffix(f".{os.getpid()}.so")
        done = subprocess.run(
            [compiler, *C_FLAGS, "-o", str(partial), str(C_SOURCE)], capture_output=True, text=True
        )
        if done.returncode != 0:
            return None, f"the C reference did not build ({how}): {done.stderr.strip()[:300]}"
        partial.replace(target)
    try:
        lib = ctypes.CDLL(str(target))
    except OSError as exc:
        return None, f"the C reference did not load: {exc}"
    pointer = ctypes.POINTER(ctypes.c_double)
    for name in ("ring_straight", "ring_interleaved"):
        fn = getattr(lib, name)
        fn.argtypes = [
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_double,
            pointer,
            pointer,
            pointer,
            pointer,
        ]
        fn.restype = None
    return lib, how


def c_run(
    lib: ctypes.CDLL, loop: str, c: dict[str, FloatArray], v0: FloatArray, steps: int, dt: float
) -> FloatArray:
    """One C loop over the batch from x = 0, v = v0; element 0's displacement (B, steps + 1)."""
    b, n = v0.shape
    coef = np.ascontiguousarray(
        np.hstack([-c["s_f"], c["d_f"], c["s_n"], c["d_n"], 1.0 / c["mass"]]), dtype=np.float64
    )
    x = np.zeros((b, n))
    v = np.ascontiguousarray(v0, dtype=np.float64).copy()
    out = np.empty((b, steps + 1))

    def ptr(a: FloatArray) -> Any:
        return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    getattr(lib, loop)(b, n, steps, dt, ptr(coef), ptr(x), ptr(v), ptr(out))
    return out
