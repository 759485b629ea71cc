"""The in-plane ring fitted to analyser FRF exports of in-plane rings it did not generate (issue 22's
ranges, virtual hammer tests of tests/inplane_cases.py: 5 averaged H1 hits, 0.3 % noise, 0.5 s records)."""

from __future__ import annotations

import numpy as np
import pytest
from inplane_cases import draw_ring, frf_export, issue_ring, radial_branch_critical_speed

import tyre_ring as tr
from tyre_ring import _core, inplane
from tyre_ring.errors import InvalidParameterError
from tyre_ring.identify import inplane_fit
from tyre_ring.identify.inplane_fit import PARAMETER_NAMES, fit_inplane

ORDERS = range(1, 10)


def _export(ring: tr.RotatingTyre, angles_deg: list[float]) -> tuple[np.ndarray, np.ndarray]:
    export = frf_export(ring, angles_deg, n_hits=5)
    frfs = [r for r in export if r.kind == "frf"]
    assert len(frfs) == len(angles_deg) and frfs[0].unit == "(m/s^2)/N"
    return np.asarray(frfs[0].abscissa), np.stack([np.asarray(r.values) for r in frfs], axis=1)


def _check(ring: tr.RotatingTyre, angles_deg: list[float]) -> None:
    f, h = _export(ring, angles_deg)
    fit = fit_inplane(f, h, np.radians(angles_deg), ring.diameter)
    truth = inplane.radial_branch_hz(ring, ORDERS)
    np.testing.assert_allclose(fit.radial_branch_hz[1:], truth, rtol=0.02)
    speed = radial_branch_critical_speed(fit.ring)
    assert speed == pytest.approx(radial_branch_critical_speed(ring), rel=0.03)
    # the band: from below order 1 past order 12
    assert fit.band_hz[0] < truth[0] and fit.band_hz[1] > inplane.radial_branch_hz(ring, [12])[0]
    assert fit.on_bound == () and fit.success
    # EA held at its start where the band does not determine it, else (the breathing mode in the band) fitted
    if fit.fixed == ():
        assert fit.ring.membrane_stiffness == pytest.approx(ring.membrane_stiffness, rel=0.05)
    else:
        assert fit.fixed == ("membrane_stiffness/mu",)
    # the truth itself leaves 0.06-0.12 here: the 0.3 % sensor noise, and ~4 % of the export's own processing
    assert fit.rms_relative_residual < 0.2
    assert fit.n_data == 2 * h.shape[1] * int(np.count_nonzero((f >= fit.band_hz[0]) & (f <= fit.band_hz[1])))
    se = dict(zip(fit.names, fit.standard_errors, strict=True))
    p = dict(zip(fit.names, fit.parameters, strict=True))
    for name in ("radial_stiffness/mu", "tangential_stiffness/mu", "pretension/mu", "1/mu"):
        assert 0 < se[name] < 0.05 * p[name]
    assert fit.ring.centrifugal_tension_share == 0.0 and fit.ring.max_order == 70


def test_the_issues_ring() -> None:
    _check(issue_ring(), [0.0, 45.0, 90.0, 180.0])


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_rings_of_the_issues_ranges(seed: int) -> None:
    _check(draw_ring(np.random.default_rng(seed)), [0.0, 45.0, 90.0, 180.0])


def test_sensors_off_any_grid() -> None:
    _check(draw_ring(np.random.default_rng(4)), [0.0, 37.5, 101.0, 180.0])


def test_a_wide_band_fits_the_membrane_stiffness() -> None:
    # the breathing mode (order 0, 1.39 kHz here) in the band: EA is determined; the radial band first
    ring = draw_ring(np.random.default_rng(0))
    f, h = _export(ring, [0.0, 45.0, 90.0, 180.0])
    fit = fit_inplane(f, h, np.radians([0.0, 45.0, 90.0, 180.0]), ring.diameter, fmax_hz=1500.0)
    assert fit.fixed == () and fit.band_hz[1] > inplane.radial_branch_hz(ring, [0])[0]
    assert fit.ring.membrane_stiffness == pytest.approx(ring.membrane_stiffness, rel=0.05)
    np.testing.assert_allclose(fit.radial_branch_hz[1:], inplane.radial_branch_hz(ring, ORDERS), rtol=0.02)


