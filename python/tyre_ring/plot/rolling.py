"""Rolling figures: the paper's Fig. 6 (the steady wave), steady-wave profiles, the response
against speed, and the critical speed and hammer delay against the inflation pressure."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..errors import InvalidParameterError
from ..modal import resolved_orders, wave_speed_table
from ..model import Tyre
from ..paper import DELAY_WAVE_SPEED_KMH, MEASURED_HALF_DELAY_RANGE_S, MEASURED_PRESSURE_PA
from ..pressure import PressureTable, delay_wave_speed
from ..rolling import SpeedSweep, SteadyWave, load_frame_profile
from ..simulate import Run
from .ring import draw_travel, patch_width_deg, ring_shape, ring_xy, road_distance
from .style import (
    COLORS,
    FONT_SIZE,
    SMALL_FONT_SIZE,
    auto_exaggeration,
    axes_of,
    check_ax,
    check_tyre,
    corner_note,
    label_points,
    new_figure,
    sensor_color,
    style_axes,
)

__all__ = ["critical_speed_vs_pressure", "fig6_steady_wave", "speed_response", "steady_wave_profiles"]


# --------------------------------------------------------------------------------------------------
# rolling: Fig. 6, the response against speed, the critical speed against pressure
# --------------------------------------------------------------------------------------------------
def _check_wave(wave: object) -> SteadyWave:
    if not isinstance(wave, SteadyWave):
        raise InvalidParameterError(
            f"wave must be a SteadyWave from tr.steady_wave, got {type(wave).__name__}"
        )
    return wave


def _wave_radius(wave: SteadyWave) -> float:
    """The tyre radius a steady wave was computed on, m (its wavelength is πD/order)."""
    return wave.wavelength * wave.dominant_order / (2.0 * math.pi)


def fig6_steady_wave(
    wave: SteadyWave,
    tyre: Tyre,
    *,
    resolved: bool = False,
    exaggeration: float | None = None,
    title: str | None = None,
    ax: Axes | None = None,
) -> Figure:
    """The paper's Fig. 6: the steady wave of a rolling tyre, drawn in the load frame.

    One call on :func:`ring_shape` with ``wave.profile`` (contact centre at element 0): the road at
    the bottom (``zero_angle_deg=-90``) with the contact patch of the load's depth marked, the
    wheel turning clockwise and travelling to the right (the load moves toward increasing θ, so
    "behind" the contact is on the left). The title says the speed against the critical speed and
    the dominant order. Radial displacements are exaggerated (the factor is on the panel).

    Args:
        wave: :func:`tyre_ring.steady_wave` of ``tyre``.
        tyre: the tyre (diameter, element count).
        resolved: draw ``wave.resolved_profile`` (the orders the lattice resolves) instead.
        exaggeration: factor on the displacement (None: automatic). title: replaces the default.
        ax: draw into this axes (several speeds side by side).

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> fig = plot.fig6_steady_wave(tr.steady_wave(tyre, 230 / 3.6), tyre)
        >>> fig.axes[0].get_title().splitlines()[1]
        'standing wave of order 4 behind the contact (λ = 0.47 m)'
    """
    wave = _check_wave(wave)
    tyre = check_tyre(tyre)
    check_ax(ax)
    if wave.profile.size != tyre.n_elements:
        raise InvalidParameterError(
            f"the wave has {wave.profile.size} elements but the tyre has {tyre.n_elements}"
        )
    v_cr = 3.6 * wave.critical_speed
    if title is None:
        side = "above" if wave.speed_kmh > v_cr else "below"
        verdict = (
            f"standing wave of order {wave.dominant_order} behind the contact (λ = {wave.wavelength:.2f} m)"
            if wave.standing_wave
            else "no standing wave: the non-rolling tyre's bowl"
        )
        title = f"{wave.speed_kmh:.0f} km/h, {side} the critical {v_cr:.0f} km/h\n{verdict}"
    profile = wave.resolved_profile if resolved else wave.profile
    radius = tyre.radius
    ax, fig = axes_of(ax, 4.2, 4.4)
    fig = ring_shape(
        profile,
        tyre,
        exaggeration=exaggeration,
        zero_angle_deg=-90.0,
        contact_angle_deg=0.0,
        contact_width_deg=patch_width_deg(wave.depth, radius),
        rotation="cw",
        title=title,
        ax=ax,
    )
    scale = (
        auto_exaggeration(float(np.max(np.abs(profile))), radius)
        if exaggeration is None
        else float(exaggeration)
    )
    road_y = -road_distance(ring_xy(profile, radius, scale, -90.0), -90.0)
    draw_travel(ax, radius, road_y)
    lim = ax.get_xlim()[1]
    ax.set_ylim(min(-lim, road_y - 0.5 * radius), lim)
    corner_note(ax, f"load {wave.load:.0f} N\n{1e3 * wave.depth:.0f} mm deep", right=True)
    return fig


def steady_wave_profiles(
    waves: Sequence[SteadyWave],
    *,
    runs: Sequence[Run | None] | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Steady waves unrolled, to scale: displacement [mm] against the angle from the contact centre.

    Negative angles are behind the contact (the load moves toward positive angles). Each wave is a
    line; with ``runs`` (time-stepped :class:`~tyre_ring.MovingLoad` runs at the same speeds, with
    snapshots) their last snapshot in the load frame (:func:`tyre_ring.rolling.load_frame_profile`)
    is drawn as dots over it: the time-stepped ring settles on the frequency-domain wave.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> fig = plot.steady_wave_profiles([tr.steady_wave(tyre, v / 3.6) for v in (150, 230)])
        >>> fig.axes[0].get_xlabel()
        'angle from the contact centre [°] (negative: behind)'
    """
    check_ax(ax)
    ws = [_check_wave(w) for w in waves]
    if not ws:
        raise InvalidParameterError("waves is empty")
    if runs is not None and len(runs) != len(ws):
        raise InvalidParameterError(f"give one run per wave (or None): {len(runs)} runs for {len(ws)} waves")
    ax, fig = axes_of(ax, 7.5, 4.0)
    ax.axhline(0.0, color=COLORS["reference"], linewidth=0.8)
    for i, w in enumerate(ws):
        alpha = np.linspace(-np.pi, np.pi, 721)
        col = sensor_color(i)
        state = f"order {w.dominant_order} stands" if w.standing_wave else "no standing wave"
        ax.plot(
            np.degrees(alpha),
            1e3 * w.evaluate(alpha),
            color=col,
            linewidth=1.3,
            label=f"{w.speed_kmh:.0f} km/h ({state}), frequency domain",
            gid="steady",
        )
        run = None if runs is None else runs[i]
        if run is not None:
            a_run, x_run = load_frame_profile(run)
            ax.plot(
                np.degrees(a_run),
                1e3 * x_run,
                "o",
                color=col,
                markersize=2.6,
                markerfacecolor="white",
                markeredgewidth=0.8,
                label=f"{w.speed_kmh:.0f} km/h, time-stepped, t = {1e3 * float(run.snapshot_t[-1]):.0f} ms",
                gid="run",
            )
    width = patch_width_deg(ws[0].depth, _wave_radius(ws[0]))
    ax.axvspan(-width / 2, width / 2, color=COLORS["mark"], alpha=0.08, linewidth=0)
    ax.text(
        0.0,
        1.0,
        "contact",
        transform=ax.get_xaxis_transform(),
        ha="center",
        va="bottom",
        fontsize=SMALL_FONT_SIZE,
    )
    ax.set_xlim(-180.0, 180.0)
    ax.set_xticks(np.arange(-180, 181, 45))
    ax.set_xlabel("angle from the contact centre [°] (negative: behind)", fontsize=FONT_SIZE)
    ax.set_ylabel("radial displacement x [mm]", fontsize=FONT_SIZE)
    ax.legend(
        fontsize=SMALL_FONT_SIZE - 0.5, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=2, frameon=False
    )
    style_axes(ax)
    return fig


