"""The model: the uniform ring's closed-form FRF as a truncated hammer record shows it, its Jacobian.

The fitted quantities are :class:`FitParams` (per mass, plus the mass scale and the channels' skew);
the parameter vector of the least-squares problem (:mod:`tyre_ring.identify.solve`) and the names of
the standard errors are generated from one field tuple, :data:`VECTOR`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .._typing import ComplexArray, FloatArray
from ..dispersion import (
    order_damping,
    order_response,
    order_stiffness,
    order_weights,
    sin2,
)
from ..model import Tyre
from ..signal._onset import _exp_on_grid
from .prepare import _Hit

#: The parameter vector's entries in order, each with the name of its standard error in
#: :attr:`~tyre_ring.Identification.standard_errors`. S_b/m comes last: it is in the vector only
#: when bending is fitted.
VECTOR = (
    ("s_f", "s_f_per_mass"),
    ("s_n", "s_n_per_mass"),
    ("d_f", "d_f_per_mass"),
    ("d_n", "d_n_per_mass"),
    ("inverse_mass", "inverse_mass"),
    ("skew", "skew_s"),
    ("s_b", "s_b_per_mass"),
)


@dataclass(frozen=True)
class FitParams:
    """The parameters of the FRF fit: a uniform ring per unit element mass, the mass and a skew.

    Attributes:
        s_f: S_f/m, the foundation stiffness per mass, 1/s².
        s_n: S_n/m, the neighbour (tension) stiffness per mass, 1/s².
        s_b: S_b/m, the bending stiffness per mass, 1/s² (0 unless bending is fitted).
        d_f: D_f/m, the foundation damping per mass, 1/s.
        d_n: D_n/m, the neighbour damping per mass, 1/s.
        inverse_mass: 1/m, the element mass's inverse, 1/kg (the FRF's scale).
        skew: the delay of the response channels after the force channel, s.

    Example:
        >>> from tyre_ring.identify.model import FitParams
        >>> p = FitParams(s_f=3e5, s_n=5e6, s_b=0.0, d_f=20.0, d_n=0.5, inverse_mass=20.0)
        >>> FitParams.fields(bending=False)
        ('s_f', 's_n', 'd_f', 'd_n', 'inverse_mass', 'skew')
        >>> FitParams.of(p.vector(bending=True), bending=True) == p
        True
    """

    s_f: float
    s_n: float
    s_b: float
    d_f: float
    d_n: float
    inverse_mass: float
    skew: float = 0.0

    @staticmethod
    def fields(bending: bool) -> tuple[str, ...]:
        """The fields in the parameter vector, in its order (:data:`VECTOR`)."""
        return tuple(name for name, _ in VECTOR if bending or name != "s_b")

    @staticmethod
    def error_names(bending: bool) -> tuple[str, ...]:
        """The names of the vector's entries' standard errors, in its order (:data:`VECTOR`)."""
        return tuple(error for name, error in VECTOR if bending or name != "s_b")

    @staticmethod
    def index(name: str) -> int:
        """The position of field ``name`` in the parameter vector."""
        return [field for field, _ in VECTOR].index(name)

    def vector(self, bending: bool) -> FloatArray:
        """The parameter vector (S_b/m only with ``bending``)."""
        return np.array([getattr(self, name) for name in self.fields(bending)], dtype=np.float64)

    @classmethod
    def of(cls, v: FloatArray, bending: bool, s_b: float = 0.0) -> FitParams:
        """The parameters of vector ``v``; without ``bending`` S_b/m is ``s_b``."""
        values = {name: float(x) for name, x in zip(cls.fields(bending), v, strict=True)}
        return cls(**{"s_b": s_b, **values})


_POWER = {"receptance": 0, "mobility": 1, "accelerance": 2}


@dataclass(frozen=True, eq=False)
class _Terms:
    """Each order's contribution to a hit's H1 per unit shape, (n_freq, n_orders), and (for the
    Jacobian) its derivatives by the order's ω_n² and c_n/m; the channels' H1 is ``terms @ shape.T``
    times the channel skew."""

    value: ComplexArray
    d_stiffness: ComplexArray | None
    d_damping: ComplexArray | None
    shift: ComplexArray  # (n_freq,) e^{−iω·skew}
    omega: FloatArray


def _terms(p: FitParams, hit: _Hit, band: npt.NDArray[np.bool_], n_elements: int, jacobian: bool) -> _Terms:
    """The ring's H1 of the truncated record, order by order. The full response's is
    g·(iω)^k/(ω_n² − ω² + iωc_n/m) with g = 1/m (:func:`tyre_ring.dispersion.order_response`); a
    record stops before the tyre has rung out, so the part after its end is subtracted: after the
    pulse each order rings freely, x(t) = Σ_p A_p e^{pt} over its two poles p = −c_n/2m ± iQ, with
    A_p = g R_p L(p), residue R_p = p^k/(2iQ) and L(p) = ∫f(s)e^{−ps}ds of the measured force; its
    samples k ≥ n sum to A_p e^{pnΔ}/(1 − e^{(p−iω)Δ}) on the n-point FFT's bins (e^{−iωnΔ} = 1),
    divided by the force's spectrum F(ω)."""
    orders, _ = order_weights(n_elements)
    wn2 = order_stiffness(p.s_f, p.s_n, orders, n_elements, p.s_b)
    beta = order_damping(p.d_f, p.d_n, orders, n_elements)
    w = 2.0 * np.pi * hit.frequency_hz[band]
    k = _POWER[hit.quantity]
    direct = p.inverse_mass * order_response(w, wn2, beta, hit.quantity)  # (F, O)

    q = np.sqrt((wn2 - 0.25 * beta**2).astype(np.complex128))
    q = np.where(np.abs(q) < 1e-9, 1e-9, q)
    big_q = np.stack([q, -q], axis=1)  # (O, 2)
    poles = -0.5 * beta[:, np.newaxis] + 1j * big_q
    dt = 1.0 / hit.fs
    nz = np.flatnonzero(hit.force)
    n_t = hit.responses.shape[0] * dt
    # L(p)·e^{p n_t} as one sum of e^{p(n_t − t_k)}: its exponents have Re ≤ 0, so it cannot overflow
    # however strongly a trial damps
    lag = n_t - nz * dt
    # the force's sum and its lag-weighted sum (d/dp) in one product; e^{p·lag} on the lags' even grid
    # from two short tables (signal._onset._exp_on_grid), increasing lags the grid's order
    force_moments = np.stack([hit.force[nz], lag * hit.force[nz]], axis=1)[::-1] * dt  # (K, 2)
    e_force = _exp_on_grid(poles.reshape(-1), lag[::-1])  # (K, 2·O)
    moments = (e_force.real.T @ force_moments + 1j * (e_force.imag.T @ force_moments)).reshape(
        *poles.shape, 2
    )
    laplace_end = moments[..., 0]  # (O, 2)
    amp = p.inverse_mass * poles**k / (2j * big_q) * laplace_end  # (O, 2)
    z = np.exp(-1j * w * dt)[:, np.newaxis, np.newaxis]  # (F, 1, 1)
    ez = np.exp(poles * dt)[np.newaxis] * z  # (F, O, 2)
    over_one_less = 1.0 / (1.0 - ez)  # (F, O, 2)
    tail = amp[np.newaxis] * over_one_less
    over_f = 1.0 / hit.force_spectrum[band][:, np.newaxis]
    value = direct - _pair_sum(tail) * over_f
    shift = np.exp(-1j * w * p.skew)
    if not jacobian:
        return _Terms(value, None, None, shift, w)

    den = wn2[np.newaxis, :] - w[:, np.newaxis] ** 2 + 1j * w[:, np.newaxis] * beta[np.newaxis, :]
    d_direct_k = -direct / den  # ∂/∂ω_n²
    d_direct_b = d_direct_k * 1j * w[:, np.newaxis]  # ∂/∂(c_n/m)
    # d ln T/dp at fixed Q, and the poles' and Q's derivatives by ω_n² and c_n/m
    d_laplace_end = moments[..., 1]  # d(L e^{p n_t})/dp
    # a trial damped so strongly that its tail underflowed has no tail to differentiate
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        ratio = d_laplace_end / laplace_end
    ratio = np.where(np.isfinite(ratio), ratio, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        g_fixed = np.where(np.abs(poles) > 0, k / poles, 0.0) + ratio
    g_p = g_fixed[np.newaxis] + dt * ez * over_one_less  # (F, O, 2)
    dp_k, dq_k = 1j / (2.0 * big_q), 1.0 / (2.0 * big_q)
    dp_b, dq_b = -0.5 - 1j * beta[:, np.newaxis] / (4.0 * big_q), -beta[:, np.newaxis] / (4.0 * big_q)
    d_tail_k = _pair_sum(tail * (g_p * dp_k[np.newaxis] - (dq_k / big_q)[np.newaxis]))
    d_tail_b = _pair_sum(tail * (g_p * dp_b[np.newaxis] - (dq_b / big_q)[np.newaxis]))
    return _Terms(value, d_direct_k - d_tail_k * over_f, d_direct_b - d_tail_b * over_f, shift, w)


def _pair_sum(x: ComplexArray) -> ComplexArray:
    """The sum over the last axis of length 2 (each order's two poles): ``x.sum(axis=-1)``, which numpy
    reduces in a slow strided loop, as one addition."""
    return np.asarray(x[..., 0] + x[..., 1], dtype=np.complex128)


def _shape_matrix(angles: FloatArray, n_elements: int) -> FloatArray:
    orders, weights = order_weights(n_elements)
    return np.asarray(weights * np.cos(np.outer(angles, orders)) / n_elements, dtype=np.float64)


def _apply(per_order: ComplexArray, shape: FloatArray, shift: ComplexArray) -> ComplexArray:
    """Channels from orders: ``per_order`` (..., n_freq, n_orders) through ``shape`` (n_channels,
    n_orders), times the skew's ``shift`` (n_freq,)."""
    # real and imaginary parts apart: a complex-by-real matmul upcasts to a (threaded, slow) zgemm
    h = per_order.real @ shape.T + 1j * (per_order.imag @ shape.T)
    return np.asarray(h * shift[:, np.newaxis], dtype=np.complex128)


def _model(
    p: FitParams, hit: _Hit, band: npt.NDArray[np.bool_], n_elements: int, shape: FloatArray | None = None
) -> ComplexArray:
    """The model's H1 (n_freq, n_channels) of the hit's truncated record; ``shape`` (n_channels,
    n_orders) replaces the ring's order-to-channel matrix (a subset of orders, or one at unit residue)."""
    t = _terms(p, hit, band, n_elements, jacobian=False)
    return _apply(t.value, _shape_matrix(hit.angles, n_elements) if shape is None else shape, t.shift)


def _model_jacobian(
    p: FitParams, hit: _Hit, band: npt.NDArray[np.bool_], n_elements: int, bending: bool
) -> tuple[ComplexArray, ComplexArray]:
    """The model's H1 and its derivatives by the parameter vector (:meth:`FitParams.vector`), (P, F, C)."""
    t = _terms(p, hit, band, n_elements, jacobian=True)
    assert t.d_stiffness is not None and t.d_damping is not None
    shape = _shape_matrix(hit.angles, n_elements)
    orders, _ = order_weights(n_elements)
    s2 = sin2(orders, n_elements)
    h = _apply(t.value, shape, t.shift)
    d_k, d_c = t.d_stiffness, t.d_damping  # by ω_n² and by c_n/m, order by order
    # each stiffness and damping parameter's per-order derivative (by ω_n² or c_n/m times its factor),
    # all through the shape in one product
    ones = np.ones_like(s2)
    by_order: dict[str, tuple[ComplexArray, FloatArray]] = {
        "s_f": (d_k, ones),
        "s_n": (d_k, 4.0 * s2),
        "s_b": (d_k, 16.0 * s2**2),
        "d_f": (d_c, ones),
        "d_n": (d_c, 4.0 * s2),
    }
    names = FitParams.fields(bending)
    through = [name for name in names if name in by_order]
    d_h = _apply(np.stack([d * factor for d, factor in (by_order[n] for n in through)]), shape, t.shift)
    row = {name: k for k, name in enumerate(through)}

    def column(name: str) -> ComplexArray:
        match name:
            case "inverse_mass":
                return h / p.inverse_mass
            case "skew":
                return -1j * t.omega[:, np.newaxis] * h
            case _:
                return np.asarray(d_h[row[name]], dtype=np.complex128)

    return h, np.stack([column(name) for name in names])


def _tyre_of(p: FitParams, n_elements: int, diameter: float, name: str | None = None) -> Tyre:
    m = 1.0 / p.inverse_mass
    return Tyre(
        n_elements=n_elements,
        diameter=diameter,
        mass=m,
        s_f=p.s_f * m,
        s_n=p.s_n * m,
        s_b=p.s_b * m,
        d_f=p.d_f * m,
        d_n=p.d_n * m,
        name=name,
    )


def _order_frequencies_hz(p: FitParams, n_elements: int) -> tuple[FloatArray, FloatArray]:
    """Undamped frequency (Hz) and damping ratio of every order 0..N/2."""
    orders, _ = order_weights(n_elements)
    wn2 = order_stiffness(p.s_f, p.s_n, orders, n_elements, p.s_b)
    wn = np.sqrt(np.maximum(wn2, 0.0))
    zeta = 0.5 * order_damping(p.d_f, p.d_n, orders, n_elements) / np.maximum(wn, 1e-12)
    return wn / (2.0 * math.pi), zeta
