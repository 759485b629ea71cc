"""An analyser's FRF export as hits: LMS Test.Lab / Simcenter, m+p, Dewesoft write averaged H1 FRFs
(UFF 58 function type 4), not the hits' time records.

Each reference point of the file (its FRFs' reference node, or reference name) is one hit: a roving
hammer's file holds several. Per hit:

* **The quantity** from the FRFs' unit: ``(m/s^2)/N`` accelerance, ``(m/s)/N`` mobility, ``m/N``
  receptance (``g/N`` in g; per kN or lbf rescaled to per N). No unit: read as accelerance, and said.
* **The record the averages came from** is 1/Δf long (Δf the export's step). The model is the ring's
  H1 of such a record after an impulse at its start (:func:`tyre_ring.identify.model._terms` with a
  unit impulse as the force: the part of the response after the record's end is subtracted), so an
  export of hits that had not rung out is fitted as it is, not as the steady-state FRF.
* **Weights** from the coherence records, where present (:func:`tyre_ring.identify.prepare.frf_sigma`):
  the H1 estimate's relative standard error √((1 − γ²)/(2γ²)) per average (Bendat & Piersol), floored
  so that a perfect coherence does not make one bin decide the fit.
* **The half delay** from the band-limited impulse response (the inverse FFT of the accelerance over
  the export's band, Tukey-tapered at the top), timed by the same front picker as time records, where
  the band resolves it (at least :data:`MIN_DELAY_CYCLES` periods of the top frequency in the delay);
  else the message says so. It is reported against the fitted model's, computed the same way, and is
  not a residual of the fit: the FRF's phase at the opposite sensor already holds it.
"""

from __future__ import annotations

import math
import re

import numpy as np
import scipy.signal

from .._typing import ComplexArray, FloatArray
from ..dispersion import FrfQuantity
from ..errors import InvalidParameterError
from ..io import Geometry, Record, Records
from ..signal import HitQuality
from .model import FitParams, _model
from .positions import Positions
from .prepare import _UNIT_QUANTITY, PositionArguments, _Hit, _measured_half_delay

#: The band-limited impulse response times the front only when the half delay holds at least this many
#: periods of the band's top frequency (its time resolution).
MIN_DELAY_CYCLES = 8.0
#: Share of the band tapered (Tukey) at its top before the inverse FFT: less ringing of the front.
TAPER_SHARE = 0.2

_PER_FORCE = {"N": 1.0, "kN": 1e-3, "lbf": 1.0 / 4.4482216152605}
_FRF_UNIT = re.compile(
    r"^\s*(?:\(\s*(?P<inner>[^()]+?)\s*\)|(?P<bare>[^()/\s]+))\s*/\s*(?P<den>N|kN|lbf)\s*$"
)
_QUANTITY_POWER: dict[str, int] = {"receptance": 0, "mobility": 1, "accelerance": 2}


def frf_quantity(unit: str) -> tuple[FrfQuantity, float, str]:
    """(quantity, scale to SI per newton, a note) of an FRF's unit label.

    Example:
        >>> frf_quantity("(m/s^2)/N")[:2], frf_quantity("g/N")[:2], frf_quantity("(m/s)/kN")[:2]
        (('accelerance', 1.0), ('accelerance', 9.80665), ('mobility', 0.001))
    """
    if not unit.strip():
        return "accelerance", 1.0, "the FRFs carry no unit: read as accelerance ((m/s²)/N)"
    m = _FRF_UNIT.match(unit)
    response = (m.group("inner") or m.group("bare")) if m else ""
    quantity = _UNIT_QUANTITY.get(response)
    if m is None or quantity is None:
        raise InvalidParameterError(
            f"the FRF unit {unit!r} is not an accelerance, mobility or receptance per force "
            "((m/s^2)/N, g/N, (m/s)/N or m/N)"
        )
    scale = (9.80665 if response == "g" else 1.0) * _PER_FORCE[m.group("den")]
    return quantity, scale, ""


