"""The uniform ring's order space: the closed forms of each Fourier order (docs/physics.md §2).

A uniform ring's matrices are circulant, so Fourier order n = 0..N/2 (n waves round the tyre) is an
independent damped oscillator with

    stiffness  s_n = S_f + 4 S_n sin²(πn/N) + 16 S_b sin⁴(πn/N)
    damping    c_n = D_f + 4 D_n sin²(πn/N)

This module is the one place in the package that writes those formulas (and the footprint of the moving
load in order space); modal analysis, rolling, identification, plots and benchmarks call it. Every
function broadcasts over NumPy arrays, so a batch of tyres (parameters of shape (B, 1)) against orders of
shape (n,) gives (B, n) at once. The parameters may be absolute (N/m, N·s/m) or per unit mass (1/s²,
1/s): the formulas are linear in them. The Rust kernel has its own copy for its hot loops
(``rust/core/src/modal.rs``); tests hold the two equal.
"""

from __future__ import annotations

import math
from typing import Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from ._typing import ComplexArray, FloatArray
from .errors import InvalidParameterError
from .model import Tyre

__all__ = [
    "FrfQuantity",
    "footprint_coefficients",
    "force_for_depth",
    "order_damping",
    "order_frequency_hz",
    "order_response",
    "order_stiffness",
    "order_weights",
    "ring_frf",
    "sin2",
    "uniform_parameters",
]

#: What a frequency response relates to the force: displacement, velocity or acceleration.
FrfQuantity: TypeAlias = Literal["receptance", "mobility", "accelerance"]


def sin2(orders: npt.ArrayLike, n_elements: int) -> FloatArray:
    """sin²(πn/N) of each order n on a ring of N elements: the lattice's Laplacian eigenvalue over 4.

    Example:
        >>> sin2([0, 18, 36], 72).round(12).tolist()   # order 0, a quarter of N, N/2
        [0.0, 0.5, 1.0]
    """
    return np.asarray(np.sin(np.pi * np.asarray(orders, dtype=np.float64) / n_elements) ** 2)


def order_stiffness(
    s_f: npt.ArrayLike,
    s_n: npt.ArrayLike,
    orders: npt.ArrayLike,
    n_elements: int,
    s_b: npt.ArrayLike = 0.0,
) -> FloatArray:
    """Modal stiffness s_n = S_f + 4 S_n sin² + 16 S_b sin⁴ of each order (N/m, or 1/s² per mass).

    Example:
        >>> import numpy as np
        >>> order_stiffness(1.0, 1.0, [0, 36], 72).tolist()   # order 0: S_f; order N/2: S_f + 4 S_n
        [1.0, 5.0]
    """
    s2 = sin2(orders, n_elements)
    return np.asarray(
        np.asarray(s_f, dtype=np.float64)
        + 4.0 * np.asarray(s_n, dtype=np.float64) * s2
        + 16.0 * np.asarray(s_b, dtype=np.float64) * s2**2,
        dtype=np.float64,
    )


def order_damping(
    d_f: npt.ArrayLike, d_n: npt.ArrayLike, orders: npt.ArrayLike, n_elements: int
) -> FloatArray:
    """Modal damping c_n = D_f + 4 D_n sin² of each order (N·s/m, or 1/s per mass).

    Example:
        >>> order_damping(2.0, 1.0, [0, 36], 72).tolist()   # order 0: D_f; order N/2: D_f + 4 D_n
        [2.0, 6.0]
    """
    d_f, d_n = np.asarray(d_f, dtype=np.float64), np.asarray(d_n, dtype=np.float64)
    return np.asarray(d_f + 4.0 * d_n * sin2(orders, n_elements), dtype=np.float64)


def order_frequency_hz(
    s_f_per_mass: npt.ArrayLike,
    s_n_per_mass: npt.ArrayLike,
    orders: npt.ArrayLike,
    n_elements: int,
    s_b_per_mass: npt.ArrayLike = 0.0,
) -> FloatArray:
    """Undamped eigenfrequency √(s_n/m)/2π of each order, Hz, from the stiffnesses per unit mass
    (1/s²); a negative modal stiffness (an unphysical fit) gives 0.

    Example:
        >>> round(float(order_frequency_hz(4 * math.pi**2 * 100.0**2, 0.0, 5, 72)[()]), 6)
        100.0
    """
    s = order_stiffness(s_f_per_mass, s_n_per_mass, orders, n_elements, s_b_per_mass)
    return np.asarray(np.sqrt(np.maximum(s, 0.0)) / (2.0 * math.pi), dtype=np.float64)