def test_a_noiseless_frf_gives_the_ring_back() -> None:
    truth = issue_ring(max_order=40)
    f = np.arange(30.0, 600.0, 0.5)
    angles = np.radians([0.0, 60.0, 150.0])
    h = inplane.point_frf(truth, f, angles, "mobility")
    fit = fit_inplane(f, h, angles, truth.diameter, quantity="mobility", max_order=40)
    for name in ("radial_stiffness", "tangential_stiffness", "pretension", "bending_stiffness"):
        assert getattr(fit.ring, name) == pytest.approx(getattr(truth, name), rel=2e-3)
    assert fit.ring.mass_per_length == pytest.approx(truth.mass_per_length, rel=1e-3)
    # from the truth itself as the start (per mass, 1/μ last): the same optimum
    start = [getattr(truth, n.split("/")[0]) / truth.mass_per_length for n in PARAMETER_NAMES[:-1]]
    again = fit_inplane(
        f, h, angles, truth.diameter, "mobility", start=[*start, 1 / truth.mass_per_length], max_order=40
    )
    np.testing.assert_allclose(again.radial_branch_hz, fit.radial_branch_hz, rtol=1e-4)


@pytest.mark.parametrize("weighted", [False, True])
def test_the_starts_ranked_at_their_tolerance_reach_the_converged_optimum(
    monkeypatch: pytest.MonkeyPatch, weighted: bool
) -> None:
    # the starts' fits stop at START_TOLERANCE (they only rank the starts); the best one then converges,
    # reweighted (weighted=False) or with the given weights: the same optimum as every start converged
    ring = draw_ring(np.random.default_rng(1))
    f, h = _export(ring, [0.0, 45.0, 90.0, 180.0])
    angles = np.radians([0.0, 45.0, 90.0, 180.0])
    weights = 1.0 / np.abs(h).max(axis=0) if weighted else None  # per channel, as given
    ranked = fit_inplane(f, h, angles, ring.diameter, weights=weights)
    monkeypatch.setattr(inplane_fit, "START_TOLERANCE", 1e-8)
    converged = fit_inplane(f, h, angles, ring.diameter, weights=weights)
    assert ranked.first_order == converged.first_order and ranked.fixed == converged.fixed
    assert ranked.success and converged.success
    free = converged.standard_errors > 0
    assert np.all(
        np.abs(ranked.parameters - converged.parameters)[free] < 0.05 * converged.standard_errors[free]
    )
    assert ranked.chi2 == pytest.approx(converged.chi2, rel=1e-4)


def test_weights_quantity_and_share() -> None:
    truth = issue_ring(max_order=40)
    f = np.arange(30.0, 600.0, 1.0)
    angles = np.radians([0.0, 45.0, 90.0, 180.0])
    h = inplane.point_frf(truth, f, angles, "receptance")
    # per-channel weights (n_ch,) as given, no reweighting; the share as asked, not fitted
    fit = fit_inplane(
        f, h, angles, truth.diameter, "receptance", weights=[1.0, 2.0, 2.0, 1.0], max_order=40,
        centrifugal_tension_share=None,
    )  # fmt: skip
    np.testing.assert_allclose(fit.radial_branch_hz[1:], inplane.radial_branch_hz(truth, ORDERS), rtol=1e-3)
    assert fit.ring.centrifugal_tension_share is None  # RotatingTyre's default share: 0.2 × the static one
    assert fit.ring.centrifugal_share == pytest.approx(0.2 * fit.ring.static_centrifugal_share)
    assert fit.rms_relative_residual < 1e-3 and not fit.at_bound
    with pytest.raises(InvalidParameterError, match="centrifugal_tension_share"):
        fit_inplane(f, h, angles, truth.diameter, "receptance", centrifugal_tension_share=2.0)


