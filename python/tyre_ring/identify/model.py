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

from .. import _core
from .._typing import ComplexArray, FloatArray
from ..dispersion import order_damping, order_stiffness, order_weights, sin2
from ..model import Tyre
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
    """A hit's H1 through the channels' weights, and (for the Jacobian) its derivatives by each
    stiffness and damping parameter, before the channels' skew ``shift``."""

    value: ComplexArray  # (n_freq, n_channels)
    partials: ComplexArray  # (n_partials, n_freq, n_channels), the order of `partial_names`
    partial_names: tuple[str, ...]
    shift: ComplexArray  # (n_freq,) e^{−iω·skew}
    omega: FloatArray


#: Each stiffness's and damping's factor on the order's ω_n² or c_n/m (:mod:`tyre_ring.dispersion`):
#: ω_n² = S_f/m + 4 sin² S_n/m + 16 sin⁴ S_b/m, c_n/m = D_f/m + 4 sin² D_n/m.
_STIFFNESS_POWERS = {"s_f": 0, "s_n": 1, "s_b": 2}
_DAMPING_POWERS = {"d_f": 0, "d_n": 1}


def _terms(
    p: FitParams,
    hit: _Hit,
    band: npt.NDArray[np.bool_],
    n_elements: int,
    weights: FloatArray,
    partials: tuple[str, ...] = (),
) -> _Terms:
    """The ring's H1 of the truncated record, summed over the orders with ``weights`` (n_channels,
    n_orders), and its derivatives by the ``partials`` (stiffness and damping fields). The full
    response's is g·(iω)^k/(ω_n² − ω² + iωc_n/m) with g = 1/m
    (:func:`tyre_ring.dispersion.order_response`); a record stops before the tyre has rung out, so the
    part after its end is subtracted: after the pulse each order rings freely, x(t) = Σ_p A_p e^{pt}
    over its two poles p = −c_n/2m ± iQ, with A_p = g R_p L(p), residue R_p = p^k/(2iQ) and
    L(p) = ∫f(s)e^{−ps}ds of the measured force; its samples k ≥ n sum to A_p e^{pnΔ}/(1 − e^{(p−iω)Δ})
    on the n-point FFT's bins (e^{−iωnΔ} = 1), divided by the force's spectrum F(ω). The per-order
    constants are formed here; the loop over bins and orders and the sum over orders run in the kernel
    (``rust/core/src/radial_frf.rs``, whose docstring gives the partials)."""
    orders, _ = order_weights(n_elements)
    wn2 = order_stiffness(p.s_f, p.s_n, orders, n_elements, p.s_b)
    beta = order_damping(p.d_f, p.d_n, orders, n_elements)
    w = 2.0 * np.pi * hit.frequency_hz[band]
    k = _POWER[hit.quantity]

    q = np.sqrt((wn2 - 0.25 * beta**2).astype(np.complex128))
    q = np.where(np.abs(q) < 1e-9, 1e-9, q)
    big_q = np.stack([q, -q], axis=1)  # (O, 2)
    poles = -0.5 * beta[:, np.newaxis] + 1j * big_q
    dt = 1.0 / hit.fs
    nz = np.flatnonzero(hit.force)
    n_t = hit.responses.shape[0] * dt
    # L(p)·e^{p n_t} as one sum of e^{p(n_t − t_k)} over the force's samples, and its lag-weighted sum
    # (d/dp): in the kernel by Horner's rule in e^{pΔ} from the latest sample back, whose exponents
    # have Re ≤ 0, so that it cannot overflow however strongly a trial damps
    first, last = (int(nz[0]), int(nz[-1])) if nz.size else (0, -1)
    index = np.arange(last, first - 1, -1)
    force = hit.force[index] * dt
    moments = np.empty((poles.size, 2), dtype=np.complex128)
    _core.radial_force_sums(poles.ravel(), force, (n_t - index * dt) * force, n_t - last * dt, dt, moments)
    moments = moments.reshape(*poles.shape, 2)
    laplace_end = moments[..., 0]  # (O, 2)
    amp = p.inverse_mass * poles**k / (2j * big_q) * laplace_end  # (O, 2)
    slope: ComplexArray | None = None
    if partials:
        # d ln(A_p)/dp at fixed Q; a trial damped so strongly that its tail underflowed has no tail
        # to differentiate
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            ratio = moments[..., 1] / laplace_end
        ratio = np.where(np.isfinite(ratio), ratio, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = np.asarray(np.where(np.abs(poles) > 0, k / poles, 0.0) + ratio, np.complex128).ravel()
    s2 = sin2(orders, n_elements)
    by_power = {n: np.asarray(weights * (4.0 * s2) ** n, dtype=np.float64) for n in range(3)}
    stiffness = tuple(name for name in partials if name in _STIFFNESS_POWERS)
    damping = tuple(name for name in partials if name in _DAMPING_POWERS)

    def stack(names: tuple[str, ...], powers: dict[str, int]) -> FloatArray:
        return np.stack([by_power[powers[n]] for n in names]) if names else np.zeros((0, *weights.shape))

    out = np.empty((1 + len(stiffness) + len(damping), w.size, weights.shape[0]), dtype=np.complex128)
    _core.radial_truncated_frf(
        w,
        np.exp(-1j * w * dt),
        1.0 / hit.force_spectrum[band],
        wn2,
        beta,
        big_q.ravel(),
        np.exp(poles * dt).ravel(),
        amp.ravel(),
        float(p.inverse_mass),
        k,
        dt,
        np.ascontiguousarray(weights, dtype=np.float64),
        stack(stiffness, _STIFFNESS_POWERS),
        stack(damping, _DAMPING_POWERS),
        out,
        slope,
    )
    return _Terms(out[0], out[1:], stiffness + damping, np.exp(-1j * w * p.skew), w)


def _shape_matrix(angles: FloatArray, n_elements: int) -> FloatArray:
    orders, weights = order_weights(n_elements)
    return np.asarray(weights * np.cos(np.outer(angles, orders)) / n_elements, dtype=np.float64)


def _model(
    p: FitParams, hit: _Hit, band: npt.NDArray[np.bool_], n_elements: int, shape: FloatArray | None = None
) -> ComplexArray:
    """The model's H1 (n_freq, n_channels) of the hit's truncated record; ``shape`` (n_channels,
    n_orders) replaces the ring's order-to-channel matrix (a subset of orders, or one at unit residue)."""
    t = _terms(p, hit, band, n_elements, _shape_matrix(hit.angles, n_elements) if shape is None else shape)
    return np.asarray(t.value * t.shift[:, np.newaxis], dtype=np.complex128)


def _model_jacobian(
    p: FitParams, hit: _Hit, band: npt.NDArray[np.bool_], n_elements: int, bending: bool
) -> tuple[ComplexArray, ComplexArray]:
    """The model's H1 and its derivatives by the parameter vector (:meth:`FitParams.vector`), (P, F, C)."""
    names = FitParams.fields(bending)
    through = tuple(n for n in names if n in _STIFFNESS_POWERS or n in _DAMPING_POWERS)
    t = _terms(p, hit, band, n_elements, _shape_matrix(hit.angles, n_elements), through)
    shift = t.shift[:, np.newaxis]
    h = t.value * shift
    row = {name: k for k, name in enumerate(t.partial_names)}

    def column(name: str) -> ComplexArray:
        match name:
            case "inverse_mass":
                return h / p.inverse_mass
            case "skew":
                return -1j * t.omega[:, np.newaxis] * h
            case _:
                return np.asarray(t.partials[row[name]] * shift, dtype=np.complex128)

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