def _key(r: Record) -> tuple[int | None, str]:
    return (r.reference_node, r.reference)


def _coherence_of(frf: Record, coherences: list[Record]) -> Record | None:
    for c in coherences:
        if c.name == f"coherence {frf.name}" or (
            c.node == frf.node and _key(c) == _key(frf) and c.node is not None
        ):
            return c
    return None


def _prepare_frf(
    recs: Records, n_elements: int, given: PositionArguments, geometry: Geometry | None
) -> list[_Hit]:
    where = recs.source or "the records"
    kinds = set(recs.kinds)
    if "time" in kinds:
        raise InvalidParameterError(
            f"{where}: holds both time records and FRFs: give the hits' time records and the FRF export "
            "as separate files"
        )
    frfs = [r for r in recs if r.kind == "frf"]
    coherences = [r for r in recs if r.kind == "coherence"]
    groups: dict[tuple[int | None, str], list[Record]] = {}
    for r in frfs:
        groups.setdefault(_key(r), []).append(r)
    if len(groups) > 1 and (given.hit_angle_deg is not None or given.hit_element is not None):
        raise InvalidParameterError(
            f"{where}: the file holds the FRFs of {len(groups)} reference points (a roving hammer); "
            "--hit-angle-deg/--hit-element name one: leave them out and let the reference nodes tell"
        )
    return [
        _hit_of(
            f"{where}" if len(groups) == 1 else f"{where} (reference {_label(key)})",
            group,
            coherences,
            n_elements,
            given,
            geometry,
        )
        for key, group in groups.items()
    ]


def _label(key: tuple[int | None, str]) -> str:
    node, name = key
    return f"node {node}" if node is not None else repr(name or "unnamed")


def _hit_of(
    where: str,
    frfs: list[Record],
    coherences: list[Record],
    n_elements: int,
    given: PositionArguments,
    geometry: Geometry | None,
) -> _Hit:
    first = frfs[0]
    for r in frfs:
        if not r.is_complex:
            raise InvalidParameterError(
                f"{where}: FRF {r.name!r} is real: the fit needs complex FRFs (real and imaginary parts)"
            )
        if r.abscissa_unit != "Hz" or r.step is None:
            raise InvalidParameterError(
                f"{where}: FRF {r.name!r} is not on a uniform frequency axis in Hz "
                f"(abscissa {r.abscissa_unit!r})"
            )
        if r.abscissa.size != first.abscissa.size or not np.allclose(r.abscissa, first.abscissa, rtol=1e-9):
            raise InvalidParameterError(
                f"{where}: the FRFs {first.name!r} and {r.name!r} differ in frequency axis"
            )
    units = {r.unit.strip() for r in frfs}
    if len(units) > 1:
        raise InvalidParameterError(f"{where}: the FRFs have different units {sorted(units)}")
    quantity, scale, unit_note = frf_quantity(units.pop())
    pos = given.resolve(where, frfs, first.reference_node, first.reference, n_elements, geometry)
    hit, sensors = pos.nearest_elements(n_elements)
    f = np.asarray(first.abscissa, dtype=np.float64)
    step = float(first.step or 0.0)
    if f[0] < -1e-9 or step <= 0:
        raise InvalidParameterError(f"{where}: the FRFs' frequency axis must start at 0 Hz or above")
    h1 = np.stack([np.asarray(r.values, dtype=np.complex128) for r in frfs], axis=1) * scale
    # the record the analyser averaged: 1/Δf long, sampled at twice the band's top (a unit impulse at
    # its start stands for the force: the model's truncation term needs only its Laplace transform, 1)
    n_fft = 2 * max(round(float(f[-1]) / step), f.size)
    fs = n_fft * step
    force = np.zeros(n_fft)
    force[0] = fs
    coh = [_coherence_of(r, coherences) for r in frfs]
    coherence = None
    if all(c is not None and c.values.size == f.size for c in coh):
        coherence = np.clip(
            np.stack([np.asarray(c.values, dtype=np.float64).real for c in coh if c], axis=1), 0, 1
        )
    names = tuple(r.name for r in frfs)
    half, half_sigma, note = _band_limited_delay(h1, f, quantity, pos, names, n_elements, fs, n_fft)
    if unit_note:
        note = f"{unit_note}; {note}" if note else unit_note
    return _Hit(
        source=where,
        fs=fs,
        force=force,
        responses=np.zeros((n_fft, len(frfs))),
        t0=0.0,
        hit_element=hit,
        sensor_elements=sensors,
        angles=pos.angles_from_hit(),
        names=names,
        quantity=quantity,
        hit_time=0.0,
        n_pre=0,
        pulse_s=0.0,
        half_delay=math.nan,  # not a residual of the fit (module docstring)
        half_delay_sigma=math.nan,
        quality=HitQuality(
            False, False, math.nan, 0.0, (), math.nan, "an FRF export (the hits are not in it)"
        ),
        frequency_hz=f,
        h1=h1,
        force_spectrum=np.full(f.size, fs, dtype=np.complex128),
        positions=pos,
        delay_note=note,
        kind="frf",
        coherence=coherence,
        band_limited_delay=half,
        band_limited_delay_sigma=half_sigma,
    )


