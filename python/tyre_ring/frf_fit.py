"""Identify a ring tyre from its hammer-test records: the ring's closed-form FRF fitted to the measured ones.

The paper's loop (Semsey 1992: "vary the parameters of the simulated model until the calculated time
delay and frequencies converge on the really measured values") from a file to a tyre, without a person
picking numbers in between:

1. **FRFs.** Each file is one hit: a force channel and accelerometers at known elements. The H1
   accelerance of every response channel is :func:`tyre_ring.signal.frf` of the force-windowed hit
   (rectangular window otherwise, no zero padding, so the bins are independent).
2. **Starts.** The peaks of the channels' summed FRF magnitude give measured eigenfrequencies; the
   frequency-only assignment search of :func:`tyre_ring.identify.identify` ranks order assignments
   (with the measured half delay) and each good one is a start.
3. **The fit.** ``scipy.optimize.least_squares`` over S_f/m, S_n/m, D_f/m, D_n/m, the mass scale 1/m
   (and S_b/m, see below) against the measured complex FRFs of every channel of every file, in a band
   round the modes, with the uniform ring's closed form (:func:`tyre_ring.dispersion.ring_frf`: all
   orders 0..N/2 at the sensors' angles from the hit). A hammer record stops before the tyre has rung
   out (0.25-0.5 s against decay times of 0.1-0.5 s), so the measured H1 is that of a truncated
   response; the model subtracts the exact spectrum of the part after the record's end (each order's
   free decay from the measured force: see ``_terms``), so the fit is exact for a ring and no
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

The positions come from the records' names (``"element <i>"``, as
:func:`tyre_ring.measure.virtual_measurement` writes them) or nodes (UFF response node, read as the
ring element; the force record's node is the hit), or from the arguments.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.fft
from scipy import stats
from scipy.optimize import least_squares, linear_sum_assignment

from .dispersion import (
    ComplexArray,
    FloatArray,
    FrfQuantity,
    order_damping,
    order_frequency_hz,
    order_response,
    order_stiffness,
    order_weights,
    sin2,
)
from .errors import InvalidParameterError
from .identify import DEFAULT_TOTAL_MASS, Candidate, Identification, identify
from .io import Record, Records, read_records
from .modal import critical_speed
from .model import Tyre
from .signal import (
    HitQuality,
    force_window,
    frf,
    frf_noise_floor,
    front_arrivals,
    hit_quality,
    mode_peaks,
    record_noise_rms,
)
from .simulate import Hammer, TyreBatch, simulate_batch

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
#: Model shapes with a MAC above this on the sensors are indistinguishable there (aliases).
ALIAS_MAC = 0.99
#: Half-width of the force window round the hammer peak, s (a few pulse durations and the
#: anti-alias filter's ringing).
FORCE_WINDOW_S = 5e-3
#: Relative uncertainty added to the measured half delay in the fit: the front picker's bias (~1 % on
#: virtual measurements) and the kernel detector's (a threshold crossing on stepped records).
DELAY_MODEL_UNCERTAINTY = 0.01
#: The measured half delay enters the fit when the FRF-only fit's model delay lies within this many
#: standard uncertainties of it; otherwise it is left out and the message says so.
DELAY_CONSISTENCY = 3.0
#: A record must hold at least this many periods of the lowest mode.
MIN_PERIODS = 10.0

_UNIT_QUANTITY: dict[str, FrfQuantity] = {
    "m/s^2": "accelerance",
    "m/s2": "accelerance",
    "m/s²": "accelerance",
    "g": "accelerance",
    "m/s": "mobility",
    "m": "receptance",
}
_ELEMENT_NAME = re.compile(r"^\s*element\s+(\d+)\s*$", re.IGNORECASE)


# --------------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class HitFit:
    """One hammer hit (one file): its measured FRFs and the fitted model's, in the fitted band.

    Attributes:
        source: the file (or "records").
        hit_element: the element hit. sensor_elements: the element of each response channel.
        names: the response channels' names. quantity: what the FRFs relate to the force.
        frequency_hz: (n_freq,) the fitted band's bins, Hz.
        measured: (n_freq, n_channels) H1 of the record, e.g. (m/s²)/N.
        model: (n_freq, n_channels) the fitted model's H1 of the same truncated record.
        noise: (n_channels,) the rms residual of each channel (its weight in the fit is 1/noise).
        half_delay: measured arrival at the point opposite the hit, s (NaN without a sensor there).
        half_delay_uncertainty: its standard uncertainty, s.
        pulse_s: the hammer pulse duration estimated from the force record, s.
        quality: the hit's check (:func:`tyre_ring.signal.hit_quality`: clipped, double hit).

    Example (a small ring, a noiseless virtual hit):
        >>> import tyre_ring as tr
        >>> truth = tr.Tyre(n_elements=24, diameter=0.6, mass=0.15, s_f=0.15 * 2.5e5, s_n=0.15 * 5e5,
        ...                 d_f=3.0, d_n=0.1)
        >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.25, integrator="exact",
        ...                   sensors=[0, 3, 6, 12])
        >>> fit = tr.identify_records(tr.measure.virtual_measurement(run, 4096.0, pretrigger_s=0.01),
        ...                           diameter=0.6)
        >>> hit = fit.hits[0]
        >>> hit.hit_element, hit.sensor_elements, hit.measured.shape == hit.model.shape
        (0, (0, 3, 6, 12), True)
    """

    source: str
    hit_element: int
    sensor_elements: tuple[int, ...]
    names: tuple[str, ...]
    quantity: FrfQuantity
    frequency_hz: FloatArray
    measured: ComplexArray
    model: ComplexArray
    noise: FloatArray
    half_delay: float
    half_delay_uncertainty: float
    pulse_s: float
    quality: HitQuality


@dataclass(frozen=True, eq=False)
class ModeEvidence:
    """What the records show of one mode of the identified tyre.

    Attributes:
        order: the order the fit gives the peak.
        frequency_hz: the measured peak, Hz. model_frequency_hz: the model's undamped ω_n/2π, Hz.
        damping_ratio: the model's ζ_n.
        shape: (n_channels_total,) complex residue of the mode at every channel of every hit (LSFD),
            scaled so that the model's is cos(n(θ − θ_hit)).
        angles: (n_channels_total,) the channels' angles from their hit, rad.
        mac: MAC of ``shape`` against the model's shape of ``order`` (NaN if the mode is not seen).
        pattern_order: the order whose shape fits ``shape`` best (the lowest of its aliases).
        aliases: other orders (0..N/2) whose shapes the arrangement cannot tell from ``order``'s.

    Example (a small ring, a noiseless virtual hit: the clearest mode's measured shape is the model's):
        >>> import tyre_ring as tr
        >>> truth = tr.Tyre(n_elements=24, diameter=0.6, mass=0.15, s_f=0.15 * 2.5e5, s_n=0.15 * 5e5,
        ...                 d_f=3.0, d_n=0.1)
        >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.25, integrator="exact",
        ...                   sensors=[0, 3, 6, 12])
        >>> fit = tr.identify_records(tr.measure.virtual_measurement(run, 4096.0, pretrigger_s=0.01),
        ...                           diameter=0.6)
        >>> clearest = max(fit.modes, key=lambda m: m.mac)
        >>> clearest.mac > 0.9, clearest.order in fit.orders
        (True, True)
    """

    order: int
    frequency_hz: float
    model_frequency_hz: float
    damping_ratio: float
    shape: ComplexArray
    angles: FloatArray
    mac: float
    pattern_order: int
    aliases: tuple[int, ...]


@dataclass(frozen=True, eq=False, repr=False)  # the summary of Identification
class RecordsIdentification(Identification):
    """:class:`~tyre_ring.identify.Identification` from hammer-test records, with the evidence.

    Attributes (beyond the base class):
        hits: the measured and fitted FRFs of each hit.
        modes: the modes the records show, with their shapes and pattern orders.
        bending_p_value: the F-test p-value of adding S_b (NaN if bending was not tried).
        suggested_elements: sensor elements (from the hit) that would tell the aliased orders apart.

    Example (a small ring, a noiseless virtual hit):
        >>> import tyre_ring as tr
        >>> truth = tr.Tyre(n_elements=24, diameter=0.6, mass=0.15, s_f=0.15 * 2.5e5, s_n=0.15 * 5e5,
        ...                 d_f=3.0, d_n=0.1)
        >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.25, integrator="exact",
        ...                   sensors=[0, 3, 6, 12])
        >>> fit = tr.identify_records(tr.measure.virtual_measurement(run, 4096.0, pretrigger_s=0.01),
        ...                           diameter=0.6)
        >>> isinstance(fit, tr.Identification), abs(fit.s_n_per_mass / 5e5 - 1) < 0.01, len(fit.hits)
        (True, True, 1)
    """

    hits: tuple[HitFit, ...] = ()
    modes: tuple[ModeEvidence, ...] = ()
    bending_p_value: float = math.nan
    suggested_elements: tuple[int, ...] = ()

    def to_json(self) -> dict[str, object]:
        """JSON-ready keys of ``tyre-ring identify --records FILE --json``."""
        out = super().to_json()

        def num(x: float) -> float | None:
            return None if not math.isfinite(x) else float(x)

        out["bending_p_value"] = num(self.bending_p_value)
        out["suggested_elements"] = list(self.suggested_elements)
        out["modes"] = [
            {
                "order": m.order,
                "frequency_hz": num(m.frequency_hz),
                "model_frequency_hz": num(m.model_frequency_hz),
                "damping_ratio": num(m.damping_ratio),
                "mac": num(m.mac),
                "pattern_order": m.pattern_order,
                "aliases": list(m.aliases),
            }
            for m in self.modes
        ]
        out["files"] = [
            {
                "source": h.source,
                "hit_element": h.hit_element,
                "sensor_elements": list(h.sensor_elements),
                "measured_half_delay_ms": num(1e3 * h.half_delay),
                "pulse_ms": num(1e3 * h.pulse_s),
                "clipped": h.quality.clipped,
                "double_hit": h.quality.double_hit,
                "hit_quality": h.quality.message,
            }
            for h in self.hits
        ]
        return out


# --------------------------------------------------------------------------------------------------
# one hit, prepared
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Hit:
    source: str
    fs: float
    force: FloatArray  # force-windowed, (n,)
    responses: FloatArray  # (n, n_ch)
    t0: float  # time of the first sample, s
    hit_element: int
    sensor_elements: tuple[int, ...]
    angles: FloatArray  # (n_ch,) θ_s − θ_hit, rad
    names: tuple[str, ...]
    quantity: FrfQuantity
    hit_time: float  # start of the hammer pulse, s (record time)
    n_pre: int  # samples before the hit (the pre-trigger, noise only)
    pulse_s: float
    half_delay: float
    half_delay_sigma: float
    quality: HitQuality
    frequency_hz: FloatArray  # rfft bins of the record (n_fft = n)
    h1: ComplexArray  # (n_freq, n_ch)
    force_spectrum: ComplexArray  # (n_freq,)

    @property
    def duration(self) -> float:
        return float(self.responses.shape[0] / self.fs)


def _is_force(r: Record) -> bool:
    return r.unit.strip() in ("N", "kN", "lbf") or any(w in r.name.lower() for w in ("force", "hammer"))


def _element_of(r: Record) -> int | None:
    m = _ELEMENT_NAME.match(r.name)
    if m:
        return int(m.group(1))
    return None


def _positions(
    recs: Records,
    force: Record,
    responses: list[Record],
    n_elements: int,
    hit_element: int | None,
    sensor_elements: Sequence[int] | None,
) -> tuple[int, tuple[int, ...]]:
    where = recs.source or "the records"
    if sensor_elements is not None:
        sensors = tuple(int(s) for s in sensor_elements)
        if len(sensors) != len(responses):
            raise InvalidParameterError(
                f"{where}: --sensor-elements gives {len(sensors)} positions for {len(responses)} "
                f"response channels ({', '.join(r.name for r in responses)})"
            )
    else:
        named = [_element_of(r) for r in responses]
        if all(e is not None for e in named):
            sensors = tuple(int(e) for e in named if e is not None)
        else:
            nodes = [r.node for r in responses]
            if all(nd is not None for nd in nodes) and len(set(nodes)) == len(nodes):
                sensors = tuple(int(nd) for nd in nodes if nd is not None)
            else:
                raise InvalidParameterError(
                    f"{where}: the sensor positions are unknown (channels "
                    f"{', '.join(repr(r.name) for r in responses)} are not named 'element <i>' and have no "
                    "distinct UFF response nodes): give --sensor-elements (sensor_elements=), the ring "
                    "element of each response channel"
                )
    if hit_element is not None:
        hit = int(hit_element)
    else:
        named_hit = _element_of(force)
        if named_hit is not None:
            hit = named_hit
        elif force.node is not None:
            hit = int(force.node)
        else:
            raise InvalidParameterError(
                f"{where}: the hit position is unknown (the force channel {force.name!r} has no UFF "
                "response node): give --hit-element (hit_element=), the ring element the hammer struck"
            )
    for e in (hit, *sensors):
        if not 0 <= e < n_elements:
            raise InvalidParameterError(
                f"{where}: element {e} is not on a ring of {n_elements} elements (0..{n_elements - 1})"
            )
    if len(set(sensors)) != len(sensors):
        raise InvalidParameterError(f"{where}: two response channels at one element: {list(sensors)}")
    return hit, sensors


def _pulse(force: FloatArray, fs: float, t0: float) -> tuple[float, float]:
    """(start time, duration) of the hammer pulse, s. The duration τ from the fall of the force's
    spectrum over the anti-alias band (a half-sine's is π²cos(ωτ/2)/(π² − ω²τ²) of its impulse), the
    start from the pulse's centroid, which lies τ/2 after it (the filter is zero-phase)."""
    from scipy.optimize import minimize_scalar

    spec = np.abs(scipy.fft.rfft(force))
    f = scipy.fft.rfftfreq(force.size, 1.0 / fs)
    use = f <= 0.7 * fs / 2.56
    ratio = spec[use] / max(spec[0], 1e-300)
    w = 2.0 * np.pi * f[use]

    def misfit(tau: float) -> float:
        u = w * tau
        den = np.pi**2 - u**2
        safe = np.where(np.abs(den) < 1e-9, 1e-9, den)
        model = np.abs(np.where(np.abs(den) < 1e-9, np.pi / 4 * np.pi, np.pi**2 * np.cos(u / 2) / safe))
        return float(np.sum((ratio - model) ** 2))

    tau = float(minimize_scalar(misfit, bounds=(0.0, 5e-3), method="bounded", options={"xatol": 1e-7}).x)
    weight = np.abs(force)
    t = t0 + np.arange(force.size) / fs
    centre = float((weight * t).sum() / weight.sum())
    if tau < 1.0 / fs:  # an impulse of a sample: an ideal hit
        return centre, 0.0
    return centre - 0.5 * tau, tau


def _measured_half_delay(
    responses: FloatArray,
    force: FloatArray,
    sensors: Sequence[int],
    hit_element: int,
    n_elements: int,
    fs: float,
    t0: float,
    pretrigger_s: float,
) -> tuple[float, float]:
    """The front's arrival at the point opposite the hit after the hit, s, and its standard
    uncertainty (:func:`tyre_ring.signal.front_arrivals`: the kernel's detector from accelerometer
    records); NaN without a sensor there."""
    opposite = (hit_element + n_elements // 2) % n_elements
    if n_elements % 2 or opposite not in sensors:
        return math.nan, math.nan
    reference = list(sensors).index(hit_element) if hit_element in sensors else 0
    arrivals = front_arrivals(
        responses,
        fs,
        reference=reference,
        pretrigger_s=pretrigger_s if pretrigger_s * fs >= 8 else None,
        elements=list(sensors),
        hit_element=hit_element,
        n_elements=n_elements,
        t0=t0,
        force=force,
    )
    s = list(sensors).index(opposite)
    t, u = float(arrivals.delay_s[s]), float(arrivals.uncertainty_s[s])
    if not (t > 0 and math.isfinite(u)):
        return math.nan, math.nan
    # the estimate's stated uncertainty is its noise; the picker's bias on virtual measurements and the
    # kernel's own threshold detector on a stepped lattice add ~1 % (DELAY_MODEL_UNCERTAINTY)
    return t, math.hypot(u, DELAY_MODEL_UNCERTAINTY * t)


def _prepare(
    recs: Records,
    n_elements: int,
    hit_element: int | None,
    sensor_elements: Sequence[int] | None,
) -> _Hit:
    where = recs.source or "the records"
    if len(recs) == 0:
        raise InvalidParameterError(f"{where}: no records")
    kinds = set(recs.kinds)
    if kinds != {"time"}:
        raise InvalidParameterError(
            f"{where}: identification needs time records of a hammer hit (force and accelerometers); "
            f"these are {sorted(kinds)}"
        )
    rates = {r.name: r.fs_hz for r in recs}
    if any(v is None for v in rates.values()):
        raise InvalidParameterError(f"{where}: a record is not uniformly sampled in seconds: {rates}")
    if len({round(float(v), 6) for v in rates.values() if v is not None}) > 1:
        listing = ", ".join(f"{k}: {v:g} Hz" for k, v in rates.items())
        raise InvalidParameterError(
            f"{where}: the channels are sampled at different rates ({listing}): resample them to one rate"
        )
    if not recs.can_stack():
        raise InvalidParameterError(
            f"{where}: the channels differ in length or start: they must share one time axis"
        )
    forces = [r for r in recs if _is_force(r)]
    responses = [r for r in recs if not _is_force(r)]
    if not forces:
        raise InvalidParameterError(
            f"{where}: no force channel (unit N, or 'force'/'hammer' in its name): the FRF fit needs the "
            "hammer's force; without it use `tyre-ring analyze` for the peaks and `tyre-ring identify "
            "--freqs-hz ... --delay-ms ...`"
        )
    if len(forces) > 1:
        raise InvalidParameterError(
            f"{where}: several force channels ({', '.join(r.name for r in forces)}): one hit per file"
        )
    if not responses:
        raise InvalidParameterError(f"{where}: only a force channel, no response to fit")
    units = {r.unit.strip() for r in responses}
    if len(units) > 1:
        raise InvalidParameterError(f"{where}: the response channels have different units {sorted(units)}")
    unit = units.pop()
    quantity = _UNIT_QUANTITY.get(unit, "accelerance")
    scale = 9.80665 if unit == "g" else 1.0
    force_rec = forces[0]
    hit, sensors = _positions(recs, force_rec, responses, n_elements, hit_element, sensor_elements)
    fs = float(rates[force_rec.name] or 0.0)
    t0 = float(force_rec.abscissa[0])
    f_raw = np.asarray(force_rec.values, dtype=np.float64)
    if not np.any(f_raw != 0.0):
        raise InvalidParameterError(f"{where}: the force channel {force_rec.name!r} is all zeros")
    x = np.stack([np.asarray(r.values, dtype=np.float64) for r in responses], axis=1) * scale
    f_win = f_raw * force_window(f_raw, fs, FORCE_WINDOW_S)
    h = frf(f_win, x, fs, method="transient", n_fft=f_raw.size)
    hit_time, pulse_s = _pulse(f_win, fs, t0)
    pretrigger = max(0.0, hit_time - t0 - 1e-3)
    quality = hit_quality(f_raw, fs, responses=x)
    if quantity == "accelerance":
        half, half_sigma = _measured_half_delay(x, f_raw, sensors, hit, n_elements, fs, t0, pretrigger)
    else:
        half = half_sigma = math.nan
    spectrum_f = scipy.fft.rfft(f_win)
    theta = 2.0 * np.pi * (np.asarray(sensors) - hit) / n_elements
    return _Hit(
        source=where,
        fs=fs,
        force=f_win,
        responses=x,
        t0=t0,
        hit_element=hit,
        sensor_elements=sensors,
        angles=theta,
        names=tuple(r.name for r in responses),
        quantity=quantity,
        hit_time=hit_time,
        n_pre=max(0, int((hit_time - t0 - 1e-3) * fs)),
        pulse_s=pulse_s,
        half_delay=half,
        half_delay_sigma=half_sigma,
        quality=quality,
        frequency_hz=h.frequency_hz,
        h1=np.asarray(h.h1).reshape(h.frequency_hz.size, -1),
        force_spectrum=np.asarray(spectrum_f, dtype=np.complex128),
    )


# --------------------------------------------------------------------------------------------------
# the model: the ring's FRF as the truncated record shows it
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Params:
    a: float  # S_f/m, 1/s²
    b: float  # S_n/m, 1/s²
    c: float  # S_b/m, 1/s²
    d_f: float  # D_f/m, 1/s
    d_n: float  # D_n/m, 1/s
    g: float  # 1/m, 1/kg
    skew: float = 0.0  # delay of the responses after the force channel, s

    def vector(self, bending: bool) -> FloatArray:
        v = [self.a, self.b, self.d_f, self.d_n, self.g, self.skew] + ([self.c] if bending else [])
        return np.array(v, dtype=np.float64)

    @classmethod
    def of(cls, v: FloatArray, bending: bool, c: float = 0.0) -> _Params:
        return cls(
            a=float(v[0]),
            b=float(v[1]),
            c=float(v[6]) if bending else c,
            d_f=float(v[2]),
            d_n=float(v[3]),
            g=float(v[4]),
            skew=float(v[5]),
        )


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


def _terms(p: _Params, hit: _Hit, band: npt.NDArray[np.bool_], n_elements: int, jacobian: bool) -> _Terms:
    """The ring's H1 of the truncated record, order by order. The full response's is
    g·(iω)^k/(ω_n² − ω² + iωc_n/m) (:func:`tyre_ring.dispersion.order_response`); a record stops before
    the tyre has rung out, so the part after its end is subtracted: after the pulse each order rings
    freely, x(t) = Σ_p A_p e^{pt} over its two poles p = −c_n/2m ± iQ, with A_p = g R_p L(p), residue
    R_p = p^k/(2iQ) and L(p) = ∫f(s)e^{−ps}ds of the measured force; its samples k ≥ n sum to
    A_p e^{pnΔ}/(1 − e^{(p−iω)Δ}) on the n-point FFT's bins (e^{−iωnΔ} = 1), divided by the force's
    spectrum F(ω)."""
    orders, _ = order_weights(n_elements)
    wn2 = order_stiffness(p.a, p.b, orders, n_elements, p.c)
    beta = order_damping(p.d_f, p.d_n, orders, n_elements)
    w = 2.0 * np.pi * hit.frequency_hz[band]
    k = _POWER[hit.quantity]
    direct = p.g * order_response(w, wn2, beta, hit.quantity)  # (F, O)

    q = np.sqrt((wn2 - 0.25 * beta**2).astype(np.complex128))
    q = np.where(np.abs(q) < 1e-9, 1e-9, q)
    big_q = np.stack([q, -q], axis=1)  # (O, 2)
    poles = -0.5 * beta[:, np.newaxis] + 1j * big_q
    dt = 1.0 / hit.fs
    nz = np.flatnonzero(hit.force)
    tk = nz * dt
    e_force = np.exp(-poles[..., np.newaxis] * tk)  # (O, 2, K)
    laplace = (e_force @ hit.force[nz]) * dt
    n_t = hit.responses.shape[0] * dt
    amp = p.g * poles**k / (2j * big_q) * laplace * np.exp(poles * n_t)  # (O, 2)
    z = np.exp(-1j * w * dt)[:, np.newaxis, np.newaxis]  # (F, 1, 1)
    ez = np.exp(poles * dt)[np.newaxis] * z  # (F, O, 2)
    tail = amp[np.newaxis] / (1.0 - ez)  # (F, O, 2)
    over_f = 1.0 / hit.force_spectrum[band][:, np.newaxis]
    value = direct - tail.sum(axis=2) * over_f
    shift = np.exp(-1j * w * p.skew)
    if not jacobian:
        return _Terms(value, None, None, shift, w)

    den = wn2[np.newaxis, :] - w[:, np.newaxis] ** 2 + 1j * w[:, np.newaxis] * beta[np.newaxis, :]
    d_direct_k = -direct / den  # ∂/∂ω_n²
    d_direct_b = d_direct_k * 1j * w[:, np.newaxis]  # ∂/∂(c_n/m)
    # d ln T/dp at fixed Q, and the poles' and Q's derivatives by ω_n² and c_n/m
    d_laplace = -(e_force @ (tk * hit.force[nz])) * dt
    with np.errstate(divide="ignore", invalid="ignore"):
        g_fixed = np.where(np.abs(poles) > 0, k / poles, 0.0) + d_laplace / laplace + n_t
    g_p = g_fixed[np.newaxis] + dt * ez / (1.0 - ez)  # (F, O, 2)
    dp_k, dq_k = 1j / (2.0 * big_q), 1.0 / (2.0 * big_q)
    dp_b, dq_b = -0.5 - 1j * beta[:, np.newaxis] / (4.0 * big_q), -beta[:, np.newaxis] / (4.0 * big_q)
    d_tail_k = (tail * (g_p * dp_k[np.newaxis] - (dq_k / big_q)[np.newaxis])).sum(axis=2)
    d_tail_b = (tail * (g_p * dp_b[np.newaxis] - (dq_b / big_q)[np.newaxis])).sum(axis=2)
    return _Terms(value, d_direct_k - d_tail_k * over_f, d_direct_b - d_tail_b * over_f, shift, w)


def _shape_matrix(angles: FloatArray, n_elements: int) -> FloatArray:
    orders, weights = order_weights(n_elements)
    return np.asarray(weights * np.cos(np.outer(angles, orders)) / n_elements, dtype=np.float64)


def _apply(per_order: ComplexArray, shape: FloatArray, shift: ComplexArray) -> ComplexArray:
    # real and imaginary parts apart: a complex-by-real matmul upcasts to a (threaded, slow) zgemm
    h = per_order.real @ shape.T + 1j * (per_order.imag @ shape.T)
    return np.asarray(h * shift[:, np.newaxis], dtype=np.complex128)


def _model(
    p: _Params, hit: _Hit, band: npt.NDArray[np.bool_], n_elements: int, shape: FloatArray | None = None
) -> ComplexArray:
    """The model's H1 (n_freq, n_channels) of the hit's truncated record; ``shape`` (n_channels,
    n_orders) replaces the ring's order-to-channel matrix (a subset of orders, or one at unit residue)."""
    t = _terms(p, hit, band, n_elements, jacobian=False)
    return _apply(t.value, _shape_matrix(hit.angles, n_elements) if shape is None else shape, t.shift)


def _model_jacobian(
    p: _Params, hit: _Hit, band: npt.NDArray[np.bool_], n_elements: int, bending: bool
) -> tuple[ComplexArray, ComplexArray]:
    """The model's H1 and its derivatives by the parameter vector (:meth:`_Params.vector`), (P, F, C)."""
    t = _terms(p, hit, band, n_elements, jacobian=True)
    assert t.d_stiffness is not None and t.d_damping is not None
    shape = _shape_matrix(hit.angles, n_elements)
    orders, _ = order_weights(n_elements)
    s2 = sin2(orders, n_elements)
    h = _apply(t.value, shape, t.shift)
    cols = [
        _apply(t.d_stiffness, shape, t.shift),  # a
        _apply(t.d_stiffness * (4.0 * s2), shape, t.shift),  # b
        _apply(t.d_damping, shape, t.shift),  # d_f
        _apply(t.d_damping * (4.0 * s2), shape, t.shift),  # d_n
        h / p.g,  # g
        -1j * t.omega[:, np.newaxis] * h,  # skew
    ]
    if bending:
        cols.append(_apply(t.d_stiffness * (16.0 * s2**2), shape, t.shift))
    return h, np.stack(cols)


@dataclass
class _Problem:
    hits: list[_Hit]
    bands: list[npt.NDArray[np.bool_]]
    n_elements: int
    weights: list[FloatArray]  # per hit (n_ch,) 1/noise
    delay: float = math.nan  # measured half delay, s
    delay_sigma: float = math.nan
    delay_model: tuple[FloatArray, float, FloatArray] | None = None  # linear surrogate: (v0, T(v0), ∇T)

    def frf_residual(self, p: _Params) -> FloatArray:
        parts = []
        for hit, band, w in zip(self.hits, self.bands, self.weights, strict=True):
            r = (hit.h1[band] - _model(p, hit, band, self.n_elements)) * w
            parts.append(r.real.ravel())
            parts.append(r.imag.ravel())
        return np.concatenate(parts)

    def frf_residual_and_jacobian(self, p: _Params, bending: bool) -> tuple[FloatArray, FloatArray]:
        parts, jparts = [], []
        for hit, band, w in zip(self.hits, self.bands, self.weights, strict=True):
            h, dh = _model_jacobian(p, hit, band, self.n_elements, bending)
            r = (hit.h1[band] - h) * w
            dr = -dh * w
            parts += [r.real.ravel(), r.imag.ravel()]
            jparts += [dr.real.reshape(dr.shape[0], -1).T, dr.imag.reshape(dr.shape[0], -1).T]
        return np.concatenate(parts), np.concatenate(jparts, axis=0)

    def delay_jacobian(self, size: int) -> FloatArray:
        if self.delay_model is None or not math.isfinite(self.delay):
            return np.zeros((0, size))
        _, _, grad = self.delay_model
        row = np.zeros((1, size))
        row[0, : len(grad)] = grad / self.delay_sigma
        return row

    def delay_residual(self, v: FloatArray) -> FloatArray:
        if self.delay_model is None or not math.isfinite(self.delay):
            return np.zeros(0)
        v0, t0, grad = self.delay_model
        m = len(grad)
        t = t0 + float(np.dot(grad, (v[:m] - v0[:m])))
        return np.array([(t - self.delay) / self.delay_sigma])


@dataclass(frozen=True)
class _Fit:
    params: _Params
    bending: bool
    cost: float  # χ² (FRF + delay)
    frf_chi2: float
    n_data: int
    jac: FloatArray
    vector: FloatArray
    delay_z: float = math.nan  # (model − measured half delay)/uncertainty at the FRF-only fit
    delay_used: bool = False  # the delay entered the fit (|delay_z| ≤ DELAY_CONSISTENCY)


def _solve(problem: _Problem, start: _Params, bending: bool, max_nfev: int = 100) -> _Fit:
    v0 = start.vector(bending)
    scale = np.maximum(np.abs(v0), 1e-6)
    scale[2] = max(scale[2], 1.0)
    scale[3] = max(scale[3], 0.1)
    scale[5] = 1e-5
    if bending:
        scale[6] = max(scale[6], 1e-3 * start.b)
    c_fixed = start.c

    cache: dict[bytes, tuple[FloatArray, FloatArray]] = {}

    def evaluate(u: FloatArray) -> tuple[FloatArray, FloatArray]:
        key = u.tobytes()
        if key not in cache:
            cache.clear()
            v = u * scale
            r, j = problem.frf_residual_and_jacobian(_Params.of(v, bending, c_fixed), bending)
            r = np.concatenate([r, problem.delay_residual(v)])
            j = np.concatenate([j, problem.delay_jacobian(v.size)], axis=0) * scale[np.newaxis, :]
            cache[key] = (r, j)
        return cache[key]

    def fun(u: FloatArray) -> FloatArray:
        return evaluate(u)[0]

    def jac(u: FloatArray) -> FloatArray:
        return evaluate(u)[1]

    lower = np.zeros(v0.size)
    lower[0] = lower[1] = lower[4] = 1e-12
    lower[5] = -np.inf
    res = least_squares(
        fun,
        v0 / scale,
        jac=jac,
        bounds=(lower / scale, np.inf),
        method="trf",
        x_scale="jac",
        tr_solver="lsmr",
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
        max_nfev=max_nfev,
    )
    v = res.x * scale
    p = _Params.of(v, bending, c_fixed)
    r_frf = problem.frf_residual(p)
    return _Fit(
        params=p,
        bending=bending,
        cost=float(res.fun @ res.fun),
        frf_chi2=float(r_frf @ r_frf),
        n_data=int(r_frf.size),
        jac=np.asarray(res.jac / scale[np.newaxis, :], dtype=np.float64),
        vector=v,
    )


# --------------------------------------------------------------------------------------------------
# starts: peaks and the frequency-only assignment search
# --------------------------------------------------------------------------------------------------
def _peaks_hz(hits: list[_Hit], fmax: float) -> tuple[FloatArray, FloatArray]:
    """Measured eigenfrequencies (and half-power ζ): :func:`tyre_ring.signal.mode_peaks` of each hit's
    H1 (zero padded) over the floor its channels' noise puts under them, merged over the hits."""
    found: list[tuple[float, float, float]] = []
    for hit in hits:
        h = frf(hit.force, hit.responses, hit.fs, method="transient")
        h1 = np.asarray(h.h1).reshape(h.frequency_hz.size, -1)
        pre = hit.n_pre / hit.fs if hit.n_pre >= 32 else None
        noise = record_noise_rms(hit.responses, hit.fs, pretrigger_s=pre)
        floor = (
            frf_noise_floor(hit.force, noise, hit.fs, hit.responses.shape[0]) if np.any(noise > 0) else None
        )
        mp = mode_peaks(
            h.frequency_hz,
            h1,
            noise_floor=floor,
            resolution_hz=h.resolution_hz,
            fmin_hz=5.0 / hit.duration,
            fmax_hz=fmax,
            min_channels=min(2, h1.shape[1]),
        )
        found += [
            (float(f), float(z), float(c))
            for f, z, c in zip(mp.frequency_hz, mp.damping_ratio, mp.confidence, strict=True)
        ]
    found.sort()
    merged: list[tuple[float, float, float]] = []
    for item in found:
        if merged and item[0] - merged[-1][0] < 1.5 / min(h.duration for h in hits):
            if item[2] > merged[-1][2]:
                merged[-1] = item
        else:
            merged.append(item)
    return np.array([m[0] for m in merged]), np.array([m[1] for m in merged])


# --------------------------------------------------------------------------------------------------
# the public function
# --------------------------------------------------------------------------------------------------
def _as_records_list(records: Any) -> list[Records]:
    if isinstance(records, Records):
        return [records]
    if isinstance(records, (str, bytes)) or hasattr(records, "__fspath__"):
        return [read_records(records)]
    if isinstance(records, Sequence):
        out: list[Records] = []
        for item in records:
            out.extend(_as_records_list(item))
        if not out:
            raise InvalidParameterError("no records given")
        return out
    raise InvalidParameterError(
        f"records must be Records, a file path or a list of them, got {type(records).__name__}"
    )


def _bending_start(p: _Params, peak_hz: FloatArray, n_elements: int, resolution: float) -> _Params:
    """A start for the fit with bending: S_f/m, S_n/m and S_b/m by linear least squares on ω_n² of the
    peaks the fit without bending has named (ω_n² = a + 4b sin² + 16c sin⁴), where that gives c ≥ 0."""
    rows, orders = _match_orders(peak_hz, p, n_elements, resolution)
    if len(orders) < 4:
        return replace(p, c=1e-3 * p.b)
    s2 = sin2(orders, n_elements)
    design = np.column_stack([np.ones_like(s2), 4.0 * s2, 16.0 * s2**2])
    (a, b, c), *_ = np.linalg.lstsq(design, (2.0 * np.pi * peak_hz[rows]) ** 2, rcond=None)
    if not (a > 0 and b > 0 and c > 0):
        return replace(p, c=1e-3 * p.b)
    return replace(p, a=float(a), b=float(b), c=float(c))


def _check_length(hits: list[_Hit], f_low: float) -> None:
    for hit in hits:
        if hit.duration * f_low < MIN_PERIODS:
            raise InvalidParameterError(
                f"{hit.source}: the record of {hit.duration:.3g} s is too short to resolve the lowest mode "
                f"({f_low:.1f} Hz): it needs at least {MIN_PERIODS / f_low:.3g} s ({MIN_PERIODS:g} periods)"
            )


def _weights_for(problem: _Problem, p: _Params) -> list[FloatArray]:
    """Each channel's weight: 1 / its rms residual (the noise in H1 the fit cannot explain)."""
    out = []
    for hit, band in zip(problem.hits, problem.bands, strict=True):
        r = hit.h1[band] - _model(p, hit, band, problem.n_elements)
        rms = np.sqrt(np.mean(np.abs(r) ** 2, axis=0) / 2.0)
        floor = 1e-9 * float(np.max(np.abs(hit.h1[band])))
        out.append(1.0 / np.maximum(rms, floor))
    return out


def _vp_gain(problem: _Problem, p: _Params) -> float:
    """The mass scale 1/m that best fits the data for the other parameters (the model is linear in it)."""
    num = den = 0.0
    unit = replace(p, g=1.0)
    for hit, band, w in zip(problem.hits, problem.bands, problem.weights, strict=True):
        m = _model(unit, hit, band, problem.n_elements) * w
        d = hit.h1[band] * w
        num += float(np.real(np.vdot(m, d)))
        den += float(np.real(np.vdot(m, m)))
    return max(num / den, 1e-12) if den > 0 else p.g


def _model_half_delays(
    fits: list[_Params], hits: list[_Hit], n_elements: int, diameter: float, threads: int | None
) -> FloatArray:
    """The kernel's half delay (its own front detector, noiseless) of each parameter set, one batched run."""
    hit = next((h for h in hits if math.isfinite(h.half_delay)), hits[0])
    # the dynamics depend on the parameters per mass only: any mass will do
    unit = 1.0 / (DEFAULT_TOTAL_MASS / n_elements)
    tyres = [_tyre_of(replace(p, g=unit), n_elements, diameter) for p in fits]
    # long enough for the slowest candidate's front: half the ring at the long-wave speed Δ√(S_n/m)
    # (a belt far softer than any tyre's, S_n/m < 1e4 1/s², is not timed)
    duration = min(3.0 * n_elements / (2.0 * math.sqrt(max(min(p.b for p in fits), 1e4))), 0.5)
    run = simulate_batch(
        TyreBatch.from_tyres(tyres),
        Hammer(element=hit.hit_element, impulse=1e-2, duration=hit.pulse_s),
        duration=duration,
        integrator="exact",
        sensors=[(hit.hit_element + n_elements // 2) % n_elements],
        record_every=10**9,
        threads=threads,
    )
    return np.asarray(run.half_delay, dtype=np.float64)


def _tyre_of(p: _Params, n_elements: int, diameter: float, name: str | None = None) -> Tyre:
    m = 1.0 / p.g
    return Tyre(
        n_elements=n_elements,
        diameter=diameter,
        mass=m,
        s_f=p.a * m,
        s_n=p.b * m,
        s_b=p.c * m,
        d_f=p.d_f * m,
        d_n=p.d_n * m,
        name=name,
    )


def _order_frequencies_hz(p: _Params, n_elements: int) -> tuple[FloatArray, FloatArray]:
    """Undamped frequency (Hz) and damping ratio of every order 0..N/2."""
    orders, _ = order_weights(n_elements)
    wn2 = order_stiffness(p.a, p.b, orders, n_elements, p.c)
    wn = np.sqrt(np.maximum(wn2, 0.0))
    zeta = 0.5 * order_damping(p.d_f, p.d_n, orders, n_elements) / np.maximum(wn, 1e-12)
    return wn / (2.0 * math.pi), zeta


def _match_orders(
    peaks_hz: FloatArray, p: _Params, n_elements: int, resolution: float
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


def _lsfd_shapes(problem: _Problem, p: _Params, orders: Sequence[int]) -> tuple[ComplexArray, FloatArray]:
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


def _covariance(fit: _Fit) -> FloatArray:
    """The parameters' covariance, (JᵀJ)⁻¹ χ²/dof, with J's columns normalised first (the parameters
    span 10 orders of magnitude)."""
    dof = max(fit.n_data - fit.vector.size, 1)
    s2 = max(fit.frf_chi2 / dof, 1e-300)
    norm = np.linalg.norm(fit.jac, axis=0)
    norm = np.where(norm > 0, norm, 1.0)
    jn = fit.jac / norm
    try:
        inner = np.linalg.inv(jn.T @ jn)
    except np.linalg.LinAlgError:
        return np.full((fit.vector.size, fit.vector.size), np.nan)
    return np.asarray(inner / np.outer(norm, norm) * s2, dtype=np.float64)


def _speed_and_error(
    p: _Params, cov: FloatArray, bending: bool, n_elements: int, diameter: float
) -> tuple[float, float]:
    """Critical speed, m/s, and its standard error from the parameters' covariance (delta method)."""
    v0 = critical_speed(_tyre_of(p, n_elements, diameter))
    idx = [0, 1] + ([6] if bending else [])
    grad = np.zeros(cov.shape[0])
    for i in idx:
        step = 1e-6 * max(abs(p.vector(bending)[i]), 1.0)
        v = p.vector(bending)
        v[i] += step
        grad[i] = (critical_speed(_tyre_of(_Params.of(v, bending, p.c), n_elements, diameter)) - v0) / step
    return v0, float(math.sqrt(max(float(grad @ cov @ grad), 0.0)))


def identify_records(
    records: Any,
    diameter: float,
    n_elements: int = 72,
    *,
    hit_element: int | None = None,
    sensor_elements: Sequence[int] | None = None,
    bending: bool | None = None,
    fmax_hz: float | None = None,
    threads: int | None = None,
) -> RecordsIdentification:
    """Identify a uniform ring tyre from hammer-test records: its stiffnesses, damping, mass, the order
    of each measured mode and the critical speed (the module docstring gives the method).

    Args:
        records: :class:`tyre_ring.io.Records` of one hit (force and accelerometers), a file path,
            or a list of them (several hits of one tyre, e.g. with the sensors moved: one fit).
        diameter: tyre diameter D, m.
        n_elements: N of the model.
        hit_element, sensor_elements: the element hit and the element of each response channel (in
            the records' order), where the records do not name them (``"element <i>"`` or UFF nodes).
        bending: fit S_b (True), not (False), or when the data support it (None: an F-test).
        fmax_hz: top of the fitted band, Hz (None: above the highest measured mode).
        threads: kernel threads for the hammer runs of the half delay.

    Returns:
        :class:`RecordsIdentification`.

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
    if isinstance(n_elements, bool) or not isinstance(n_elements, int) or n_elements < 3:
        raise InvalidParameterError(f"n_elements = {n_elements!r} must be an integer >= 3")
    hits = [_prepare(r, n_elements, hit_element, sensor_elements) for r in _as_records_list(records)]
    fs_min = min(h.fs for h in hits)
    band_top = 0.8 * fs_min / 2.56
    peak_hz, peak_zeta = _peaks_hz(hits, band_top)
    if peak_hz.size < 2:
        raise InvalidParameterError(
            f"{hits[0].source}: fewer than two modes stand out of the FRFs ({peak_hz.size} found): "
            "no identification (is the hammer force recorded, the record long enough?)"
        )
    _check_length(hits, float(peak_hz[0]))

    # the measured half delay: the hits' weighted mean
    d = np.array([h.half_delay for h in hits])
    sd = np.array([h.half_delay_sigma for h in hits])
    ok = np.isfinite(d) & np.isfinite(sd) & (sd > 0)
    if np.any(ok):
        wts = 1.0 / sd[ok] ** 2
        delay = float(np.sum(wts * d[ok]) / wts.sum())
        delay_sigma = float(1.0 / math.sqrt(wts.sum()))
    else:
        delay = delay_sigma = math.nan

    # starts: the frequency-only assignment search on the clearest peaks
    use = peak_hz[: min(peak_hz.size, 6)]
    seed = identify(
        use,
        diameter=float(diameter),
        n_elements=n_elements,
        delay=delay if math.isfinite(delay) else None,
        tolerance_hz=5.0,
        delay_tolerance=max(3.0 * delay_sigma, 1e-3) if math.isfinite(delay) else 1.5e-3,
        threads=threads,
    )
    starts = [(seed.orders, seed.s_f_per_mass, seed.s_n_per_mass)] + [
        (c.orders, c.s_f_per_mass, c.s_n_per_mass) for c in seed.alternatives
    ]
    zeta0 = float(np.nanmedian(peak_zeta)) if np.any(np.isfinite(peak_zeta)) else 0.02
    zeta0 = min(max(zeta0, 0.003), 0.1)

    # the band: from below the lowest peak to above the highest mode any start puts below the cut-off
    top_start = max(float(order_frequency_hz(a0, b0, n_elements // 2, n_elements)) for _, a0, b0 in starts)
    f_model_top = fmax_hz if fmax_hz is not None else min(band_top, 1.1 * top_start)
    f_low = 0.6 * float(peak_hz[0])
    bands = [(h.frequency_hz >= f_low) & (h.frequency_hz <= f_model_top) for h in hits]
    scale_w = [
        np.full(len(h.sensor_elements), 1.0 / float(np.max(np.abs(h.h1[b]))))
        for h, b in zip(hits, bands, strict=True)
    ]
    problem = _Problem(hits=hits, bands=bands, n_elements=n_elements, weights=scale_w)

    # pass 1: every start, unweighted
    first: list[_Fit] = []
    for _, a0, b0 in starts:
        p0 = _Params(a=a0, b=b0, c=0.0, d_f=2.0 * zeta0 * math.sqrt(a0), d_n=0.0, g=1.0)
        p0 = replace(p0, g=_vp_gain(problem, p0))
        first.append(_solve(problem, p0, bending=False, max_nfev=12))
    # the promising starts go on to convergence
    first = sorted(first, key=lambda f: f.cost)[:3]
    first = [_solve(problem, f.params, bending=False) for f in first]
    best1 = min(first, key=lambda f: f.cost)
    problem.weights = _weights_for(problem, best1.params)
    problem.delay, problem.delay_sigma = delay, delay_sigma

    # pass 2: weighted by the noise, with the delay (a linear surrogate of the kernel's half delay)
    def refit(start: _Params, with_bending: bool) -> _Fit:
        fit = _solve(problem, start, with_bending)
        if math.isfinite(delay):
            p = fit.params
            v = p.vector(with_bending)
            idx = [0, 1] + ([6] if with_bending else [])
            steps = [1e-3 * v[i] if v[i] > 0 else 1e-3 * p.b for i in idx]
            probes = [p]
            for i, st in zip(idx, steps, strict=True):
                vi = v.copy()
                vi[i] += st
                probes.append(_Params.of(vi, with_bending, p.c))
            t = _model_half_delays(probes, hits, n_elements, float(diameter), threads)
            grad = np.zeros(v.size)
            for j, (i, st) in enumerate(zip(idx, steps, strict=True)):
                grad[i] = (t[j + 1] - t[0]) / st
            z = (float(t[0]) - delay) / delay_sigma
            if abs(z) <= DELAY_CONSISTENCY:
                problem.delay_model = (v, float(t[0]), grad)
                fit = _solve(problem, fit.params, with_bending)
                problem.delay_model = None
                return replace(fit, delay_z=z, delay_used=True)
            # a delay the FRFs contradict is the picker's failure more often than the FRFs': left out
            return replace(fit, cost=fit.frf_chi2 + DELAY_CONSISTENCY**2, delay_z=z)
        return fit

    fits = [refit(f.params, False) for f in sorted(first, key=lambda f: f.cost)]
    fits.sort(key=lambda f: f.cost)
    best = fits[0]
    p_value = math.nan
    if bending is not False:
        with_b = refit(
            _bending_start(best.params, peak_hz, n_elements, resolution=1.0 / hits[0].duration), True
        )
        dof = max(with_b.n_data - with_b.vector.size, 1)
        f_stat = (best.frf_chi2 - with_b.frf_chi2) / max(with_b.frf_chi2 / dof, 1e-300)
        p_value = float(stats.f.sf(max(f_stat, 0.0), 1, dof))
        if bending or p_value < BENDING_P_VALUE:
            best = with_b
    return _assemble(problem, best, fits, peak_hz, float(diameter), p_value, delay, delay_sigma, threads)


_NAMES = (
    "s_f_per_mass",
    "s_n_per_mass",
    "d_f_per_mass",
    "d_n_per_mass",
    "inverse_mass",
    "skew_s",
    "s_b_per_mass",
)


def _candidate(
    problem: _Problem, fit: _Fit, peak_hz: FloatArray, diameter: float, half: float, resolution: float
) -> Candidate:
    rows, orders = _match_orders(peak_hz, fit.params, problem.n_elements, resolution)
    f_model, _ = _order_frequencies_hz(fit.params, problem.n_elements)
    residual = f_model[orders] - peak_hz[rows]
    return Candidate(
        orders=tuple(orders),
        s_f_per_mass=fit.params.a,
        s_n_per_mass=fit.params.b,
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
    standard = {name: float(e) for name, e in zip(_NAMES, err, strict=False)}
    standard["mass"] = float(err[4] / p.g**2)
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
        pattern = int(np.nanargmax(macs)) if np.any(np.isfinite(macs)) else n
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
                noise=1.0 / w,
                half_delay=hit.half_delay,
                half_delay_uncertainty=hit.half_delay_sigma,
                pulse_s=hit.pulse_s,
                quality=hit.quality,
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
        parts.append("no sensor opposite the hit (or at the hit): the half delay was not measured")
    if math.isfinite(p_value):
        parts.append(
            f"bending S_b/m = {p.c:.4g} 1/s² (significant, p = {p_value:.2g})"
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
            "peaks the model does not explain: " + ", ".join(f"{f:.1f}" for f in unexplained) + " Hz"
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
        s_f_per_mass=p.a,
        s_n_per_mass=p.b,
        uncertainty=(float(err[0]), float(err[1])),
        critical_speed=v_cr,
        half_delay=float(halves[0]),
        alternatives=alternatives,
        ambiguous=ambiguous,
        message="; ".join(parts),
        frequencies_hz=np.asarray(peak_hz[rows], dtype=np.float64),
        model_frequencies_hz=np.asarray(f_model[orders], dtype=np.float64),
        s_b_per_mass=p.c,
        damping_ratios=np.asarray(zeta[orders], dtype=np.float64),
        measured_half_delay=delay,
        measured_half_delay_uncertainty=delay_sigma,
        fit_rms=fit_rms,
        standard_errors=standard,
        hits=tuple(hit_fits),
        modes=tuple(evidence),
        bending_p_value=p_value,
        suggested_elements=tuple(int(e) for e in suggested),
    )
