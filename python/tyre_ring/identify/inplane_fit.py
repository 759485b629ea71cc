"""Fit the in-plane flexible ring at rest to measured radial FRFs (docs/rotating.md, "The equations,
order by order").

The model is :func:`tyre_ring.inplane.point_frf`: per Fourier order n the 2×2 dynamic stiffness
K_n − ω²μ + iωC_n, the radial response at the sensors' angles from the hit summed over orders
0..``max_order``, continuous in angle. Divided by μ the matrices depend only on the parameters per unit
mass, k_r/μ, k_t/μ, T₀/μ, EA/μ, EI/μ, c_r/μ, c_t/μ, c_b/μ, and the FRF is those matrices' response times
the scale 1/μ: these nine are the fitted vector. The start comes from the FRF's peaks (the in-plane
ring's lowest radial peak is order 1, the rim translation; then 2, 3, ...), the inextensional ring's
frequencies (linear in the stiffnesses per mass) fitted to them by non-negative least squares, and
1/μ by linear least squares; scipy's trust-region reflective least squares (its small dense form,
:mod:`tyre_ring.identify.trust_region`) then fits the complex FRFs with an analytic Jacobian (the
order matrices are linear in the parameters, so their derivatives are the matrices of unit rings). The
loop over bins and orders (the inverse dynamic stiffness's ww entry and its derivatives) runs in the
kernel, ``rust/core/src/inplane_frf.rs``; the sums over orders are matrix products here.
"""

from __future__ import annotations

import functools
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
import numpy.typing as npt
from scipy.optimize import nnls

from .. import _core
from .._checks import integer, real_number
from .._typing import ComplexArray, FloatArray
from ..dispersion import FrfQuantity
from ..errors import InvalidParameterError
from ..inplane import order_matrices, point_weights, radial_branch_hz
from ..rotating import RotatingTyre
from ..signal import mode_peaks
from . import trust_region

__all__ = ["PARAMETER_NAMES", "InPlaneFit", "fit_inplane"]

#: The fitted vector: the ring's parameters per unit mass, then the scale 1/μ.
PARAMETER_NAMES: tuple[str, ...] = (
    "radial_stiffness/mu",
    "tangential_stiffness/mu",
    "pretension/mu",
    "membrane_stiffness/mu",
    "bending_stiffness/mu",
    "radial_damping/mu",
    "tangential_damping/mu",
    "belt_damping/mu",
    "1/mu",
)
#: The RotatingTyre field each per-mass parameter scales (the first eight of PARAMETER_NAMES).
_FIELDS = (
    "radial_stiffness",
    "tangential_stiffness",
    "pretension",
    "membrane_stiffness",
    "bending_stiffness",
    "radial_damping",
    "tangential_damping",
    "belt_damping",
)
_N_STIFF = 5  # the first five are stiffnesses (K_n), the next three dampings (C_n)
#: Fitted in log space (positive); bending and belt damping are fitted linearly with a bound at 0 (a
#: membrane without bending, no belt damping, are models too).
_LOG = np.array([True, True, True, True, False, True, True, False, True])
_POWER: dict[str, int] = {"receptance": 0, "mobility": 1, "accelerance": 2}
#: EA per unit mass started where no membrane peak is in the band (5e6 N on 1.91 kg/m).
EA_START_PER_MASS = 5e6 / 1.91
#: Log-space parameters are bounded within this factor of their start.
BOUND_FACTOR = 1e4
#: EA is kept free when the standard error of its log is below this (else held at its start): at
#: 0.2 it was kept 55-60 % off on rings whose band it barely touches.
EA_DETERMINED = 0.1
#: EA values tried before EA is freed, N (issue 22's range and beyond, log-spaced).
EA_GRID = np.geomspace(5e5, 5e7, 21)
#: A band reaching past this times the radial band's top is fitted in two steps (radial band first).
GROW = 1.5
#: The starts' fits stop at this ftol, xtol and gtol (:data:`CONVERGED_TOLERANCE` for the fits that give
#: the answer): they only rank the starts, and the best converges (reweighted) from where it stopped.
#: On the benchmark's eight files (benches/identify_speed.py) it halves the Jacobians (851 → 409 a file
#: on average) with the in-plane values within 0.01 of their standard errors and every outcome the same;
#: at 1e-2 two files' outcomes moved (docs/performance.md, "The in-plane fit (third pass)").
START_TOLERANCE = 1e-3
#: The fits that give the answer stop at this ftol and xtol (scipy's default).
CONVERGED_TOLERANCE = 1e-8
#: Orders of the radial branch reported.
REPORTED_ORDERS = tuple(range(10))


