"""Solve: the weighted least-squares problem of the FRF fit, the noise weights, the delay as a residual,
the covariance of the fitted parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from .._typing import FloatArray
from ..modal import critical_speed
from ..simulate import Hammer
from .delay import simulated_half_delays
from .model import FitParams, _model, _model_jacobian, _tyre_of
from .peaks import DEFAULT_TOTAL_MASS
from .prepare import _Hit, frf_sigma
from .trust_region import least_squares

#: The measured half delay enters the fit when the FRF-only fit's model delay lies within this many
#: standard uncertainties of it; otherwise it is left out and the message says so.
DELAY_CONSISTENCY = 3.0
#: Relative step of the finite differences that linearise the kernel's half delay in the fit.
DELAY_PROBE_STEP = 1e-3
#: The solver works in parameters over a scale: each one's start magnitude, at least this ...
SCALE_FLOOR = 1e-6
#: ... at least these for D_f/m and D_n/m, 1/s (a start without damping still moves) ...
DAMPING_SCALE_FLOOR = (1.0, 0.1)
#: ... for S_b/m at least this fraction of S_n/m ...
BENDING_SCALE_FLOOR = 1e-3
#: ... and the skew's scale, s, fixed (a fraction of a sample at the rates of hammer tests).
SKEW_SCALE = 1e-5
#: Lower bound of S_f/m, S_n/m and 1/m (positive; the damping is only not negative).
POSITIVE_FLOOR = 1e-12
#: Relative tolerance (xtol, ftol, gtol of ``least_squares``) of the fits whose optimum is the result:
#: the noise-weighted pass 2, with and without the delay.
FINAL_TOLERANCE = 1e-12
#: ... and of the pass-1 fits that only choose the band and carry the starts to it (each is refitted
#: in pass 2 to :data:`FINAL_TOLERANCE`); scipy's default. Far below the parameters' standard errors
#: (~1e-4 relative): the band's test compares residuals with 35 % of the FRF.
BAND_TOLERANCE = 1e-8


@dataclass(frozen=True)
class _Problem:
    """The weighted least-squares problem: every hit's measured H1 in its band against the model's,
    and (with ``delay_model``) the measured half delay as one more residual."""

    hits: list[_Hit]
    bands: list[npt.NDArray[np.bool_]]
    n_elements: int
    weights: list[FloatArray]  # per hit (n_ch,) 1/noise, or (n_band, n_ch) for a weighted FRF export
    delay: float = math.nan  # measured half delay, s
    delay_sigma: float = math.nan
    delay_model: tuple[FloatArray, float, FloatArray] | None = None  # linear surrogate: (v0, T(v0), ∇T)

    def frf_residual(self, p: FitParams) -> FloatArray:
        parts = []
        for hit, band, w in zip(self.hits, self.bands, self.weights, strict=True):
            r = (hit.h1[band] - _model(p, hit, band, self.n_elements)) * w
            parts.append(r.real.ravel())
            parts.append(r.imag.ravel())
        return np.concatenate(parts)

    def frf_residual_and_jacobian(self, p: FitParams, bending: bool) -> tuple[FloatArray, FloatArray]:
        parts, jparts = [], []
        for hit, band, w in zip(self.hits, self.bands, self.weights, strict=True):
            h, dh = _model_jacobian(p, hit, band, self.n_elements, bending)
            r = (hit.h1[band] - h) * w
            dr = -dh * w
            parts += [r.real.ravel(), r.imag.ravel()]
            jparts += [dr.real.reshape(dr.shape[0], -1).T, dr.imag.reshape(dr.shape[0], -1).T]
        return np.concatenate(parts), np.concatenate(jparts, axis=0)

    def delay_jacobian(self, size: int) -> FloatArray:
        if self.delay_model is None or not math.isfinite(self.delay):
            return np.zeros((0, size))
        _, _, grad = self.delay_model
        row = np.zeros((1, size))
        row[0, : len(grad)] = grad / self.delay_sigma
        return row

    def delay_residual(self, v: FloatArray) -> FloatArray:
        if self.delay_model is None or not math.isfinite(self.delay):
            return np.zeros(0)
        v0, t0, grad = self.delay_model
        m = len(grad)
        t = t0 + float(np.dot(grad, (v[:m] - v0[:m])))
        return np.array([(t - self.delay) / self.delay_sigma])


@dataclass(frozen=True)
class _Fit:
    params: FitParams
    bending: bool
    cost: float  # χ² (FRF + delay)
    frf_chi2: float
    n_data: int
    jac: FloatArray
    vector: FloatArray
    delay_z: float = math.nan  # (model − measured half delay)/uncertainty at the FRF-only fit
    delay_used: bool = False  # the delay entered the fit (|delay_z| ≤ DELAY_CONSISTENCY)


def _solve(
    problem: _Problem,
    start: FitParams,
    bending: bool,
    max_nfev: int = 100,
    tolerance: float = FINAL_TOLERANCE,
) -> _Fit:
    """The least-squares fit of ``problem`` from ``start``, in scaled parameters (:data:`SCALE_FLOOR`), to
    the relative ``tolerance``."""
    at = FitParams.index
    v0 = start.vector(bending)
    scale = np.maximum(np.abs(v0), SCALE_FLOOR)
    scale[at("d_f")] = max(scale[at("d_f")], DAMPING_SCALE_FLOOR[0])
    scale[at("d_n")] = max(scale[at("d_n")], DAMPING_SCALE_FLOOR[1])
    scale[at("skew")] = SKEW_SCALE
    if bending:
        scale[at("s_b")] = max(scale[at("s_b")], BENDING_SCALE_FLOOR * start.s_n)
    s_b_fixed = start.s_b

    cache: dict[bytes, tuple[FloatArray, FloatArray]] = {}

    def evaluate(u: FloatArray) -> tuple[FloatArray, FloatArray]:
        key = u.tobytes()
        if key not in cache:
            cache.clear()
            v = u * scale
            r, j = problem.frf_residual_and_jacobian(FitParams.of(v, bending, s_b_fixed), bending)
            r = np.concatenate([r, problem.delay_residual(v)])
            j = np.concatenate([j, problem.delay_jacobian(v.size)], axis=0) * scale[np.newaxis, :]
            cache[key] = (r, j)
        return cache[key]

    def fun(u: FloatArray) -> FloatArray:
        return evaluate(u)[0]

    def jac(u: FloatArray) -> FloatArray:
        return evaluate(u)[1]

    lower = np.zeros(v0.size)
    lower[at("s_f")] = lower[at("s_n")] = lower[at("inverse_mass")] = POSITIVE_FLOOR
    lower[at("skew")] = -np.inf
    res = least_squares(
        fun,
        jac,
        v0 / scale,
        (lower / scale, np.full(v0.size, np.inf)),
        ftol=tolerance,
        xtol=tolerance,
        gtol=tolerance,
        max_nfev=max_nfev,
    )
    v = res.x * scale
    p = FitParams.of(v, bending, s_b_fixed)
    r_all, j_all = evaluate(res.x)
    # the residual at the optimum: FRF parts first, the delay's after them
    r_frf = np.asarray(r_all[: r_all.size - problem.delay_residual(v).size], dtype=np.float64)
    return _Fit(
        params=p,
        bending=bending,
        cost=float(r_all @ r_all),
        frf_chi2=float(r_frf @ r_frf),
        n_data=int(r_frf.size),
        jac=np.asarray(j_all / scale[np.newaxis, :], dtype=np.float64),
        vector=v,
    )


def _stiffness_indices(bending: bool) -> list[int]:
    """The positions of S_f/m, S_n/m (and S_b/m with ``bending``) in the parameter vector: what the
    half delay and the critical speed depend on."""
    return [FitParams.index(name) for name in ("s_f", "s_n", "s_b") if bending or name != "s_b"]


def _refit(problem: _Problem, start: FitParams, bending: bool, diameter: float, threads: int | None) -> _Fit:
    """The noise-weighted fit from ``start`` and, when the problem has a measured half delay that the
    FRF-only fit's model delay agrees with (within :data:`DELAY_CONSISTENCY` standard uncertainties),
    the fit again with the delay as a residual: the kernel's half delay, linearised by finite
    differences of S_f/m, S_n/m (and S_b/m) of :data:`DELAY_PROBE_STEP` relative. ``problem`` is not
    changed."""
    fit = _solve(problem, start, bending)
    if not math.isfinite(problem.delay):
        return fit
    p = fit.params
    v = p.vector(bending)
    idx = _stiffness_indices(bending)
    steps = [DELAY_PROBE_STEP * v[i] if v[i] > 0 else DELAY_PROBE_STEP * p.s_n for i in idx]
    probes = [p]
    for i, st in zip(idx, steps, strict=True):
        vi = v.copy()
        vi[i] += st
        probes.append(FitParams.of(vi, bending, p.s_b))
    t = _model_half_delays(probes, problem.hits, problem.n_elements, diameter, threads)
    grad = np.zeros(v.size)
    for j, (i, st) in enumerate(zip(idx, steps, strict=True)):
        grad[i] = (t[j + 1] - t[0]) / st
    z = (float(t[0]) - problem.delay) / problem.delay_sigma
    if abs(z) <= DELAY_CONSISTENCY:
        with_delay = replace(problem, delay_model=(v, float(t[0]), grad))
        return replace(_solve(with_delay, fit.params, bending), delay_z=z, delay_used=True)
    # a delay the FRFs contradict is the picker's failure more often than the FRFs': left out
    return replace(fit, cost=fit.frf_chi2 + DELAY_CONSISTENCY**2, delay_z=z)


def _weights_for(problem: _Problem, p: FitParams) -> list[FloatArray]:
    """Each channel's weight: 1 / its rms residual (the noise in H1 the fit cannot explain); for an FRF
    export with coherence, each bin's: 1 / the standard error its coherence gives, scaled so that its
    channel's rms weighted residual is that of the rest."""
    out = []
    for hit, band in zip(problem.hits, problem.bands, strict=True):
        if hit.coherence is not None:
            sigma = frf_sigma(hit)[band]
            misfit = np.abs(hit.h1[band] - _model(p, hit, band, problem.n_elements)) / sigma
            # the coherence tells the shape of the noise over frequency, the residual its level
            level = np.sqrt(np.mean(misfit**2, axis=0) / 2.0)
            out.append(1.0 / (sigma * np.maximum(level, 1e-12)))
            continue
        r = hit.h1[band] - _model(p, hit, band, problem.n_elements)
        rms = np.sqrt(np.mean(np.abs(r) ** 2, axis=0) / 2.0)
        floor = 1e-9 * float(np.max(np.abs(hit.h1[band])))
        out.append(1.0 / np.maximum(rms, floor))
    return out


