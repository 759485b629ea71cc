"""The peaks path: a ring tyre from measured eigenfrequencies and, optionally, the hammer-hit delay.

The paper's method: "vary the parameters of the simulated model until the calculated time delay and
frequencies converge on the really measured values". For the uniform ring without bending each order is
one oscillator, f_n² = (a + 4b·sin²(πn/N))/(4π²) with a = S_f/m and b = S_n/m, so frequencies of known
orders fix (a, b) by least squares. Which measured peak is which order is usually not known (a sensor near
a node hides a mode; order 0, the breathing mode, is a mode too), so every increasing assignment of orders
to the peaks is tried and ranked. Different assignments can fit the frequencies comparably while implying
very different wave speeds, hence critical speeds: the measured delay from the hit point to the opposite
point decides between them, through each candidate's own simulated hammer run (one batched kernel call).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .._checks import integer
from .._display import Cell, Field, fields_html, fields_text, html_table, short_list, text_table
from .._typing import FloatArray
from ..dispersion import order_damping, order_frequency_hz, order_stiffness, sin2
from ..errors import InvalidParameterError
from ..modal import critical_speed
from ..model import Tyre
from ..simulate import Hammer
from .delay import simulated_half_delays

__all__ = ["Candidate", "Identification", "identify"]

#: Default vibrating mass: 3.6 kg of belt and tread spread over the elements (the dynamics depend only
#: on S_f/m and S_n/m, so the mass only scales the stiffness and damping reported).
DEFAULT_TOTAL_MASS = 3.6


@dataclass(frozen=True)
class Candidate:
    """One order assignment and the tyre it implies.

    Attributes:
        orders: the order assigned to each measured frequency.
        s_f_per_mass, s_n_per_mass: a = S_f/m and b = S_n/m, 1/s².
        residual_hz: model minus measured frequency of each peak, Hz.
        rms_residual_hz: their root mean square, Hz.
        critical_speed: m/s (over the orders the lattice resolves).
        half_delay: the simulated hammer delay from the hit to the opposite point, s (NaN if not run).
        score: the ranking figure: √((rms/tolerance_hz)² + (delay error/delay_tolerance)²).

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import paper
        >>> fit = tr.identify(paper.MEASURED_PEAKS_HZ, paper.TABLE1_DIAMETER_M)   # no delay: ambiguous
        >>> other = fit.alternatives[0]
        >>> len(other.orders) == len(paper.MEASURED_PEAKS_HZ), other.rms_residual_hz < 3.0   # Hz
        (True, True)
        >>> speeds = [c.critical_speed_kmh for c in fit.alternatives]   # km/h: they fit alike, yet
        >>> round(min(speeds)), round(max(speeds))                      # imply twice the speed
        (94, 199)
    """

    orders: tuple[int, ...]
    s_f_per_mass: float
    s_n_per_mass: float
    residual_hz: FloatArray
    rms_residual_hz: float
    critical_speed: float
    half_delay: float
    score: float

    @property
    def critical_speed_kmh(self) -> float:
        return 3.6 * self.critical_speed


@dataclass(frozen=True, repr=False)
class Identification:
    """The result of :func:`identify`.

    Attributes:
        tyre: the identified tyre (uniform, mass as given or the default).
        orders: the order of each measured frequency, lowest frequency first (frequencies given
            without orders are sorted before the search).
        residual_hz: model minus measured frequency, Hz, in the order of ``orders``.
        s_f_per_mass, s_n_per_mass: 1/s²; uncertainty: their standard errors (NaN when there are no
            more frequencies than parameters).
        critical_speed: m/s. half_delay: the identified tyre's simulated hammer delay, s (NaN if no
            delay was given).
        alternatives: other assignments that fit within the tolerances, best first.
        ambiguous: True when an alternative's critical speed differs from the best one's by more than
            ``ambiguity`` (relative): the data cannot decide, measure the delay (or more peaks).
        message: a sentence for a person on what was found and how sure it is.
        frequencies_hz: the measured eigenfrequency of each order, Hz.
        model_frequencies_hz: the identified tyre's undamped frequency of each order, Hz.
        s_b_per_mass: S_b/m, 1/s² (0 unless fitted from records).
        damping_ratios: the identified tyre's ζ of each order (NaN where the damping is not known).
        measured_half_delay: the measured hit-to-opposite delay, s (NaN if none).
        measured_half_delay_uncertainty: its standard uncertainty, s (NaN if not known).
        fit_rms: from records, the rms FRF residual over the rms measured FRF in the fitted band
            (dimensionless); NaN from frequencies alone (see ``residual_hz``).
        standard_errors: standard errors of the fitted quantities by name (``s_f_per_mass``,
            ``s_n_per_mass``, ``s_b_per_mass``, ``d_f_per_mass``, ``d_n_per_mass``, ``mass``,
            ``critical_speed_kmh``), in their units.

    Printed, a short summary (the orders, the stiffnesses with their standard errors, the critical
    speed, the delay against the measured one), a table of the peaks against the model and one of
    the alternatives; in Jupyter the same as HTML.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import paper
        >>> delay = paper.IDENTIFICATION_HALF_DELAY_S   # 15.5 ms
        >>> fit = tr.identify(paper.MEASURED_PEAKS_HZ, paper.TABLE1_DIAMETER_M, delay=delay)
        >>> fit.orders, fit.ambiguous   # the delay picks one assignment: order 2 did not show
        ((1, 3, 4, 5, 6, 7), False)
        >>> print(repr(fit).splitlines()[0])
        Identification: orders 1, 3, 4, 5, 6, 7; critical speed 199.3 km/h; no other assignment fits
    """

    tyre: Tyre
    orders: tuple[int, ...]
    residual_hz: FloatArray
    s_f_per_mass: float
    s_n_per_mass: float
    uncertainty: tuple[float, float]
    critical_speed: float
    half_delay: float
    alternatives: list[Candidate] = field(default_factory=list)
    ambiguous: bool = False
    message: str = ""
    frequencies_hz: FloatArray = field(default_factory=lambda: np.zeros(0))
    model_frequencies_hz: FloatArray = field(default_factory=lambda: np.zeros(0))
    s_b_per_mass: float = 0.0
    damping_ratios: FloatArray = field(default_factory=lambda: np.zeros(0))
    measured_half_delay: float = math.nan
    measured_half_delay_uncertainty: float = math.nan
    fit_rms: float = math.nan
    standard_errors: dict[str, float] = field(default_factory=dict)

    @property
    def critical_speed_kmh(self) -> float:
        return 3.6 * self.critical_speed

    def _summary(self) -> tuple[str, list[Field], list[tuple[list[str], list[list[Cell]], list[str]]]]:
        n_other = len(self.alternatives)
        verdict = (
            f"ambiguous: {n_other} other assignment{'s' if n_other != 1 else ''} fit"
            if self.ambiguous
            else (f"{n_other} other assignments fit alike" if n_other else "no other assignment fits")
        )
        title = (
            f"Identification: orders {short_list(list(self.orders))}; "
            f"critical speed {self.critical_speed_kmh:.1f} km/h; {verdict}"
        )
        err = self.standard_errors

        def plus_minus(value: float, name: str) -> str:
            e = err.get(name, math.nan)
            return f"{value:.4g}" + ("" if math.isnan(e) else f" ± {e:.2g}")

        t = self.tyre
        rows: list[Field] = [
            ("S_f/m", plus_minus(self.s_f_per_mass, "s_f_per_mass"), "", "1/s^2"),
            ("S_n/m", plus_minus(self.s_n_per_mass, "s_n_per_mass"), "", "1/s^2"),
        ]
        if self.s_b_per_mass:
            rows.append(("S_b/m", plus_minus(self.s_b_per_mass, "s_b_per_mass"), "", "1/s^2"))
        rows.append(("critical speed", plus_minus(self.critical_speed_kmh, "critical_speed_kmh"), "", "km/h"))
        if not math.isnan(self.half_delay):
            measured = (
                ""
                if math.isnan(self.measured_half_delay)
                else f" (measured {1e3 * self.measured_half_delay:.4g} ms)"
            )
            rows.append(("half delay", f"{1e3 * self.half_delay:.4g} ms{measured}", "", ""))
        rms = float(np.sqrt(np.mean(np.square(self.residual_hz)))) if len(self.residual_hz) else math.nan
        rows.append(("rms residual", rms, ".3g", "Hz"))
        if not math.isnan(self.fit_rms):
            rows.append(("FRF fit rms", self.fit_rms, ".3g", "(of the measured)"))
        rows.append(
            ("tyre", f"{t.n_elements} elements, D = {t.diameter:.4g} m, m = {t._shown('mass')}", "", "")
        )
        peaks: list[list[Cell]] = [
            [
                int(n),
                float(self.frequencies_hz[k]) if k < len(self.frequencies_hz) else None,
                float(self.model_frequencies_hz[k]) if k < len(self.model_frequencies_hz) else None,
                float(self.residual_hz[k]),
                float(self.damping_ratios[k]) if k < len(self.damping_ratios) else None,
            ]
            for k, n in enumerate(self.orders)
        ]
        tables = [
            (
                ["order", "measured Hz", "model Hz", "model − measured Hz", "ζ"],
                peaks,
                ["d", ".2f", ".2f", "+.2f", ".4f"],
            )
        ]
        if self.alternatives:
            others: list[list[Cell]] = [
                [
                    short_list(list(c.orders)),
                    c.rms_residual_hz,
                    c.critical_speed_kmh,
                    None if math.isnan(c.half_delay) else 1e3 * c.half_delay,
                ]
                for c in self.alternatives
            ]
            tables.append(
                (
                    ["other orders", "rms residual Hz", "critical speed km/h", "half delay ms"],
                    others,
                    ["", ".2f", ".1f", ".2f"],
                )
            )
        return title, rows, tables

    def __repr__(self) -> str:
        title, rows, tables = self._summary()
        text = [fields_text(title, rows)]
        text += [text_table(headers, cells, formats=formats) for headers, cells, formats in tables]
        return "\n".join(text)

    def _repr_html_(self) -> str:
        title, rows, tables = self._summary()
        return fields_html(title, rows) + "".join(
            html_table(headers, cells, formats=formats) for headers, cells, formats in tables
        )

    def to_json(self) -> dict[str, object]:
        """JSON-ready keys of ``tyre-ring identify --json``."""

        def nan_none(x: float) -> float | None:
            return None if math.isnan(x) else x

        return {
            "orders": list(self.orders),
            "frequencies_hz": [nan_none(float(f)) for f in self.frequencies_hz],
            "model_frequencies_hz": [nan_none(float(f)) for f in self.model_frequencies_hz],
            "s_f_per_mass": self.s_f_per_mass,
            "s_n_per_mass": self.s_n_per_mass,
            "s_b_per_mass": self.s_b_per_mass,
            "damping_ratios": [nan_none(float(z)) for z in self.damping_ratios],
            "uncertainty": [nan_none(u) for u in self.uncertainty],
            "standard_errors": {k: nan_none(v) for k, v in self.standard_errors.items()},
            "residual_hz": [float(r) for r in self.residual_hz],
            "critical_speed_kmh": self.critical_speed_kmh,
            "half_delay_ms": nan_none(1e3 * self.half_delay),
            "measured_half_delay_ms": nan_none(1e3 * self.measured_half_delay),
            "fit_rms": nan_none(self.fit_rms),
            "ambiguous": self.ambiguous,
            "message": self.message,
            "alternatives": [
                {
                    "orders": list(c.orders),
                    "s_f_per_mass": c.s_f_per_mass,
                    "s_n_per_mass": c.s_n_per_mass,
                    "rms_residual_hz": c.rms_residual_hz,
                    "critical_speed_kmh": c.critical_speed_kmh,
                    "half_delay_ms": nan_none(1e3 * c.half_delay),
                }
                for c in self.alternatives
            ],
        }


def _design(orders: npt.ArrayLike, n_elements: int) -> FloatArray:
    """∂(ω²)/∂(a, b) of each order, (k, 2): ω² = a + 4b sin²(nπ/N)."""
    s2 = sin2(orders, n_elements)
    return np.column_stack([np.ones_like(s2), 4.0 * s2])


def _frequency_jacobian(a: float, b: float, orders: npt.ArrayLike, n_elements: int) -> FloatArray:
    """∂f/∂(a, b) of each order's frequency in Hz, (k, 2): f = √k/2π with k = ω² (:func:`_design`), so
    ∂f/∂k = 1/(8π² f)."""
    f_hz = np.maximum(order_frequency_hz(a, b, orders, n_elements), 1e-9)
    jac = _design(orders, n_elements) / (8.0 * math.pi**2 * f_hz)[:, np.newaxis]
    return np.asarray(jac, dtype=np.float64)


def _fit(
    freqs: FloatArray, orders: npt.ArrayLike, n_elements: int
) -> tuple[float, float, FloatArray, tuple[float, float]]:
    """Least squares in Hz for (a, b) = (S_f/m, S_n/m) ≥ 0 given the orders; returns (a, b, residual,
    std errors)."""
    w2 = (2 * np.pi * freqs) ** 2
    start, *_ = np.linalg.lstsq(_design(orders, n_elements), w2, rcond=None)
    start = np.maximum(start, [1.0, 1.0])
    scale = np.maximum(np.abs(start), 1.0)
    from scipy.optimize import least_squares  # here: `import tyre_ring` does not load scipy

    fit = least_squares(
        lambda p: order_frequency_hz(p[0], p[1], orders, n_elements) - freqs,
        start,
        jac=lambda p: _frequency_jacobian(float(p[0]), float(p[1]), orders, n_elements),
        bounds=([0.0, 0.0], [np.inf, np.inf]),
        x_scale=scale,
        xtol=1e-14,
        ftol=1e-14,
        gtol=1e-14,
    )
    # scipy's Jacobian at its x is jacobian(x): the result's errors are taken from it alike
    return _fit_result(freqs, orders, n_elements, float(fit.x[0]), float(fit.x[1]))


#: The frequency-only fits of many assignments run as Gauss-Newton steps on all of them at once; one
#: has converged when a step moves S_f/m and S_n/m by less than this relative amount ...
BATCH_FIT_TOLERANCE = 1e-13
#: ... within this many steps; one that does not, or that leaves S_f/m, S_n/m > 0, is fitted alone
#: (:func:`_fit`, whose bounds hold it).
BATCH_FIT_STEPS = 40


def _fit_all(
    freqs: FloatArray, assignments: list[tuple[int, ...]], n_elements: int
) -> list[tuple[float, float, FloatArray, tuple[float, float]]]:
    """:func:`_fit` of every assignment: the same least-squares problem in Hz (its optimum inside the
    bounds, so the same answer to rounding), solved for all at once by Gauss-Newton steps from the
    linear fit of ω², each 2×2 normal system in closed form; an assignment whose steps do not
    converge inside the bounds gets :func:`_fit` itself."""
    if not assignments:
        return []
    x = 4.0 * sin2(np.array(assignments), n_elements)  # (K, k): ∂ω²/∂(S_n/m)
    w2 = (2 * np.pi * freqs) ** 2
    # the start: the linear fit of ω² = a + b·x per assignment (_fit's lstsq), held ≥ 1 as there
    xm = x.mean(axis=1, keepdims=True)
    sxx = ((x - xm) ** 2).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.where(sxx > 0, ((x - xm) * (w2 - w2.mean())).sum(axis=1) / sxx, 1.0)
    a = np.maximum(w2.mean() - b * xm[:, 0], 1.0)
    b = np.maximum(b, 1.0)
    done = np.zeros(a.size, dtype=bool)
    for _ in range(BATCH_FIT_STEPS):
        with np.errstate(invalid="ignore", divide="ignore"):
            f_model = np.sqrt(a[:, None] + b[:, None] * x) / (2 * np.pi)
            r = f_model - freqs
            # J = (1, x)/(8π² f): the 2×2 normal equations JᵀJ δ = −Jᵀr per assignment
            g = 1.0 / (8.0 * np.pi**2 * f_model)
            j0, j1 = g, g * x
            h00, h01, h11 = (j0 * j0).sum(1), (j0 * j1).sum(1), (j1 * j1).sum(1)
            r0, r1 = (j0 * r).sum(1), (j1 * r).sum(1)
            det = h00 * h11 - h01 * h01
            da = -(h11 * r0 - h01 * r1) / det
            db = -(h00 * r1 - h01 * r0) / det
        moving = ~done
        a = np.where(moving, a + da, a)
        b = np.where(moving, b + db, b)
        with np.errstate(invalid="ignore", divide="ignore"):
            small = (np.abs(da) <= BATCH_FIT_TOLERANCE * np.abs(a)) & (
                np.abs(db) <= BATCH_FIT_TOLERANCE * np.abs(b)
            )
        done |= moving & small
        if np.all(done | ~np.isfinite(a) | ~np.isfinite(b)):
            break
    out = []
    for i, assignment in enumerate(assignments):
        if not (done[i] and a[i] > 0 and b[i] > 0):
            out.append(_fit(freqs, assignment, n_elements))
            continue
        out.append(_fit_result(freqs, assignment, n_elements, float(a[i]), float(b[i])))
    return out


def _fit_result(
    freqs: FloatArray, orders: npt.ArrayLike, n_elements: int, a: float, b: float
) -> tuple[float, float, FloatArray, tuple[float, float]]:
    """(a, b, residual, std errors) of the frequency-only fit at its optimum (a, b)."""
    residual = order_frequency_hz(a, b, orders, n_elements) - freqs
    dof = len(freqs) - 2
    if dof <= 0:
        return a, b, residual, (math.nan, math.nan)
    jac = _frequency_jacobian(a, b, orders, n_elements)
    try:
        cov = np.linalg.inv(jac.T @ jac) * float(residual @ residual) / dof
        err = (float(np.sqrt(cov[0, 0])), float(np.sqrt(cov[1, 1])))
    except np.linalg.LinAlgError:
        err = (math.nan, math.nan)
    return a, b, residual, err


def _assignments(max_order: int, k: int) -> npt.NDArray[np.int64]:
    """Every increasing choice of ``k`` orders from 0..``max_order``, (n_combos, k), in
    ``itertools.combinations``' order (read straight into the array: no list of tuples)."""
    n = math.comb(max_order + 1, k)
    flat = itertools.chain.from_iterable(itertools.combinations(range(max_order + 1), k))
    return np.fromiter(flat, dtype=np.int64, count=n * k).reshape(n, k)


