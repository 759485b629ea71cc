"""Preparation: hammer-test records to hits (force-windowed FRFs, positions, the pulse, the measured
half delay) and the measured peaks that start the fit.

Each file is one hit: a force channel and accelerometers at known elements. The positions come from
the records' names (``"element <i>"``, as :func:`tyre_ring.measure.virtual_measurement` writes them) or
nodes (UFF response node, read as the ring element; the force record's node is the hit), or from the
arguments.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.fft

from .._typing import ComplexArray, FloatArray
from ..dispersion import FrfQuantity
from ..errors import InvalidParameterError
from ..io import Record, Records, read_records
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
_ELEMENT_NAME = re.compile(r"^\s*element\s+(\d+)\s*$", re.IGNORECASE)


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
# the measured peaks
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
