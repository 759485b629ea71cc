"""The in-plane ring's order-space closed forms against the time-stepped ring in Rust and each other."""

from __future__ import annotations

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring import inplane
from tyre_ring.errors import InvalidParameterError


def _ring(**changes: float) -> tr.RotatingTyre:
    base = dict(bending_stiffness=2.0, max_order=70, centrifugal_tension_share=0.0, diameter=0.632)
    return tr.RotatingTyre(**{**base, **changes})  # type: ignore[arg-type]


def test_radial_branch_is_the_kernels_lower_branch() -> None:
    ring = _ring(radial_damping=0.0, tangential_damping=0.0, belt_damping=0.0)
    orders = list(range(1, 13))
    kernel = ring.modes(0.0, orders=orders).forward_hz[:, 0]
    np.testing.assert_allclose(inplane.radial_branch_hz(ring, orders), kernel, rtol=1e-8)
    r, mu = ring.radius, ring.mass_per_length
    breathing = ring.radial_stiffness + (ring.membrane_stiffness - ring.pretension) / r**2
    np.testing.assert_allclose(inplane.radial_branch_hz(ring, [0]), np.sqrt(breathing / mu) / (2 * np.pi))


def test_point_frf_is_the_time_stepped_rings_spectrum() -> None:
    ring = _ring()
    impulse, dt = 1e-2, 1.0 / 8192
    run = ring.simulate(tr.Hammer(element=0, impulse=impulse), 1.0, speed=0.0, dt=dt, n_points=144)
    w = run.radial[:, [0, 18, 36, 72]]  # 0°, 45°, 90°, 180°
    measured = np.fft.rfft(w, axis=0) * dt / impulse  # the ring rests before the impulse at t = 0
    f = np.fft.rfftfreq(w.shape[0], dt)
    band = (f > 50.0) & (f < 1500.0)  # radial branch and the first membrane modes
    model = inplane.point_frf(ring, f[band], np.radians([0.0, 45.0, 90.0, 180.0]), "receptance")
    # the kernel's hammer carries Lanczos σ-factors (2.6 % at order 9 of 70): 1 % of the peak
    assert np.abs(measured[band] - model).max() < 0.01 * np.abs(model).max()


def test_point_frf_symmetry_and_quantities() -> None:
    ring = _ring()
    f = np.linspace(20.0, 600.0, 50)
    theta = np.radians([10.0, 77.0, 133.0])
    h = inplane.point_frf(ring, f, theta, "receptance")
    np.testing.assert_allclose(inplane.point_frf(ring, f, -theta, "receptance"), h)
    w = 2 * np.pi * f[:, None]
    np.testing.assert_allclose(inplane.point_frf(ring, f, theta, "mobility"), 1j * w * h)
    np.testing.assert_allclose(inplane.point_frf(ring, f, theta), -(w**2) * h)
    with pytest.raises(InvalidParameterError, match="quantity"):
        inplane.point_frf(ring, f, theta, "compliance")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="finite"):
        inplane.point_frf(ring, [np.nan], theta)