@dataclass(frozen=True, eq=False)
class InPlaneFit:
    """The in-plane ring fitted to radial FRFs.

    Attributes:
        ring: the fitted :class:`~tyre_ring.RotatingTyre`, with the ``centrifugal_tension_share``
            asked for (default 0: the foundation carries the centrifugal load, the picture whose
            critical speed is the radial branch's stationary one; at rest the share does not enter the
            FRF, so the data cannot tell it).
        parameters: (9,) the fitted vector, in the order of ``names``.
        names: :data:`PARAMETER_NAMES`.
        standard_errors: (9,) their standard errors, from the Jacobian at the optimum scaled by the
            residual (χ²/(n_data − n_free)): for the log-space ones p·σ(log p); 0 for a parameter
            held (``fixed``), NaN where the Jacobian is singular.
        chi2: the weighted sum of squared residuals (real and imaginary parts).
        n_data: the number of real residuals (2 × bins × channels).
        rms_relative_residual: ‖H − H_model‖/‖H‖ over the fitted band (weighted).
        radial_branch_hz: (10,) the fitted ring's radial-branch frequencies of orders 0..9, Hz.
        on_bound: names of the parameters at a bound (bending or belt damping at 0, or a log-space
            parameter at its limit).
        fixed: names of the parameters held at their start (EA, when the band does not determine it).
        band_hz: (low, high) of the fitted band, Hz.
        start: (9,) the start the fit converged from.
        first_order: the order its assignment gave the lowest peak (0 for a given ``start``).
        seconds: wall time of the fit.
        success: the optimiser's status was a convergence.

    Example:
        >>> import numpy as np
        >>> truth = RotatingTyre(bending_stiffness=2.0, max_order=40, centrifugal_tension_share=0.0)
        >>> f = np.arange(20.0, 700.0, 1.0)
        >>> from tyre_ring.inplane import point_frf
        >>> h = point_frf(truth, f, np.radians([0.0, 45.0, 90.0, 180.0]))
        >>> fit = fit_inplane(f, h, np.radians([0.0, 45.0, 90.0, 180.0]), truth.diameter, max_order=40)
        >>> bool(np.allclose(fit.radial_branch_hz[1:], radial_branch_hz(truth, range(1, 10)), rtol=1e-3))
        True
    """

    ring: RotatingTyre
    parameters: FloatArray
    names: tuple[str, ...]
    standard_errors: FloatArray
    chi2: float
    n_data: int
    rms_relative_residual: float
    radial_branch_hz: FloatArray
    on_bound: tuple[str, ...]
    fixed: tuple[str, ...]
    band_hz: tuple[float, float]
    start: FloatArray
    first_order: int
    seconds: float
    success: bool

    @property
    def at_bound(self) -> bool:
        """Any free parameter sits on a bound (``on_bound`` is not empty)."""
        return bool(self.on_bound)


# --------------------------------------------------------------------------------------------------
# the model and its Jacobian
# --------------------------------------------------------------------------------------------------
def _unit_matrices(diameter: float, orders: npt.NDArray[np.int64]) -> FloatArray:
    """∂K_n/∂p for the five stiffnesses and ∂C_n/∂p for the three dampings, as (3, 8, n_orders)
    real arrays of the (ww, vv, Im wv) entries: the order matrices of rings with one parameter 1."""
    out = np.zeros((3, len(_FIELDS), orders.size))
    zero = {name: 0.0 for name in _FIELDS}
    for j, name in enumerate(_FIELDS):
        stiff = name if j < _N_STIFF else "radial_stiffness"  # the kernel ring needs a stiffness
        ring = RotatingTyre(
            **{**zero, stiff: 1.0, name: 1.0},  # type: ignore[arg-type]
            diameter=diameter,
            mass_per_length=1.0,
            centrifugal_tension_share=0.0,
            max_order=max(int(orders.max()), 1),
        )
        k, c = order_matrices(ring, orders)
        if j < _N_STIFF:
            out[:, j] = k[:, 0, 0].real, k[:, 1, 1].real, k[:, 0, 1].imag
        else:
            out[:2, j] = c[:, 0, 0], c[:, 1, 1]
    return out