def test_the_kernels_compliance_is_the_formula() -> None:
    # rust/core/src/inplane_frf.rs against the formula in complex numpy: ww = d/(a d − x²),
    # ∂ww/∂a = −ww², ∂ww/∂d = −(x/det)², ∂ww/∂x = 2 x ww/det
    rng = np.random.default_rng(7)
    n_f, n_o = 50, 9
    omega = 2 * np.pi * np.linspace(20.0, 900.0, n_f)
    k_ww, k_vv, k_wv = (rng.uniform(1e5, 2e7, n_o) for _ in range(3))
    c_ww, c_vv = rng.uniform(10.0, 200.0, n_o), rng.uniform(0.0, 200.0, n_o)
    w = omega[:, None]
    a, d = k_ww - w**2 + 1j * w * c_ww, k_vv - w**2 + 1j * w * c_vv
    det = a * d - k_wv**2
    ww = d / det
    want = np.concatenate([-(ww**2), -((k_wv / det) ** 2), 2 * k_wv * ww / det], axis=1)
    buffers = [np.empty((n_f, n_o)), np.empty((n_f, n_o)), np.empty((n_f, 3 * n_o)), np.empty((n_f, 3 * n_o))]
    _core.inplane_compliance(omega, k_ww, k_vv, k_wv, c_ww, c_vv, *buffers[:2])
    np.testing.assert_allclose(buffers[0] + 1j * buffers[1], ww, rtol=1e-13, atol=1e-13 * np.abs(ww).max())
    alone = buffers[0].copy(), buffers[1].copy()
    _core.inplane_compliance(omega, k_ww, k_vv, k_wv, c_ww, c_vv, *buffers)
    assert np.array_equal(buffers[0], alone[0]) and np.array_equal(buffers[1], alone[1])
    np.testing.assert_allclose(
        buffers[2] + 1j * buffers[3], want, rtol=1e-12, atol=1e-13 * np.abs(want).max()
    )
    # bad input: an error, not a crash
    with pytest.raises(InvalidParameterError, match="one value per order"):
        _core.inplane_compliance(omega, k_ww[:-1], k_vv, k_wv, c_ww, c_vv, *buffers[:2])
    with pytest.raises(InvalidParameterError, match="ww_re has shape"):
        _core.inplane_compliance(omega, k_ww, k_vv, k_wv, c_ww, c_vv, buffers[2], buffers[1])
    # the right size in another shape would be filled in an order nobody reads
    with pytest.raises(InvalidParameterError, match=r"ww_im has shape \[9, 50\]"):
        _core.inplane_compliance(omega, k_ww, k_vv, k_wv, c_ww, c_vv, buffers[0], np.empty((n_o, n_f)))
    with pytest.raises(InvalidParameterError, match="partial_re has shape"):
        wrong = np.empty((3 * n_o, n_f))
        _core.inplane_compliance(omega, k_ww, k_vv, k_wv, c_ww, c_vv, *buffers[:2], wrong, buffers[3])
    with pytest.raises(InvalidParameterError, match="C-contiguous"):
        _core.inplane_compliance(omega, k_ww, k_vv, k_wv, c_ww, c_vv, buffers[2][:, ::3], buffers[1])
    with pytest.raises(InvalidParameterError, match="go together"):
        _core.inplane_compliance(omega, k_ww, k_vv, k_wv, c_ww, c_vv, *buffers[:3])
    with pytest.raises(InvalidParameterError, match="finite"):
        _core.inplane_compliance(np.full(n_f, np.nan), k_ww, k_vv, k_wv, c_ww, c_vv, *buffers[:2])
    with pytest.raises(InvalidParameterError, match="float64"):
        _core.inplane_compliance(omega.astype(np.float32), k_ww, k_vv, k_wv, c_ww, c_vv, *buffers[:2])


def test_bad_input() -> None:
    f = np.arange(10.0, 500.0, 1.0)
    angles = np.radians([0.0, 90.0])
    h = inplane.point_frf(issue_ring(max_order=30), f, angles)
    with pytest.raises(InvalidParameterError, match="angles"):
        fit_inplane(f, h, angles[:1], 0.632)
    with pytest.raises(InvalidParameterError, match="frf must be"):
        fit_inplane(f[:-1], h, angles, 0.632)
    with pytest.raises(InvalidParameterError, match="finite"):
        fit_inplane(f, np.where(f[:, None] > 100, np.nan, h), angles, 0.632)
    with pytest.raises(InvalidParameterError, match="diameter"):
        fit_inplane(f, h, angles, -1.0)
    with pytest.raises(InvalidParameterError, match="quantity"):
        fit_inplane(f, h, angles, 0.632, quantity="compliance")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="weights"):
        fit_inplane(f, h, angles, 0.632, weights=np.ones(3))
    with pytest.raises(InvalidParameterError, match="start"):
        fit_inplane(f, h, angles, 0.632, start=[1.0, 2.0])
    with pytest.raises(InvalidParameterError, match="increasing"):
        fit_inplane(f[::-1], h, angles, 0.632)
    # no modes: pure noise has no peaks to start from, and says so
    rng = np.random.default_rng(0)
    noise = rng.normal(size=h.shape) + 1j * rng.normal(size=h.shape)
    with pytest.raises(InvalidParameterError, match="peak"):
        fit_inplane(f, noise, angles, 0.632)
