"""Spectra: the paper's Fig. 3 (spectra at the sensors), Fig. 4 (cross-correlation) and the
measured spectra, FRFs and PSDs that ``tyre-ring analyze`` reads."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from .. import signal as sig
from .._typing import FloatArray
from ..errors import InvalidParameterError
from ..identify.records import RecordsIdentification
from ..io import Records
from ..modal import modes
from ..model import Tyre
from ..simulate import Run
from .channels import sensor_channels
from .style import (
    COLORS,
    FONT_SIZE,
    SMALL_FONT_SIZE,
    check_tyre,
    hit_element,
    label_points,
    new_figure,
    panel_label,
    sensor_color,
    style_axes,
)

__all__ = ["NODE_DROP_DB", "fig3_spectra", "fig4_cross_correlation", "identified_frfs", "measured_spectra"]

#: A sensor is marked "near a node" of a mode on Fig. 3 when its level there lies this many dB
#: below the median of the other sensors (see :func:`tyre_ring.signal.near_nodes`).
NODE_DROP_DB = 9.0


# --------------------------------------------------------------------------------------------------
# Fig. 3: spectra
# --------------------------------------------------------------------------------------------------
def fig3_spectra(
    data: Run | Records,
    *,
    tyre: Tyre | None = None,
    quantity: str = "acceleration",
    fmax_hz: float = 350.0,
    fig: Figure | None = None,
) -> Figure:
    """The paper's Fig. 3: the amplitude spectrum at each sensor, the model's eigenfrequencies marked.

    One panel per sensor (shared frequency axis). A sensor near a node of a mode shows that peak
    "almost disappearing": :func:`tyre_ring.signal.near_nodes` finds them (a drop of
    :data:`NODE_DROP_DB` against the other sensors) and marks them with a triangle. The spectrum
    is that of the whole record (:func:`tyre_ring.signal.spectrum`, transient). The damped
    eigenfrequencies of ``tyre`` (default: the run's tyre) are the dotted lines, labelled with
    their order.

    Args:
        data: a Run (its sensor records of ``quantity``) or time Records (force channels skipped).
        tyre: the model whose eigenfrequencies are marked (None: the run's; none for Records).
        quantity: for a Run, ``"acceleration"`` (the paper's accelerometers), ``"velocity"`` or
            ``"displacement"``.
        fmax_hz: upper end of the frequency axis, Hz.
        fig: draw into this (empty) figure.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=0.1,
        ...                   record_every=10)
        >>> fig = plot.fig3_spectra(run)
        >>> len(fig.axes), fig.axes[-1].get_xlabel()
        (4, 'frequency [Hz]')
    """
    ch = sensor_channels(data, quantity, "fig3_spectra")
    if tyre is None and ch.run is not None:
        tyre = ch.run.tyre
    if tyre is not None:
        check_tyre(tyre)
    if not (math.isfinite(fmax_hz) and fmax_hz > 0):
        raise InvalidParameterError(f"fmax_hz must be positive, got {fmax_hz!r}")
    spec = sig.spectrum(ch.x, ch.fs, method="transient")
    f = spec.frequency_hz
    amp = spec.amplitude if spec.amplitude.ndim == 2 else spec.amplitude[:, None]
    keep = f <= fmax_hz
    floor = float(amp[keep].max()) * 1e-6 if np.any(keep) else 1e-300
    db = 20.0 * np.log10(np.maximum(amp, floor))
    model_f: FloatArray = np.empty(0)
    model_n: npt.NDArray[np.int64] = np.empty(0, dtype=np.int64)
    if tyre is not None:
        m = modes(tyre)
        sel = (m.damped_frequency_hz > 0) & (m.damped_frequency_hz <= fmax_hz)
        model_f = m.damped_frequency_hz[sel]
        model_n = m.order[sel]
    node_pairs: list[tuple[float, int]] = []
    if amp.shape[1] >= 2:
        probe = model_f if model_f.size else None
        node_pairs = sig.near_nodes(f, amp, mode_frequencies_hz=probe, drop_db=NODE_DROP_DB).pairs()
    n_ch = amp.shape[1]
    fig = new_figure(fig, 7.5, 1.45 * n_ch + 1.0)
    axes = fig.subplots(n_ch, 1, sharex=True, squeeze=False)[:, 0]
    lo = float(np.min(db[keep])) if np.any(keep) else 0.0
    hi = float(np.max(db[keep])) if np.any(keep) else 1.0
    unit = ch.unit
    for c, ax in enumerate(axes):
        for fm in model_f:
            ax.axvline(fm, color=COLORS["reference"], linestyle=":", linewidth=0.9, zorder=1)
        ax.plot(f[keep], db[keep, c], color=sensor_color(c), linewidth=1.1, zorder=3)
        ax.set_ylim(max(lo, hi - 60.0), hi + 8.0)
        panel_label(ax, ch.labels[c], sensor_color(c))
        marks = [fm for fm, cc in node_pairs if cc == c]
        if marks:
            kk = [int(np.argmin(np.abs(f - fm))) for fm in marks]
            ax.plot(
                marks,
                db[kk, c] + 6.0,
                "v",
                color=COLORS["mark"],
                markersize=5,
                linestyle="none",
                label="near a node: the peak almost disappears",
                gid="nodes",
            )
            ax.legend(loc="lower right", fontsize=SMALL_FONT_SIZE - 0.5, framealpha=0.85)
        ax.set_ylabel(f"dB re 1 {unit}", fontsize=SMALL_FONT_SIZE)
        style_axes(ax)
    if model_f.size:
        top = axes[0]
        for fm, nn in zip(model_f, model_n, strict=True):
            top.text(
                fm,
                1.0,
                f"{nn}",
                transform=top.get_xaxis_transform(),
                ha="center",
                va="bottom",
                fontsize=SMALL_FONT_SIZE - 1,
                color="#555555",
            )
    axes[-1].set_xlim(0.0, fmax_hz)
    axes[-1].set_xlabel("frequency [Hz]", fontsize=FONT_SIZE)
    what = "model eigenfrequencies (dotted, by order)" if model_f.size else "no model given"
    fig.suptitle(f"Amplitude spectra at the sensors; {what}", fontsize=FONT_SIZE + 1)
    return fig


# --------------------------------------------------------------------------------------------------
# Fig. 4: cross-correlation
# --------------------------------------------------------------------------------------------------
def fig4_cross_correlation(
    data: Run | Records,
    *,
    reference: int = 0,
    quantity: str = "acceleration",
    max_delay_s: float | None = None,
    window_s: float | None = None,
    fig: Figure | None = None,
) -> Figure:
    """The paper's Fig. 4: the cross-correlation between the hit sensor and each other sensor.

    The extreme (:func:`tyre_ring.signal.cross_correlation_delay`) is marked with its delay and
    whether it is a minimum (the wave inverted on the way); for comparison the first-arrival delay
    is marked too (a Run's ``arrival_time``, so ``run.half_delay`` at the opposite point; for
    Records :func:`tyre_ring.signal.arrival_times`). On a dispersive ring the two need not agree:
    the correlation follows the energy of the ringing, the arrival the front.

    Args:
        data: a Run or time Records. reference: the hit channel.
        quantity: for a Run, the recorded quantity.
        max_delay_s: lag range shown and searched, s (default: 2.5 × the largest first-arrival
            delay, at most half the record).
        window_s: correlate only the first ``window_s`` seconds of the records (None: all).
        fig: draw into this (empty) figure.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=0.06,
        ...                   record_every=5)
        >>> fig = plot.fig4_cross_correlation(run)
        >>> len(fig.axes), fig.axes[-1].get_xlabel()
        (3, 'delay after the hit sensor [ms]')
    """
    ch = sensor_channels(data, quantity, "fig4_cross_correlation")
    n_ch = ch.x.shape[1]
    if n_ch < 2:
        raise InvalidParameterError("fig4_cross_correlation needs at least two channels")
    if not -n_ch <= reference < n_ch:
        raise InvalidParameterError(f"reference {reference} out of range: {n_ch} channels")
    reference %= n_ch
    x = ch.x
    if window_s is not None:
        if not (math.isfinite(window_s) and window_s > 0):
            raise InvalidParameterError(f"window_s must be positive, got {window_s!r}")
        x = x[: max(8, round(window_s * ch.fs))]
    if ch.run is not None:
        arrivals = np.asarray(ch.run.arrival_time, dtype=np.float64) - (
            0.0 if hit_element(ch.run) is not None else math.nan
        )
        first = arrivals - (0.0 if reference == 0 else arrivals[reference])
        arrival_label = "first arrival (run)"
    else:
        first = sig.arrival_times(ch.x, ch.fs, reference=reference).delay_s
        arrival_label = "first arrival"
    half_record = 0.5 * x.shape[0] / ch.fs
    if max_delay_s is None:
        finite = first[np.isfinite(first)]
        guess = 2.5 * float(finite.max()) if finite.size and finite.max() > 0 else half_record
        max_delay = min(guess, half_record)
    else:
        if not (math.isfinite(max_delay_s) and max_delay_s > 0):
            raise InvalidParameterError(f"max_delay_s must be positive, got {max_delay_s!r}")
        max_delay = min(float(max_delay_s), half_record)
    others = [c for c in range(n_ch) if c != reference]
    fig = new_figure(fig, 7.5, 1.6 * len(others) + 1.0)
    axes = fig.subplots(len(others), 1, sharex=True, squeeze=False)[:, 0]
    for ax, c in zip(axes, others, strict=True):
        lags, cc = sig.cross_correlation(x[:, reference], x[:, c], ch.fs)
        sel = np.abs(lags) <= max_delay
        d = sig.cross_correlation_delay(x[:, reference], x[:, c], ch.fs, max_delay_s=max_delay)
        ax.axhline(0.0, color=COLORS["reference"], linewidth=0.6)
        ax.plot(1e3 * lags[sel], cc[sel], color=sensor_color(c), linewidth=1.1)
        kind = "minimum: inverted" if d.inverted else "maximum"
        ax.axvline(1e3 * d.delay_s, color=COLORS["mark"], linewidth=1.2, gid="delay")
        ax.plot(
            1e3 * d.delay_s,
            d.coefficient,
            "o",
            color=COLORS["mark"],
            markersize=5,
            label=f"extreme at {1e3 * d.delay_s:.1f} ms ({kind}, r = {d.coefficient:.2f})",
        )
        if math.isfinite(first[c]):
            ax.axvline(
                1e3 * first[c],
                color="black",
                linestyle="--",
                linewidth=1.0,
                gid="arrival",
                label=f"{arrival_label}: {1e3 * first[c]:.1f} ms",
            )
        lim = min(1.05, 1.3 * float(np.max(np.abs(cc[sel]))))
        ax.set_ylim(-lim, lim)
        ax.set_ylabel("correlation [-]", fontsize=SMALL_FONT_SIZE)
        panel_label(ax, f"{ch.labels[reference]} → {ch.labels[c]}", sensor_color(c))
        # the negative lags are quiet (nothing arrives before the hit): the legend goes there
        ax.legend(loc="lower left", fontsize=SMALL_FONT_SIZE - 0.5, framealpha=0.85)
        style_axes(ax)
    axes[-1].set_xlim(-1e3 * max_delay, 1e3 * max_delay)
    axes[-1].set_xlabel("delay after the hit sensor [ms]", fontsize=FONT_SIZE)
    fig.suptitle("Cross-correlation with the hit sensor", fontsize=FONT_SIZE + 1)
    return fig


# --------------------------------------------------------------------------------------------------
# measured records: what `tyre-ring analyze` found
# --------------------------------------------------------------------------------------------------
def measured_spectra(
    records: Records,
    analysis: dict[str, Any],
    *,
    fmax_hz: float | None = None,
    fig: Figure | None = None,
) -> Figure:
    """The spectrum (time records) or the magnitude (FRFs, PSDs, spectra) of each measured channel,
    with the peaks that ``tyre-ring analyze`` found (:func:`tyre_ring.cli_analyze.analyze_records`)
    marked and labelled (Hz). The figure draws an analysis; it does not make one.

    Args:
        records: the records (:func:`tyre_ring.io.read_records`).
        analysis: ``analyze_records(records)``: its channels and peaks are drawn.
        fmax_hz: upper end of the frequency axis (None: 1.3 × the highest peak, within the data).
        fig: draw into this (empty) figure.

    Example:
        >>> import numpy as np
        >>> from tyre_ring import plot
        >>> from tyre_ring.io import Records
        >>> t = np.arange(4096) / 2048.0
        >>> x = np.exp(-4 * t) * np.sin(2 * np.pi * 100 * t)
        >>> from tyre_ring.cli_analyze import analyze_records
        >>> records = Records.from_array(x, 2048.0, unit="m/s^2")
        >>> fig = plot.measured_spectra(records, analyze_records(records))
        >>> fig.axes[-1].get_xlabel()
        'frequency [Hz]'
    """
    if not isinstance(records, Records):
        raise InvalidParameterError(f"records must be tyre_ring.io.Records, got {type(records).__name__}")
    out = analysis
    channels = [str(c) for c in out["channels"]]
    peaks_hz = out["peaks_hz"]
    curves: list[tuple[FloatArray, FloatArray, str]] = []
    if out["kind"] == "time":
        by_name = {r.name: r for r in records}
        x = np.column_stack([np.asarray(by_name[c].values, dtype=np.float64) for c in channels])
        welch = out["spectrum_method"] == "welch"
        method: Literal["welch", "transient"] = "welch" if welch else "transient"
        spec = sig.spectrum(x, float(out["fs_hz"]), method=method)
        amp = spec.amplitude if spec.amplitude.ndim == 2 else spec.amplitude[:, None]
        for c, name in enumerate(channels):
            unit = by_name[name].unit.replace("^2", "²") or "unit"
            curves.append(
                (spec.frequency_hz, 20.0 * np.log10(np.maximum(amp[:, c], 1e-300)), f"dB re 1 {unit}")
            )
        what = f"{method.capitalize()} spectrum"
    else:
        power = {"psd", "auto_spectrum", "power_spectrum"}
        for rec in records:
            mag = np.abs(np.asarray(rec.values))
            f = np.asarray(rec.abscissa, dtype=np.float64)
            unit = rec.unit.replace("^2", "²") or "unit"
            if rec.kind in power:
                curves.append((f, 10.0 * np.log10(np.maximum(mag, 1e-300)), f"dB re 1 {unit}"))
            else:
                curves.append((f, 20.0 * np.log10(np.maximum(mag, 1e-300)), f"dB re 1 {unit}"))
        kind = str(out["kind"])
        what = f"{ {'frf': 'FRF', 'psd': 'PSD'}.get(kind, kind) } magnitude"
    all_peaks = [float(v) for ps in peaks_hz for v in ps if v is not None]
    f_top = max(float(c[0][-1]) for c in curves)
    if fmax_hz is None:
        fmax = min(f_top, 1.3 * max(all_peaks)) if all_peaks else f_top
    else:
        if not (math.isfinite(fmax_hz) and fmax_hz > 0):
            raise InvalidParameterError(f"fmax_hz must be positive, got {fmax_hz!r}")
        fmax = float(fmax_hz)
    n_ch = len(curves)
    fig = new_figure(fig, 7.5, 1.45 * n_ch + 1.0)
    axes = fig.subplots(n_ch, 1, sharex=True, squeeze=False)[:, 0]
    for c, (ax, (f, db, label)) in enumerate(zip(axes, curves, strict=True)):
        keep = f <= fmax
        ax.plot(f[keep], db[keep], color=sensor_color(c), linewidth=1.0, zorder=3)
        if np.any(keep):
            hi = float(np.max(db[keep]))
            ax.set_ylim(max(float(np.min(db[keep])), hi - 70.0), hi + 22.0)
        marks = [float(v) for v in peaks_hz[c] if v is not None and v <= fmax]
        if marks:
            at = np.interp(marks, f, db)
            ax.plot(
                marks, at, "v", color=COLORS["mark"], markersize=4.5, linestyle="none", zorder=4, gid="peaks"
            )
            label_points(
                ax,
                marks,
                at,
                [f"{fm:.1f}" for fm in marks],
                offset_pt=(0, 6),
                ha="center",
                va="bottom",
                rotation=90,
                fontsize=SMALL_FONT_SIZE - 1.5,
                color=COLORS["mark"],
            )
        panel_label(ax, channels[c] if c < len(channels) else f"channel {c}", sensor_color(c), right=True)
        ax.set_ylabel(label, fontsize=SMALL_FONT_SIZE)
        style_axes(ax)
    axes[-1].set_xlim(0.0, fmax)
    axes[-1].set_xlabel("frequency [Hz]", fontsize=FONT_SIZE)
    source = Path(str(out["source"])).name if out.get("source") else "records"
    fig.suptitle(f"{source}: {what} of each channel, peaks found (Hz)", fontsize=FONT_SIZE + 1)
    return fig


# --------------------------------------------------------------------------------------------------
# identification from records: measured FRFs against the fitted model's, measured mode shapes
# --------------------------------------------------------------------------------------------------
def identified_frfs(
    fit: RecordsIdentification,
    *,
    max_shapes: int = 6,
    fig: Figure | None = None,
) -> Figure:
    """The FRF fit of :func:`tyre_ring.identify_records`: each channel's measured H1 magnitude (dB)
    against the fitted ring's (of the same truncated record), the identified orders marked; and,
    below, the measured mode shapes (the LSFD residue at every sensor, signed real part scaled to the
    model's) beside the model's cos(n(θ − θ_hit)) over the angle from the hit.

    Args:
        fit: the identification from records.
        max_shapes: draw the shapes of at most this many modes (the lowest).
        fig: draw into this (empty) figure.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> truth = tr.Tyre(diameter=0.632, mass=0.05, s_f=0.05 * 3.1e5, s_n=0.05 * 5.4e6, d_f=1.0, d_n=0.025)
        >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.3, integrator="exact",
        ...                   sensors=[0, 9, 18, 36])
        >>> fit = tr.identify_records(tr.measure.virtual_measurement(run, 8192.0), diameter=0.632)
        >>> fig = plot.identified_frfs(fit)
        >>> fig.axes[0].get_ylabel()
        'dB re 1 (m/s²)/N'
    """
    if not isinstance(fit, RecordsIdentification):
        raise InvalidParameterError(
            f"identified_frfs draws the result of tyre_ring.identify_records, got {type(fit).__name__}"
        )
    channels = [(h, c) for h in fit.hits for c in range(len(h.sensor_elements))]
    shapes = list(fit.modes[: max(0, int(max_shapes))])
    n_rows = len(channels) + (1 if shapes else 0)
    fig = new_figure(fig, 7.5, 1.35 * len(channels) + (2.0 if shapes else 0.0) + 0.8)
    grid = fig.add_gridspec(n_rows, max(len(shapes), 1))
    unit = {"accelerance": "(m/s²)/N", "mobility": "(m/s)/N", "receptance": "m/N"}
    first = None
    for row, (hit, c) in enumerate(channels):
        ax = fig.add_subplot(grid[row, :], sharex=first)
        first = first or ax
        f = hit.frequency_hz
        ax.plot(
            f,
            20 * np.log10(np.maximum(np.abs(hit.measured[:, c]), 1e-300)),
            color=sensor_color(c),
            linewidth=1.0,
            label="measured H1",
        )
        ax.plot(
            f,
            20 * np.log10(np.maximum(np.abs(hit.model[:, c]), 1e-300)),
            color=COLORS["ink"],
            linewidth=0.8,
            linestyle="--",
            label="fitted ring",
        )
        for m in fit.modes:
            ax.axvline(
                m.model_frequency_hz, color=COLORS["reference"], linestyle=":", linewidth=0.7, zorder=1
            )
        panel_label(
            ax,
            f"{hit.names[c]} (element {hit.sensor_elements[c]}, hit at {hit.hit_element})",
            sensor_color(c),
            bold=False,
        )
        ax.set_ylabel(f"dB re 1 {unit[hit.quantity]}", fontsize=SMALL_FONT_SIZE)
        style_axes(ax)
        if row == 0:
            ax.legend(loc="lower right", fontsize=SMALL_FONT_SIZE - 0.5, framealpha=0.85)
            gap = (float(f[-1]) - float(f[0])) / 45.0  # labels no closer than this, Hz
            last = -math.inf
            for m in fit.modes:
                if m.model_frequency_hz - last < gap:
                    continue
                last = m.model_frequency_hz
                ax.text(
                    m.model_frequency_hz,
                    1.0,
                    str(m.order),
                    transform=ax.get_xaxis_transform(),
                    ha="center",
                    va="bottom",
                    fontsize=SMALL_FONT_SIZE - 1,
                    color=COLORS["ink"],
                )
        if row == len(channels) - 1:
            ax.set_xlabel("frequency [Hz]", fontsize=FONT_SIZE)
    theta = np.linspace(-180.0, 180.0, 361)
    for k, m in enumerate(shapes):
        ax = fig.add_subplot(grid[n_rows - 1, k])
        deg = (np.degrees(m.angles) + 180.0) % 360.0 - 180.0
        # the residue's component in phase with the model's shape, scaled to it
        model = np.cos(m.order * m.angles)
        scale = float(np.real(np.vdot(model, m.shape)) / max(float(np.dot(model, model)), 1e-300))
        phase = np.exp(-1j * np.angle(scale)) if scale != 0 else 1.0
        measured = np.real(m.shape * phase) / max(abs(scale), 1e-300)
        ax.plot(theta, np.cos(m.order * np.radians(theta)), color=COLORS["reference"], linewidth=0.9)
        ax.plot(deg, measured, "o", color=COLORS["model"], markersize=4)
        ax.set_title(
            f"n = {m.order}, {m.frequency_hz:.0f} Hz\nMAC {m.mac:.2f}", fontsize=SMALL_FONT_SIZE - 0.5
        )
        ax.set_xlim(-180, 180)
        ax.set_ylim(-1.6, 1.6)
        ax.set_xticks([-180, 0, 180])
        if k == 0:
            ax.set_ylabel("shape", fontsize=SMALL_FONT_SIZE)
            ax.set_xlabel("angle from the hit [°]", fontsize=SMALL_FONT_SIZE - 0.5)
        else:
            ax.set_yticklabels([])
        style_axes(ax)
    return fig