def band_limited_impulse_response(
    h: ComplexArray, frequency_hz: FloatArray, quantity: FrfQuantity, fs: float, n_fft: int
) -> FloatArray:
    """The acceleration after a unit impulse at t = 0 as the band 0..f_top shows it, (n_fft, n_ch),
    from FRFs (n_freq, n_ch) on the bins ``frequency_hz`` (multiples of fs/n_fft)."""
    w = 2.0 * np.pi * frequency_hz[:, None]
    acc = h * (1j * w) ** (2 - _QUANTITY_POWER[quantity])
    full = np.zeros((n_fft // 2 + 1, h.shape[1]), dtype=np.complex128)
    bins = np.rint(frequency_hz * n_fft / fs).astype(int)
    taper = scipy.signal.windows.tukey(2 * bins.size, TAPER_SHARE)[bins.size :]
    full[bins] = acc * taper[:, None]
    return np.asarray(np.fft.irfft(full, n=n_fft, axis=0) * fs, dtype=np.float64)


def _band_limited_delay(
    h1: ComplexArray,
    f: FloatArray,
    quantity: FrfQuantity,
    pos: Positions,
    names: tuple[str, ...],
    n_elements: int,
    fs: float,
    n_fft: int,
) -> tuple[float, float, str]:
    ir = band_limited_impulse_response(h1, f, quantity, fs, n_fft)
    t, sigma, note = _measured_half_delay(ir, None, pos, names, n_elements, fs, 0.0, 0.0)
    if note:
        return t, sigma, note
    if t * float(f[-1]) < MIN_DELAY_CYCLES:
        return (
            math.nan,
            math.nan,
            f"the FRFs' band (to {f[-1]:.0f} Hz) is too narrow to time a front of {1e3 * t:.1f} ms from "
            f"their impulse response (it needs {MIN_DELAY_CYCLES / t:.0f} Hz): the half delay was not "
            "measured",
        )
    return t, sigma, ""


def model_band_limited_delay(p: FitParams, hit: _Hit, n_elements: int) -> float:
    """The fitted model's half delay timed as the export's was: its FRFs over the export's band, the
    band-limited impulse response, the same front picker, s (NaN where the picker finds none)."""
    every = np.ones(hit.frequency_hz.size, dtype=bool)
    model = _model(p, hit, every, n_elements)
    n_fft = hit.force.size
    ir = band_limited_impulse_response(model, hit.frequency_hz, hit.quantity, hit.fs, n_fft)
    t, _, _ = _measured_half_delay(ir, None, hit.positions, hit.names, n_elements, hit.fs, 0.0, 0.0)
    return t