def _screen(freqs: FloatArray, n_elements: int, max_order: int, keep: int) -> list[tuple[int, ...]]:
    """All increasing order assignments, ranked by a vectorised linear fit of f² (the screen); the best
    ``keep`` go on to the full fit."""
    combos = _assignments(max_order, len(freqs))
    s2 = sin2(combos, n_elements)  # (n_combos, k)
    w2 = (2 * np.pi * freqs) ** 2
    # closed-form 2-parameter linear least squares on ω² = a + 4b·s², per assignment
    x = 4.0 * s2
    xm = x.mean(axis=1, keepdims=True)
    ym = w2.mean()
    sxx = ((x - xm) ** 2).sum(axis=1)
    sxy = ((x - xm) * (w2 - ym)).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.where(sxx > 0, sxy / sxx, np.nan)
    a = ym - b * xm[:, 0]
    ok = (a >= 0) & (b >= 0) & np.isfinite(b)
    model = np.sqrt(np.maximum(a[:, None] + b[:, None] * x, 0.0)) / (2 * np.pi)
    rms = np.sqrt(((model - freqs) ** 2).mean(axis=1))
    rms[~ok] = np.inf
    best = np.argsort(rms, kind="stable")[:keep]
    return [tuple(int(o) for o in combos[i]) for i in best if np.isfinite(rms[i])]


