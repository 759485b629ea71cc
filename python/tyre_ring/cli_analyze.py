"""The ``tyre-ring analyze`` command's JSON: spectra, peaks, damping, delays and arrivals of records.

It sits above :mod:`tyre_ring.signal` (the analysis) and :mod:`tyre_ring.io` (the files), which
know nothing of each other.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any, Literal

import numpy as np

from tyre_ring._checks import positive
from tyre_ring._cli_base import note, print_table
from tyre_ring._display import Cell
from tyre_ring.errors import InvalidParameterError
from tyre_ring.io import Records, read_records
from tyre_ring.signal import (
    FloatArray,
    Peaks,
    arrival_times,
    cross_correlation_delay,
    frf,
    frf_noise_floor,
    front_arrivals,
    hit_quality,
    mode_peaks,
    near_nodes,
    peaks,
    record_noise_rms,
    spectrum,
    spectrum_noise_floor,
)

__all__ = ["analyze_records"]


def _json_float(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


_POWER_KINDS = {"psd", "auto_spectrum", "esd", "cross_spectrum"}


def _peaks_json(p: Peaks) -> dict[str, list[float | None]]:
    return {
        "peaks_hz": [_json_float(v) for v in p.frequency_hz],
        "peak_amplitudes": [_json_float(v) for v in p.amplitude],
        "damping_ratios": [_json_float(v) for v in p.damping_ratio],
    }


#: A ring fit whose model explains less of the records than this is not trusted for the arrivals.
RING_FIT_EXPLAINED = 0.8


def ring_fit_shortfall(explained: float) -> str:
    """Why a ring fit is not trusted, from its share of the records explained (1 − Σ residual² /
    Σ record²: negative where the residual is larger than the records, a fit that failed).

    Example:
        >>> ring_fit_shortfall(0.62)
        'the ring fit explains only 62% of the records'
        >>> ring_fit_shortfall(-146.5)
        'the ring fit explains none of the records (its residual is 148 times their energy)'
    """
    if explained >= 0.005:
        return f"the ring fit explains only {explained:.0%} of the records"
    if explained > -0.005:
        return "the ring fit explains none of the records"
    ratio = 1.0 - explained
    return f"the ring fit explains none of the records (its residual is {ratio:.3g} times their energy)"


def _elements(records: Records, indices: list[int]) -> list[int] | None:
    """The ring element of each channel: the record's node, else an ``element <i>`` name; None when
    any is unknown."""
    out = []
    for i in indices:
        rec = records[i]
        if rec.node is not None:
            out.append(int(rec.node))
            continue
        match = re.fullmatch(r"\s*element\s+(\d+)\s*", rec.name)
        if match is None:
            return None
        out.append(int(match.group(1)))
    return out


def _above_floor(p: Peaks, floor: FloatArray, margin_db: float) -> Peaks:
    """The peaks standing ``margin_db`` over the noise floor (per bin)."""
    keep = p.amplitude >= floor[p.index] * 10.0 ** (margin_db / 20.0)
    return Peaks(
        frequency_hz=p.frequency_hz[keep],
        amplitude=p.amplitude[keep],
        damping_ratio=p.damping_ratio[keep],
        index=p.index[keep],
        prominence_db=p.prominence_db[keep],
    )


def _force_band_hz(force: FloatArray, fs: float) -> float:
    """Where the hit's spectrum has fallen 20 dB below its low-frequency level (the FRF is noise
    beyond), at most the analysers' usable band fs/2.56."""
    spec = np.abs(np.fft.rfft(force - np.median(force)))
    freq = np.fft.rfftfreq(force.size, 1.0 / fs)
    low = spec[0] if spec[0] > 0.0 else float(spec.max())
    beyond = np.flatnonzero(spec < 0.1 * low)
    limit = float(freq[beyond[0]]) if beyond.size else float(freq[-1])
    return min(limit, fs / 2.56)


