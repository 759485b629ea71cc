"""Time and space-time figures: the paper's Fig. 2 (wave fronts), Fig. 5 (time records) and the
space-time diagram of the whole ring."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .. import signal as sig
from .._typing import FloatArray
from ..errors import InvalidParameterError
from ..io import Records
from ..simulate import Run
from .channels import sensor_channels
from .ring import ring_shape
from .style import (
    COLORS,
    FONT_SIZE,
    SMALL_FONT_SIZE,
    angle_from,
    auto_exaggeration,
    axes_of,
    check_ax,
    check_run,
    hit_element,
    new_figure,
    panel_label,
    sensor_color,
    style_axes,
)

__all__ = ["fig2_wave_fronts", "fig5_time_records", "space_time"]


def _snapshots(run: object, what: str) -> tuple[Run, FloatArray, FloatArray]:
    run = check_run(run, what)
    snaps = np.asarray(run.snapshots, dtype=np.float64)
    if snaps.ndim != 2 or snaps.shape[0] < 2:
        raise InvalidParameterError(
            f"{what} needs a run with snapshots of the whole ring: "
            "simulate(..., snapshot_every=k) (this run has none)"
        )
    return run, snaps, np.asarray(run.snapshot_t, dtype=np.float64)


# --------------------------------------------------------------------------------------------------
# Fig. 2: wave fronts
# --------------------------------------------------------------------------------------------------
def space_time(run: Run, *, ax: Axes | None = None, fronts: bool = True, colorbar: bool = True) -> Figure:
    """The whole ring against time: element angle from the hit point vs time, coloured by x.

    The two fronts of a hammer hit appear as a V from the hit point (0°) to the opposite point
    (±180°); the sensors' arrival times (``run.arrival_time``) are marked, and the lines of the
    front speed ``run.front_speed`` are drawn (``fronts=True``). Any run with snapshots works (the
    angle is then counted from element 0).

    Args:
        run: a Run with snapshots (``simulate(..., snapshot_every=k)``).
        ax: draw into this axes. fronts: draw the front lines and arrivals.
        colorbar: add a colour bar (radial displacement, mm).

    Raises:
        InvalidParameterError: the run has no snapshots.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=0.02,
        ...                   snapshot_every=25)
        >>> plot.space_time(run).axes[0].get_xlabel()
        'time after the hit [ms]'
    """
    check_ax(ax)
    run, snaps, st = _snapshots(run, "space_time")
    n = run.tyre.n_elements
    hit = hit_element(run)
    origin = 0 if hit is None else hit
    # rows ordered by angle from the origin, -180..180 (the opposite point repeated at both ends)
    rel = (np.arange(n) - origin + n // 2) % n - n // 2
    order = np.argsort(rel)
    angles = rel[order] * 360.0 / n
    img = snaps[:, order].T * 1e3
    if n % 2 == 0:
        img = np.vstack([img, img[:1]])
        angles = np.append(angles, 180.0)
    ax, fig_out = axes_of(ax, 7.0, 4.2)
    # colour limit: the fronts, not the hit element's own first peak, should carry the contrast
    far = np.abs(rel[order]) > max(2, n // 24)
    lim_src = np.abs(snaps[:, order][:, far]) * 1e3
    vmax = float(np.percentile(lim_src, 99.5)) if lim_src.size else float(np.abs(img).max())
    vmax = vmax if vmax > 0 else 1.0
    dt_ms = 1e3 * float(st[1] - st[0])
    d_ang = 360.0 / n
    image = ax.imshow(
        img,
        origin="lower",
        aspect="auto",
        cmap="RdBu_r",
        vmin=-vmax,
        vmax=vmax,
        interpolation="nearest",
        extent=(
            1e3 * st[0] - dt_ms / 2,
            1e3 * st[-1] + dt_ms / 2,
            angles[0] - d_ang / 2,
            angles[-1] + d_ang / 2,
        ),
    )
    if colorbar:
        cb = fig_out.colorbar(image, ax=ax, extend="both", pad=0.01)
        cb.set_label("radial displacement x [mm]", fontsize=SMALL_FONT_SIZE)
        cb.ax.tick_params(labelsize=SMALL_FONT_SIZE)
    t_end = 1e3 * float(st[-1])
    if fronts and hit is not None:
        v = run.front_speed
        if math.isfinite(v) and v > 0:
            deg_per_ms = math.degrees(v / run.tyre.radius) * 1e-3
            t_meet = 180.0 / deg_per_ms
            tt = np.array([0.0, min(t_meet, t_end)])
            for sgn in (1.0, -1.0):
                ax.plot(
                    tt,
                    sgn * deg_per_ms * tt,
                    color="black",
                    linestyle="--",
                    linewidth=1.0,
                    label=f"front, {3.6 * v:.0f} km/h" if sgn > 0 else None,
                )
        for k, (s, ta) in enumerate(zip(run.sensors, run.arrival_time, strict=True)):
            if not math.isfinite(ta):
                continue
            ang = angle_from(int(s), origin, n)
            ys = [180.0, -180.0] if abs(ang) == 180.0 else [ang]
            for j, y in enumerate(ys):
                ax.plot(
                    1e3 * ta,
                    y,
                    "o",
                    markersize=6,
                    markerfacecolor=sensor_color(k),
                    markeredgecolor="white",
                    zorder=5,
                    label=f"arrival at element {int(s)}: {1e3 * ta:.1f} ms" if j == 0 else None,
                )
        ax.legend(
            loc="lower center",
            bbox_to_anchor=(0.5, 1.0),
            ncols=3,
            fontsize=SMALL_FONT_SIZE - 0.5,
            frameon=False,
        )
    ax.set_xlim(1e3 * st[0], t_end)
    ax.set_ylim(-180 - d_ang / 2, 180 + d_ang / 2)
    ax.set_yticks(np.arange(-180, 181, 90))
    ax.set_xlabel("time after the hit [ms]" if hit is not None else "time [ms]", fontsize=FONT_SIZE)
    ax.set_ylabel(
        "angle from the hit point [°]" if hit is not None else "angle from element 0 [°]", fontsize=FONT_SIZE
    )
    style_axes(ax, grid=False)
    return fig_out


def fig2_wave_fronts(
    run: Run,
    *,
    times_s: Sequence[float] | None = None,
    exaggeration: float | None = None,
    fig: Figure | None = None,
) -> Figure:
    """The paper's Fig. 2: the two wave fronts spreading from the hammer hit, and the whole story in
    one space-time diagram.

    Top: the ring at four instants (radial displacement exaggerated by one common factor, written on
    each panel; the hammer arrow at the hit element). Bottom: :func:`space_time`, with the
    sensors' arrival times and the front lines.

    Args:
        run: a hammer Run with snapshots (``simulate(..., snapshot_every=k)``).
        times_s: the instants of the ring panels, s (the nearest snapshots are drawn); default
            0.15, 0.4, 0.7 and 1.0 times ``run.half_delay``.
        exaggeration: the displacement factor of the ring panels (None: automatic).
        fig: draw into this (empty) figure.

    Raises:
        InvalidParameterError: not a Run, or a run without snapshots.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=0.02,
        ...                   snapshot_every=25)
        >>> len(plot.fig2_wave_fronts(run).axes)   # four rings, the diagram, its colour bar
        6
    """
    run, snaps, st = _snapshots(run, "fig2_wave_fronts")
    if times_s is None:
        t_ref = run.half_delay if math.isfinite(run.half_delay) else float(st[-1])
        times = [f * min(t_ref, float(st[-1])) for f in (0.15, 0.4, 0.7, 1.0)]
    else:
        times = [float(t) for t in times_s]
        if not times or len(times) > 6:
            raise InvalidParameterError(f"times_s must hold 1 to 6 instants, got {len(times)}")
    picks = [int(np.argmin(np.abs(st - t))) for t in times]
    radius = run.tyre.radius
    peak = float(max(np.max(np.abs(snaps[k])) for k in picks))
    scale = auto_exaggeration(peak, radius) if exaggeration is None else float(exaggeration)
    fig = new_figure(fig, 9.0, 6.6)
    grid = fig.add_gridspec(2, len(picks), height_ratios=[1.0, 1.25])
    hit = hit_element(run)
    for j, k in enumerate(picks):
        ax = fig.add_subplot(grid[0, j])
        ring_shape(
            snaps[k],
            run.tyre,
            exaggeration=scale,
            hit_element=hit,
            title=f"t = {1e3 * st[k]:.1f} ms",
            ax=ax,
        )
        if hit is not None and math.isfinite(run.front_speed):
            # where the fronts should be by now, at the speed of the front
            travelled = run.front_speed * float(st[k]) / radius
            if travelled < math.pi:
                for sgn in (1.0, -1.0):
                    a = math.radians(90.0 + 360.0 * hit / run.tyre.n_elements) + sgn * travelled
                    ax.plot(
                        [0.8 * radius * math.cos(a), 1.12 * radius * math.cos(a)],
                        [0.8 * radius * math.sin(a), 1.12 * radius * math.sin(a)],
                        color="black",
                        linestyle=":",
                        linewidth=0.9,
                    )
    ax_st = fig.add_subplot(grid[1, :])
    space_time(run, ax=ax_st)
    title = "Wave fronts after a hammer hit"
    if hit is not None:
        title += f" on element {hit}"
        if math.isfinite(run.half_delay):
            title += f": {1e3 * run.half_delay:.1f} ms to the opposite point"
    fig.suptitle(title, fontsize=FONT_SIZE + 1)
    return fig


# --------------------------------------------------------------------------------------------------
# Fig. 5: time records
# --------------------------------------------------------------------------------------------------
def fig5_time_records(
    data: Run | Records,
    *,
    quantity: str = "acceleration",
    t_max_s: float | None = None,
    reference: int = 0,
    fig: Figure | None = None,
) -> Figure:
    """The paper's Fig. 5: the time records at the sensors, their first arrivals marked.

    For a Run the arrivals are the kernel's (``run.arrival_time``; at the opposite point that is
    ``run.half_delay``); for Records they come from :func:`tyre_ring.signal.arrival_times` (the
    same definition). Each record is scaled to its own range (the unit is on its axis).

    Args:
        data: a Run or time Records.
        quantity: for a Run, ``"acceleration"``, ``"velocity"`` or ``"displacement"``.
        t_max_s: end of the time axis, s (default: 2.5 × the last arrival, within the record).
        reference: the hit channel (Records).
        fig: draw into this (empty) figure.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=0.04)
        >>> fig = plot.fig5_time_records(run)
        >>> fig.axes[-1].get_xlabel()
        'time after the hit [ms]'
    """
    ch = sensor_channels(data, quantity, "fig5_time_records")
    n_ch = ch.x.shape[1]
    if ch.run is not None:
        arrivals = np.asarray(ch.run.arrival_time, dtype=np.float64)
    else:
        if not -n_ch <= reference < n_ch:
            raise InvalidParameterError(f"reference {reference} out of range: {n_ch} channels")
        arrivals = sig.arrival_times(ch.x, ch.fs, reference=reference, t0=float(ch.t[0])).time_s
    finite = arrivals[np.isfinite(arrivals)]
    t_end = float(ch.t[-1])
    if t_max_s is None:
        t_max = (
            min(t_end, float(ch.t[0]) + 2.5 * (float(finite.max()) - float(ch.t[0])))
            if finite.size
            else t_end
        )
        if t_max <= float(ch.t[0]):
            t_max = t_end
    else:
        if not (math.isfinite(t_max_s) and t_max_s > float(ch.t[0])):
            raise InvalidParameterError(f"t_max_s must be after the first sample, got {t_max_s!r}")
        t_max = min(float(t_max_s), t_end)
    shown = ch.t <= t_max
    scale, unit = (1e3, "mm") if ch.unit == "m" else (1.0, ch.unit)
    symbol = {"m/s²": "a", "m/s": "v", "m": "x"}.get(ch.unit, "value")
    fig = new_figure(fig, 7.5, 1.35 * n_ch + 1.0)
    axes = fig.subplots(n_ch, 1, sharex=True, squeeze=False)[:, 0]
    for c, ax in enumerate(axes):
        y = scale * ch.x[shown, c]
        ax.axhline(0.0, color=COLORS["reference"], linewidth=0.6)
        ax.plot(1e3 * ch.t[shown], y, color=sensor_color(c), linewidth=1.0)
        ta = float(arrivals[c])
        if math.isfinite(ta):
            ax.axvline(1e3 * ta, color=COLORS["mark"], linestyle="--", linewidth=1.1, gid="arrival")
            ax.annotate(
                f"first arrival {1e3 * ta:.1f} ms",
                xy=(1e3 * ta, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(4, -2),
                textcoords="offset points",
                ha="left",
                va="top",
                fontsize=SMALL_FONT_SIZE - 0.5,
                color=COLORS["mark"],
                bbox={"boxstyle": "square,pad=0.1", "facecolor": "white", "edgecolor": "none", "alpha": 0.85},
            )
        peak = float(np.max(np.abs(y))) if y.size else 1.0
        ax.set_ylim(-1.15 * peak, 1.15 * peak)
        ax.set_ylabel(f"{symbol} [{unit}]", fontsize=SMALL_FONT_SIZE)
        panel_label(ax, ch.labels[c], sensor_color(c), right=True)
        style_axes(ax)
    axes[-1].set_xlim(1e3 * float(ch.t[0]), 1e3 * t_max)
    hit = ch.run is not None and hit_element(ch.run) is not None
    axes[-1].set_xlabel("time after the hit [ms]" if hit else "time [ms]", fontsize=FONT_SIZE)
    title = f"Time records ({quantity}) at the sensors"
    if ch.run is not None and math.isfinite(ch.run.half_delay):
        title += f"; to the opposite point in {1e3 * ch.run.half_delay:.1f} ms"
    fig.suptitle(title, fontsize=FONT_SIZE + 1)
    return fig
