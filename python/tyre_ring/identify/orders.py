"""Orders: which model order each measured peak is (by frequency), the modes' measured shapes (LSFD)
and their MAC against the model's, the orders a sensor arrangement cannot tell apart (aliases) and the
sensor positions that would.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from .._typing import ComplexArray, FloatArray
from ..dispersion import order_weights
from .model import FitParams, _model, _order_frequencies_hz, _shape_matrix
from .solve import _Problem

#: Model shapes with a MAC above this on the sensors are indistinguishable there (aliases).
ALIAS_MAC = 0.99
#: MACs within this of the best are a tie (exact aliases differ only by rounding).
MAC_TIE = 1e-9


def _match_orders(
    peaks_hz: FloatArray, p: FitParams, n_elements: int, resolution: float
) -> tuple[list[int], list[int]]:
    """Pair measured peaks with model orders by frequency (each order once); returns (peak index,
    order) of the pairs within a tolerance of 3 resolution cells or 3 half-power bandwidths."""
    f, zeta = _order_frequencies_hz(p, n_elements)
    gap = np.abs(peaks_hz[:, np.newaxis] - f[np.newaxis, :])
    tol = np.maximum(3.0 * resolution, 6.0 * zeta * f)[np.newaxis, :]
    # pairs beyond the tolerance cost the same, more than any set of pairs within it (so that a peak no
    # order explains does not push the others about); only peaks near some order take part
    near = np.flatnonzero(np.any(gap <= tol, axis=1))
    cost = np.where(gap[near] <= tol, gap[near], 1e9)
    sub, cols = linear_sum_assignment(cost)
    rows = near[sub]
    ok = gap[rows, cols] <= tol[0, cols]
    pairs = sorted(zip(rows[ok].tolist(), cols[ok].tolist(), strict=True))
    return [r for r, _ in pairs], [c for _, c in pairs]


def _lsfd_shapes(problem: _Problem, p: FitParams, orders: Sequence[int]) -> tuple[ComplexArray, FloatArray]:
    """Each listed order's complex residue at every channel of every hit, fitted linearly to the data
    with the fitted poles (LSFD): data − (model without these orders) = Σ_k r_k·φ_k, with φ_k the
    order's own term at unit shape. Scaled so that the model's residue is cos(n(θ − θ_hit))."""
    n_el = problem.n_elements
    all_orders, weights = order_weights(n_el)
    shapes: list[ComplexArray] = []
    angles: list[FloatArray] = []
    for hit, band in zip(problem.hits, problem.bands, strict=True):
        keep = np.ones(all_orders.size, dtype=bool)
        keep[list(orders)] = False
        shape_full = _shape_matrix(hit.angles, n_el)
        rest = _model(p, hit, band, n_el, shape_full * keep)
        data = hit.h1[band] - rest  # (F, C)
        basis = []
        for n in orders:
            unit = np.zeros((1, all_orders.size))
            unit[0, n] = weights[n] / n_el
            basis.append(_model(p, hit, band, n_el, unit)[:, 0])
        design = np.stack(basis, axis=1)  # (F, K)
        coef, *_ = np.linalg.lstsq(design, data, rcond=None)  # (K, C)
        shapes.append(np.asarray(coef.T, dtype=np.complex128))  # (C, K)
        angles.append(hit.angles)
    return np.concatenate(shapes, axis=0).T, np.concatenate(angles)  # (K, C_total), (C_total,)


def _mac(a: ComplexArray, b: FloatArray) -> float:
    den = float(np.real(np.vdot(a, a)) * np.dot(b, b))
    return float(abs(np.vdot(b, a)) ** 2 / den) if den > 0 else math.nan


def _pattern_order(macs: FloatArray, fallback: int) -> int:
    """The order whose model shape fits a measured shape best, given the MACs of every order 0..N/2:
    the lowest of those tied with the best (within `MAC_TIE`), so that rounding does not choose
    among exact aliases; `fallback` when no MAC is finite.

        >>> _pattern_order(np.array([0.2, 1.0 - 1e-15, 0.5, 1.0]), 3)
        1
        >>> _pattern_order(np.array([np.nan, np.nan]), 1)
        1
    """
    if not np.any(np.isfinite(macs)):
        return fallback
    best = float(np.nanmax(macs))
    return int(np.flatnonzero(macs >= best - MAC_TIE)[0])


def _alias_groups(angles: FloatArray, n_elements: int) -> FloatArray:
    """MAC between the model shapes cos(nθ) of every pair of orders 0..N/2 at the channels' angles."""
    orders, _ = order_weights(n_elements)
    phi = np.cos(np.outer(angles, orders))  # (C, O)
    gram = phi.T @ phi
    norm = np.sqrt(np.maximum(np.diag(gram), 1e-300))
    return np.asarray(gram**2 / np.outer(norm**2, norm**2), dtype=np.float64)


def _suggest(angles: FloatArray, pairs: list[tuple[int, int]], n_elements: int) -> tuple[int, ...]:
    """Sensor elements (from the hit) that tell every aliased pair apart: greedily, the element where the
    pairs' shapes differ most, until no pair is left."""
    chosen: list[int] = []
    left = list(pairs)
    while left and len(chosen) < 3:
        e = np.arange(n_elements)
        th = 2.0 * np.pi * e / n_elements
        gap = np.array([np.abs(np.cos(n * th) - np.cos(m * th)) for n, m in left])  # (P, E)
        best = int(np.argmax(gap.min(axis=0)))
        if gap[:, best].min() < 0.2:
            best = int(np.argmax(gap.sum(axis=0)))
        chosen.append(best)
        extra = np.append(angles, 2.0 * np.pi * np.array(chosen) / n_elements)
        mac = _alias_groups(extra, n_elements)
        left = [(n, m) for n, m in left if mac[n, m] > ALIAS_MAC]
    return tuple(chosen)


def _classes(pairs: set[tuple[int, int]]) -> list[list[int]]:
    """The connected groups of aliased order pairs, each sorted, lowest first."""
    groups: list[set[int]] = []
    for a, b in sorted(pairs):
        hit = [g for g in groups if a in g or b in g]
        merged = {a, b}.union(*hit)
        groups = [g for g in groups if g not in hit] + [merged]
    return sorted(sorted(g) for g in groups)
