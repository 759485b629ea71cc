"""The references of ``tyre-ring bench``: the kernel's equations once more, in NumPy and in C.

They are not part of the wheel (the package must not carry a second copy of its physics): they ship
in the sdist and live in a source checkout, and the bench finds them with ``tyre-ring bench
--references DIR`` (this folder) or, without the flag, in the checkout beside the package
(docs/performance.md). Each figure of the bench runs next to them in the same process.

- NumPy: symplectic Euler of uniform rings vectorised over the batch, one ring as ``simulate()``
  runs it, the exact integrator in modal coordinates, and the prescribed moving load
  (docs/physics.md §1, §4, §6), each in the kernel's order of operations.
- C: ``c/ring_ref.c``, built once per instruction set with the kernel's floating-point flags and
  loaded with ctypes.
- Numba (optional): the ``njit`` loops a user would write instead of the kernel, per ring and
  structure-of-arrays, when numba is installed (the ``bench`` extra).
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
C_FLAGS = ("-O3", "-ffp-contract=off", "-shared", "-fPIC")
#: the instruction set of each build, by the kernel's names of them (``tyre_ring._core.kernel_isa``)
C_ISA_FLAGS = {"baseline": (), "avx2": ("-mavx2",), "avx512f": ("-mavx512f",)}


def c_reference(isa: str = "avx512f") -> tuple[ctypes.CDLL | None, str]:
    """Build the C reference for the instruction set ``isa`` once (cached in the temp dir by source and
    flags) and load it.

    Returns (library, how it was built) or (None, why there is none).
    """
    if not C_SOURCE.is_file():
        return None, f"no C source at {C_SOURCE}"
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if compiler is None:
        return None, "no C compiler found (cc, gcc, clang or $CC)"
    flags = (*C_FLAGS, *C_ISA_FLAGS[isa])
    source = C_SOURCE.read_bytes()
    key = hashlib.sha256(source + " ".join((compiler, *flags)).encode()).hexdigest()[:16]
    target = Path(tempfile.gettempdir()) / f"tyre-ring-cref-{key}" / "ring_ref.so"
    how = f"{compiler} {' '.join(flags)}"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        partial = target.with_suffix(f".{os.getpid()}.so")
        done = subprocess.run(
            [compiler, *flags, "-o", str(partial), str(C_SOURCE)], capture_output=True, text=True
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


# ---------------------------------------------------------------- a Numba peer (what a user would write)


def numba_peer() -> tuple[dict[str, Callable[..., None]] | None, str]:
    """The Numba ``njit`` loops of the same batch, compiled once per process for the CPU Numba targets
    (``NUMBA_CPU_NAME``, else this one): ``per_ring`` steps one tyre after another (state (B, N),
    the ring's ends wrapped by index), ``soa`` the batch structure-of-arrays (state (N, B), the
    inner loop over tyres). Both record element 0's displacement at every step into ``out`` (B,
    steps + 1); coef is (B, 5) for ``per_ring`` and (5, B) for ``soa``: −s_f, d_f, s_n, d_n, 1/m.

    Returns (loops, how) or (None, why there are none): numba is optional (``pip install
    'tyre-ring[bench]'``).
    """
    if _NUMBA:
        return _NUMBA, _NUMBA_HOW[0]
    try:
        import numba
    except ImportError as exc:
        return None, f"numba is not importable ({exc}); `pip install 'tyre-ring[bench]'` adds it"
    njit = numba.njit(fastmath=False, nogil=True)

    @njit  # type: ignore[misc]
    def per_ring(coef, x, v, steps, dt, out):  # type: ignore[no-untyped-def]
        n_tyres, n = x.shape
        a = np.empty(n)
        for b in range(n_tyres):
            neg_s_f, d_f, s_n, d_n, inv_m = coef[b, 0], coef[b, 1], coef[b, 2], coef[b, 3], coef[b, 4]
            for k in range(steps + 1):
                out[b, k] = x[b, 0]
                if k == steps:
                    break
                for i in range(n):
                    m = i - 1 if i > 0 else n - 1
                    p = i + 1 if i < n - 1 else 0
                    f = (
                        neg_s_f * x[b, i]
                        - d_f * v[b, i]
                        - s_n * (2.0 * x[b, i] - (x[b, m] + x[b, p]))
                        - d_n * (2.0 * v[b, i] - (v[b, m] + v[b, p]))
                    )
                    a[i] = f * inv_m
                for i in range(n):
                    v[b, i] += dt * a[i]
                    x[b, i] += dt * v[b, i]

    @njit  # type: ignore[misc]
    def soa(coef, x, v, steps, dt, out):  # type: ignore[no-untyped-def]
        n, n_tyres = x.shape
        a = np.empty((n, n_tyres))
        for k in range(steps + 1):
            for b in range(n_tyres):
                out[b, k] = x[0, b]
            if k == steps:
                break
            for i in range(n):
                m = i - 1 if i > 0 else n - 1
                p = i + 1 if i < n - 1 else 0
                for b in range(n_tyres):
                    f = (
                        coef[0, b] * x[i, b]
                        - coef[1, b] * v[i, b]
                        - coef[2, b] * (2.0 * x[i, b] - (x[m, b] + x[p, b]))
                        - coef[3, b] * (2.0 * v[i, b] - (v[m, b] + v[p, b]))
                    )
                    a[i, b] = f * coef[4, b]
            for i in range(n):
                for b in range(n_tyres):
                    v[i, b] += dt * a[i, b]
                    x[i, b] += dt * v[i, b]

    loops = {"per_ring": per_ring, "soa": soa}
    cpu = os.environ.get("NUMBA_CPU_NAME") or "host"
    _NUMBA_HOW[0] = f"numba {numba.__version__} njit (fastmath off), CPU {cpu}"
    for name in loops:  # compile now, not in the first timing
        numba_run(loops, name, {k: np.ones((1, 1)) for k in _COEF}, np.zeros((1, 3)), 1, 1e-5)
    _NUMBA.update(loops)
    return _NUMBA, _NUMBA_HOW[0]


_NUMBA: dict[str, Callable[..., None]] = {}
_NUMBA_HOW = [""]
_COEF = ("s_f", "d_f", "s_n", "d_n", "mass")


def numba_run(
    loops: dict[str, Callable[..., None]],
    loop: str,
    c: dict[str, FloatArray],
    v0: FloatArray,
    steps: int,
    dt: float,
) -> FloatArray:
    """One Numba loop over the batch from x = 0, v = v0; element 0's displacement (B, steps + 1)."""
    b, n = v0.shape
    coef = np.hstack([-c["s_f"], c["d_f"], c["s_n"], c["d_n"], 1.0 / c["mass"]])
    out = np.empty((b, steps + 1))
    if loop == "per_ring":
        loops[loop](
            np.ascontiguousarray(coef), np.zeros((b, n)), np.array(v0, dtype=np.float64), steps, dt, out
        )
    else:
        x = np.zeros((n, b))
        v = np.ascontiguousarray(np.array(v0, dtype=np.float64).T)
        loops[loop](np.ascontiguousarray(coef.T), x, v, steps, dt, out)
    return out