def _vp_gain(problem: _Problem, p: FitParams) -> float:
    """The mass scale 1/m that best fits the data for the other parameters (the model is linear in it)."""
    num = den = 0.0
    unit = replace(p, inverse_mass=1.0)
    for hit, band, w in zip(problem.hits, problem.bands, problem.weights, strict=True):
        m = _model(unit, hit, band, problem.n_elements) * w
        d = hit.h1[band] * w
        num += float(np.real(np.vdot(m, d)))
        den += float(np.real(np.vdot(m, m)))
    return max(num / den, POSITIVE_FLOOR) if den > 0 else p.inverse_mass


def _model_half_delays(
    fits: list[FitParams], hits: list[_Hit], n_elements: int, diameter: float, threads: int | None
) -> FloatArray:
    """The kernel's half delay (its own front detector, noiseless) of each parameter set, one batched run
    of the measured hit (its element and pulse)."""
    hit = next((h for h in hits if math.isfinite(h.half_delay)), hits[0])
    # the dynamics depend on the parameters per mass only: any mass will do
    unit = 1.0 / (DEFAULT_TOTAL_MASS / n_elements)
    tyres = [_tyre_of(replace(p, inverse_mass=unit), n_elements, diameter) for p in fits]
    # long enough for the slowest candidate's front: half the ring at the long-wave speed Δ√(S_n/m)
    # (a belt far softer than any tyre's, S_n/m < 1e4 1/s², is not timed)
    duration = min(3.0 * n_elements / (2.0 * math.sqrt(max(min(p.s_n for p in fits), 1e4))), 0.5)
    hammer = Hammer(element=hit.hit_element, impulse=1e-2, duration=hit.pulse_s)
    return simulated_half_delays(tyres, hammer, duration, integrator="exact", threads=threads)