def _hammer_analysis(
    records: Records,
    resp: FloatArray,
    force: FloatArray | None,
    resp_idx: list[int],
    force_idx: list[int],
    fs: float,
    out: dict[str, Any],
    notes: list[str],
) -> None:
    """The hammer-record keys: noise floors, peaks above them, mode peaks, arrivals, hit quality."""
    t0 = float(records[resp_idx[0]].abscissa[0]) if records.fs_hz_or_none() else 0.0
    pretrigger = -t0 if t0 < 0.0 else None
    noise = record_noise_rms(resp, fs, pretrigger_s=pretrigger)
    band = fs / 2.56 if force is None else _force_band_hz(force, fs)
    # per-channel peaks: only those 10 dB over the channel's noise floor (noise alone reaches that at
    # ~1 bin in 10⁴), within the usable band
    spec = spectrum(resp, fs, method="transient")
    floor = spectrum_noise_floor(noise, fs, resp.shape[0])
    for key in ("peaks_hz", "peak_amplitudes", "damping_ratios"):
        out[key] = []
    for c in range(resp.shape[1]):
        p = _above_floor(spec.peaks(c, fmax_hz=band), floor[:, c], 10.0)
        for key, val in _peaks_json(p).items():
            out[key].append(val)
    if force is not None:
        h = frf(force, resp, fs)
        h1 = np.where(np.isfinite(h.h1), h.h1, 0.0).reshape(h.frequency_hz.size, -1)
        mp = mode_peaks(
            h.frequency_hz,
            h1,
            noise_floor=frf_noise_floor(force, noise, fs),
            resolution_hz=h.resolution_hz,
            fmax_hz=band,
        )
    else:
        mp = mode_peaks(
            spec.frequency_hz,
            spec.amplitude.reshape(spec.frequency_hz.size, -1),
            noise_floor=floor,
            resolution_hz=spec.resolution_hz,
            fmax_hz=band,
        )
    out["mode_peaks_hz"] = [float(v) for v in mp.frequency_hz]
    out["mode_peak_confidence"] = [float(v) for v in mp.confidence]
    out["mode_damping_ratios"] = [_json_float(float(v)) for v in mp.damping_ratio]

    elements = _elements(records, resp_idx)
    hit_element = records[force_idx[0]].node if len(force_idx) == 1 else None
    reference = 0
    if elements is not None and hit_element is not None and int(hit_element) in elements:
        reference = elements.index(int(hit_element))
    arrivals = None
    if elements is not None and len(set(elements)) > 1:
        try:
            fa = front_arrivals(
                resp,
                fs,
                reference=reference,
                elements=elements,
                hit_element=None if hit_element is None else int(hit_element),
                pretrigger_s=pretrigger,
                t0=t0,
                force=force,
            )
        except InvalidParameterError as exc:
            notes.append(f"ring fit for the arrivals failed ({exc})")
        else:
            assert fa.model is not None
            if fa.model.explained >= RING_FIT_EXPLAINED and np.all(np.isfinite(fa.delay_s)):
                arrivals = fa
            elif fa.model.explained >= RING_FIT_EXPLAINED:
                notes.append(
                    "the fitted ring's front does not reach every sensor: arrivals by the threshold on "
                    "the records instead (late under noise)"
                )
            else:
                notes.append(
                    f"{ring_fit_shortfall(fa.model.explained)}: arrivals by the threshold on the records "
                    "instead (late under noise)"
                )
    elif elements is not None:
        notes.append(
            f"every sensor sits at element {elements[0]}: the front needs sensors at two places or more; "
            "arrivals by the threshold on the records (late under noise)"
        )
    else:
        notes.append(
            "sensor positions unknown (no UFF nodes or 'element <i>' names): arrivals by the threshold "
            "on the records (late under noise)"
        )
    if arrivals is not None:
        out["arrival_ms"] = [_json_float(v * 1e3) for v in arrivals.delay_s]
        out["arrival_uncertainty_ms"] = [_json_float(v * 1e3) for v in arrivals.uncertainty_s]
        out["arrival_method"] = arrivals.method
    else:
        arr = arrival_times(resp, fs, t0=t0, reference=reference)
        out["arrival_ms"] = [_json_float(v * 1e3) for v in arr.delay_s]
        out["arrival_method"] = "threshold"
    if force is not None:
        q = hit_quality(force, fs, responses=resp)
        out["hit_quality"] = {
            "ok": q.ok,
            "clipped": q.clipped,
            "double_hit": q.double_hit,
            "peak": q.peak,
            "duration_ms": float(q.duration_s) * 1e3,
            "clipped_channels": [out["channels"][c] for c in q.clipped_channels],
            "message": q.message,
        }
        if not q.ok:
            notes.append(q.message)


