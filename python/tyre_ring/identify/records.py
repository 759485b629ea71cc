"""The records path: a ring tyre from its hammer-test records, the ring's closed-form FRF fitted to the
measured ones.

The paper's loop (Semsey 1992: "vary the parameters of the simulated model until the calculated time
delay and frequencies converge on the really measured values") from a file to a tyre, without a person
picking numbers in between:

1. **FRFs.** Each file is one hit: a force channel and accelerometers at known elements. The H1
   accelerance of every response channel is :func:`tyre_ring.signal.frf` of the force-windowed hit
   (rectangular window otherwise, no zero padding, so the bins are independent).
2. **Starts.** The peaks of the channels' summed FRF magnitude give measured eigenfrequencies; the
   frequency-only assignment search of :func:`tyre_ring.identify` ranks order assignments
   (with the measured half delay) and each good one is a start.
3. **The fit.** ``scipy.optimize.least_squares`` over S_f/m, S_n/m, D_f/m, D_n/m, the mass scale 1/m
   (and S_b/m, see below) against the measured complex FRFs of every channel of every file, in a band
   round the modes, with the uniform ring's closed form (:func:`tyre_ring.dispersion.ring_frf`: all
   orders 0..N/2 at the sensors' angles from the hit). A hammer record stops before the tyre has rung
   out (0.25-0.5 s against decay times of 0.1-0.5 s), so the measured H1 is that of a truncated
   response; the model subtracts the exact spectrum of the part after the record's end (each order's
   free decay from the measured force: :mod:`tyre_ring.identify.model`), so the fit is exact for a ring and no
   exponential window (which would smear close orders) is needed. Each file's channels are weighted
   by their noise (the rms of a first fit's residual). The measured half delay enters as one more
   residual, (model − measured)/uncertainty, the model's being the kernel's own detector on a hammer
   run of the candidate tyre (one batched run for the derivatives). Bending S_b is added when it
   lowers the residual beyond chance (an F-test at 1 %).
4. **Which start wins.** The candidates' costs (χ² of the FRFs and the delay) are compared; others
   within the noise (Δχ² < :data:`AMBIGUITY_CHI2`) with a critical speed more than 10 % off are
   alternatives and make the answer ambiguous.
5. **The orders from the sensor pattern.** With the fitted poles, each mode's complex residue at each
   sensor is a linear least-squares fit (LSFD) of the data; its MAC against the model's shape
   cos(n(θ − θ_hit)) says which order the pattern shows, and the orders that the arrangement cannot
   tell apart (aliases: sensors at 0°, 45°, 90°, 180° see n, 8 − n and n + 8 alike) are listed with a
   sensor position that would.

The stages live beside this module: :mod:`~tyre_ring.identify.prepare` (1 and the peaks of 2),
:mod:`~tyre_ring.identify.model` and :mod:`~tyre_ring.identify.solve` (3),
:mod:`~tyre_ring.identify.orders` (5); this module holds the results, the starts and step 4.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any, Literal, TypeAlias, overload

import numpy as np
import numpy.typing as npt
from scipy import stats

from .._checks import integer
from .._typing import FloatArray
from ..dispersion import order_weights, sin2
from ..errors import IdentificationError, InvalidParameterError
from ..io import Records
from ..modal import critical_speed
from .band import BandChoice, grow_band
from .exports import _prepare_frf, model_band_limited_delay
from .inplane_records import (
    InPlaneIdentification,
    ModelComparison,
    _bic,
    _identify_inplane,
    _inplane_residual,
)
from .model import FitParams, _model, _order_frequencies_hz, _tyre_of
from .orders import (
    ALIAS_MAC,
    _alias_groups,
    _classes,
    _lsfd_shapes,
    _mac,
    _match_orders,
    _pattern_order,
    _suggest,
)
from .peaks import Candidate, identify
from .prepare import (
    PositionArguments,
    _as_records_list,
    _check_length,
    _geometry_of,
    _Hit,
    _hits_half_delay,
    _peaks_hz,
    _prepare,
)
from .results import HitFit, ModeEvidence, RecordsIdentification
from .solve import (
    BAND_TOLERANCE,
    POSITIVE_FLOOR,
    _covariance,
    _Fit,
    _model_half_delays,
    _Problem,
    _refit,
    _solve,
    _speed_and_error,
    _vp_gain,
    _weights_for,
)

#: The models identify_records fits: the paper's radial ring, the in-plane flexible ring, or the better.
ModelName: TypeAlias = Literal["radial", "in-plane", "auto"]
MODELS: tuple[ModelName, ...] = ("radial", "in-plane", "auto")

__all__ = [
    "AMBIGUITY_CHI2",
    "HitFit",
    "ModeEvidence",
    "RecordsIdentification",
    "identify_records",
]

#: Candidates whose χ² lies within this of the best one's are as good as the data can tell (5 σ).
AMBIGUITY_CHI2 = 25.0
#: An alternative makes the answer ambiguous when its critical speed differs by more than this.
AMBIGUITY_SPEED = 0.1
#: Bending is kept when its F-test p-value is below this.
BENDING_P_VALUE = 0.01

# the starts and the band (identify_records' Notes)
#: Records are sampled at this many times their anti-alias filter's cut-off ...
ANTI_ALIAS_OVERSAMPLING = 2.56
#: ... and this fraction of that cut-off is the top of the fitted band (the filter rolls off above).
USABLE_BAND = 0.8
#: The frequency-only assignment search runs on at most this many of the clearest peaks ...
START_PEAKS = 6
#: ... with this frequency tolerance, Hz ...
START_TOLERANCE_HZ = 5.0
#: ... and a delay tolerance of this many standard uncertainties of the measured delay ...
START_DELAY_SIGMAS = 3.0
#: ... but at least this, s.
START_DELAY_TOLERANCE_S = 1e-3
#: The starts' damping ratio where no peak's half-power width gives one ...
START_DAMPING_RATIO = 0.02
#: ... and the range the peaks' median ratio is held to.
START_DAMPING_RANGE = (0.003, 0.1)
#: The fitted band runs from this fraction of the lowest peak ...
BAND_BELOW = 0.6
#: Every start gets this many evaluations of the unweighted fit ...
FIRST_PASS_EVALUATIONS = 12
#: ... and this many of the best go on to convergence.
FIRST_PASS_KEEP = 3
#: The fit with bending starts from S_b/m = this fraction of S_n/m where the peaks do not give one.
BENDING_START = 1e-3

# when a fit does not support its answer (_refuse_if_unsupported)
#: a stiffness or the mass scale within this factor of the solver's lower bound is on the bound
BOUND_FACTOR = 10.0
#: more than this share of the modes with a sensor pattern of another order refutes the orders
MAX_PATTERN_DISAGREEMENT = 0.34
#: at least this many modes must lie in the band the ring explains
MIN_EXPLAINED_MODES = 3


@overload
def identify_records(
    records: Any,
    diameter: float,
    n_elements: int = 72,
    *,
    hit_element: int | None = None,
    sensor_elements: Sequence[int] | None = None,
    hit_angle_deg: float | None = None,
    sensor_angles_deg: Sequence[float] | None = None,
    bending: bool | None = None,
    fmax_hz: float | None = None,
    threads: int | None = None,
    model: Literal["radial"] = "radial",
) -> RecordsIdentification: ...
@overload
def identify_records(
    records: Any,
    diameter: float,
    n_elements: int = 72,
    *,
    hit_element: int | None = None,
    sensor_elements: Sequence[int] | None = None,
    hit_angle_deg: float | None = None,
    sensor_angles_deg: Sequence[float] | None = None,
    bending: bool | None = None,
    fmax_hz: float | None = None,
    threads: int | None = None,
    model: Literal["in-plane"],
) -> InPlaneIdentification: ...
@overload
def identify_records(
    records: Any,
    diameter: float,
    n_elements: int = 72,
    *,
    hit_element: int | None = None,
    sensor_elements: Sequence[int] | None = None,
    hit_angle_deg: float | None = None,
    sensor_angles_deg: Sequence[float] | None = None,
    bending: bool | None = None,
    fmax_hz: float | None = None,
    threads: int | None = None,
    model: Literal["auto"],
) -> RecordsIdentification | InPlaneIdentification: ...
def identify_records(
    records: Any,
    diameter: float,
    n_elements: int = 72,
    *,
    hit_element: int | None = None,
    sensor_elements: Sequence[int] | None = None,
    hit_angle_deg: float | None = None,
    sensor_angles_deg: Sequence[float] | None = None,
    bending: bool | None = None,
    fmax_hz: float | None = None,
    threads: int | None = None,
    model: ModelName = "radial",
) -> RecordsIdentification | InPlaneIdentification:
    """Identify a uniform ring tyre from hammer-test records: its stiffnesses, damping, mass, the order
    of each measured mode and the critical speed (the module docstring gives the method).

    Args:
        records: :class:`tyre_ring.io.Records` of one hit (force and accelerometers) or an analyser's
            FRF export (kind ``"frf"``, with ``"coherence"`` records where present; one hit per
            reference point), a file path, or a list of them (several hits of one tyre, e.g. with the
            sensors moved or a roving hammer: one fit).
        diameter: tyre diameter D, m.
        n_elements: N of the model.
        hit_element, sensor_elements: the element hit and the element of each response channel (in
            the records' order), where the records do not name them (``"element <i>"`` or UFF nodes).
        hit_angle_deg, sensor_angles_deg: the same as angles round the ring, degrees, anywhere (not
            rounded to elements: the model's FRF is continuous in angle); instead of the elements.
            Without either, the file's node geometry (UFF dataset 15/2411) gives them where it has
            every node (:mod:`tyre_ring.identify.positions`).
        bending: fit S_b (True), not (False), or when the data support it (None: an F-test).
        fmax_hz: the highest the fitted band may reach, Hz (None: the records' usable band). The band
            itself is where the ring explains the data (:mod:`tyre_ring.identify.band`), so the answer
            does not depend on ``fmax_hz`` once it lies above that band.
        threads: kernel threads for the hammer runs of the half delay.
        model: ``"radial"`` (the paper's ring; the default here, the command's is ``"auto"``),
            ``"in-plane"`` (the flexible ring with tangential motion and a membrane,
            :mod:`tyre_ring.identify.inplane_records`), or ``"auto"`` (both, the one the evidence
            favours: the BIC on the bins both fitted; the other is reported in ``model_comparison``).

    Returns:
        :class:`RecordsIdentification` (radial) or
        :class:`~tyre_ring.identify.inplane_records.InPlaneIdentification`.

    Raises:
        IdentificationError: no model's fit holds (the message says what did not fit and what to try).

    Notes:
        The band and the starts are heuristics, named constants of this module and of
        :mod:`tyre_ring.identify.band`. The band may reach ``USABLE_BAND`` of the anti-alias cut-off
        (the sampling rate over ``ANTI_ALIAS_OVERSAMPLING``; an FRF export's whole band), its bottom
        is ``BAND_BELOW`` of the lowest peak it holds; it grows peak by peak from the lowest while
        the ring explains every peak in it, and the peaks it leaves out are listed. In each band tried
        from scratch the frequency-only search
        (:func:`tyre_ring.identify`) runs on the ``START_PEAKS`` clearest peaks with a tolerance of
        ``START_TOLERANCE_HZ`` and of ``START_DELAY_SIGMAS`` standard uncertainties of the measured
        delay (at least ``START_DELAY_TOLERANCE_S``). Each assignment it keeps is a start: its S_f/m
        and S_n/m, D_f/m = 2ζ√(S_f/m) with ζ the peaks' median half-power ratio held to
        ``START_DAMPING_RANGE`` (``START_DAMPING_RATIO`` where no peak gives one), D_n/m = 0, and 1/m
        the best linear scale. Each start gets ``FIRST_PASS_EVALUATIONS`` evaluations of the
        unweighted fit; the ``FIRST_PASS_KEEP`` best converge, then are refitted weighted by the
        noise and with the delay (:func:`tyre_ring.identify.solve._refit`). The fit with bending
        starts from the peaks' own S_b/m where a linear fit of ω_n² gives one, else
        ``BENDING_START`` of S_n/m.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> truth = tr.Tyre(diameter=0.632, mass=0.05, s_f=0.05 * 3.1e5, s_n=0.05 * 5.4e6, d_f=1.0, d_n=0.025)
        >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.4, integrator="exact",
        ...                   sensors=[0, 9, 18, 36])
        >>> records = tr.measure.virtual_measurement(run, 8192.0, pretrigger_s=0.01)
        >>> fit = tr.identify_records(records, diameter=0.632)
        >>> round(fit.s_n_per_mass / 5.4e6, 3), fit.orders[:3]   # orders 0 and 1 merge in one peak
        (1.0, (1, 2, 3))
    """
    if not (isinstance(diameter, int | float) and math.isfinite(diameter) and diameter > 0):
        raise InvalidParameterError(f"diameter = {diameter!r} m must be a positive number")
    n_elements = integer(n_elements, "n_elements", minimum=3)
    if model not in MODELS:
        raise InvalidParameterError(f"model must be one of {list(MODELS)}, got {model!r}")
    given = PositionArguments(hit_element, sensor_elements, hit_angle_deg, sensor_angles_deg)
    hits = [h for r in _as_records_list(records) for h in _hits_of(r, n_elements, given)]
    band_top = min(_usable_top(h) for h in hits)
    if model == "in-plane":
        return _identify_inplane(hits, float(diameter), fmax_hz, band_top)
    if model == "auto":
        return _auto(hits, n_elements, float(diameter), bending, fmax_hz, threads, band_top)
    return _radial(hits, n_elements, float(diameter), bending, fmax_hz, threads, band_top)


def _auto(
    hits: list[_Hit],
    n_elements: int,
    diameter: float,
    bending: bool | None,
    fmax_hz: float | None,
    threads: int | None,
    band_top: float,
) -> RecordsIdentification | InPlaneIdentification:
    """Both models; the one with the lower BIC on the bins both fitted (module docstring of
    :mod:`tyre_ring.identify.inplane_records`)."""
    results: dict[str, RecordsIdentification | InPlaneIdentification] = {}
    failures: dict[str, str] = {}
    evidence: dict[str, object] = {}
    for name in MODELS[:2]:
        try:
            if name == "radial":
                results[name] = _radial(hits, n_elements, diameter, bending, fmax_hz, threads, band_top)
            else:
                results[name] = _identify_inplane(hits, diameter, fmax_hz, band_top)
        except (IdentificationError, InvalidParameterError) as exc:
            failures[name] = str(exc)
            if isinstance(exc, IdentificationError):
                evidence[name] = exc.evidence
    if not results:
        raise IdentificationError(
            "neither model explains the records: " + " | ".join(f"{k}: {v}" for k, v in failures.items()),
            reason="neither model explains the records",
            evidence=evidence,
        )
    speeds = {k: r.critical_speed_kmh for k, r in results.items()}
    bics: dict[str, float] = {}
    n_bins = 0
    radial = results.get("radial")
    inplane = results.get("in-plane")
    if isinstance(radial, RecordsIdentification) and isinstance(inplane, InPlaneIdentification):
        lo = max(radial.band_hz[0], inplane.fit.band_hz[0])
        hi = min(radial.band_hz[1], inplane.fit.band_hz[1])
        bands = [(h.frequency_hz >= lo) & (h.frequency_hz <= hi) for h in hits]
        rss_r, n_bins = _radial_residual(radial, hits, bands, n_elements)
        rss_i, _ = _inplane_residual(inplane, hits, bands)
        k_r = len(FitParams.fields(radial.s_b_per_mass > 0))
        k_i = len(inplane.fit.names) - len(inplane.fit.fixed)
        bics = {"radial": _bic(rss_r, n_bins, k_r), "in-plane": _bic(rss_i, n_bins, k_i)}
        chosen = min(bics, key=lambda k: bics[k])
    else:
        chosen = next(iter(results))
    comparison = ModelComparison(chosen, bics, speeds, failures, n_bins)
    best = results[chosen]
    other = [k for k in MODELS[:2] if k != chosen]
    why = (
        f"model: {chosen} (BIC {bics[chosen]:.1f} against {bics[other[0]]:.1f} for the {other[0]} ring "
        f"over {n_bins} bins; its critical speed {speeds[other[0]]:.1f} km/h)"
        if bics
        else f"model: {chosen} (the {other[0]} ring does not fit)"
    )
    # the spread over the models that fit joins the spread over the bands
    low, high = best.critical_speed_model_form
    every = [low, high, *(r.critical_speed for r in results.values())]
    finite = [v for v in every if math.isfinite(v)]
    spread = (min(finite), max(finite)) if finite else (math.nan, math.nan)
    return replace(
        best, model_comparison=comparison, message=f"{why}; {best.message}", critical_speed_model_form=spread
    )


def _radial_residual(
    result: RecordsIdentification, hits: list[_Hit], bands: list[npt.NDArray[np.bool_]], n_elements: int
) -> tuple[float, int]:
    """Σ|H − H_model|² of the radial fit over ``bands``, each channel scaled by its largest FRF."""
    p = result.fit_params
    assert p is not None  # every radial result of _radial carries it
    rss, n = 0.0, 0
    for hit, band in zip(hits, bands, strict=True):
        if not np.any(band):
            continue
        m = _model(p, hit, band, n_elements)
        scale = 1.0 / np.maximum(np.abs(hit.h1[band]).max(axis=0), 1e-300)
        rss += float(np.sum(np.abs((hit.h1[band] - m) * scale) ** 2))
        n += int(m.size)
    return rss, n


def _radial(
    hits: list[_Hit],
    n_elements: int,
    diameter: float,
    bending: bool | None,
    fmax_hz: float | None,
    threads: int | None,
    band_top: float,
) -> RecordsIdentification:
    """The radial ring's identification (the module docstring's steps)."""
    peak_hz, peak_zeta = _peaks_hz(hits, band_top)
    if peak_hz.size < 2:
        raise IdentificationError(
            f"{hits[0].source}: fewer than two modes stand out of the FRFs ({peak_hz.size} found): "
            "no identification (is the hammer force recorded, the record long enough, the coherence "
            "good?)",
            reason="no modes above the noise",
            evidence={"peaks_hz": [float(f) for f in peak_hz]},
        )
    _check_length(hits, float(peak_hz[0]))

    delay, delay_sigma = _hits_half_delay(hits)
    zeta0 = float(np.nanmedian(peak_zeta)) if np.any(np.isfinite(peak_zeta)) else START_DAMPING_RATIO
    zeta0 = min(max(zeta0, START_DAMPING_RANGE[0]), START_DAMPING_RANGE[1])

    def from_scratch(bottom: float, top: float, first: int) -> tuple[_Problem, list[_Fit]]:
        """Pass 1 in a band: every start of the frequency-only search on the peaks from ``first``."""
        use = peak_hz[first : first + START_PEAKS]
        seed = identify(
            use,
            diameter=float(diameter),
            n_elements=n_elements,
            delay=delay if math.isfinite(delay) else None,
            tolerance_hz=START_TOLERANCE_HZ,
            delay_tolerance=max(START_DELAY_SIGMAS * delay_sigma, START_DELAY_TOLERANCE_S)
            if math.isfinite(delay)
            else START_DELAY_TOLERANCE_S,  # not used without a delay
            threads=threads,
        )
        starts = [(seed.s_f_per_mass, seed.s_n_per_mass)] + [
            (c.s_f_per_mass, c.s_n_per_mass) for c in seed.alternatives
        ]
        problem = _problem_in(hits, n_elements, bottom, top)
        first_fits: list[_Fit] = []
        for a0, b0 in starts:
            p0 = FitParams(
                s_f=a0, s_n=b0, s_b=0.0, d_f=2.0 * zeta0 * math.sqrt(a0), d_n=0.0, inverse_mass=1.0
            )
            p0 = replace(p0, inverse_mass=_vp_gain(problem, p0))
            first_fits.append(_solve(problem, p0, bending=False, max_nfev=FIRST_PASS_EVALUATIONS))
        # the promising starts go on to convergence
        kept = sorted(first_fits, key=lambda f: f.cost)[:FIRST_PASS_KEEP]
        converged = (_solve(problem, f.params, bending=False, tolerance=BAND_TOLERANCE) for f in kept)
        return problem, sorted(converged, key=lambda f: f.cost)

    candidates: dict[float, list[_Fit]] = {}

    def scratch_best(bottom: float, top: float, first: int) -> tuple[_Problem, _Fit]:
        problem, fits = from_scratch(bottom, top, first)
        candidates[top] = fits
        return problem, fits[0]

    def warm(bottom: float, top: float, fit: _Fit) -> tuple[_Problem, _Fit]:
        problem = _problem_in(hits, n_elements, bottom, top)
        return problem, _solve(problem, fit.params, bending=False, tolerance=BAND_TOLERANCE)

    limit = band_top if fmax_hz is None else min(band_top, float(fmax_hz))

    def speed_of(fit: _Fit) -> float:
        return critical_speed(_tyre_of(fit.params, n_elements, float(diameter)))

    choice, tried = grow_band(peak_hz, limit, BAND_BELOW, scratch_best, warm, speed_of)
    if choice is None:
        raise IdentificationError(
            f"{hits[0].source}: the ring does not explain the lowest measured modes (bands tried: "
            + "; ".join(tried)
            + "): no identification. Check the sensor angles and the hit position; a tyre far from the "
            "radial ring may need the in-plane model",
            reason="the lowest modes are not explained",
            evidence={"peaks_hz": [float(f) for f in peak_hz], "bands_tried": list(tried)},
        )
    problem = choice.problem
    # the other starts of the starting band, carried to the chosen band
    start_fits = candidates.get(choice.top_hz) or [
        warm(choice.bottom_hz, choice.top_hz, f)[1] for f in list(candidates.values())[-1][1:]
    ]
    first = sorted([choice.fit, *[f for f in start_fits if f is not choice.fit]], key=lambda f: f.cost)
    all_peaks_hz = peak_hz
    peak_hz = peak_hz[choice.first : choice.last + 1]
    best1 = first[0]
    problem = replace(
        problem, weights=_weights_for(problem, best1.params), delay=delay, delay_sigma=delay_sigma
    )

    # pass 2: weighted by the noise, with the delay (a linear surrogate of the kernel's half delay)
    fits = [_refit(problem, f.params, False, float(diameter), threads) for f in first]
    fits.sort(key=lambda f: f.cost)
    best = fits[0]
    p_value = math.nan
    if bending is not False:
        start = _bending_start(best.params, peak_hz, n_elements, resolution=1.0 / hits[0].duration)
        with_b = _refit(problem, start, True, float(diameter), threads)
        dof = max(with_b.n_data - with_b.vector.size, 1)
        f_stat = (best.frf_chi2 - with_b.frf_chi2) / max(with_b.frf_chi2 / dof, 1e-300)
        p_value = float(stats.f.sf(max(f_stat, 0.0), 1, dof))
        if bending or p_value < BENDING_P_VALUE:
            best = with_b
    result = _assemble(
        problem, best, fits, peak_hz, float(diameter), p_value, delay, delay_sigma, threads, choice
    )
    _refuse_if_unsupported(result, best, choice, all_peaks_hz)
    return result


def _usable_top(hit: _Hit) -> float:
    """The top of the band a hit's FRFs can be fitted in, Hz: below the anti-alias filter's roll-off
    of time records; an FRF export's whole band (the analyser cut it)."""
    if hit.kind == "frf":
        return float(hit.frequency_hz[-1])
    return USABLE_BAND * hit.fs / ANTI_ALIAS_OVERSAMPLING


def _problem_in(hits: list[_Hit], n_elements: int, bottom: float, top: float) -> _Problem:
    """The unweighted problem (each channel scaled by its largest FRF) in the band bottom..top, Hz."""
    bands = [(h.frequency_hz >= bottom) & (h.frequency_hz <= top) for h in hits]
    scale_w = [
        np.full(len(h.sensor_elements), 1.0 / max(float(np.max(np.abs(h.h1[b]), initial=0.0)), 1e-300))
        for h, b in zip(hits, bands, strict=True)
    ]
    return _Problem(hits=hits, bands=bands, n_elements=n_elements, weights=scale_w)


def _hits_of(recs: Records, n_elements: int, given: PositionArguments) -> list[_Hit]:
    """One file's hits: its time records' one, or one per reference point of an FRF export."""
    geometry = _geometry_of(recs)
    if "frf" in set(recs.kinds):
        return _prepare_frf(recs, n_elements, given, geometry)
    return [_prepare(recs, n_elements, given, geometry)]


def _bending_start(p: FitParams, peak_hz: FloatArray, n_elements: int, resolution: float) -> FitParams:
    """A start for the fit with bending: S_f/m, S_n/m and S_b/m by linear least squares on ω_n² of the
    peaks the fit without bending has named (ω_n² = S_f/m + 4 S_n/m sin² + 16 S_b/m sin⁴), where that
    gives all three positive; else the fit's own with S_b/m = ``BENDING_START`` of S_n/m."""
    rows, orders = _match_orders(peak_hz, p, n_elements, resolution)
    if len(orders) < 4:
        return replace(p, s_b=BENDING_START * p.s_n)
    s2 = sin2(orders, n_elements)
    design = np.column_stack([np.ones_like(s2), 4.0 * s2, 16.0 * s2**2])
    (s_f, s_n, s_b), *_ = np.linalg.lstsq(design, (2.0 * np.pi * peak_hz[rows]) ** 2, rcond=None)
    if not (s_f > 0 and s_n > 0 and s_b > 0):
        return replace(p, s_b=BENDING_START * p.s_n)
    return replace(p, s_f=float(s_f), s_n=float(s_n), s_b=float(s_b))


def _spread(final: float, speeds: list[float]) -> tuple[float, float]:
    """(lowest, highest) of the final answer and the admissible bands' speeds, m/s."""
    finite = [v for v in [final, *speeds] if math.isfinite(v)]
    return (min(finite), max(finite)) if finite else (math.nan, math.nan)


def _refuse_if_unsupported(
    result: RecordsIdentification, best: _Fit, choice: BandChoice, peak_hz: FloatArray
) -> None:
    """Raise :class:`~tyre_ring.IdentificationError` when the fit does not support its answer: a
    parameter on its bound, an uncertainty past the value, orders the sensor pattern contradicts."""
    where = result.hits[0].source if result.hits else "the records"
    p = best.params
    evidence: dict[str, object] = {
        "band_hz": [choice.bottom_hz, choice.top_hz],
        "peaks_hz": [float(f) for f in peak_hz],
        "left_out_hz": list(choice.left_out_hz),
        "orders": list(result.orders),
        "critical_speed_kmh": result.critical_speed * 3.6 if math.isfinite(result.critical_speed) else None,
        "fit_rms": result.fit_rms,
    }
    at_bound = [
        name for name in ("s_f", "s_n", "inverse_mass") if getattr(p, name) <= BOUND_FACTOR * POSITIVE_FLOOR
    ]
    v_err = result.standard_errors.get("critical_speed_kmh", math.nan) / 3.6
    disagree = [m for m in result.modes if m.pattern_order != m.order and m.pattern_order not in m.aliases]
    problems: list[tuple[str, str]] = []
    if at_bound:
        problems.append(("a parameter on its bound", f"{', '.join(at_bound)} sit on the fit's lower bound"))
    if not (math.isfinite(result.critical_speed) and math.isfinite(v_err)) or v_err >= result.critical_speed:
        problems.append(
            (
                "the uncertainty exceeds the value",
                f"the critical speed {3.6 * result.critical_speed:.4g} ± {3.6 * v_err:.2g} km/h is not "
                "determined",
            )
        )
    if result.modes and len(disagree) > MAX_PATTERN_DISAGREEMENT * len(result.modes):
        problems.append(
            (
                "the orders contradict the sensor pattern",
                f"the sensor pattern contradicts the order of {len(disagree)} of {len(result.modes)} modes",
            )
        )
    if len(result.orders) < MIN_EXPLAINED_MODES:
        problems.append(
            ("too few modes explained", f"only {len(result.orders)} mode(s) in the band the ring explains")
        )
    if not problems:
        return
    evidence["failed"] = [reason for reason, _ in problems]
    raise IdentificationError(
        f"{where}: no identification: " + "; ".join(text for _, text in problems) + f" (band "
        f"{choice.bottom_hz:.0f}-{choice.top_hz:.0f} Hz, orders {list(result.orders)}). Try: sensors at "
        "other angles (the suggestion in the message of a fit that holds), a longer record or more "
        "averages, --fmax-hz, or the in-plane model for a tyre far from the radial ring",
        reason=problems[0][0],
        evidence=evidence,
    )


def _candidate(
    problem: _Problem, fit: _Fit, peak_hz: FloatArray, diameter: float, half: float, resolution: float
) -> Candidate:
    rows, orders = _match_orders(peak_hz, fit.params, problem.n_elements, resolution)
    f_model, _ = _order_frequencies_hz(fit.params, problem.n_elements)
    residual = f_model[orders] - peak_hz[rows]
    return Candidate(
        orders=tuple(orders),
        s_f_per_mass=fit.params.s_f,
        s_n_per_mass=fit.params.s_n,
        residual_hz=np.asarray(residual, dtype=np.float64),
        rms_residual_hz=float(np.sqrt(np.mean(residual**2))) if residual.size else math.nan,
        critical_speed=critical_speed(_tyre_of(fit.params, problem.n_elements, diameter)),
        half_delay=half,
        score=fit.cost,
    )


def _assemble(
    problem: _Problem,
    best: _Fit,
    fits: list[_Fit],
    peak_hz: FloatArray,
    diameter: float,
    p_value: float,
    delay: float,
    delay_sigma: float,
    threads: int | None,
    choice: BandChoice,
) -> RecordsIdentification:
    n_el = problem.n_elements
    p = best.params
    resolution = 1.0 / min(h.duration for h in problem.hits)
    others = [f for f in fits if f is not best]
    halves = _model_half_delays([p] + [f.params for f in others], problem.hits, n_el, diameter, threads)
    cand = _candidate(problem, best, peak_hz, diameter, float(halves[0]), resolution)
    alternatives: list[Candidate] = []
    for f, t in zip(others, halves[1:], strict=True):
        if f.cost - best.cost > AMBIGUITY_CHI2 * max(best.cost / max(best.n_data, 1), 1.0):
            continue
        c = _candidate(problem, f, peak_hz, diameter, float(t), resolution)
        if c.orders == cand.orders or any(c.orders == a.orders for a in alternatives):
            continue
        alternatives.append(c)
    ambiguous = any(abs(c.critical_speed / cand.critical_speed - 1.0) > AMBIGUITY_SPEED for c in alternatives)

    rows, orders = _match_orders(peak_hz, p, n_el, resolution)
    f_model, zeta = _order_frequencies_hz(p, n_el)
    cov = _covariance(best)
    err = np.sqrt(np.maximum(np.diag(cov), 0.0))
    v_cr, v_err = _speed_and_error(p, cov, best.bending, n_el, diameter)
    names = FitParams.error_names(best.bending)
    standard = {name: float(e) for name, e in zip(names, err, strict=True)}
    standard["mass"] = float(err[FitParams.index("inverse_mass")] / p.inverse_mass**2)
    standard.setdefault("s_b_per_mass", 0.0 if not best.bending else math.nan)
    standard["critical_speed_kmh"] = 3.6 * v_err
    standard.pop("inverse_mass")

    # the sensor pattern of each measured mode
    shapes, angles = _lsfd_shapes(problem, p, orders) if orders else (np.zeros((0, 0), complex), np.zeros(0))
    alias_mac = _alias_groups(angles, n_el) if angles.size else np.zeros((0, 0))
    all_orders, _ = order_weights(n_el)
    phi = np.cos(np.outer(angles, all_orders))
    evidence = []
    aliased_pairs: set[tuple[int, int]] = set()
    for k, (row, n) in enumerate(zip(rows, orders, strict=True)):
        sh = shapes[k]
        macs = np.array([_mac(sh, phi[:, j]) for j in range(all_orders.size)])
        pattern = _pattern_order(macs, n)
        aliases = tuple(int(j) for j in np.flatnonzero(alias_mac[n] > ALIAS_MAC) if j != n)
        aliased_pairs.update((min(n, j), max(n, j)) for j in aliases if j <= max(orders))
        evidence.append(
            ModeEvidence(
                order=int(n),
                frequency_hz=float(peak_hz[row]),
                model_frequency_hz=float(f_model[n]),
                damping_ratio=float(zeta[n]),
                shape=np.asarray(sh, dtype=np.complex128),
                angles=angles,
                mac=float(macs[n]),
                pattern_order=pattern,
                aliases=aliases,
            )
        )
    suggested = _suggest(angles, sorted(aliased_pairs), n_el) if aliased_pairs else ()

    hit_fits = []
    rss = ref = 0.0
    for hit, band, w in zip(problem.hits, problem.bands, problem.weights, strict=True):
        model = _model(p, hit, band, n_el)
        rss += float(np.sum(np.abs(hit.h1[band] - model) ** 2))
        ref += float(np.sum(np.abs(hit.h1[band]) ** 2))
        hit_fits.append(
            HitFit(
                source=hit.source,
                hit_element=hit.hit_element,
                sensor_elements=hit.sensor_elements,
                names=hit.names,
                quantity=hit.quantity,
                frequency_hz=hit.frequency_hz[band],
                measured=hit.h1[band],
                model=model,
                noise=1.0 / w if w.ndim == 1 else np.sqrt(np.mean(w**-2.0, axis=0)),
                half_delay=hit.half_delay,
                half_delay_uncertainty=hit.half_delay_sigma,
                pulse_s=hit.pulse_s,
                quality=hit.quality,
                sensor_nodes=hit.sensor_nodes,
            )
        )
    fit_rms = math.sqrt(rss / ref) if ref > 0 else math.nan

    top = max(float(h.frequency_hz[b][-1]) for h, b in zip(problem.hits, problem.bands, strict=True))
    unexplained = [float(f) for i, f in enumerate(peak_hz) if i not in rows and f <= top]
    band_hz = problem.hits[0].frequency_hz[problem.bands[0]]
    parts = [
        f"orders {list(orders)} from the FRFs of {sum(len(h.sensor_elements) for h in problem.hits)} "
        f"channel(s) in {len(problem.hits)} file(s), {band_hz.size} bins "
        f"{band_hz[0]:.0f}-{band_hz[-1]:.0f} Hz: "
        f"rms residual {100 * fit_rms:.2g} % of the FRF",
        f"critical speed {3.6 * v_cr:.1f} ± {3.6 * v_err:.2g} km/h (noise only)",
    ]
    if math.isfinite(delay):
        parts.append(
            f"half delay {1e3 * halves[0]:.2f} ms (model) against {1e3 * delay:.2f} ± "
            f"{1e3 * delay_sigma:.2f} ms measured"
            + (
                ""
                if best.delay_used
                else f" (left out of the fit: the FRF-only fit's delay is {best.delay_z:+.1f} σ off; "
                "check the front picker's arrival at the opposite sensor)"
            )
        )
    else:
        timed = [h for h in problem.hits if h.kind == "frf" and math.isfinite(h.band_limited_delay)]
        for h in timed:
            parts.append(
                f"half delay {1e3 * h.band_limited_delay:.2f} ms from the FRFs' band-limited impulse "
                f"response against {1e3 * model_band_limited_delay(p, h, n_el):.2f} ms from the model's "
                "(timed alike; a check, not fitted)"
            )
        notes = dict.fromkeys(h.delay_note for h in problem.hits if h.delay_note)
        parts += [note for note in notes] or ([] if timed else ["the half delay was not measured"])
    if math.isfinite(p_value):
        parts.append(
            f"bending S_b/m = {p.s_b:.4g} 1/s² (significant, p = {p_value:.2g})"
            if best.bending
            else f"bending not supported by the data (F-test p = {p_value:.2g})"
        )
    disagree = [m for m in evidence if m.pattern_order != m.order and m.pattern_order not in m.aliases]
    if disagree:
        parts.append(
            "the sensor pattern points elsewhere for "
            + ", ".join(
                f"order {m.order} ({m.frequency_hz:.1f} Hz: pattern {m.pattern_order}, MAC {m.mac:.2f})"
                for m in disagree
            )
        )
    if aliased_pairs:
        classes = ", ".join("{" + ", ".join(map(str, c)) + "}" for c in _classes(aliased_pairs))
        elements = ", ".join(str((problem.hits[0].hit_element + e) % n_el) for e in suggested)
        parts.append(
            f"the arrangement cannot tell orders {classes} apart by their pattern (the frequencies do); "
            f"a sensor at element(s) {elements} would"
        )
    for hit in problem.hits:
        if not hit.quality.ok:
            parts.append(f"{hit.source}: {hit.quality.message}")
    if unexplained:
        parts.append(
            "peaks in the band matched to no single order (close orders, or a mode the pattern leaves open): "
            + ", ".join(f"{f:.1f}" for f in unexplained)
            + " Hz"
        )
    if choice.left_out_hz:
        parts.append(
            "peaks left out of the fit, outside the band the ring explains: "
            + ", ".join(f"{f:.1f}" for f in choice.left_out_hz)
            + " Hz (membrane or cavity modes, side walls, or orders past the model)"
        )
    if ambiguous:
        speeds = ", ".join(f"{c.critical_speed_kmh:.0f}" for c in alternatives)
        parts.append(
            f"AMBIGUOUS: {len(alternatives)} other assignment(s) fit within the noise with critical "
            f"speeds {speeds} km/h"
        )
    tyre = _tyre_of(p, n_el, diameter, name="identified")
    return RecordsIdentification(
        tyre=tyre,
        orders=tuple(int(o) for o in orders),
        residual_hz=np.asarray(f_model[orders] - peak_hz[rows], dtype=np.float64),
        s_f_per_mass=p.s_f,
        s_n_per_mass=p.s_n,
        uncertainty=(float(err[FitParams.index("s_f")]), float(err[FitParams.index("s_n")])),
        critical_speed=v_cr,
        half_delay=float(halves[0]),
        alternatives=alternatives,
        ambiguous=ambiguous,
        message="; ".join(parts),
        frequencies_hz=np.asarray(peak_hz[rows], dtype=np.float64),
        model_frequencies_hz=np.asarray(f_model[orders], dtype=np.float64),
        s_b_per_mass=p.s_b,
        damping_ratios=np.asarray(zeta[orders], dtype=np.float64),
        measured_half_delay=delay,
        measured_half_delay_uncertainty=delay_sigma,
        fit_rms=fit_rms,
        standard_errors=standard,
        hits=tuple(hit_fits),
        modes=tuple(evidence),
        bending_p_value=p_value,
        suggested_elements=tuple(int(e) for e in suggested),
        band_hz=(choice.bottom_hz, choice.top_hz),
        fit_params=p,
        left_out_hz=choice.left_out_hz,
        critical_speed_model_form=_spread(v_cr, [speed for _, _, speed in choice.admissible]),
    )
