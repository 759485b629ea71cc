"""Preparation: hammer-test records to hits (force-windowed FRFs, positions, the pulse, the measured
half delay) and the measured peaks that start the fit.

A file of time records is one hit: a force channel and accelerometers. An FRF export (UFF 58 function
type 4, and the tables :func:`tyre_ring.io.read_records` reads) holds one hit per reference point
(:mod:`tyre_ring.identify.exports`). Where the hit and the sensors sat is
:mod:`tyre_ring.identify.positions`' business: angles from the arguments, the file's node geometry,
the channels' names or their nodes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import scipy.fft

from .._typing import ComplexArray, FloatArray
from ..dispersion import FrfQuantity
from ..errors import InvalidParameterError
from ..io import Geometry, Record, Records, read_geometry, read_records
from ..signal import (
    HitQuality,
    force_window,
    frf,
    frf_noise_floor,
    front_arrivals,
    hit_quality,
    mode_peaks,
    record_noise_rms,
)
from .positions import Positions, positions

#: Half-width of the force window round the hammer peak, s (a few pulse durations and the
#: anti-alias filter's ringing).
FORCE_WINDOW_S = 5e-3
#: Relative uncertainty added to the measured half delay in the fit: the front picker's bias (~1 % on
#: virtual measurements) and the kernel detector's (a threshold crossing on stepped records).
DELAY_MODEL_UNCERTAINTY = 0.01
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
    positions: Positions
    delay_note: str = ""  # what became of the half delay, when it was not measured
    kind: Literal["time", "frf"] = "time"  # time records of a hit, or an analyser's FRF export
    coherence: FloatArray | None = None  # (n_freq, n_ch) of an averaged FRF export
    noise_rms: FloatArray | None = None  # (n_ch,) each time record's noise, in its unit
    band_limited_delay: float = math.nan  # an export's half delay from its impulse response, s
    band_limited_delay_sigma: float = math.nan
    sensor_nodes: tuple[int | None, ...] = ()  # each response channel's UFF node (None: none)

    @property
    def duration(self) -> float:
        return float(self.responses.shape[0] / self.fs)


def _is_force(r: Record) -> bool:
    return r.unit.strip() in ("N", "kN", "lbf") or any(w in r.name.lower() for w in ("force", "hammer"))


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
    force: FloatArray | None,
    where: Positions,
    names: Sequence[str],
    n_elements: int,
    fs: float,
    t0: float,
    pretrigger_s: float,
) -> tuple[float, float, str]:
    """The front's arrival at the point opposite the hit after the hit, s, its standard uncertainty
    (:func:`tyre_ring.signal.front_arrivals`: the kernel's detector from accelerometer records), and,
    when it was not measured (NaN), a sentence that says why."""
    opposite = where.opposite_channel(n_elements)
    if opposite is None:
        nearest = float(np.min(where.offsets_deg(180.0))) if where.sensor_angles_deg else math.nan
        return (
            math.nan,
            math.nan,
            f"no sensor opposite the hit (the nearest is {nearest:.1f}° from that point): "
            "the half delay was not measured",
        )
    if n_elements % 2:
        odd = f"the model ring's N = {n_elements} is odd: it has no element opposite the hit"
        return math.nan, math.nan, odd
    hit_element, sensors = where.nearest_elements(n_elements)
    at_hit = where.hit_channel(n_elements)
    arrivals = front_arrivals(
        responses,
        fs,
        reference=at_hit if at_hit is not None else 0,
        pretrigger_s=pretrigger_s if pretrigger_s * fs >= 8 else None,
        elements=list(sensors),
        hit_element=hit_element,
        n_elements=n_elements,
        t0=t0,
        force=force,
    )
    t, u = float(arrivals.delay_s[opposite]), float(arrivals.uncertainty_s[opposite])
    if not (t > 0 and math.isfinite(u)):
        return (
            math.nan,
            math.nan,
            f"the front picker found no clear first arrival at {names[opposite]!r}, the sensor opposite "
            "the hit: the half delay was not measured",
        )
    # the estimate's stated uncertainty is its noise; the picker's bias on virtual measurements and the
    # kernel's own threshold detector on a stepped lattice add ~1 % (DELAY_MODEL_UNCERTAINTY)
    return t, math.hypot(u, DELAY_MODEL_UNCERTAINTY * t), ""


def _prepare(
    recs: Records,
    n_elements: int,
    where_given: PositionArguments,
    geometry: Geometry | None = None,
) -> _Hit:
    """The hit of one file of time records (a force channel and accelerometers); FRF exports are
    :mod:`tyre_ring.identify.exports`'."""
    where = recs.source or "the records"
    if len(recs) == 0:
        raise InvalidParameterError(f"{where}: no records")
    kinds = set(recs.kinds)
    if kinds != {"time"}:
        raise InvalidParameterError(
            f"{where}: identification needs the time records of a hammer hit (force and accelerometers) "
            f"or an FRF export (UFF 58 function type 4: FRFs, optionally with coherence); these are "
            f"{sorted(kinds)}"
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
    pos = where_given.resolve(where, responses, force_rec.node, force_rec.name, n_elements, geometry)
    hit, sensors = pos.nearest_elements(n_elements)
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
    names = tuple(r.name for r in responses)
    if quantity == "accelerance":
        half, half_sigma, note = _measured_half_delay(x, f_raw, pos, names, n_elements, fs, t0, pretrigger)
    else:
        half, half_sigma = math.nan, math.nan
        note = f"the records are {quantity} (unit {unit!r}), not accelerations: the half delay was not timed"
    spectrum_f = scipy.fft.rfft(f_win)
    hit_rec = _Hit(
        source=where,
        fs=fs,
        force=f_win,
        responses=x,
        t0=t0,
        hit_element=hit,
        sensor_elements=sensors,
        angles=pos.angles_from_hit(),
        names=names,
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
        positions=pos,
        delay_note=note,
        noise_rms=record_noise_rms(x, fs, pretrigger_s=pretrigger if pretrigger * fs >= 32 else None),
        sensor_nodes=tuple(r.node for r in responses),
    )
    return hit_rec


# --------------------------------------------------------------------------------------------------
# the measured peaks
# --------------------------------------------------------------------------------------------------
def _peaks_hz(hits: list[_Hit], fmax: float) -> tuple[FloatArray, FloatArray]:
    """Measured eigenfrequencies (and half-power ζ): :func:`tyre_ring.signal.mode_peaks` of each hit's
    H1 (zero padded) over the floor its channels' noise puts under them, merged over the hits."""
    found: list[tuple[float, float, float]] = []
    for hit in hits:
        if hit.kind == "frf":
            f_hz, h1, resolution = hit.frequency_hz, hit.h1, float(hit.frequency_hz[1] - hit.frequency_hz[0])
            floor = None if hit.coherence is None else frf_sigma(hit)
        else:
            h = frf(hit.force, hit.responses, hit.fs, method="transient")
            f_hz, h1, resolution = (
                h.frequency_hz,
                np.asarray(h.h1).reshape(h.frequency_hz.size, -1),
                h.resolution_hz,
            )
            pre = hit.n_pre / hit.fs if hit.n_pre >= 32 else None
            noise = record_noise_rms(hit.responses, hit.fs, pretrigger_s=pre)
            floor = (
                frf_noise_floor(hit.force, noise, hit.fs, hit.responses.shape[0])
                if np.any(noise > 0)
                else None
            )
        mp = mode_peaks(
            f_hz,
            h1,
            noise_floor=floor,
            resolution_hz=resolution,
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


@dataclass(frozen=True)
class PositionArguments:
    """The positions the caller gave (None: from the file)."""

    hit_element: int | None = None
    sensor_elements: Sequence[int] | None = None
    hit_angle_deg: float | None = None
    sensor_angles_deg: Sequence[float] | None = None

    def resolve(
        self,
        where: str,
        responses: Sequence[Record],
        hit_node: int | None,
        hit_name: str,
        n_elements: int,
        geometry: Geometry | None,
    ) -> Positions:
        """The positions of one hit's channels: these arguments, else the file's."""
        return positions(
            where,
            responses,
            hit_node,
            hit_name,
            n_elements,
            hit_element=self.hit_element,
            sensor_elements=self.sensor_elements,
            hit_angle_deg=self.hit_angle_deg,
            sensor_angles_deg=self.sensor_angles_deg,
            geometry=geometry,
        )


def _geometry_of(recs: Records) -> Geometry | None:
    """The node geometry of the UFF file the records were read from, if it holds one."""
    source = Path(recs.source) if recs.source else None
    if source is None or source.suffix.lower() not in (".uff", ".unv") or not source.is_file():
        return None
    try:
        return read_geometry(source)
    except InvalidParameterError:
        return None


#: An FRF bin's standard error is floored at this fraction of the hit's largest |H| (rounding, the
#: model's form): without it a coherence of 1 would give one bin all the weight.
COHERENCE_FLOOR = 1e-3


def frf_sigma(hit: _Hit) -> FloatArray:
    """(n_freq, n_ch) standard error of an averaged H1 from its coherence γ²: |H|·√((1 − γ²)/(2γ²))
    (Bendat & Piersol, per average), at least :data:`COHERENCE_FLOOR` of the largest |H|."""
    assert hit.coherence is not None
    g2 = np.clip(hit.coherence, 1e-6, 1.0)
    sigma = np.abs(hit.h1) * np.sqrt((1.0 - g2) / (2.0 * g2))
    return np.asarray(np.maximum(sigma, COHERENCE_FLOOR * float(np.max(np.abs(hit.h1)))), dtype=np.float64)


def bin_sigma(hit: _Hit) -> FloatArray | None:
    """(n_freq, n_ch) standard error of each H1 bin: from an FRF export's coherence
    (:func:`frf_sigma`), or for time records the white noise of each record through the force's
    spectrum, σ√n/|F(ω)|; None when neither is known."""
    if hit.coherence is not None:
        return frf_sigma(hit)
    if hit.noise_rms is None or hit.kind != "time":
        return None
    n = hit.responses.shape[0]
    spectrum = np.maximum(np.abs(hit.force_spectrum), 1e-300)
    return np.asarray(hit.noise_rms[np.newaxis, :] * math.sqrt(n) / spectrum[:, np.newaxis], dtype=np.float64)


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


def _check_length(hits: list[_Hit], f_low: float) -> None:
    for hit in hits:
        if hit.duration * f_low < MIN_PERIODS:
            raise InvalidParameterError(
                f"{hit.source}: the record of {hit.duration:.3g} s is too short to resolve the lowest mode "
                f"({f_low:.1f} Hz): it needs at least {MIN_PERIODS / f_low:.3g} s ({MIN_PERIODS:g} periods)"
            )


def _hits_half_delay(hits: list[_Hit]) -> tuple[float, float]:
    """The measured half delay of the hits, s, and its standard uncertainty: the mean of the hits' own,
    weighted by their inverse variances (NaN, NaN when no hit measured it)."""
    d = np.array([h.half_delay for h in hits])
    sd = np.array([h.half_delay_sigma for h in hits])
    ok = np.isfinite(d) & np.isfinite(sd) & (sd > 0)
    if not np.any(ok):
        return math.nan, math.nan
    wts = 1.0 / sd[ok] ** 2
    return float(np.sum(wts * d[ok]) / wts.sum()), float(1.0 / math.sqrt(wts.sum()))