def _covariance(fit: _Fit) -> FloatArray:
    """The parameters' covariance, (JᵀJ)⁻¹ χ²/dof, with J's columns normalised first (the parameters
    span 10 orders of magnitude)."""
    dof = max(fit.n_data - fit.vector.size, 1)
    s2 = max(fit.frf_chi2 / dof, 1e-300)
    norm = np.linalg.norm(fit.jac, axis=0)
    norm = np.where(norm > 0, norm, 1.0)
    jn = fit.jac / norm
    try:
        inner = np.linalg.inv(jn.T @ jn)
    except np.linalg.LinAlgError:
        return np.full((fit.vector.size, fit.vector.size), np.nan)
    return np.asarray(inner / np.outer(norm, norm) * s2, dtype=np.float64)


def _speed_and_error(
    p: FitParams, cov: FloatArray, bending: bool, n_elements: int, diameter: float
) -> tuple[float, float]:
    """Critical speed, m/s, and its standard error from the parameters' covariance (delta method)."""
    v0 = critical_speed(_tyre_of(p, n_elements, diameter))
    idx = _stiffness_indices(bending)
    grad = np.zeros(cov.shape[0])
    for i in idx:
        step = 1e-6 * max(abs(p.vector(bending)[i]), 1.0)
        v = p.vector(bending)
        v[i] += step
        grad[i] = (
            critical_speed(_tyre_of(FitParams.of(v, bending, p.s_b), n_elements, diameter)) - v0
        ) / step
    return v0, float(math.sqrt(max(float(grad @ cov @ grad), 0.0)))