def analyze_records(records: Any, fs_hz: float | None = None) -> dict[str, Any]:
    """Spectra, peaks, damping, delays and arrivals of measured records, as a JSON-ready dict.

    This is the ``tyre-ring analyze FILE [--fs-hz F] [--json]`` command. ``records`` is a
    :class:`tyre_ring.io.Records` (from :func:`tyre_ring.io.read_records`) or a path to read.

    Time records (all of one length and step): channels that carry a force
    (:attr:`tyre_ring.io.Record.is_force`: unit N, kN or lbf, or "force" or "hammer" in the name)
    are set aside as the force. ``delays_ms`` (alias ``correlation_lag_ms``) holds the lag of the
    whole-record cross-correlation's extreme of each response channel after the first
    (``len = n_channels - 1``), with ``inverted`` and ``correlation``: the paper's tool, but on a
    ringing tyre NOT the hit-to-sensor delay (it locks onto the ringing modes; on the issue-13 tyre
    it read 14, 45 and 63 ms for fronts at 3.5, 7.3 and 15 ms); the hit-to-sensor delay is
    ``arrival_ms``.

    Hammer (transient) records: each channel's noise RMS (pre-trigger, or the band above 0.46 fs)
    sets a noise floor; ``peaks_hz`` (with ``peak_amplitudes``, ``damping_ratios``) lists each
    channel's peaks 10 dB over it within the usable band (fs/2.56, or where the hit's spectrum has
    fallen 20 dB); ``mode_peaks_hz`` the modes of :func:`tyre_ring.signal.mode_peaks` on the H1 FRFs
    (the response spectra without a force), with ``mode_peak_confidence`` and
    ``mode_damping_ratios``; ``arrival_ms`` the kernel's first arrival after the hit's start at each
    channel by :func:`tyre_ring.signal.front_arrivals` (a fit of the ring; sensor positions from
    the UFF nodes or ``element <i>`` names, the hit from the force's node) with
    ``arrival_uncertainty_ms`` and ``arrival_method`` (``"ring-fit"``, or ``"threshold"``:
    :func:`tyre_ring.signal.arrival_times` relative to the hit channel, late under noise, where the
    positions are unknown or the ring does not fit); with one force channel ``hit_quality``
    (:func:`tyre_ring.signal.hit_quality`: clipped or double hits, clipped responses) and
    ``frf_peaks_hz`` (peaks of |H1| per channel). Ambient (stationary) records keep the pooled
    spectrum's peaks as ``mode_peaks_hz`` and ``near_nodes``. ``fs_hz`` overrides the file's sample
    rate (needed when the file has none, e.g. a bare .npy array).

    Frequency records (FRF, PSD, spectra, ...): the peaks of each record's magnitude (power
    conventions for PSD and auto spectra); ``delays_ms`` and ``arrival_ms`` are ``None``.

    Keys: ``source, kind, fs_hz, n_samples, channels, units, force_channel, spectrum_method,
    resolution_hz, peaks_hz, peak_amplitudes, damping_ratios, delays_ms, inverted, correlation,
    arrival_ms, mode_peaks_hz, near_nodes, frf_peaks_hz, notes``; hammer records add
    ``correlation_lag_ms, mode_peak_confidence, mode_damping_ratios, arrival_uncertainty_ms,
    arrival_method, hit_quality``. Lists hold one entry per
    channel; NaN becomes ``None``.

    Example:
        >>> from tyre_ring.io import Records
        >>> t = np.arange(4096) / 2048.0
        >>> x = np.exp(-4 * t) * np.sin(2 * np.pi * 100 * t)
        >>> out = analyze_records(Records.from_array(np.stack([x, x], axis=1), 2048.0))
        >>> [round(v) for v in out["peaks_hz"][0]], out["delays_ms"]
        ([100], [0.0])
    """
    if not isinstance(records, Records):
        records = read_records(records)
    if len(records) == 0:
        raise InvalidParameterError("no records to analyse")
    kinds = set(records.kinds)
    notes: list[str] = []
    out: dict[str, Any] = {
        "source": records.source,
        "kind": None,
        "fs_hz": None,
        "n_samples": None,
        "channels": [],
        "units": [],
        "force_channel": None,
        "spectrum_method": None,
        "resolution_hz": None,
        "peaks_hz": [],
        "peak_amplitudes": [],
        "damping_ratios": [],
        "delays_ms": None,
        "inverted": None,
        "correlation": None,
        "arrival_ms": None,
        "mode_peaks_hz": [],
        "near_nodes": [],
        "frf_peaks_hz": None,
        "notes": notes,
    }
    if kinds == {"time"}:
        out["kind"] = "time"
        if fs_hz is not None:
            fs = positive(fs_hz, "fs_hz")
            file_fs = records.fs_hz_or_none()
            if file_fs is not None and abs(file_fs - fs) > 1e-6 * fs:
                notes.append(f"fs_hz={fs:g} overrides the file's sample rate {file_fs:g} Hz")
        else:
            file_fs = records.fs_hz_or_none()
            if file_fs is None:
                raise InvalidParameterError(
                    "the records carry no sample rate (abscissa in samples): give fs_hz"
                )
            fs = file_fs
        data = records.stack()
        names = list(records.names)
        units = list(records.units)
        force_idx = [i for i, r in enumerate(records) if r.is_force]
        resp_idx = [i for i in range(len(names)) if i not in force_idx]
        if not resp_idx:
            raise InvalidParameterError("the records hold only force channels: nothing to analyse")
        if len(force_idx) > 1:
            notes.append("several force channels: FRFs not computed")
        resp = data[:, resp_idx]
        out["fs_hz"] = fs
        out["n_samples"] = int(data.shape[0])
        out["channels"] = [names[i] for i in resp_idx]
        out["units"] = [units[i] for i in resp_idx]
        out["force_channel"] = names[force_idx[0]] if len(force_idx) == 1 else None
        spec = spectrum(resp, fs)
        out["spectrum_method"] = spec.method
        out["resolution_hz"] = spec.resolution_hz
        for c in range(len(resp_idx)):
            for key, val in _peaks_json(spec.peaks(c)).items():
                out[key].append(val)
        delays: list[float | None] = []
        inv: list[bool | None] = []
        corr: list[float | None] = []
        for c in range(1, len(resp_idx)):
            if np.ptp(resp[:, 0]) == 0.0 or np.ptp(resp[:, c]) == 0.0:
                delays.append(None)
                inv.append(None)
                corr.append(None)
                continue
            d = cross_correlation_delay(resp[:, 0], resp[:, c], fs)
            delays.append(d.delay_s * 1e3)
            inv.append(d.inverted)
            corr.append(d.coefficient)
        out["delays_ms"], out["inverted"], out["correlation"] = delays, inv, corr
        out["correlation_lag_ms"] = delays
        if len(resp_idx) >= 2:
            nm = near_nodes(spec.frequency_hz, spec.amplitude)
            out["mode_peaks_hz"] = [float(v) for v in nm.frequency_hz]
            out["near_nodes"] = [{"frequency_hz": fr, "channel": out["channels"][c]} for fr, c in nm.pairs()]
        else:
            out["mode_peaks_hz"] = list(out["peaks_hz"][0])
        if spec.method == "transient" and np.any(resp[:, 0] != 0.0):
            force = data[:, force_idx[0]] if len(force_idx) == 1 else None
            _hammer_analysis(records, resp, force, resp_idx, force_idx, fs, out, notes)
        elif spec.method == "transient":
            notes.append(
                f"the first response channel ({out['channels'][0]}) is all zeros: no hit to time the "
                "arrivals from"
            )
        else:
            notes.append("arrival times are defined for hammer (transient) records only")
        if len(force_idx) == 1:
            h = frf(data[:, force_idx[0]], resp, fs)
            out["frf_peaks_hz"] = []
            for c in range(len(resp_idx)):
                hc = h.h1[:, c]
                ok = np.isfinite(hc)
                if not np.all(ok):
                    hc = np.where(ok, hc, 0.0)
                out["frf_peaks_hz"].append(
                    [float(v) for v in peaks(h.frequency_hz, hc, resolution_hz=h.resolution_hz).frequency_hz]
                )
        return out

    if "time" in kinds:
        raise InvalidParameterError(
            "the records mix time and frequency records: analyse them separately "
            "(records.select(kind='time') and the rest)"
        )
    out["kind"] = records.kinds[0] if len(kinds) == 1 else "mixed"
    if fs_hz is not None:
        notes.append("fs_hz is ignored for frequency records")
    out["channels"] = list(records.names)
    out["units"] = list(records.units)
    for rec in records:
        quantity: Literal["amplitude", "power"] = "power" if rec.kind in _POWER_KINDS else "amplitude"
        try:
            p = peaks(rec.abscissa, rec.values, quantity=quantity)
        except InvalidParameterError as exc:
            notes.append(f"{rec.name}: no peaks ({exc})")
            p = peaks(np.arange(3.0), np.zeros(3))
        for key, val in _peaks_json(p).items():
            out[key].append(val)
    if len(records) >= 2:
        try:
            stacked = records.stack()
            nm = near_nodes(records[0].abscissa, np.abs(stacked))
            out["mode_peaks_hz"] = [float(v) for v in nm.frequency_hz]
            out["near_nodes"] = [{"frequency_hz": fr, "channel": out["channels"][c]} for fr, c in nm.pairs()]
        except InvalidParameterError as exc:
            notes.append(f"node analysis skipped: {exc}")
    elif out["peaks_hz"]:
        out["mode_peaks_hz"] = [v for v in out["peaks_hz"][0] if v is not None]
    return out