def speed_response(sweep: SpeedSweep, *, tyre: Tyre | None = None, ax: Axes | None = None) -> Figure:
    """The rolling tyre's response against speed: where the standing waves start, and of which order.

    The amplitude of the dominant resolved order (line) and the largest displacement behind the
    contact away from the patch (thin) against the rolling speed; the speeds with a standing wave
    shaded, the onset (the lowest swept speed with one) and the critical speed (the lowest wave
    speed V_n of the resolved orders) marked; each hump is labelled with its dominant order. With
    ``tyre`` the wave speeds V_n of the orders are ticks on the top axis: each order resonates where
    the rolling speed equals its wave speed.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> from tyre_ring import plot
        >>> sweep = tr.speed_sweep(tr.Tyre.preset("pirelli-175-70-r13"), np.arange(100, 301, 5) / 3.6)
        >>> ax = plot.speed_response(sweep).axes[0]
        >>> ax.get_xlabel(), ax.get_ylabel()
        ('rolling speed [km/h]', 'amplitude [mm]')
    """
    if not isinstance(sweep, SpeedSweep):
        raise InvalidParameterError(
            f"sweep must be a SpeedSweep from tr.speed_sweep, got {type(sweep).__name__}"
        )
    check_ax(ax)
    if tyre is not None:
        check_tyre(tyre)
    order = np.argsort(sweep.speeds)
    v = 3.6 * np.asarray(sweep.speeds, dtype=np.float64)[order]
    amp = 1e3 * np.asarray(sweep.amplitude, dtype=np.float64)[order]
    behind = 1e3 * np.asarray(sweep.amplitude_behind, dtype=np.float64)[order]
    standing = np.asarray(sweep.standing_wave, dtype=bool)[order]
    dominant = np.asarray(sweep.dominant_order, dtype=np.int64)[order]
    v_cr = 3.6 * sweep.critical_speed
    ax, fig = axes_of(ax, 7.5, 3.8)
    if standing.any():
        ax.fill_between(
            v,
            0.0,
            1.0,
            where=standing,
            transform=ax.get_xaxis_transform(),
            color=COLORS["mark"],
            alpha=0.07,
            linewidth=0,
            step="mid",
            label="standing wave",
        )
    ax.plot(
        v, amp, color=COLORS["model"], linewidth=1.5, label="amplitude of the dominant order", gid="amplitude"
    )
    ax.plot(
        v,
        behind,
        color=COLORS["model"],
        linewidth=0.8,
        alpha=0.55,
        linestyle="-",
        label="largest |x| behind the contact",
        gid="behind",
    )
    ax.axvline(
        v_cr, color=COLORS["mark"], linestyle="--", linewidth=1.1, label=f"critical speed {v_cr:.0f} km/h"
    )
    if math.isfinite(sweep.onset_speed):
        v_on = 3.6 * sweep.onset_speed
        a_on = float(np.interp(v_on, v, amp))
        ax.plot(
            v_on,
            a_on,
            "o",
            color=COLORS["mark"],
            markersize=6,
            zorder=5,
            gid="onset",
            label=f"onset {v_on:.0f} km/h (first standing wave)",
        )
    top = float(amp.max()) if amp.size else 1.0
    # label each hump of the standing region with its dominant order (not too close together)
    k = 0
    last_label = 3.6 * sweep.onset_speed if math.isfinite(sweep.onset_speed) else -math.inf
    while k < v.size:
        j = k
        while j + 1 < v.size and dominant[j + 1] == dominant[k] and standing[j + 1] == standing[k]:
            j += 1
        peak = k + int(np.argmax(amp[k : j + 1]))
        if standing[k] and v[peak] - last_label >= 0.03 * (v[-1] - v[0]):
            last_label = float(v[peak])
            edge = peak == v.size - 1
            ax.annotate(
                f"n = {dominant[k]}",
                xy=(v[peak], amp[peak]),
                xytext=(-2 if edge else 0, 4),
                textcoords="offset points",
                ha="right" if edge else "center",
                va="bottom",
                fontsize=SMALL_FONT_SIZE,
                color=COLORS["ink"],
                gid="order-label",
            )
        k = j + 1
    if not standing.all() and (~standing).any():
        first = int(np.argmax(~standing))
        ax.text(
            v[first] + 0.02 * (v[-1] - v[0]),
            0.5 * top,
            "no standing wave:\nthe static bowl",
            fontsize=SMALL_FONT_SIZE,
            color="#555555",
            va="center",
        )
    if tyre is not None:
        rows = [
            r
            for r in wave_speed_table(tyre, range(2, resolved_orders(tyre).stop))
            if v[0] <= r.wave_speed_kmh <= v[-1]
        ]
        if rows:
            sec = ax.secondary_xaxis("top")
            sec.set_xticks([r.wave_speed_kmh for r in rows], [f"{r.order}" for r in rows])
            sec.tick_params(labelsize=SMALL_FONT_SIZE - 1, length=3, colors="#555555")
            sec.set_xlabel("wave speed V_n of order n", fontsize=SMALL_FONT_SIZE, color="#555555")
    ax.set_xlim(float(v[0]), float(v[-1]))
    ax.set_ylim(0.0, 1.15 * top)
    ax.set_xlabel("rolling speed [km/h]", fontsize=FONT_SIZE)
    ax.set_ylabel("amplitude [mm]", fontsize=FONT_SIZE)
    depth = sweep.waves[0].depth if sweep.waves else float("nan")
    ax.set_title(
        f"Response to a rolling load ({1e3 * depth:.0f} mm deep) against speed",
        fontsize=FONT_SIZE,
        loc="left",
    )
    ax.legend(fontsize=SMALL_FONT_SIZE - 0.5, loc="upper left", framealpha=0.9)
    style_axes(ax)
    return fig


