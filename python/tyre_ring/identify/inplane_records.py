"""The second model: the in-plane flexible ring identified from hammer-test records (``model="in-plane"``),
and the choice between it and the radial ring by evidence (``model="auto"``).

The radial ring of the paper has no tangential motion and no membrane: a tyre whose lowest radial mode
is the rim translation (order 1) with no breathing mode beside it, whose residues carry tangential
motion, or whose records show the membrane branch, is not that ring. The in-plane ring
(:class:`tyre_ring.RotatingTyre` at rest: k_r, k_t, T₀, EA, EI, μ, damping) explains those; it is fitted
to the same hits' FRFs by :func:`tyre_ring.identify.inplane_fit.fit_inplane`, every channel of every
hit on the first hit's frequency axis at its angle from its own hit.

The critical speed of the result is the stationary picture's (the paper's): the lowest 2π f_n R/n of the
radial branch over orders 1..9. The fitted ring converts to a :class:`~tyre_ring.RotatingTyre` for
rolling predictions (:meth:`InPlaneIdentification.to_rotating_tyre`).

``auto`` fits both and compares them on the bins both fitted, by the Bayesian information criterion
(n ln(RSS/n) + k ln n, each channel scaled by its largest FRF): the lower wins, the other is reported.
A model whose fit does not hold (an :class:`~tyre_ring.IdentificationError`) cannot win.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from .._display import Field, fields_text
from .._typing import FloatArray
from ..errors import IdentificationError, InvalidParameterError
from ..inplane import point_frf, radial_branch_hz
from ..rotating import RotatingTyre
from .inplane_fit import PARAMETER_NAMES, InPlaneFit, _ring_of, fit_inplane
from .prepare import _Hit, bin_sigma

#: The in-plane fit holds when its relative residual is at most this (the true ring leaves 0.06-0.12 of
#: an export with 0.3 % noise; wrong order assignments 0.27-0.9) ...
MAX_INPLANE_RESIDUAL = 0.25
#: ... or at most this many times what the records' noise alone leaves (a single noisy hit) ...
NOISE_RESIDUAL_FACTOR = 1.5
#: ... but never more than this
MAX_NOISY_RESIDUAL = 0.45
#: FRFs whose noise alone leaves this share of them in the band are mostly noise: no fit holds there
MAX_NOISE_SHARE = 0.5
#: The fit's band ends above the peak of this order; when no fit holds, the others are tried in turn
#: (a band wider than the first only where the first band's fit did not show that the ring cannot
#: explain it: :func:`_wider_band_can_hold`).
RETRY_TOP_ORDERS = (12, 8, 16)
#: The orders whose wave speeds give the critical speed (the stationary picture's, as the paper's).
CRITICAL_ORDERS = tuple(range(1, 10))
#: The relative step of the finite differences that carry the standard errors to the critical speed.
SPEED_PROBE_STEP = 1e-4
#: Parameters whose bound is a physical answer, not a failure: no bending, no belt damping.
MAY_SIT_ON_ZERO = ("bending_stiffness/mu", "belt_damping/mu")


def stationary_critical_speed(ring: RotatingTyre, orders: tuple[int, ...] = CRITICAL_ORDERS) -> float:
    """The lowest wave speed 2π f_n R/n of the ring's radial branch over ``orders``, m/s.

    Example:
        >>> round(stationary_critical_speed(RotatingTyre(centrifugal_tension_share=0.0)) * 3.6)
        196
    """
    n = np.asarray(orders, dtype=np.float64)
    return float(np.min(2.0 * np.pi * radial_branch_hz(ring, list(orders)) * ring.radius / n))


@dataclass(frozen=True)
class ModelComparison:
    """Both models on the bins both fitted (``model="auto"``).

    Attributes:
        chosen: ``"radial"`` or ``"in-plane"``.
        bic: {model: its BIC} (absent where that model's fit did not hold).
        critical_speed_kmh: {model: its critical speed, km/h}.
        failures: {model: why its fit did not hold}.
        n_bins: the complex bins compared.

    Example:
        >>> c = ModelComparison("radial", {"radial": -4979.0, "in-plane": -4263.0}, n_bins=412)
        >>> c.chosen, min(c.bic, key=c.bic.get)
        ('radial', 'radial')
    """

    chosen: str
    bic: dict[str, float] = field(default_factory=dict)
    critical_speed_kmh: dict[str, float] = field(default_factory=dict)
    failures: dict[str, str] = field(default_factory=dict)
    n_bins: int = 0

    def to_json(self) -> dict[str, object]:
        return {
            "chosen": self.chosen,
            "bic": dict(self.bic),
            "critical_speed_kmh": dict(self.critical_speed_kmh),
            "failures": dict(self.failures),
            "n_bins": self.n_bins,
        }


@dataclass(frozen=True, eq=False, repr=False)
class InPlaneIdentification:
    """The in-plane ring identified from records.

    Attributes:
        ring: the fitted ring (``centrifugal_tension_share`` 0: at rest the data cannot tell the share).
        fit: the fit itself (parameters, standard errors, band, residual).
        orders: the orders of ``radial_branch_hz``, 0..9.
        radial_branch_hz: the fitted ring's radial-branch frequencies, Hz.
        critical_speed: the stationary picture's critical speed, m/s (:func:`stationary_critical_speed`).
        critical_speed_error: its standard error from the fit's, m/s.
        sources: the files (or "records") of the hits fitted.
        message: a sentence for a person.
        model_comparison: with ``model="auto"``, both models' evidence.
        critical_speed_model_form: (lowest, highest) critical speed over the models that fit, m/s
            (with ``model="auto"``; else this answer's own).

    Example (an analyser's export of the in-plane ring itself, from its closed form):
        >>> import numpy as np, tyre_ring as tr
        >>> truth = tr.RotatingTyre(bending_stiffness=2.0, max_order=40, centrifugal_tension_share=0.0)
        >>> f = np.arange(0.0, 800.0, 1.0)
        >>> angles = [0.0, 45.0, 90.0, 180.0]
        >>> h = tr.inplane.point_frf(truth, f, np.radians(angles))
        >>> export = tr.io.Records([
        ...     tr.io.Record(f"acc {k}", f, h[:, k], kind="frf", unit="(m/s^2)/N", abscissa_unit="Hz",
        ...                  node=k + 1, reference="hammer", reference_node=9) for k in range(4)])
        >>> fit = tr.identify_records(export, diameter=truth.diameter, model="in-plane",
        ...                           sensor_angles_deg=angles, hit_angle_deg=0.0)
        >>> round(fit.critical_speed_kmh), round(stationary_critical_speed(truth) * 3.6)
        (219, 219)
    """

    ring: RotatingTyre
    fit: InPlaneFit
    orders: tuple[int, ...]
    radial_branch_hz: FloatArray
    critical_speed: float
    critical_speed_error: float
    sources: tuple[str, ...]
    message: str
    model_comparison: ModelComparison | None = None
    critical_speed_model_form: tuple[float, float] = (math.nan, math.nan)

    model = "in-plane"

    @property
    def critical_speed_kmh(self) -> float:
        """The critical speed, km/h."""
        return 3.6 * self.critical_speed

    def save(self, path: str | Path) -> Path:
        """Write the fitted ring as TOML, table ``[rotating_tyre]`` of :class:`~tyre_ring.RotatingTyre`'s
        fields (SI): ``tr.RotatingTyre(**tomllib.load(f)["rotating_tyre"])`` reads it back."""
        import tomli_w

        ring = self.ring
        data = {
            f.name: getattr(ring, f.name)
            for f in fields(ring)
            if f.name != "name" and getattr(ring, f.name) is not None
        }
        out = Path(path)
        out.write_text(tomli_w.dumps({"rotating_tyre": data}), encoding="utf-8")
        return out

    def to_rotating_tyre(self) -> RotatingTyre:
        """The fitted ring, for rolling predictions (``ring.replace(centrifugal_tension_share=...)``)."""
        return self.ring

    def to_json(self) -> dict[str, object]:
        """JSON-ready keys of ``tyre-ring identify --records ... --model in-plane --json``."""

        def num(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None

        fit = self.fit
        out: dict[str, object] = {
            "model": "in-plane",
            "orders": list(self.orders),
            "radial_branch_hz": [num(f) for f in self.radial_branch_hz],
            "critical_speed_kmh": num(self.critical_speed_kmh),
            "critical_speed_interval_kmh": {
                "noise": [
                    num(3.6 * (self.critical_speed - self.critical_speed_error)),
                    num(3.6 * (self.critical_speed + self.critical_speed_error)),
                ],
                "model_form": [num(3.6 * v) for v in self.critical_speed_model_form],
            },
            "parameters": {name: num(v) for name, v in zip(fit.names, fit.parameters, strict=True)},
            "standard_errors": {name: num(v) for name, v in zip(fit.names, fit.standard_errors, strict=True)},
            "ring": {
                "diameter_m": self.ring.diameter,
                "mass_per_length_kg_m": self.ring.mass_per_length,
                "pretension_n": self.ring.pretension,
                "membrane_stiffness_n": self.ring.membrane_stiffness,
                "bending_stiffness_nm2": self.ring.bending_stiffness,
                "radial_stiffness_n_m2": self.ring.radial_stiffness,
                "tangential_stiffness_n_m2": self.ring.tangential_stiffness,
            },
            "fixed": list(fit.fixed),
            "band_hz": [num(f) for f in fit.band_hz],
            "fit_rms": num(fit.rms_relative_residual),
            "files": list(self.sources),
            "message": self.message,
        }
        if self.model_comparison is not None:
            out["model_comparison"] = self.model_comparison.to_json()
        return out

    def _summary(self) -> str:
        rows: list[Field] = [
            ("critical speed", self.critical_speed_kmh, ".1f", "km/h (stationary picture, orders 1-9)"),
            ("EA", self.ring.membrane_stiffness, ".4g", "N"),
            ("EI", self.ring.bending_stiffness, ".4g", "N·m²"),
            ("T₀", self.ring.pretension, ".4g", "N"),
            ("k_r", self.ring.radial_stiffness, ".4g", "N/m²"),
            ("k_t", self.ring.tangential_stiffness, ".4g", "N/m²"),
            ("μ", self.ring.mass_per_length, ".4g", "kg/m"),
        ]
        return fields_text("InPlaneIdentification", rows)

    def __repr__(self) -> str:
        return self._summary()


def _channels(hits: list[_Hit]) -> tuple[FloatArray, np.ndarray, FloatArray, list[str]]:
    """Every channel of the hits on the first hit's frequency axis: (f, H, angles, notes)."""
    first = hits[0]
    same = [h for h in hits if h.frequency_hz.size == first.frequency_hz.size
            and np.allclose(h.frequency_hz, first.frequency_hz) and h.quantity == first.quantity]  # fmt: skip
    notes = [
        f"{h.source}: left out of the in-plane fit (another frequency axis or quantity than {first.source})"
        for h in hits
        if h not in same
    ]
    h1 = np.concatenate([h.h1 for h in same], axis=1)
    angles = np.concatenate([h.angles for h in same])
    keep = first.frequency_hz > 0
    return first.frequency_hz[keep], h1[keep], angles, notes


def _judge(
    fit: InPlaneFit, hits: list[_Hit], diameter: float
) -> tuple[list[str], float, float, dict[str, object]]:
    """What keeps a fit from holding (empty: it holds), its critical speed and error, m/s, the evidence."""
    v_cr = stationary_critical_speed(fit.ring)
    v_err = _speed_error(fit, diameter)
    evidence: dict[str, object] = {
        "model": "in-plane",
        "fit_rms": fit.rms_relative_residual,
        "on_bound": list(fit.on_bound),
        "band_hz": list(fit.band_hz),
        "critical_speed_kmh": 3.6 * v_cr,
    }
    bounded = [name for name in fit.on_bound if name not in MAY_SIT_ON_ZERO]
    problems = []
    if not fit.success:
        problems.append("the fit did not converge")
    noise = _noise_share(hits, fit.band_hz)
    limit = _residual_limit(noise)
    evidence["noise_share"] = noise
    if noise > MAX_NOISE_SHARE:
        problems.append(
            f"the FRFs in its band are mostly noise (the records' noise alone leaves {100 * noise:.0f} % "
            "of them)"
        )
    elif fit.rms_relative_residual > limit:
        problems.append(
            f"its residual is {100 * fit.rms_relative_residual:.0f} % of the FRFs (at most "
            f"{100 * limit:.0f} % for a fit that holds; the noise alone leaves {100 * noise:.0f} %)"
        )
    if bounded:
        problems.append(f"{', '.join(bounded)} sit on a bound")
    if not (math.isfinite(v_cr) and math.isfinite(v_err)) or v_err >= v_cr:
        problems.append(f"the critical speed {3.6 * v_cr:.4g} ± {3.6 * v_err:.2g} km/h is not determined")
    return problems, v_cr, v_err, evidence


def _residual_limit(noise_share: float) -> float:
    """The largest relative residual of a fit that holds, given the share the records' noise alone
    leaves of the FRFs in its band.

    Example:
        >>> _residual_limit(0.0), round(_residual_limit(0.2), 6), _residual_limit(0.4)
        (0.25, 0.3, 0.45)
    """
    return max(MAX_INPLANE_RESIDUAL, min(NOISE_RESIDUAL_FACTOR * noise_share, MAX_NOISY_RESIDUAL))


def _wider_band_can_hold(first: InPlaneFit, hits: list[_Hit]) -> bool:
    """Whether a band wider than the first attempt's is worth a fit: not when that fit, with the same
    weights and starts, converged and still left more than a holding fit may of the FRFs in its band
    (the ring at its optimum does not explain the peaks up to order ``RETRY_TOP_ORDERS[0]``, and the
    wider band holds every one of them). A first fit that did not converge (the optimiser stopped in
    the band's many peaks), or that was refused only for a bound or an undetermined speed, leaves the
    wider band to be tried."""
    limit = _residual_limit(_noise_share(hits, first.band_hz))
    return not (first.success and first.rms_relative_residual > limit)


def _channel_sigma(hits: list[_Hit], usable: np.ndarray) -> np.ndarray | None:
    """(n_usable, n_channels) standard error of every channel's bins on the first hit's axis, or None."""
    first = hits[0]
    same = [h for h in hits if h.frequency_hz.size == first.frequency_hz.size and h.quantity == first.quantity
            and np.allclose(h.frequency_hz, first.frequency_hz)]  # fmt: skip
    sigmas = [bin_sigma(h) for h in same]
    if any(s is None for s in sigmas):
        return None
    keep = first.frequency_hz > 0
    full = np.concatenate([s for s in sigmas if s is not None], axis=1)[keep]
    return np.asarray(full[usable], dtype=np.float64)


def _noise_share(hits: list[_Hit], band_hz: tuple[float, float]) -> float:
    """√(Σσ²/Σ|H|²) over the band: the relative residual the records' noise alone leaves (0 unknown)."""
    num = den = 0.0
    for hit in hits:
        sigma = bin_sigma(hit)
        if sigma is None:
            return 0.0
        band = (hit.frequency_hz >= band_hz[0]) & (hit.frequency_hz <= band_hz[1])
        num += float(np.sum(sigma[band] ** 2))
        den += float(np.sum(np.abs(hit.h1[band]) ** 2))
    return math.sqrt(num / den) if den > 0 else 0.0


def _speed_error(fit: InPlaneFit, diameter: float) -> float:
    """The critical speed's standard error from the parameters' (uncorrelated, finite differences)."""
    p = np.asarray(fit.parameters, dtype=np.float64)
    v0 = stationary_critical_speed(_ring_of(p, diameter, fit.ring.max_order))
    var = 0.0
    for j, sigma in enumerate(fit.standard_errors):
        if not (math.isfinite(sigma) and sigma > 0 and p[j] != 0):
            continue
        q = p.copy()
        q[j] *= 1.0 + SPEED_PROBE_STEP
        dv = (stationary_critical_speed(_ring_of(q, diameter, fit.ring.max_order)) - v0) / (
            SPEED_PROBE_STEP * p[j]
        )
        var += (dv * sigma) ** 2
    return math.sqrt(var) if var > 0 else (0.0 if fit.standard_errors.size else math.nan)


def _identify_inplane(
    hits: list[_Hit], diameter: float, fmax_hz: float | None, top_hz: float
) -> InPlaneIdentification:
    """The in-plane ring fitted to the hits; raises :class:`~tyre_ring.IdentificationError` when the fit
    does not hold (residual past :data:`MAX_INPLANE_RESIDUAL`, a parameter on a bound that is not a
    physical zero, no convergence, the critical speed undetermined)."""
    f, h1, angles, notes = _channels(hits)
    usable = f <= top_hz  # the fit's own band stops at the order-12 peak unless fmax_hz asks for more
    where = hits[0].source
    # its own weights first (reweighted by the residual: the coherence's can starve its start of the
    # peaks), then the records' noise where that is known, then other bands, until one holds
    sigma = _channel_sigma(hits, usable)
    attempts: list[tuple[np.ndarray | None, int]] = [(None, top) for top in RETRY_TOP_ORDERS[:1]]
    if sigma is not None:
        attempts.append((1.0 / sigma, RETRY_TOP_ORDERS[0]))
    attempts += [(None, top) for top in RETRY_TOP_ORDERS[1:]]
    tried: list[tuple[InPlaneFit, list[str], float, float, dict[str, object]]] = []
    for weights, top_order in attempts:
        if tried and top_order > RETRY_TOP_ORDERS[0] and not _wider_band_can_hold(tried[0][0], hits):
            continue
        try:
            fit = fit_inplane(
                f[usable],
                h1[usable],
                angles,
                diameter,
                hits[0].quantity,
                weights=weights,
                fmax_hz=None if fmax_hz is None else min(top_hz, fmax_hz),
                top_order=top_order,
            )
        except InvalidParameterError as exc:
            # the arrays are checked already: what is left is the data's (no peaks to start from)
            raise IdentificationError(
                f"{where}: the in-plane ring cannot start: {exc}",
                reason="no radial-branch peaks to start the in-plane fit",
                evidence={"model": "in-plane"},
            ) from exc
        tried.append((fit, *_judge(fit, hits, diameter)))
        if not tried[-1][1]:
            break
    fit, problems, v_cr, v_err, evidence = min(
        tried, key=lambda t: (len(t[1]) > 0, t[0].rms_relative_residual)
    )
    ring = fit.ring
    if problems:
        raise IdentificationError(
            f"{where}: the in-plane ring does not fit: " + "; ".join(problems) + " (band "
            f"{fit.band_hz[0]:.0f}-{fit.band_hz[1]:.0f} Hz). Try the sensor angles and the hit position, "
            "more averages, or --fmax-hz",
            reason="the in-plane ring does not fit",
            evidence=evidence,
        )
    orders = tuple(range(fit.radial_branch_hz.size))
    parts = [
        f"the in-plane ring from {h1.shape[1]} channel(s) of {len(hits)} hit(s), {fit.band_hz[0]:.0f}-"
        f"{fit.band_hz[1]:.0f} Hz: rms residual {100 * fit.rms_relative_residual:.2g} % of the FRF",
        f"critical speed {3.6 * v_cr:.1f} ± {3.6 * v_err:.2g} km/h (stationary picture, orders 1-9; "
        "noise only)",
        "radial branch "
        + ", ".join(f"{n}: {fh:.1f}" for n, fh in zip(orders, fit.radial_branch_hz, strict=True))
        + " Hz",
        f"EA {ring.membrane_stiffness:.3g} N"
        + (" (held: the band does not determine it)" if "membrane_stiffness/mu" in fit.fixed else ""),
        *notes,
    ]
    return InPlaneIdentification(
        ring=ring,
        fit=fit,
        orders=orders,
        radial_branch_hz=np.asarray(fit.radial_branch_hz, dtype=np.float64),
        critical_speed=v_cr,
        critical_speed_error=v_err,
        sources=tuple(dict.fromkeys(h.source for h in hits)),
        message="; ".join(parts),
        critical_speed_model_form=(v_cr, v_cr),
    )


def _inplane_residual(
    result: InPlaneIdentification, hits: list[_Hit], bands: list[np.ndarray]
) -> tuple[float, int]:
    """Σ|H − H_model|² of the in-plane ring over ``bands``, each channel scaled by its largest FRF, and
    the number of complex bins."""
    rss, n = 0.0, 0
    for hit, band in zip(hits, bands, strict=True):
        if not np.any(band):
            continue
        model = point_frf(result.ring, hit.frequency_hz[band], hit.angles, hit.quantity)
        scale = 1.0 / np.maximum(np.abs(hit.h1[band]).max(axis=0), 1e-300)
        rss += float(np.sum(np.abs((hit.h1[band] - model) * scale) ** 2))
        n += int(model.size)
    return rss, n


def _bic(rss: float, n_bins: int, n_parameters: int) -> float:
    """n ln(RSS/n) + k ln n over n = 2·bins real residuals (real and imaginary parts)."""
    n = 2 * n_bins
    return float(n * math.log(max(rss, 1e-300) / n) + n_parameters * math.log(n)) if n > 0 else math.nan


__all__ = [
    "CRITICAL_ORDERS",
    "MAX_INPLANE_RESIDUAL",
    "PARAMETER_NAMES",
    "InPlaneIdentification",
    "ModelComparison",
    "stationary_critical_speed",
]