def order_weights(n_elements: int) -> tuple[npt.NDArray[np.int64], FloatArray]:
    """Orders 0..N/2 and their weight in a real band-limited sum over the ring: 2 for the ± pairs,
    1 for order 0 and (N even) order N/2.

    Example:
        >>> orders, weights = order_weights(6)
        >>> orders.tolist(), weights.tolist()   # the weights count the N = 6 degrees of freedom
        ([0, 1, 2, 3], [1.0, 2.0, 2.0, 1.0])
    """
    k = np.arange(n_elements // 2 + 1)
    w = np.full(k.shape, 2.0)
    w[0] = 1.0
    if n_elements % 2 == 0:
        w[-1] = 1.0
    return k, w


def footprint_coefficients(n_elements: int, half_angle: float, orders: npt.ArrayLike) -> FloatArray:
    """Fourier coefficients P_k of a unit raised-cosine footprint on N elements (force per element
    p(ψ) = −(1 + cos(πψ/h))/2 · Δθ/h, pushing inward, summing to 1 N):
    P_k = −sinc(kh/π) / (N(1 − (kh/π)²)), h the patch's half angle in rad.

    Example:
        >>> # order 0 is the mean force per element, −1/N; kh = π is the removable singularity, −1/(2N)
        >>> (footprint_coefficients(72, 0.2, [0, math.pi / 0.2]) * 72).round(12).tolist()
        [-1.0, -0.5]
    """
    u = np.asarray(orders, dtype=np.float64) * half_angle / math.pi
    denom = 1.0 - u**2
    near = np.abs(denom) < 1e-9
    value = np.where(near, 0.5, np.sinc(u) / np.where(near, 1.0, denom))
    return np.asarray(-value / n_elements, dtype=np.float64)


def uniform_parameters(tyre: Tyre, why: str) -> tuple[float, float, float, float, float]:
    """(mass, S_f, S_n, D_f, D_n) of a uniform tyre; a non-uniform one is refused with ``why``.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> mass, s_f, s_n, d_f, d_n = uniform_parameters(tyre, "needs a uniform tyre")
        >>> (mass, s_n) == (tyre.mass, tyre.s_n)   # a uniform tyre stores its parameters as numbers
        True
    """
    try:
        return (
            tyre.uniform_value("mass"),
            tyre.uniform_value("s_f"),
            tyre.uniform_value("s_n"),
            tyre.uniform_value("d_f"),
            tyre.uniform_value("d_n"),
        )
    except InvalidParameterError:
        raise InvalidParameterError(why) from None


def force_for_depth(tyre: Tyre, depth: float, half_angle: float) -> float:
    """The raised-cosine footprint's total force, N, whose static deflection at the contact centre is
    ``depth`` m on a uniform tyre, for a patch of half angle ``half_angle`` rad.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> 100 < force_for_depth(tyre, 0.005, 0.18) < 10_000
        True
    """
    _, s_f, s_n, _, _ = uniform_parameters(
        tyre, "the footprint force for a depth needs a uniform tyre: give MovingLoad(load=...) in N"
    )
    n = tyre.n_elements
    k, w = order_weights(n)
    stiffness = order_stiffness(s_f, s_n, k, n, tyre.s_b)
    centre = float(np.sum(w * footprint_coefficients(n, half_angle, k) / stiffness))
    return depth / -centre


def ring_frf(
    frequency_hz: npt.ArrayLike,
    angles: npt.ArrayLike,
    n_elements: int,
    s_f_per_mass: float,
    s_n_per_mass: float,
    *,
    s_b_per_mass: float = 0.0,
    d_f_per_mass: float = 0.0,
    d_n_per_mass: float = 0.0,
    damping_ratios: npt.ArrayLike | None = None,
    mass: float = 1.0,
    quantity: FrfQuantity = "accelerance",
) -> ComplexArray:
    """The uniform ring's frequency response from a force on one element to the motion of others,
    in closed form: a sum over the orders n = 0..N/2 (docs/physics.md §2).

    A force F on element j moves element i by X = H F with the receptance

        H(ω) = 1/(N m) · Σ_n w_n cos(n(θ_i − θ_j)) / (ω_n² − ω² + 2iζ_n ω_n ω)

    where w_n are the :func:`order_weights` (2 for the cosine/sine pairs, 1 for n = 0 and N/2),
    ω_n² = s_n/m the order's stiffness per mass and 2ζ_nω_n = c_n/m its damping per mass (from
    ``d_f_per_mass``, ``d_n_per_mass``, or ``damping_ratios`` ζ_n given per order 0..N/2). Each order
    carries 1/(N m) of the driving point's flexibility: the magnitude fixes the mass. Mobility is
    iωH and accelerance −ω²H. Sign convention: that of numpy's and scipy's FFT (a record's spectrum
    is Σ x_k e^{−iωt_k}, so d/dt is iω), the one :func:`tyre_ring.signal.frf` measures H1 in; a
    force pushing outward (positive) gives a positive receptance at low frequency.

    Args:
        frequency_hz: (n_freq,) frequencies, Hz.
        angles: (n_points,) angles θ_i − θ_j of the responding points from the force, rad
            (element i at 2πi/N).
        n_elements: N.
        s_f_per_mass, s_n_per_mass, s_b_per_mass: S_f/m, S_n/m, S_b/m, 1/s².
        d_f_per_mass, d_n_per_mass: D_f/m, D_n/m, 1/s (ignored where ``damping_ratios`` is given).
        damping_ratios: ζ_n of each order 0..N/2 (N/2 + 1 values), or None.
        mass: element mass m, kg.
        quantity: ``"receptance"`` (m/N), ``"mobility"`` (m/s/N) or ``"accelerance"`` (m/s²/N).

    Returns:
        (n_freq, n_points) complex.

    Example:
        >>> # without links (S_n = 0) each element is its own oscillator: 1/(S_f − mω²) at the hit, 0 beside
        >>> theta = [0.0, 2 * math.pi * 5 / 72]
        >>> h = ring_frf([10.0], theta, 72, 1.0e5, 0.0, mass=0.05, quantity="receptance")
        >>> w = 2 * math.pi * 10.0
        >>> bool(np.isclose(h[0, 0].real, 1 / (0.05 * 1.0e5 - 0.05 * w**2))), bool(abs(h[0, 1]) < 1e-18)
        (True, True)
    """
    if quantity not in ("receptance", "mobility", "accelerance"):
        raise InvalidParameterError(
            f"quantity must be 'receptance', 'mobility' or 'accelerance', got {quantity!r}"
        )
    if not (math.isfinite(mass) and mass > 0):
        raise InvalidParameterError(f"mass = {mass!r} kg must be positive")
    orders, weights = order_weights(n_elements)
    omega = 2.0 * math.pi * np.asarray(frequency_hz, dtype=np.float64).ravel()
    theta = np.asarray(angles, dtype=np.float64).ravel()
    omega_n2 = order_stiffness(s_f_per_mass, s_n_per_mass, orders, n_elements, s_b_per_mass)
    if damping_ratios is None:
        two_sigma = order_damping(d_f_per_mass, d_n_per_mass, orders, n_elements)
    else:
        zeta = np.asarray(damping_ratios, dtype=np.float64).ravel()
        if zeta.shape != orders.shape:
            raise InvalidParameterError(
                f"damping_ratios needs one ζ per order 0..{n_elements // 2} ({orders.size} values), "
                f"got {zeta.size}"
            )
        two_sigma = 2.0 * zeta * np.sqrt(np.maximum(omega_n2, 0.0))
    shape = weights * np.cos(np.outer(theta, orders)) / (n_elements * mass)  # (n_points, n_orders)
    per_order = order_response(omega, omega_n2, two_sigma, quantity)
    # real and imaginary parts apart: a complex-by-real matmul upcasts to a (threaded, slow) zgemm
    return np.asarray(per_order.real @ shape.T + 1j * (per_order.imag @ shape.T), dtype=np.complex128)


def order_response(
    omega: npt.ArrayLike,
    stiffness_per_mass: npt.ArrayLike,
    damping_per_mass: npt.ArrayLike,
    quantity: FrfQuantity = "receptance",
) -> ComplexArray:
    """Each order's response per unit modal force per unit mass: (iω)^k/(ω_n² − ω² + iω c_n/m), k = 0,
    1, 2 for receptance, mobility, accelerance; shape (n_freq, n_orders) for ``omega`` (rad/s) against
    the orders' ``stiffness_per_mass`` ω_n² (1/s²) and ``damping_per_mass`` c_n/m (1/s). The sign
    convention is :func:`ring_frf`'s.

    Example:
        >>> order_response([0.0], [4.0], [0.0]).tolist()   # static: 1/ω_n²
        [[(0.25+0j)]]
    """
    w = np.asarray(omega, dtype=np.float64).ravel()[:, np.newaxis]
    wn2 = np.asarray(stiffness_per_mass, dtype=np.float64).ravel()[np.newaxis, :]
    beta = np.asarray(damping_per_mass, dtype=np.float64).ravel()[np.newaxis, :]
    power = {"receptance": 0, "mobility": 1, "accelerance": 2}[quantity]
    return np.asarray((1j * w) ** power / (wn2 - w**2 + 1j * w * beta), dtype=np.complex128)