def _by_row_blocks(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a @ b`` for a real (m, k) and (k, n), computed in blocks of rows of
    :data:`.trust_region.ONE_THREAD_MULTIPLICATIONS` multiplications at most (one BLAS thread each)."""
    rows = max(1, trust_region.ONE_THREAD_MULTIPLICATIONS // (b.shape[0] * b.shape[1]))
    out = np.empty((a.shape[0], b.shape[1]))
    for lo in range(0, a.shape[0], rows):
        out[lo : lo + rows] = a[lo : lo + rows] @ b
    return out


#: An order matrix's entries per unit mass, (n_orders,) each: K_ww, K_vv, Im K_wv, C_ww, C_vv.
_Entries: TypeAlias = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


class _Model:
    """The radial FRF of the per-mass ring times 1/μ at fixed bins and angles, and its derivatives."""

    def __init__(self, f_hz: FloatArray, angles: FloatArray, diameter: float, max_order: int, power: int):
        self.orders = np.arange(max_order + 1)
        self.unit = _unit_matrices(diameter, self.orders)
        self.f = f_hz
        self.w = 2.0 * np.pi * f_hz
        radius = 0.5 * diameter
        self.shape = point_weights(self.orders, angles, radius)  # (n_orders, n_ch)
        self.gain = (1j * self.w) ** power  # (n_f,)
        # the Jacobian's sum over orders as a real matrix product for each entry k = ww, vv, Im wv:
        # row n, column (j, c) holds unit[k, j, n] · shape[n, c] for the parameters j that enter it
        # (half of the 3 × 8: the dampings enter ww or vv, bending and EA all three)
        n_orders, n_ch = self.shape.shape
        enters = [np.flatnonzero(row) for row in np.abs(self.unit).max(axis=2) > 0]
        self.unit_shape = [
            np.ascontiguousarray(
                (self.unit[k, js][:, :, None] * self.shape)
                .transpose(1, 0, 2)
                .reshape(n_orders, js.size * n_ch)
            )
            for k, js in enumerate(enters)
        ]
        # where each parameter's sum is: (k, its column block in k's product)
        self._terms = [
            [(k, int(np.flatnonzero(js == j)[0])) for k, js in enumerate(enters) if j in js]
            for j in range(len(_FIELDS))
        ]
        self._last: tuple[bytes, tuple[ComplexArray, ComplexArray, _Entries]] | None = None
        # the kernel's buffers (rust/core/src/inplane_frf.rs), reused by every call: ww's real and
        # imaginary parts (n_f, n_orders), and ∂ww/∂(a, d, x)'s, real parts above imaginary ones
        # (2 n_f, 3 n_orders)
        n_f = self.w.size
        self._ww = (np.empty((n_f, n_orders)), np.empty((n_f, n_orders)))
        self._partials = np.empty((2 * n_f, 3 * n_orders))

    def _value(self, p: FloatArray) -> tuple[ComplexArray, ComplexArray, _Entries]:
        """H, the gain g (1/μ times (iω)^power) and the order entries (K_ww, K_vv, Im K_wv, C_ww,
        C_vv per unit mass) at p; the last p's are kept (the optimiser asks for the Jacobian at the
        point whose residual it has just taken)."""
        key = p.tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        stiff = p[:_N_STIFF] @ self.unit[:, :_N_STIFF]  # (3, n_orders)
        damp = p[_N_STIFF:8] @ self.unit[:, _N_STIFF:]
        entries = (stiff[0], stiff[1], stiff[2], damp[0], damp[1])
        # (n_f, n_orders): [(K − ω² + iωC)⁻¹]_ww per unit mass, real and imaginary parts apart
        # (rust/core/src/inplane_frf.rs)
        ww_re, ww_im = self._ww
        _core.inplane_compliance(self.w, *entries, ww_re, ww_im)
        g = p[8] * self.gain[:, None]
        # real and imaginary parts apart: a complex-by-real product would upcast to a zgemm (threaded)
        h = g * (ww_re @ self.shape + 1j * (ww_im @ self.shape))
        self._last = (key, (h, g, entries))
        return self._last[1]

    def evaluate(self, p: FloatArray, jacobian: bool) -> tuple[ComplexArray, ComplexArray | None]:
        """H (n_f, n_ch) and ∂H/∂p (n_f, n_ch, 9) at the physical vector p."""
        h, g, entries = self._value(p)
        if not jacobian:
            return h, None
        w = self.w[:, None]
        # ∂ww/∂(a, d, x), side by side, then summed over the orders with the unit rings' entries
        n_f, n_ch = h.shape
        n_orders = self.orders.size
        partials = self._partials
        _core.inplane_compliance(self.w, *entries, *self._ww, partials[:n_f], partials[n_f:])
        products = [
            _by_row_blocks(partials[:, k * n_orders : (k + 1) * n_orders], u).reshape(2 * n_f, -1, n_ch)
            for k, u in enumerate(self.unit_shape)
        ]
        sums = np.empty((2 * n_f, len(_FIELDS), n_ch))
        for j, ((k, i), *more) in enumerate(self._terms):
            sums[:, j] = products[k][:, i]
            for k, i in more:
                sums[:, j] += products[k][:, i]
        dh = sums[:n_f] + 1j * sums[n_f:]
        dh[:, _N_STIFF:] *= 1j * w[:, :, None]  # the dampings enter as iωC
        jac = np.empty((*h.shape, 9), dtype=np.complex128)
        jac[:, :, :8] = g[:, :, None] * dh.transpose(0, 2, 1)
        jac[:, :, 8] = h / p[8]
        return h, jac


# --------------------------------------------------------------------------------------------------
# the start
# --------------------------------------------------------------------------------------------------
def _peaks(f: FloatArray, frf: ComplexArray, weights: FloatArray, fmin: float | None) -> FloatArray:
    """The frequencies of the modes the FRFs show (:func:`tyre_ring.signal.mode_peaks`), lowest first."""
    return np.asarray(
        mode_peaks(f, frf * weights, fmin_hz=fmin, min_channels=1).frequency_hz, dtype=np.float64
    )


def _design(n: FloatArray, radius: float) -> FloatArray:
    return np.stack(
        [n**2, np.ones_like(n), n**2 * (n**2 - 1) / radius**2, n**2 * (n**2 - 1) ** 2 / radius**4], 1
    )


def _inextensional_frequencies(x: FloatArray, radius: float, top: int = 64) -> FloatArray:
    """The inextensional ring's radial-branch frequencies of orders 0..``top``, Hz (see below)."""
    m = np.arange(top + 1, dtype=np.float64)
    return np.asarray(
        np.sqrt(np.maximum(_design(m, radius) @ x / (m**2 + 1), 0.0)) / (2 * np.pi), dtype=np.float64
    )


def _inextensional(
    peaks_hz: FloatArray, orders: npt.NDArray[np.int64], radius: float
) -> tuple[FloatArray, FloatArray]:
    """k_r, k_t, T₀, EI per mass from the inextensional ring's ω_n²(n² + 1) = k_r n² + k_t +
    T₀ n²(n² − 1)/R² + EI n²(n² − 1)²/R⁴ (the lower branch as EA → ∞) at the assigned orders, by
    non-negative least squares relative to each ω_n²; and that ring's frequencies of orders 0..64, Hz."""
    n = orders.astype(np.float64)
    a = _design(n, radius)
    b = (2 * np.pi * peaks_hz) ** 2 * (n**2 + 1)
    scale = np.abs(a).max(axis=0)
    x, _ = nnls(a / scale / b[:, None], np.ones_like(b))
    x = x / scale
    return x, _inextensional_frequencies(x, radius)


