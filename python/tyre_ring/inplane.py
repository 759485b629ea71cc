"""The in-plane flexible ring at rest, order by order: its natural frequencies and its point FRF.

The ring of :class:`tyre_ring.RotatingTyre` (docs/rotating.md, "The equations, order by order") with
Ω = 0: radial w and tangential v, membrane EA, bending EI, pre-tension T₀, foundation k_r, k_t. Each
Fourier order n is a 2×2 problem μü + C_n u̇ + K_n u = f with

    K_n = diag(k_r + (n² − 1)T₀/R², k_t) + EA/R² [[1, in], [−in, n²]] + EI/R⁴ [[n⁴, in³], [−in³, n²]]
    C_n = diag(c_r + c_b n²/R², c_t)

A radial point force F at θ = 0 is the load F/(πR)·(½ + Σ cos nθ) per length; its radial response
at angle θ is

    H(ω, θ) = Σ_n ε_n cos(nθ)/(2πR) · [(K_n − ω²μ + iωC_n)⁻¹]_ww,   ε_0 = 1, ε_n = 2,

exact for every order to ``max_order`` (the ww element is the same for ±n). This is the form an
identification evaluates at the sensors' true angles, continuous in θ; the time-stepped ring in Rust
(``RotatingTyre.simulate``) is its independent check (tests/test_inplane.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ._typing import ComplexArray, FloatArray
from .dispersion import FrfQuantity
from .errors import InvalidParameterError

if TYPE_CHECKING:
    from .rotating import RotatingTyre

__all__ = ["order_matrices", "point_frf", "point_weights", "radial_branch_hz"]

_POWER: dict[str, int] = {"receptance": 0, "mobility": 1, "accelerance": 2}


def order_matrices(ring: RotatingTyre, orders: npt.ArrayLike) -> tuple[ComplexArray, FloatArray]:
    """K_n (n_orders, 2, 2) complex Hermitian [N/m²] and C_n (n_orders, 2, 2) real [N·s/m²] at rest.

    Example:
        >>> import tyre_ring as tr
        >>> k, c = order_matrices(tr.RotatingTyre(), [0, 2])
        >>> k.shape, bool(np.allclose(k, np.conj(np.swapaxes(k, 1, 2))))
        ((2, 2, 2), True)
    """
    n = np.asarray(orders, dtype=np.float64).ravel()
    r = ring.radius
    ea, ei, t0 = ring.membrane_stiffness, ring.bending_stiffness, ring.pretension
    k = np.zeros((n.size, 2, 2), dtype=np.complex128)
    k[:, 0, 0] = ring.radial_stiffness + (n**2 - 1.0) * t0 / r**2 + ea / r**2 + ei * n**4 / r**4
    k[:, 1, 1] = ring.tangential_stiffness + ea * n**2 / r**2 + ei * n**2 / r**4
    k[:, 0, 1] = 1j * (ea * n / r**2 + ei * n**3 / r**4)
    k[:, 1, 0] = np.conj(k[:, 0, 1])
    c = np.zeros((n.size, 2, 2), dtype=np.float64)
    c[:, 0, 0] = ring.radial_damping + ring.belt_damping * n**2 / r**2
    c[:, 1, 1] = ring.tangential_damping
    return k, c


def radial_branch_hz(ring: RotatingTyre, orders: Sequence[int]) -> FloatArray:
    """Undamped natural frequency of the radial (flexural) branch of each order at rest [Hz]: for n ≥ 1
    the lower of the order's two modes (branch 0 of :meth:`RotatingTyre.modes`; order 1 is the rim
    translation), for n = 0 the breathing mode (w alone: order 0's other mode is the torsion v, which a
    radial accelerometer does not see).

    Example:
        >>> import tyre_ring as tr
        >>> ring = tr.RotatingTyre(radial_damping=0.0, tangential_damping=0.0, belt_damping=0.0)
        >>> f = radial_branch_hz(ring, [4])
        >>> bool(np.isclose(f[0], ring.modes(0.0, orders=[4]).forward_hz[0, 0]))
        True
    """
    n = np.asarray(orders, dtype=np.int64).ravel()
    k, _ = order_matrices(ring, n)
    lam = np.linalg.eigvalsh(k / ring.mass_per_length)[:, 0]
    lam = np.where(n == 0, k[:, 0, 0].real / ring.mass_per_length, lam)
    return np.asarray(np.sqrt(np.maximum(lam, 0.0)) / (2.0 * np.pi), dtype=np.float64)


def point_weights(orders: npt.ArrayLike, angles_rad: npt.ArrayLike, radius: float) -> FloatArray:
    """ε_n cos(nθ)/(2πR) of each order and angle (n_orders, n_angles): how a radial point force's
    per-order response adds up at the angle θ from it (ε_0 = 1, ε_n = 2).

    Example:
        >>> point_weights([0, 1], [0.0], 0.5).round(4).tolist()
        [[0.3183], [0.6366]]
    """
    n = np.asarray(orders, dtype=np.float64).ravel()
    theta = np.asarray(angles_rad, dtype=np.float64).ravel()
    weight = np.where(n == 0, 1.0, 2.0) / (2.0 * np.pi * radius)
    return np.asarray(np.cos(np.outer(n, theta)) * weight[:, None], dtype=np.float64)


def point_frf(
    ring: RotatingTyre,
    frequency_hz: npt.ArrayLike,
    angles_rad: npt.ArrayLike,
    quantity: FrfQuantity = "accelerance",
) -> ComplexArray:
    """The radial response at ``angles_rad`` from the hit to a radial point force [unit/N], orders
    0..``ring.max_order``: (n_freq, n_angles) complex.

    ``quantity`` is ``"receptance"`` (m/N), ``"mobility"`` ((m/s)/N) or ``"accelerance"``
    ((m/s²)/N), the response's k-th time derivative (iω)^k.

    Example:
        >>> import tyre_ring as tr
        >>> ring = tr.RotatingTyre()
        >>> f4 = radial_branch_hz(ring, [4])[0]
        >>> h = point_frf(ring, [f4], [0.0, np.pi / 8])   # order 4: antinode and node
        >>> bool(abs(h[0, 0]) > 4 * abs(h[0, 1]))
        True
    """
    if quantity not in _POWER:
        raise InvalidParameterError(f"quantity must be one of {sorted(_POWER)}, got {quantity!r}")
    f = np.asarray(frequency_hz, dtype=np.float64).ravel()
    theta = np.asarray(angles_rad, dtype=np.float64).ravel()
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(theta))):
        raise InvalidParameterError("frequency_hz and angles_rad must be finite")
    orders = np.arange(ring.max_order + 1)
    k, c = order_matrices(ring, orders)
    w = 2.0 * np.pi * f
    mu = ring.mass_per_length
    # [(K − ω²μ + iωC)⁻¹]_ww = (K_vv − ω²μ + iωC_vv) / det, per frequency and order
    kww = k[None, :, 0, 0] - (w**2)[:, None] * mu + 1j * w[:, None] * c[None, :, 0, 0]
    kvv = k[None, :, 1, 1] - (w**2)[:, None] * mu + 1j * w[:, None] * c[None, :, 1, 1]
    kwv = k[None, :, 0, 1]
    det = kww * kvv - kwv * np.conj(kwv)
    ww = kvv / det  # (n_freq, n_orders)
    h = ww @ point_weights(orders, theta, ring.radius)
    return np.asarray(h * (1j * w[:, None]) ** _POWER[quantity], dtype=np.complex128)