# ---- the text of the JSON (tyre-ring analyze without --json) ---------------------------------------
def _fmt_list(values: Sequence[float | None], digits: int = 1) -> str:
    if not values:
        return "-"
    return ", ".join("-" if v is None else f"{v:.{digits}f}" for v in values)


def print_analysis(out: dict[str, Any]) -> None:
    channels: list[str] = out["channels"]
    if out["kind"] == "time":
        n = out["n_samples"]
        print(
            f"{out['source']}: {len(channels)} time records, {n} samples at {out['fs_hz']:g} Hz "
            f"({n / out['fs_hz']:g} s)"
        )
        print(f"spectrum: {out['spectrum_method']}, resolution {out['resolution_hz']:.4g} Hz")
    else:
        print(f"{out['source']}: {len(channels)} {out['kind']} records")
    if out["force_channel"] is not None:
        print(f"force channel (not analysed as a response): {out['force_channel']}")
    width = max(len("channel"), *(len(c) for c in channels))
    rows: list[list[Cell]] = []
    for c, u, fr, z in zip(channels, out["units"], out["peaks_hz"], out["damping_ratios"], strict=True):
        peaks = ", ".join(
            f"{f:.1f}" + ("" if d is None else f" ({100 * d:.1f})") for f, d in zip(fr, z, strict=True)
        )
        rows.append([c, u or "-", peaks or "-"])
    print_table(
        ["channel", "unit", "peaks Hz (damping %)"], rows, ["", "", ""], align="<<<", widths=[0, 10, 0]
    )
    if out["delays_ms"] is not None and len(channels) > 1:
        print(f"cross-correlation delay after {channels[0]!r}:")
        delays = zip(channels[1:], out["delays_ms"], out["inverted"], out["correlation"], strict=True)
        print_table(
            ["channel", "delay ms", "inverted", "coefficient"],
            [[c, d, None if d is None else bool(inv), None if d is None else r] for c, d, inv, r in delays],
            ["", ".3f", "", ".3f"],
            align="<>>>",
            widths=[width, 9, 8, 11],
        )
    if out["arrival_ms"] is not None:
        print(f"first arrival after {channels[0]!r}, ms: {_fmt_list(out['arrival_ms'], 3)}")
    if len(channels) > 1:
        print(f"mode peaks (all channels), Hz: {_fmt_list(out['mode_peaks_hz'])}")
        nodes = [f"{d['frequency_hz']:.1f} Hz at {d['channel']}" for d in out["near_nodes"]]
        print(f"near a node (peak almost disappears): {', '.join(nodes) or '-'}")
    if out["frf_peaks_hz"] is not None:
        for c, fr in zip(channels, out["frf_peaks_hz"], strict=True):
            print(f"FRF peaks {c}, Hz: {_fmt_list(fr)}")
    for line in out["notes"]:
        note(f"note: {line}")