def _check_frequencies(frequencies_hz: object) -> FloatArray:
    try:
        f = np.array(frequencies_hz, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        raise InvalidParameterError("frequencies_hz must be a list of numbers") from None
    if f.size == 0:
        raise InvalidParameterError("frequencies_hz is empty: give the measured eigenfrequencies")
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise InvalidParameterError(f"frequencies_hz must be positive and finite, got {f.tolist()}")
    if f.size < 2:
        raise InvalidParameterError("identification needs at least two frequencies (two parameters)")
    return f


def identify(
    frequencies_hz: Sequence[float] | npt.ArrayLike,
    diameter: float,
    n_elements: int = 72,
    delay: float | None = None,
    orders: Sequence[int] | None = None,
    *,
    damping_ratios: Sequence[float] | None = None,
    mass: float | None = None,
    max_order: int | None = None,
    tolerance_hz: float = 3.0,
    delay_tolerance: float = 1.5e-3,
    ambiguity: float = 0.1,
    threads: int | None = None,
) -> Identification:
    """Fit S_f/m and S_n/m of a uniform ring to measured eigenfrequencies (and the hammer delay).

    Args:
        frequencies_hz: measured eigenfrequencies, Hz (any order of listing if ``orders`` is None).
        diameter: tyre diameter D, m.
        n_elements: N of the model.
        delay: measured delay of the hammer's wave front from the hit point to the opposite point, s
            (the paper's T; 14-17 ms for its tyre). Enters through each candidate's simulated delay.
        orders: the order of each frequency, if known (then a least-squares fit with uncertainties).
        damping_ratios: measured ζ of each frequency (NaN where unknown); with two or more, D_f and D_n
            are fitted too (c_n = D_f + 4D_n sin²(πn/N) = 2mω_nζ_n, least squares, not negative).
        mass: element mass m, kg; None is 3.6 kg/N (the dynamics depend only on the ratios).
        max_order: highest order tried when orders are unknown; None is max(2k + 6, N/4) for k peaks.
        tolerance_hz: an assignment "fits" when its rms frequency residual is at most this, Hz.
        delay_tolerance: ... and its simulated delay is within this of ``delay``, s.
        ambiguity: relative difference of critical speeds above which alternatives make the answer
            ambiguous.
        threads: kernel threads for the batched hammer runs.

    Example:
        >>> import tyre_ring as tr
        >>> fit = tr.identify([82.2, 95.4, 114.6, 135.8, 160.2], diameter=0.6, orders=[1, 2, 3, 4, 5])
        >>> round(fit.critical_speed_kmh)
        196
    """
    f = _check_frequencies(frequencies_hz)
    if not (isinstance(diameter, int | float) and math.isfinite(diameter) and diameter > 0):
        raise InvalidParameterError(f"diameter = {diameter!r} m must be a positive number")
    n_elements = integer(n_elements, "n_elements", minimum=3)
    if delay is not None and not (isinstance(delay, int | float) and math.isfinite(delay) and delay > 0):
        raise InvalidParameterError(f"delay = {delay!r} s must be a positive number of seconds")
    m = DEFAULT_TOTAL_MASS / n_elements if mass is None else float(mass)
    if not (math.isfinite(m) and m > 0):
        raise InvalidParameterError(f"mass = {mass!r} kg must be positive")
    zeta = None
    if damping_ratios is not None:
        zeta = np.array(damping_ratios, dtype=np.float64).ravel()
        if zeta.shape != f.shape:
            raise InvalidParameterError(
                f"damping_ratios has {zeta.size} entries for {f.size} frequencies (use NaN where unknown)"
            )
        if np.any(zeta[np.isfinite(zeta)] < 0) or np.sum(np.isfinite(zeta)) < 2:
            raise InvalidParameterError("damping_ratios needs at least two known values, none negative")

    if orders is not None:
        o = np.array(orders)
        if o.shape != f.shape or not np.issubdtype(o.dtype, np.integer):
            raise InvalidParameterError(f"orders must be {f.size} integers, one per frequency")
        if np.any(o < 0) or np.any(o > n_elements // 2):
            raise InvalidParameterError(f"orders must lie in 0..{n_elements // 2}")
        if np.any(np.diff(o) <= 0):
            raise InvalidParameterError("orders must increase strictly (one frequency per order)")
        if np.any(np.diff(f) <= 0):
            raise InvalidParameterError(
                "with orders given the frequencies must increase with the order "
                f"(the ring's dispersion rises with n), got {f.tolist()}"
            )
        assignments = [tuple(int(v) for v in o)]
    else:
        # the assignment search wants rising frequencies; measured damping ratios travel with them
        rising = np.argsort(f, kind="stable")
        f = f[rising]
        if zeta is not None:
            zeta = zeta[rising]
        if np.any(np.diff(f) == 0):
            raise InvalidParameterError(f"frequencies_hz repeats a value: {f.tolist()}")
        top = max(2 * f.size + 6, n_elements // 4) if max_order is None else int(max_order)
        top = min(top, n_elements // 2)
        if top + 1 < f.size:
            raise InvalidParameterError(f"max_order = {top} leaves fewer orders than frequencies")
        assignments = _screen(f, n_elements, top, keep=64)
        if not assignments:
            raise InvalidParameterError("no order assignment gives a physical ring (S_f, S_n >= 0)")

    fits = [
        (assignment, *fit)
        for assignment, fit in zip(assignments, _fit_all(f, assignments, n_elements), strict=True)
    ]

    def tyre_of(a: float, b: float) -> Tyre:
        return Tyre(n_elements=n_elements, diameter=float(diameter), mass=m, s_f=a * m, s_n=b * m)

    tyres = [tyre_of(a, b) for _, a, b, _, _ in fits]
    if delay is not None:
        half = simulated_half_delays(tyres, Hammer(), 3.0 * delay, threads=threads)
    else:
        half = np.full(len(tyres), np.nan)

    candidates = []
    for (assignment, a, b, residual, _), tyre, t_half in zip(fits, tyres, half, strict=True):
        rms = float(np.sqrt(np.mean(residual**2)))
        score2 = (rms / tolerance_hz) ** 2
        if delay is not None:
            score2 += ((t_half - delay) / delay_tolerance) ** 2 if np.isfinite(t_half) else np.inf
        candidates.append(
            Candidate(
                orders=assignment,
                s_f_per_mass=a,
                s_n_per_mass=b,
                residual_hz=residual,
                rms_residual_hz=rms,
                critical_speed=critical_speed(tyre),
                half_delay=float(t_half),
                score=float(math.sqrt(score2)),
            )
        )
    order_of = sorted(range(len(candidates)), key=lambda i: (candidates[i].score, i))
    best_i = order_of[0]
    best = candidates[best_i]

    def fits_within(c: Candidate) -> bool:
        ok = c.rms_residual_hz <= tolerance_hz
        if delay is not None:
            ok = ok and bool(np.isfinite(c.half_delay)) and abs(c.half_delay - delay) <= delay_tolerance
        return ok

    alternatives = [candidates[i] for i in order_of[1:] if fits_within(candidates[i])][:10]
    spread = [abs(c.critical_speed / best.critical_speed - 1) for c in alternatives]
    ambiguous = any(s > ambiguity for s in spread)

    tyre = tyres[best_i]
    if zeta is not None:
        tyre = _with_damping(tyre, np.array(best.orders), zeta)
    err = fits[best_i][4]

    parts = [
        f"orders {list(best.orders)}: rms residual {best.rms_residual_hz:.2f} Hz, "
        f"critical speed {best.critical_speed_kmh:.0f} km/h"
    ]
    if delay is not None:
        parts.append(f"simulated delay {1e3 * best.half_delay:.1f} ms against {1e3 * delay:.1f} ms measured")
    if not fits_within(best):
        parts.append("no assignment fits within the tolerances: check the peaks (or the model)")
    if ambiguous:
        speeds = ", ".join(f"{c.critical_speed_kmh:.0f}" for c in alternatives)
        parts.append(
            f"AMBIGUOUS: {len(alternatives)} other assignment(s) fit comparably with critical speeds "
            f"{speeds} km/h"
            + ("; give the hammer delay to decide" if delay is None else "; measure more peaks")
        )
    return Identification(
        tyre=tyre,
        orders=best.orders,
        residual_hz=best.residual_hz,
        s_f_per_mass=best.s_f_per_mass,
        s_n_per_mass=best.s_n_per_mass,
        uncertainty=err,
        critical_speed=best.critical_speed,
        half_delay=best.half_delay,
        alternatives=alternatives,
        ambiguous=ambiguous,
        message="; ".join(parts),
        frequencies_hz=np.asarray(f, dtype=np.float64),
        model_frequencies_hz=np.asarray(f + best.residual_hz, dtype=np.float64),
        damping_ratios=_order_damping_ratios(tyre, best.orders)
        if zeta is not None
        else np.full(f.size, np.nan),
        measured_half_delay=math.nan if delay is None else float(delay),
        standard_errors={"s_f_per_mass": err[0], "s_n_per_mass": err[1]},
    )


def _order_damping_ratios(tyre: Tyre, orders: Sequence[int]) -> FloatArray:
    """ζ_n = c_n/(2 m ω_n) of the given orders of a uniform tyre."""
    o = np.asarray(orders)
    m = tyre.uniform_value("mass")
    stiffness = order_stiffness(
        tyre.uniform_value("s_f"), tyre.uniform_value("s_n"), o, tyre.n_elements, tyre.s_b
    )
    c = order_damping(tyre.uniform_value("d_f"), tyre.uniform_value("d_n"), o, tyre.n_elements)
    return np.asarray(c / (2.0 * np.sqrt(m * stiffness)), dtype=np.float64)


def _with_damping(tyre: Tyre, orders: npt.NDArray[np.int64], zeta: FloatArray) -> Tyre:
    known = np.isfinite(zeta)
    s2 = sin2(orders[known], tyre.n_elements)
    m = tyre.uniform_value("mass")
    # ζ_n = c_n/(2mω_n) at the model's own ω_n, so the identified tyre shows the measured ratios
    stiffness = order_stiffness(
        tyre.uniform_value("s_f"), tyre.uniform_value("s_n"), orders[known], tyre.n_elements, tyre.s_b
    )
    omega = np.sqrt(stiffness / m)
    target = 2 * m * omega * zeta[known]
    design = np.column_stack([np.ones_like(s2), 4 * s2])
    from scipy.optimize import nnls

    (d_f, d_n), _ = nnls(design, target)
    return tyre.replace(d_f=float(d_f), d_n=float(d_n))