def _match(
    peaks_hz: FloatArray, seeds: int, orders: npt.NDArray[np.int64], radius: float, tolerance: float
) -> tuple[FloatArray, int, float]:
    """From the lowest ``seeds`` peaks on ``orders``, each further peak in turn on the next order or
    the one after (a missing peak) whose predicted frequency lies within ``tolerance`` of it,
    refitted after each (one order ahead, the prediction is close); a peak that fits neither is left
    out. Returns the stiffnesses per mass, how many peaks are explained and their rms relative
    misfit."""
    idx, on = list(range(seeds)), [int(n) for n in orders]
    x, pred = _inextensional(peaks_hz[idx], np.asarray(on), radius)
    for i in range(seeds, peaks_hz.size):
        nxt = np.array([on[-1] + 1, on[-1] + 2])
        nxt = nxt[nxt < pred.size]
        if nxt.size == 0:
            break
        err = np.abs(pred[nxt] / peaks_hz[i] - 1.0)
        j = int(np.argmin(err))
        if err[j] < tolerance:
            idx.append(i)
            on.append(int(nxt[j]))
            x, pred = _inextensional(peaks_hz[idx], np.asarray(on), radius)
    used = peaks_hz[idx]
    misfit = float(np.sqrt(np.mean((pred[np.asarray(on)] / used - 1.0) ** 2)))
    return x, len(idx), misfit


def _assignments(
    peaks_hz: FloatArray, first_orders: Sequence[int], radius: float
) -> list[tuple[FloatArray, int]]:
    """:func:`_assignment_search` of these peaks, kept for the next calls (the records' attempts,
    ``identify.inplane_records``, start from the same peaks in other bands); each x read-only."""
    peaks = np.ascontiguousarray(peaks_hz, dtype=np.float64).tobytes()
    return list(_assignment_search(peaks, tuple(int(n) for n in first_orders), float(radius)))


@functools.lru_cache(maxsize=8)
def _assignment_search(
    peaks: bytes, first_orders: tuple[int, ...], radius: float, tolerance: float = 0.05
) -> tuple[tuple[FloatArray, int], ...]:
    """Inextensional starts from order assignments of the peaks (their float64 bytes): the lowest peak
    on each of ``first_orders``, the next three one or two orders up (a peak may be missing: a sensor
    pattern's node, a merged pair), the rest matched (:func:`_match`); those distinct in their orders
    1..9, as (stiffnesses per mass, first order), the ones explaining the most peaks (then with the
    least misfit) first. The frequencies alone do not tell them apart (the inextensional ring bends to
    fit shifted orders); the sensor pattern in the FRFs does."""
    peaks_hz = np.frombuffer(peaks, dtype=np.float64)
    k = min(4, peaks_hz.size)
    scored = []
    for first in first_orders:
        for steps in itertools.product((1, 2), repeat=k - 1):
            orders = first + np.concatenate([[0], np.cumsum(steps)]).astype(np.int64)
            x, n, misfit = _match(peaks_hz, k, orders, radius, tolerance)
            scored.append((-n, misfit, int(first), x))
    scored.sort(key=lambda item: (item[0], item[1]))
    out: list[tuple[FloatArray, int]] = []
    seen: list[FloatArray] = []
    for _, _, first, x in scored:
        f19 = _inextensional_frequencies(x, radius)[1:10]
        if not any(np.max(np.abs(f19 / g - 1.0)) < 0.01 for g in seen):
            seen.append(f19)
            x.setflags(write=False)
            out.append((x, first))
    return tuple(out)


def _with_gain(
    model: _Model, p: FloatArray, data: ComplexArray, weights: FloatArray
) -> tuple[FloatArray, ComplexArray]:
    """p with 1/μ by linear least squares for the other parameters, and its FRF: the FRF is linear in
    1/μ, so one evaluation at 1/μ = 1 gives both."""
    q = p.copy()
    q[8] = 1.0
    h, _ = model.evaluate(q, False)
    num = float(np.sum((np.conj(h) * data).real * weights**2))
    den = float(np.sum(np.abs(h) ** 2 * weights**2))
    q[8] = max(num / den, 1e-12) if den > 0 else 1.0
    return q, q[8] * h


# --------------------------------------------------------------------------------------------------
# the fit
# --------------------------------------------------------------------------------------------------
def _check(
    frequency_hz: npt.ArrayLike, frf: npt.ArrayLike, angles_rad: npt.ArrayLike, weights: npt.ArrayLike | None
) -> tuple[FloatArray, ComplexArray, FloatArray, FloatArray]:
    f = np.asarray(frequency_hz, dtype=np.float64)
    h = np.asarray(frf)
    if h.ndim == 1:
        h = h[:, None]
    h = h.astype(np.complex128)
    theta = np.asarray(angles_rad, dtype=np.float64).ravel()
    if f.ndim != 1 or f.size < 8:
        raise InvalidParameterError(f"frequency_hz must be 1-d with at least 8 bins, got shape {f.shape}")
    if h.ndim != 2 or h.shape[0] != f.size:
        raise InvalidParameterError(f"frf must be (n_freq, n_channels) = ({f.size}, n), got {h.shape}")
    if theta.size != h.shape[1]:
        raise InvalidParameterError(f"angles_rad has {theta.size} angles for {h.shape[1]} FRF channels")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(h)) and np.all(np.isfinite(theta))):
        raise InvalidParameterError("frequency_hz, frf and angles_rad must be finite")
    if np.any(np.diff(f) <= 0) or f[0] < 0:
        raise InvalidParameterError("frequency_hz must be non-negative and increasing")
    if weights is None:
        w = np.ones(h.shape)
    else:
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim == 1 and w.size == h.shape[1]:
            w = np.broadcast_to(w, h.shape).copy()
        if w.shape != h.shape:
            raise InvalidParameterError(f"weights must be {h.shape} or ({h.shape[1]},), got {w.shape}")
        if not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
            raise InvalidParameterError("weights must be finite, non-negative and not all zero")
    return f, h, theta, w