def critical_speed_vs_pressure(
    table: PressureTable,
    *,
    paper: bool = True,
    fig: Figure | None = None,
) -> Figure:
    """How the critical speed and the hammer delay move with the inflation pressure.

    Left: the critical speed (:func:`tyre_ring.critical_speed`) and the paper's wave speed from the
    hammer delay, πD/(2T), against pressure [MPa]. Right: the simulated half delay T [ms] (hit point
    to the opposite point). The numbers are those of ``table``
    (:func:`tyre_ring.pressure.pressure_table`). With ``paper``, the paper's measurement at 0.2 MPa
    (14–17 ms, about 200 km/h) is marked.

    Raises:
        InvalidParameterError: ``table`` is not a PressureTable (e.g. the tyre and pressures this
            function took before the table moved out of the plots).

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> from tyre_ring.pressure import pressure_table
        >>> table = pressure_table(tr.Tyre.preset("pirelli-175-70-r13"), [1.5e5, 2e5, 2.5e5])
        >>> [ax.get_ylabel() for ax in plot.critical_speed_vs_pressure(table).axes]
        ['speed [km/h]', 'hammer half delay T [ms]']
    """
    if not isinstance(table, PressureTable):
        raise InvalidParameterError(
            "critical_speed_vs_pressure takes the table of tyre_ring.pressure.pressure_table(tyre, "
            f"pressures_pa), got {type(table).__name__}"
        )
    rows = table.by_pressure()
    p = np.array([1e-6 * r.pressure for r in rows])
    v_cr = np.array([3.6 * r.critical_speed for r in rows])
    t_ms = np.array([1e3 * r.half_delay for r in rows])
    v_t = np.array([3.6 * r.half_delay_speed for r in rows])
    fig = new_figure(fig, 8.5, 3.6)
    ax_v, ax_t = fig.subplots(1, 2)
    model = {"color": COLORS["model"], "linewidth": 1.5, "markersize": 5}
    ax_v.plot(p, v_cr, "o-", **model, label="critical speed (model)", gid="critical")
    ax_v.plot(
        p,
        v_t,
        "s--",
        color=COLORS["model"],
        linewidth=1.0,
        markersize=4,
        markerfacecolor="white",
        label="πD/(2T) from the simulated hammer delay",
        gid="delay-speed",
    )
    ax_t.plot(p, t_ms, "o-", **model, label="simulated (model)", gid="half-delay")
    # each model value beside its point: the speeds below, the delays above
    for ax, y, fmt, dy, va in ((ax_v, v_cr, "{:.0f}", -4, "top"), (ax_t, t_ms, "{:.1f}", 2, "bottom")):
        label_points(ax, p, y, [fmt.format(q) for q in y], offset_pt=(8, dy), ha="left", va=va)
    if paper:
        band = {
            "color": COLORS["paper"],
            "linewidth": 7,
            "alpha": 0.3,
            "solid_capstyle": "butt",
            "gid": "paper",
        }
        p_mpa = 1e-6 * MEASURED_PRESSURE_PA
        t_lo, t_hi = (1e3 * t for t in MEASURED_HALF_DELAY_RANGE_S)
        ax_t.plot(
            [p_mpa, p_mpa],
            [t_lo, t_hi],
            label=f"paper, measured at {p_mpa:g} MPa: {t_lo:.0f}–{t_hi:.0f} ms",
            **band,
        )
        v_fast, v_slow = (3.6 * delay_wave_speed(table.diameter, t) for t in MEASURED_HALF_DELAY_RANGE_S)
        ax_v.plot(
            [p_mpa, p_mpa],
            [v_slow, v_fast],
            label=f"paper: πD/(2T) over {t_lo:.0f}–{t_hi:.0f} ms = {v_slow:.0f}–{v_fast:.0f} km/h",
            **band,
        )
        ax_v.plot(
            [p_mpa],
            [DELAY_WAVE_SPEED_KMH],
            "D",
            color=COLORS["paper"],
            markersize=5,
            label=f"paper: “about {DELAY_WAVE_SPEED_KMH:.0f} km/h”",
        )
    span = float(p.max() - p.min()) or 0.05
    for ax in (ax_v, ax_t):
        ax.set_xlabel("inflation pressure [MPa]", fontsize=FONT_SIZE)
        ax.set_xlim(float(p.min()) - 0.15 * span, float(p.max()) + 0.15 * span)
        ax.legend(
            fontsize=SMALL_FONT_SIZE - 0.5, loc="upper left" if ax is ax_v else "upper right", framealpha=0.9
        )
        style_axes(ax)
    lo, hi = ax_v.get_ylim()
    ax_v.set_ylim(lo - 0.06 * (hi - lo), hi + 0.5 * (hi - lo))
    lo, hi = ax_t.get_ylim()
    ax_t.set_ylim(lo, hi + 0.3 * (hi - lo))
    ax_v.set_ylabel("speed [km/h]", fontsize=FONT_SIZE)
    ax_t.set_ylabel("hammer half delay T [ms]", fontsize=FONT_SIZE)
    ax_v.set_title("The dangerous speed falls with the pressure", fontsize=FONT_SIZE)
    ax_t.set_title("The hammer delay grows as the pressure falls", fontsize=FONT_SIZE)
    return fig
