"""Bounded nonlinear least squares for small dense problems: the trust-region reflective method of
``scipy.optimize.least_squares(method="trf", tr_solver="lsmr", x_scale="jac")``, step for step, with
its one large-problem part done the small-problem way.

scipy's method (Branch, Coleman and Li's subspace trust region with reflections off the bounds) takes
each step in the plane of the scaled gradient and a Gauss-Newton direction, which it finds by LSMR on
the (m, n) Jacobian as a linear operator: made for millions of residuals, it costs the
radial and in-plane fits (a few thousand residuals, at most nine parameters) more than the model
does, in Python calls.
Every quantity the step needs is a norm or an inner product of Jacobian images, J s, which the
triangular factor R of J = QR keeps: ‖J s‖ = ‖R s‖. So here each Jacobian is reduced once to R and
Qᵀf (:func:`_factor`: the Cholesky factor of its column-scaled Gram matrix, or a blocked QR where that
is near singular), the Gauss-Newton direction is the exact solution of the regularised problem on those
n × n numbers (LSMR, stopped after n iterations, was often far from it: in the in-plane fits 0.1 % off
at the median, 63 % at the 90th percentile), the 2-d Newton step and the plane's basis are closed
forms, and the rest (the regularisation, the reflections, the radius update and the stopping tests)
is scipy's as it is written. No product is large enough for OpenBLAS to thread.

Example (a decaying exponential, its rate bounded):
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 50)
    >>> y = 2.0 * np.exp(-3.0 * t)
    >>> def residual(x):
    ...     return x[0] * np.exp(-x[1] * t) - y
    >>> def jacobian(x):
    ...     e = np.exp(-x[1] * t)
    ...     return np.stack([e, -x[0] * t * e], axis=1)
    >>> fit = least_squares(residual, jacobian, np.array([1.0, 1.0]), (np.zeros(2), np.full(2, 10.0)))
    >>> fit.success, np.round(fit.x, 6).tolist()
    (True, [2.0, 3.0])
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray

__all__ = ["TrustRegionFit", "least_squares"]

#: scipy's ``least_squares`` statuses: 0 the evaluation budget, 1 gtol, 2 ftol, 3 xtol, 4 ftol and xtol.
_BUDGET = 0


@dataclass(frozen=True)
class TrustRegionFit:
    """The optimum of :func:`least_squares`.

    Attributes:
        x: (n,) the optimum.
        cost: ½‖f(x)‖².
        status: as scipy's: 0 the budget ran out, 1 gtol, 2 ftol, 3 xtol, 4 ftol and xtol.
        nfev: residuals evaluated (the start's included).
        njev: Jacobians evaluated.

    Example:
        >>> box = (np.zeros(2), np.ones(2))
        >>> fit = least_squares(lambda x: x - [0.5, 2.0], lambda x: np.eye(2), np.full(2, 0.1), box)
        >>> fit.success, np.round(fit.x, 6).tolist(), round(fit.cost, 6), fit.nfev >= fit.njev
        (True, [0.5, 1.0], 0.5, True)
    """

    x: FloatArray
    cost: float
    status: int
    nfev: int
    njev: int

    @property
    def success(self) -> bool:
        """A tolerance was met (not the budget)."""
        return self.status > _BUDGET


def _quadratic(r: FloatArray, diag: FloatArray, g: FloatArray, s: FloatArray) -> float:
    """½(‖R s‖² + s·diag·s) + g·s: the model's change along s (scipy's ``evaluate_quadratic``)."""
    rs = r @ s
    return float(0.5 * (rs @ rs + s @ (diag * s)) + g @ s)


def _quadratic_1d(
    r: FloatArray, diag: FloatArray, g: FloatArray, s: FloatArray, s0: FloatArray | None = None
) -> tuple[float, float, float]:
    """a, b, c of the model along s0 + t s as a t² + b t + c (scipy's ``build_quadratic_1d``)."""
    v = r @ s
    a = 0.5 * float(v @ v + s @ (diag * s))
    b = float(g @ s)
    if s0 is None:
        return a, b, 0.0
    u = r @ s0
    b += float(u @ v + s0 @ (diag * s))
    c = float(0.5 * (u @ u) + g @ s0 + 0.5 * (s0 @ (diag * s0)))
    return a, b, c


def _minimize_1d(a: float, b: float, lo: float, hi: float, c: float = 0.0) -> tuple[float, float]:
    """The lowest of a t² + b t + c on [lo, hi]: (t, value) (scipy's ``minimize_quadratic_1d``)."""
    t = [lo, hi]
    if a != 0:
        extremum = -0.5 * b / a
        if lo < extremum < hi:
            t.append(extremum)
    ts = np.asarray(t)
    y = ts * (a * ts + b) + c
    i = int(np.argmin(y))
    return float(ts[i]), float(y[i])


def _to_bound(x: FloatArray, s: FloatArray, lb: FloatArray, ub: FloatArray) -> tuple[float, FloatArray]:
    """The step along s to the nearest bound and which bounds it hits, ±1 (``step_size_to_bound``)."""
    steps = np.full_like(x, np.inf)
    nz = s != 0
    with np.errstate(over="ignore"):
        steps[nz] = np.maximum((lb - x)[nz] / s[nz], (ub - x)[nz] / s[nz])
    m = float(np.min(steps))
    return m, np.equal(steps, m) * np.sign(s)


def _to_radius(x: FloatArray, s: FloatArray, delta: float) -> float:
    """The larger t with ‖x + t s‖ = Δ (``intersect_trust_region``'s second root)."""
    a = float(s @ s)
    b = float(x @ s)
    c = float(x @ x) - delta**2
    d = math.sqrt(b * b - a * c)
    q = -(b + math.copysign(d, b))
    return max(q / a, c / q)


def _trust_region_2d(b: FloatArray, g: FloatArray, delta: float) -> FloatArray:
    """The minimum of ½ pᵀB p + g·p over ‖p‖ ≤ Δ in two dimensions (``solve_trust_region_2d``)."""
    b00, b01, b11 = float(b[0, 0]), float(b[0, 1]), float(b[1, 1])
    det = b00 * b11 - b01 * b01
    if b00 > 0 and det > 0:  # positive definite: the Newton step, when it is inside
        p = np.array([b01 * g[1] - b11 * g[0], b01 * g[0] - b00 * g[1]], dtype=np.float64) / det
        if float(p @ p) <= delta**2:
            return p
    a_, b_, c_ = b[0, 0] * delta**2, b[0, 1] * delta**2, b[1, 1] * delta**2
    d_, f_ = g[0] * delta, g[1] * delta
    roots = np.roots([-b_ + d_, 2 * (a_ - c_ + f_), 6 * b_, 2 * (-a_ + c_ + f_), -b_ - d_])
    t = np.real(roots[np.isreal(roots)])
    p = delta * np.vstack((2 * t / (1 + t**2), (1 - t**2) / (1 + t**2)))
    value = 0.5 * np.sum(p * (b @ p), axis=0) + g @ p
    return np.asarray(p[:, int(np.argmin(value))], dtype=np.float64)


def _select_step(
    x: FloatArray,
    r: FloatArray,
    diag: FloatArray,
    g: FloatArray,
    p: FloatArray,
    p_h: FloatArray,
    d: FloatArray,
    delta: float,
    lb: FloatArray,
    ub: FloatArray,
    theta: float,
) -> tuple[FloatArray, FloatArray, float]:
    """The trust-region step p, or its reflection off the first bound it crosses, or the scaled
    gradient's step, whichever lowers the model most: (step, step in hat space, predicted reduction)
    (trf.py's ``select_step``; r is the hat-space factor R·diag(d))."""
    if np.all((x + p >= lb) & (x + p <= ub)):
        return p, p_h, -_quadratic(r, diag, g, p_h)
    p_stride, hits = _to_bound(x, p, lb, ub)
    r_h = p_h.copy()
    r_h[hits.astype(bool)] *= -1
    refl = d * r_h
    p = p * p_stride
    p_h = p_h * p_stride
    to_tr = _to_radius(p_h, r_h, delta)
    to_bound, _ = _to_bound(x + p, refl, lb, ub)
    r_stride = min(to_bound, to_tr)
    if r_stride > 0:
        lo = (1 - theta) * p_stride / r_stride
        hi = theta * to_bound if r_stride == to_bound else to_tr
    else:
        lo, hi = 0.0, -1.0
    r_value = math.inf
    if lo <= hi:
        a, b, c = _quadratic_1d(r, diag, g, r_h, s0=p_h)
        t, r_value = _minimize_1d(a, b, lo, hi, c)
        r_h = p_h + t * r_h
        refl = r_h * d
    p = p * theta
    p_h = p_h * theta
    p_value = _quadratic(r, diag, g, p_h)
    ag_h = -g
    ag = d * ag_h
    to_tr = delta / float(np.linalg.norm(ag_h))
    to_bound, _ = _to_bound(x, ag, lb, ub)
    a, b, _ = _quadratic_1d(r, diag, g, ag_h)
    t, ag_value = _minimize_1d(a, b, 0.0, theta * to_bound if to_bound < to_tr else to_tr)
    if p_value < r_value and p_value < ag_value:
        return p, p_h, -p_value
    if r_value < p_value and r_value < ag_value:
        return refl, r_h, -r_value
    return t * ag, t * ag_h, -ag_value


def _strictly_feasible(x: FloatArray, lb: FloatArray, ub: FloatArray, rstep: float) -> FloatArray:
    """x moved just inside the bounds it sits on (scipy's ``make_strictly_feasible``)."""
    out = x.copy()
    if rstep == 0:
        low, high = x <= lb, x >= ub
        out[low] = np.nextafter(lb[low], ub[low])
        out[high] = np.nextafter(ub[high], lb[high])
    else:
        lower_dist, upper_dist = x - lb, ub - x
        low = np.isfinite(lb) & (lower_dist <= np.minimum(upper_dist, rstep * np.maximum(1, np.abs(lb))))
        high = np.isfinite(ub) & (upper_dist <= np.minimum(lower_dist, rstep * np.maximum(1, np.abs(ub))))
        out[low] = lb[low] + rstep * np.maximum(1, np.abs(lb[low]))
        out[high] = ub[high] - rstep * np.maximum(1, np.abs(ub[high]))
    tight = (out < lb) | (out > ub)
    out[tight] = 0.5 * (lb[tight] + ub[tight])
    return out


#: OpenBLAS runs a matrix product of up to this many multiplications on one thread; past it it threads
#: the call, and with its default threads on a loaded 2-core machine a product of a millisecond costs
#: ten times that (the in-plane fit's order sums keep under it too, ``inplane_fit._by_row_blocks``).
ONE_THREAD_MULTIPLICATIONS = 2**18
#: Rows of the blocks the Jacobian is factored in: LAPACK's QR of a tall matrix threads its BLAS calls
#: as the products do, and one QR of a (3000, 10) matrix took longer than the fit's model. Blocks of
#: this many rows stay on one thread for a Gram matrix of up to ten columns and the residual (64 for
#: the QR).
_GRAM_BLOCK = 2048
assert _GRAM_BLOCK * 11**2 <= ONE_THREAD_MULTIPLICATIONS
_QR_BLOCK = 64
#: The Cholesky factor of the column-scaled Gram matrix serves when its diagonal spans less than this
#: (the scaled Jacobian's condition below about 1e6, the Gram's 1e12); else the QR does.
_CHOLESKY_SPAN = 1e-6


def _qr_factor(a: FloatArray) -> FloatArray:
    """The triangular factor of a tall a, by blocks: the factors of :data:`_QR_BLOCK` rows at a time,
    stacked, factored again until one block is left (a tall-skinny QR)."""
    k = a.shape[1]
    while a.shape[0] > _QR_BLOCK:
        blocks = -(-a.shape[0] // _QR_BLOCK)
        padded = np.zeros((blocks * _QR_BLOCK, k))
        padded[: a.shape[0]] = a
        a = np.asarray(np.linalg.qr(padded.reshape(blocks, _QR_BLOCK, k), mode="r")).reshape(-1, k)
    return np.asarray(np.linalg.qr(a, mode="r"))


def _factor(jac: FloatArray, f: FloatArray) -> tuple[FloatArray, FloatArray]:
    """R and Qᵀf of J = QR (up to the sign of each row of both): from the Cholesky factor of the Gram
    matrix of J's columns scaled to unit norm (the fits' scaled Jacobians' condition numbers were
    under 6e3, so the Gram's stays far from the rounding), or where that is near singular from the
    QR of [J f]."""
    n = jac.shape[1]
    norms = np.sqrt(np.sum(jac**2, axis=0))
    norms[norms == 0] = 1.0
    a = np.column_stack([jac / norms, f])
    gram = np.zeros((n + 1, n + 1))
    for lo in range(0, a.shape[0], _GRAM_BLOCK):
        block = a[lo : lo + _GRAM_BLOCK]
        gram += block.T @ block
    try:
        lower = np.linalg.cholesky(gram[:n, :n])
    except np.linalg.LinAlgError:
        lower = None
    diag = np.abs(np.diag(lower)) if lower is not None else np.zeros(n)
    if lower is not None and diag.min() > _CHOLESKY_SPAN * diag.max():
        return lower.T * norms, np.asarray(np.linalg.solve(lower, gram[:n, n]), dtype=np.float64)
    rf = _qr_factor(np.column_stack([jac, f]))
    return rf[:n, :n], rf[:n, n]


def _regularised_solution(r: FloatArray, damp: FloatArray, qf: FloatArray) -> FloatArray:
    """The y of least ‖[R; diag(√damp)] y − [Qᵀf; 0]‖: from the normal equations' Cholesky factor
    where it is well conditioned (R's condition is the scaled Jacobian's, under 6e3 in the fits), else
    by least squares on the (2n, n) system."""
    normal = r.T @ r + np.diag(damp)
    try:
        lower = np.linalg.cholesky(normal)
        diag = np.abs(np.diag(lower))
        if diag.min() > _CHOLESKY_SPAN * diag.max():
            y = np.linalg.solve(lower.T, np.linalg.solve(lower, r.T @ qf))
            return np.asarray(y, dtype=np.float64)
    except np.linalg.LinAlgError:
        pass
    system = np.vstack([r, np.diag(np.sqrt(damp))])
    return np.asarray(np.linalg.lstsq(system, np.concatenate([qf, np.zeros(r.shape[1])]), rcond=None)[0])


def _plane(a: FloatArray, b: FloatArray) -> FloatArray:
    """An orthonormal basis (n, 2) of the plane of a and b (Gram-Schmidt; a QR where b is along a)."""
    q1 = a / np.linalg.norm(a)
    v = b - (q1 @ b) * q1
    norm_v = float(np.linalg.norm(v))
    if norm_v > 1e-12 * float(np.linalg.norm(b)):
        return np.column_stack([q1, v / norm_v])
    return np.asarray(np.linalg.qr(np.column_stack([a, b]))[0], dtype=np.float64)


def least_squares(
    fun: Callable[[FloatArray], FloatArray],
    jac: Callable[[FloatArray], FloatArray],
    x0: FloatArray,
    bounds: tuple[FloatArray, FloatArray],
    ftol: float = 1e-8,
    xtol: float = 1e-8,
    gtol: float = 1e-8,
    max_nfev: int = 100,
) -> TrustRegionFit:
    """min ½‖fun(x)‖² over lb ≤ x ≤ ub from x0 (inside the bounds), with the Jacobian ``jac``, the
    variables scaled by the Jacobian's column norms: scipy's ``least_squares(fun, x0, jac,
    bounds, method="trf", x_scale="jac", tr_solver="lsmr", ftol, xtol, gtol, max_nfev)`` (see the
    module's text for the difference). ``jac`` is asked only at points whose residual was just
    taken.

    Example (a line through three points, its slope bounded below by 3):
        >>> t, y = np.array([0.0, 1.0, 2.0]), np.array([1.0, 3.0, 5.0])
        >>> fit = least_squares(
        ...     lambda x: x[0] + x[1] * t - y,
        ...     lambda x: np.stack([np.ones(3), t], axis=1),
        ...     np.array([0.0, 4.0]),
        ...     (np.array([-np.inf, 3.0]), np.full(2, np.inf)),
        ... )
        >>> (np.round(fit.x, 6) + 0.0).tolist(), fit.status > 0
        ([0.0, 3.0], True)
    """
    lb, ub = (np.asarray(b, dtype=np.float64) for b in bounds)
    if np.size(x0) < 2:
        # the step is taken in a plane (scipy's own LSMR form fails on one variable too)
        raise ValueError(f"least_squares needs at least two variables, got {np.size(x0)}")
    x = _strictly_feasible(np.asarray(x0, dtype=np.float64), lb, ub, 1e-10)
    f = fun(x)
    jm = jac(x)
    nfev = njev = 1
    n = jm.shape[1]
    cost = 0.5 * float(f @ f)
    r_full, qf = _factor(jm, f)
    g = r_full.T @ qf  # Jᵀf
    scale_inv = np.sqrt(np.sum(jm**2, axis=0))
    scale_inv[scale_inv == 0] = 1.0
    scale = 1.0 / scale_inv

    def scaling(x: FloatArray, g: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Coleman and Li's v, dv: the distance to the bound the gradient points at."""
        v, dv = np.ones(n), np.zeros(n)
        mask = (g < 0) & np.isfinite(ub)
        v[mask], dv[mask] = ub[mask] - x[mask], -1.0
        mask = (g > 0) & np.isfinite(lb)
        v[mask], dv[mask] = x[mask] - lb[mask], 1.0
        return v, dv

    v, dv = scaling(x, g)
    v[dv != 0] *= scale_inv[dv != 0]
    delta = float(np.linalg.norm(x * scale_inv / np.sqrt(v))) or 1.0
    status: int | None = None
    while True:
        v, dv = scaling(x, g)
        g_norm = float(np.max(np.abs(g * v)))
        if g_norm < gtol or g_norm == 0:  # (a zero gradient stops it even without a gtol)
            status = 1
        if status is not None or nfev == max_nfev:
            break
        v[dv != 0] *= scale_inv[dv != 0]
        d = np.sqrt(v) * scale
        diag_h = g * dv * scale
        g_h = d * g
        r_h = r_full * d  # J_h = J diag(d) = Q (R diag(d))
        a, b = _quadratic_1d(r_h, diag_h, g_h, -g_h)[:2]
        ag_value = _minimize_1d(a, b, 0.0, delta / float(np.linalg.norm(g_h)))[1]
        reg = -ag_value / delta**2
        # the Gauss-Newton direction of the regularised problem, ‖[J_h; √(diag_h + reg)] y − [f; 0]‖
        # least, on R's rows: LSMR's answer in scipy
        gn_h = _regularised_solution(r_h, diag_h + reg, qf)
        s_basis = _plane(g_h, gn_h)
        rs = r_h @ s_basis
        b_s = rs.T @ rs + (s_basis.T * diag_h) @ s_basis
        g_s = s_basis.T @ g_h
        theta = max(0.995, 1 - g_norm)
        reduction = -1.0
        while reduction <= 0 and nfev < max_nfev:
            p_h = s_basis @ _trust_region_2d(b_s, g_s, delta)
            step, step_h, predicted = _select_step(x, r_h, diag_h, g_h, d * p_h, p_h, d, delta, lb, ub, theta)
            x_new = _strictly_feasible(x + step, lb, ub, 0.0)
            f_new = fun(x_new)
            nfev += 1
            step_h_norm = float(np.linalg.norm(step_h))
            if not np.all(np.isfinite(f_new)):
                delta = 0.25 * step_h_norm
                continue
            cost_new = 0.5 * float(f_new @ f_new)
            reduction = cost - cost_new
            if predicted > 0:
                ratio = reduction / predicted
            elif predicted == reduction == 0:
                ratio = 1.0
            else:
                ratio = 0.0
            if ratio < 0.25:
                delta_new = 0.25 * step_h_norm
            elif ratio > 0.75 and step_h_norm > 0.95 * delta:
                delta_new = 2.0 * delta
            else:
                delta_new = delta
            ftol_met = reduction < ftol * cost and ratio > 0.25
            xtol_met = float(np.linalg.norm(step)) < xtol * (xtol + float(np.linalg.norm(x)))
            if ftol_met or xtol_met:
                status = 4 if ftol_met and xtol_met else (2 if ftol_met else 3)
                break
            delta = delta_new
        if reduction > 0:
            x, f, cost = x_new, f_new, cost_new
            jm = jac(x)
            njev += 1
            r_full, qf = _factor(jm, f)
            g = r_full.T @ qf
            scale_inv = np.maximum(np.sqrt(np.sum(jm**2, axis=0)), scale_inv)
            scale = 1.0 / scale_inv
    return TrustRegionFit(x=x, cost=cost, status=_BUDGET if status is None else status, nfev=nfev, njev=njev)