def _to_u(p: FloatArray) -> FloatArray:
    return np.where(_LOG, np.log(np.maximum(p, 1e-300)), p)


def _to_p(u: FloatArray) -> FloatArray:
    return np.where(_LOG, np.exp(np.where(_LOG, u, 0.0)), u)


def _bounds(start: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The optimiser's bounds in u: log-space parameters within :data:`BOUND_FACTOR` of the start,
    bending and belt damping ≥ 0."""
    u0 = _to_u(start)
    span = math.log(BOUND_FACTOR)
    return np.where(_LOG, u0 - span, 0.0), np.where(_LOG, u0 + span, np.inf)


def _solve(
    model: _Model,
    data: ComplexArray,
    weights: FloatArray,
    start: FloatArray,
    free: npt.NDArray[np.bool_],
    max_nfev: int,
    bounds: tuple[FloatArray, FloatArray],
    tolerance: float | None = None,
) -> tuple[FloatArray, float, bool]:
    """Least squares over the ``free`` parameters from ``start`` (:func:`.trust_region.least_squares`):
    the optimum p, its χ², success. ``tolerance``: the ftol, xtol and gtol of a start's fit; None,
    converged: ftol = xtol = :data:`CONVERGED_TOLERANCE` and no gradient test (gtol is absolute, in the
    data's units squared: on a receptance's scale, 1e-6 m/N, it stopped fits at their start)."""
    sel = weights > 0
    wv = weights[sel]
    u_all = _to_u(start)

    def full(uf: FloatArray) -> FloatArray:
        u = u_all.copy()
        u[free] = uf
        return _to_p(u)

    def fun(uf: FloatArray) -> FloatArray:
        h, _ = model.evaluate(full(uf), False)
        r = (h - data)[sel] * wv
        return np.concatenate([r.real, r.imag])

    def jac(uf: FloatArray) -> FloatArray:
        p = full(uf)
        _, j = model.evaluate(p, True)
        assert j is not None
        jj = (j[sel] * wv[:, None] * np.where(_LOG, p, 1.0))[:, free]  # ∂/∂log p = p ∂/∂p
        return np.concatenate([jj.real, jj.imag])

    lower, upper = bounds[0][free], bounds[1][free]
    u0 = np.clip(u_all[free], lower, upper)
    res = trust_region.least_squares(
        fun,
        jac,
        u0,
        (lower, upper),
        ftol=CONVERGED_TOLERANCE if tolerance is None else tolerance,
        xtol=CONVERGED_TOLERANCE if tolerance is None else tolerance,
        gtol=0.0 if tolerance is None else tolerance,
        max_nfev=max_nfev,
    )
    return full(res.x), float(2.0 * res.cost), bool(res.success)


def _on_bound(
    p: FloatArray, free: npt.NDArray[np.bool_], bounds: tuple[FloatArray, FloatArray]
) -> tuple[str, ...]:
    u = _to_u(p)
    tol = np.where(_LOG, 1e-6, 0.0)
    hit = free & ((u <= bounds[0] + tol) | (u >= bounds[1] - tol))
    return tuple(name for name, h in zip(PARAMETER_NAMES, hit, strict=True) if h)


def _ring_of(p: FloatArray, diameter: float, max_order: int) -> RotatingTyre:
    """The ring of a vector (per mass, 1/μ last)."""
    mu = 1.0 / p[8]
    values = {name_: float(p[j] * mu) for j, name_ in enumerate(_FIELDS)}
    if values["radial_stiffness"] + values["tangential_stiffness"] + values["pretension"] <= 0:
        values["radial_stiffness"] = 1e-9
    return RotatingTyre(
        **values,  # type: ignore[arg-type]
        diameter=diameter,
        mass_per_length=mu,
        centrifugal_tension_share=0.0,
        max_order=max_order,
    )


def _start_ring(p: FloatArray, diameter: float, max_order: int, orders: Sequence[int]) -> FloatArray:
    """A start's radial-branch frequencies of ``orders``, Hz (the mass does not change them)."""
    return radial_branch_hz(_ring_of(np.where(np.arange(9) == 8, 1.0, p), diameter, max_order), orders)


def fit_inplane(
    frequency_hz: npt.ArrayLike,
    frf: npt.ArrayLike,
    angles_rad: npt.ArrayLike,
    diameter: float,
    quantity: FrfQuantity = "accelerance",
    weights: npt.ArrayLike | None = None,
    start: Sequence[float] | npt.ArrayLike | None = None,
    max_order: int = 70,
    *,
    fmin_hz: float | None = None,
    fmax_hz: float | None = None,
    top_order: int = 12,
    fmax_margin: float = 1.1,
    fmin_ratio: float = 0.6,
    n_start_peaks: int = 12,
    n_starts: int = 5,
    first_orders: Sequence[int] = (1, 2, 3, 4),
    reweight: bool = True,
    max_nfev: int = 60,
    centrifugal_tension_share: float | None = 0.0,
) -> InPlaneFit:
    """Fit the in-plane flexible ring at rest to radial FRFs of one hit point.

    Args:
        frequency_hz: (n_f,) increasing bins, Hz.
        frf: (n_f, n_ch) complex FRFs, radial response per radial force (e.g. (m/s²)/N).
        angles_rad: (n_ch,) each sensor's angle minus the hit's, rad (any angle: the model is
            continuous in it).
        diameter: the ring's diameter D, m (not fitted: the FRF depends on R and the stiffnesses only
            through their ratios).
        quantity: ``"accelerance"``, ``"mobility"`` or ``"receptance"``.
        weights: (n_f, n_ch) or (n_ch,) non-negative weights of the residual (e.g. 1/σ of each bin);
            None: 1, with ``reweight``.
        start: (9,) a start vector in the order of :data:`PARAMETER_NAMES` (None: from the peaks).
        max_order: the model's highest Fourier order.

    Returns:
        :class:`InPlaneFit`.

    Raises:
        InvalidParameterError: inputs of the wrong shape, not finite, or no peak to start from.

    Notes:
        The steps: (1) the peaks (:func:`tyre_ring.signal.mode_peaks`, a peak in any one channel);
        (2) order assignments: the lowest peak on each of ``first_orders``, the next three one or two
        orders up, the rest of the ``n_start_peaks`` lowest peaks matched one by one; each gives
        k_r, k_t, T₀, EI per mass from the inextensional ring (EA → ∞, linear in them) by
        non-negative least squares, EA at :data:`EA_START_PER_MASS`, ζ = 2 % at the third peak, 1/μ
        by linear least squares; (3) the ``n_starts`` assignments whose FRFs' log magnitude per
        channel (the sensor pattern) fits best are fitted with EA held to :data:`START_TOLERANCE`
        (enough to rank them), the lowest χ² kept and converged, (``reweight``) with each channel
        weighted by 1/(its rms residual) (each sensor's noise scales with its own signal); (4) EA
        is freed, started from the best of its start, the values that put the breathing mode on one
        of the band's peaks and :data:`EA_GRID`, and kept
        free when that lowers χ², does not reach a bound and determines EA (σ(log EA) <
        :data:`EA_DETERMINED`); else EA stays in ``fixed``.

        The knobs:

        - ``fmin_hz``, ``fmax_hz``: the fitted band. None: from ``fmin_ratio`` (0.6) × the lower of
          the lowest peak and the starts' order 1 (not under half the lowest peak) to ``fmax_margin``
          (1.1) × the ``top_order``-th (12th) peak: past orders 1..9, and orders 10..12 hold the
          bending; with ``start``, from its order 1 and order ``top_order``. A ``fmax_hz`` past
          :data:`GROW` × that top is fitted in two steps: the radial band from the starts, then the
          whole band from its optimum (the wide band's many peaks would trap the starts). A band
          holding the breathing mode (order 0) determines EA; the whole band of an export (the
          membrane branch to 3 kHz) is a fit of 4-15 s rather than ~1 s, so it is not the default.
        - ``n_start_peaks`` (12), ``first_orders`` (1..4: the in-plane ring's lowest radial peak is
          order 1, the rim translation; a sensor pattern may hide the lowest ones), ``n_starts`` (5):
          the assignment search above.
        - ``reweight``: as above (only without ``weights``).
        - ``max_nfev``: the optimiser's evaluation budget per fit (60).
        - ``centrifugal_tension_share``: the fitted ring's share α (not fitted: see ``ring``); None is
          :class:`~tyre_ring.RotatingTyre`'s default (its ``belt_mass_fraction`` 0.2 × the static share).

    Example:
        >>> import numpy as np
        >>> from tyre_ring.inplane import point_frf
        >>> truth = RotatingTyre(max_order=40, centrifugal_tension_share=0.0)
        >>> f = np.arange(20.0, 600.0, 1.0)
        >>> angles = np.radians([0.0, 45.0, 90.0, 180.0])
        >>> fit = fit_inplane(f, point_frf(truth, f, angles), angles, 0.6, max_order=40)
        >>> round(fit.ring.radial_stiffness / truth.radial_stiffness, 3), fit.rms_relative_residual < 1e-4
        (1.0, True)
    """
    t_start = time.perf_counter()
    f, data, theta, w_user = _check(frequency_hz, frf, angles_rad, weights)
    if quantity not in _POWER:
        raise InvalidParameterError(f"quantity must be one of {sorted(_POWER)}, got {quantity!r}")
    d = float(diameter)
    if not (math.isfinite(d) and d > 0):
        raise InvalidParameterError(f"diameter = {diameter!r} must be positive and finite")
    max_order = integer(max_order, "max_order", minimum=2, maximum=4096)
    share = centrifugal_tension_share
    if share is not None and not 0 <= real_number(share, "centrifugal_tension_share") <= 1:
        raise InvalidParameterError(f"centrifugal_tension_share = {share!r} must be None or in [0, 1]")
    radius = 0.5 * d
    power = _POWER[quantity]

    starts: list[tuple[FloatArray, int]] = []
    lowest_peak = top_peak = math.nan
    if start is not None:
        s = np.asarray(start, dtype=np.float64).ravel()
        if s.shape != (9,) or not np.all(np.isfinite(s)) or np.any(s < 0) or np.any(s[_LOG] <= 0):
            raise InvalidParameterError(
                f"start must be 9 finite values ({', '.join(PARAMETER_NAMES)}), positive but for "
                f"bending and belt damping (≥ 0); got {start!r}"
            )
        starts.append((s, 0))
    else:
        peaks = _peaks(f, data, w_user, fmin_hz)
        peaks = peaks[peaks <= fmax_hz] if fmax_hz is not None else peaks
        if peaks.size < 3:
            raise InvalidParameterError(
                f"the FRF shows {peaks.size} mode peak(s) in the band: at least 3 radial-branch peaks are "
                "needed to start the in-plane fit (give start= or widen the band)"
            )
        lowest_peak = float(peaks[0])
        top_peak = float(peaks[min(top_order, peaks.size) - 1])
        for x, first in _assignments(peaks[:n_start_peaks], first_orders, radius):
            w3 = 2 * np.pi * float(peaks[min(2, peaks.size - 1)])
            c0 = 2.0 * 0.02 * w3  # ζ = 2 % near the third peak
            p0 = np.array([x[0], x[1], x[2], EA_START_PER_MASS, x[3], c0, c0, 0.0, 1.0])
            p0[:3] = np.maximum(p0[:3], 1e-3 * (2 * np.pi * lowest_peak) ** 2)
            starts.append((p0, int(first)))

    # the radial band: from below order 1 to past order ``top_order``
    if start is not None:
        f1, f_top = _start_ring(starts[0][0], d, max_order, [1, min(top_order, max_order)])
    else:
        # below the lowest peak and below order 1 of the starts (a start may put order 1 under it),
        # above the ``top_order``-th lowest peak (past order ``top_order`` unless a peak is missing)
        lowest = min(float(_start_ring(p0, d, max_order, [1])[0]) for p0, _ in starts)
        f1, f_top = max(0.5 * lowest_peak, min(lowest_peak, lowest)), top_peak
    low = float(fmin_hz) if fmin_hz is not None else fmin_ratio * float(f1)
    radial_top = fmax_margin * float(f_top)
    high = float(fmax_hz) if fmax_hz is not None else radial_top
    # EA first held at its start (the radial branch hardly depends on it), then freed where the band
    # holds what determines it (the breathing mode)
    free = np.ones(9, dtype=bool)
    free[3] = False
    rw = reweight and weights is None
    if high > GROW * radial_top:
        # a wide band: the orders from the radial band's fit first, then the whole band from it (the
        # wide band's many peaks would trap the starts)
        p, _, p0, first, _, _, _ = _stage(
            f,
            data,
            w_user,
            (low, radial_top),
            theta,
            d,
            max_order,
            power,
            starts,
            free,
            max_nfev,
            rw,
            n_starts,
        )
        starts = [(p, first)]
    p, wfit, p_start, first, sel, ok, model = _stage(
        f, data, w_user, (low, high), theta, d, max_order, power, starts, free, max_nfev, rw, n_starts
    )
    if high <= GROW * radial_top:
        p0 = p_start
    db = data[sel]
    fixed_fit = _Result.of(model, p, db, wfit, free)
    all_peaks = _peaks(f, data, w_user, None) if start is not None else peaks
    result, ok_ea = _free_membrane(model, p, db, wfit, _bounds(p0), max_nfev, fixed_fit, all_peaks, radius)
    if result is None:
        result = fixed_fit
    else:
        ok = ok_ea
    ring = _ring_of(result.p, d, max_order).replace(centrifugal_tension_share=centrifugal_tension_share)
    fb = f[sel]
    return InPlaneFit(
        ring=ring,
        parameters=result.p,
        names=PARAMETER_NAMES,
        standard_errors=result.se,
        chi2=result.chi2,
        n_data=result.n_data,
        rms_relative_residual=result.rel,
        radial_branch_hz=radial_branch_hz(ring, REPORTED_ORDERS),
        on_bound=_on_bound(result.p, result.free, _bounds(p0)),
        fixed=tuple(name for name, fr in zip(PARAMETER_NAMES, result.free, strict=True) if not fr),
        band_hz=(float(fb[0]), float(fb[-1])),
        start=p0,
        first_order=first,
        seconds=time.perf_counter() - t_start,
        success=ok,
    )


@dataclass(frozen=True)
class _Result:
    """A fit's optimum and its statistics."""

    p: FloatArray
    free: npt.NDArray[np.bool_]
    chi2: float
    n_data: int
    se: FloatArray
    se_u: FloatArray
    rel: float

    @classmethod
    def of(
        cls,
        model: _Model,
        p: FloatArray,
        data: ComplexArray,
        weights: FloatArray,
        free: npt.NDArray[np.bool_],
    ) -> _Result:
        """χ², the standard errors from the Jacobian at p scaled by the residual, the relative residual."""
        h, jc = model.evaluate(p, True)
        assert jc is not None
        r = (h - data) * weights
        chi2 = float(np.sum(np.abs(r) ** 2))
        n_data = 2 * int(np.count_nonzero(weights))
        k = int(free.sum())
        jr = (jc * weights[:, :, None] * np.where(_LOG, p, 1.0))[:, :, free]  # in u: log p or p
        jj = np.concatenate([jr.real.reshape(-1, k), jr.imag.reshape(-1, k)])
        se_u = np.zeros(9)
        try:
            cov = np.linalg.inv(jj.T @ jj) * chi2 / max(n_data - k, 1)
            se_u[free] = np.sqrt(np.maximum(np.diag(cov), 0.0))
        except np.linalg.LinAlgError:
            se_u[free] = np.nan
        se = np.where(_LOG, p * se_u, se_u)  # the delta method for the log-space ones
        rel = float(np.linalg.norm(r) / np.linalg.norm(data * weights))
        return cls(p=p, free=free.copy(), chi2=chi2, n_data=n_data, se=se, se_u=se_u, rel=rel)


def _free_membrane(
    model: _Model,
    p: FloatArray,
    data: ComplexArray,
    weights: FloatArray,
    bounds: tuple[FloatArray, FloatArray],
    max_nfev: int,
    fixed: _Result,
    peaks_hz: FloatArray,
    radius: float,
) -> tuple[_Result | None, bool]:
    """The fit with EA free, when it lowers χ² with EA off its bounds and determined (standard error
    of log EA below :data:`EA_DETERMINED`); else None. EA starts from the best (χ², the rest held, 1/μ
    by linear least squares) of its start, of the values that put the breathing mode (order 0:
    ω² = k_r/μ + (EA − T₀)/(μR²)) on each peak in the band (one of them may be the breathing mode,
    close to a radial-branch peak or hiding one) and of :data:`EA_GRID` (a wide band's
    higher orders have local minima in EA)."""
    in_band = peaks_hz[(peaks_hz >= model.f[0]) & (peaks_hz <= model.f[-1])]
    breathing = [radius**2 * ((2 * np.pi * f0) ** 2 - p[0]) + p[2] for f0 in in_band]
    candidates = [p[3], *breathing, *(EA_GRID * p[8])]  # EA/μ = EA · (1/μ)
    grid = []
    for ea in candidates:
        if ea <= 0:
            continue
        q = p.copy()
        q[3] = ea
        q, h = _with_gain(model, q, data, weights)
        grid.append((float(np.sum(np.abs((h - data) * weights) ** 2)), q))
    q = min(grid, key=lambda item: item[0])[1]
    free = np.ones(9, dtype=bool)
    p_free, _, ok = _solve(model, data, weights, q, free, max_nfev, bounds)
    result = _Result.of(model, p_free, data, weights, free)
    if "membrane_stiffness/mu" in _on_bound(p_free, free, bounds) or not result.se_u[3] < EA_DETERMINED:
        return None, False
    return (result, ok) if result.chi2 < fixed.chi2 else (None, False)


def _reweighted(model: _Model, p: FloatArray, data: ComplexArray, weights: FloatArray) -> FloatArray:
    """Each channel's weights scaled by 1/(its weighted rms residual) (its noise, as the fit sees it)."""
    h, _ = model.evaluate(p, False)
    rms = np.sqrt(np.mean(np.abs((h - data) * weights) ** 2, axis=0))
    return np.asarray(weights / np.maximum(rms, 1e-12 * rms.max() + 1e-300), dtype=np.float64)


def _log_misfit(h: ComplexArray, data: ComplexArray, weights: FloatArray) -> float:
    """The rms difference of log |H| over the weighted bins, each channel's mean difference removed."""
    sel = weights > 0
    diff = np.where(sel, np.log(np.abs(h) + 1e-300) - np.log(np.abs(data) + 1e-300), 0.0)
    n = np.maximum(sel.sum(axis=0), 1)
    diff = np.where(sel, diff - diff.sum(axis=0) / n, 0.0)
    return float(np.sqrt(np.sum(diff**2) / max(int(sel.sum()), 1)))


def _stage(
    f: FloatArray,
    data: ComplexArray,
    w_user: FloatArray,
    band_hz: tuple[float, float],
    theta: FloatArray,
    diameter: float,
    max_order: int,
    power: int,
    starts: list[tuple[FloatArray, int]],
    free: npt.NDArray[np.bool_],
    max_nfev: int,
    reweight: bool,
    n_starts: int,
) -> tuple[FloatArray, FloatArray, FloatArray, int, npt.NDArray[np.bool_], bool, _Model]:
    """The fit in one band from the ``n_starts`` starts whose log magnitude fits best (1/μ by linear
    least squares first; each fitted to :data:`START_TOLERANCE`), the lowest χ² kept and converged,
    (``reweight``) with each channel weighted by its residual. Returns p, the weights, the winning
    start, its first order, the band's bins, success and the band's model."""
    sel = (f >= band_hz[0]) & (f <= band_hz[1])
    if sel.sum() < 8:
        raise InvalidParameterError(
            f"the band {band_hz[0]:.4g}-{band_hz[1]:.4g} Hz holds {sel.sum()} bins: at least 8 are needed"
        )
    model = _Model(f[sel], theta, diameter, max_order, power)
    db, wb = data[sel], w_user[sel]
    screened = []
    for p0, first in starts:
        if first > 0:  # a start from the peaks: its 1/μ from the data
            p0, h = _with_gain(model, p0, db, wb)
        else:
            p0 = p0.copy()
            h, _ = model.evaluate(p0, False)
        # the frequencies alone do not rank the assignments (the inextensional ring bends to fit
        # shifted orders), nor does the complex χ² at the start (a 1 % frequency error is a phase
        # error of the whole peak); the log magnitude per channel, the sensor pattern, does
        screened.append((_log_misfit(h, db, wb), p0, first))
    screened.sort(key=lambda item: item[0])
    best: tuple[float, FloatArray, bool, FloatArray, int] | None = None
    for _, p0, first in screened[:n_starts]:
        p, cost, ok = _solve(model, db, wb, p0, free, max_nfev, _bounds(p0), START_TOLERANCE)
        if best is None or cost < best[0]:
            best = (cost, p, ok, p0, first)
    assert best is not None
    _, p, ok, p0, first = best
    # the starts stopped at START_TOLERANCE: the best one converges (reweighted, or with its weights)
    wfit = _reweighted(model, p, db, wb) if reweight else wb
    p, _, ok = _solve(model, db, wfit, p, free, max_nfev, _bounds(p0))
    return p, wfit, p0, first, sel, ok, model
