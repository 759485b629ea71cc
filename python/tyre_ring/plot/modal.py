"""Modal figures: the paper's Table 1 (wave speed against order) and the identification fit."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ..dispersion import order_frequency_hz
from ..errors import InvalidParameterError
from ..identify import Identification
from ..modal import critical_speed, resolved_orders, wave_speed_table
from ..model import Tyre
from ..paper import TABLE1 as PAPER_TABLE1
from .style import COLORS, FONT_SIZE, SMALL_FONT_SIZE, check_ax, check_tyre, main_panel, style_axes

__all__ = ["identification_fit", "table1"]


# --------------------------------------------------------------------------------------------------
# Table 1: wave speed against order
# --------------------------------------------------------------------------------------------------
def table1(
    tyre: Tyre,
    *,
    orders: Iterable[int] = range(1, 10),
    paper: bool = True,
    ax: Axes | None = None,
    fig: Figure | None = None,
) -> Figure:
    """The paper's Table 1 as a figure: the wave speed V_n = πD f_n/n of each order, the critical
    speed (the lowest V_n over the orders the lattice resolves, :func:`tyre_ring.critical_speed`),
    and the model's numbers beside the paper's.

    Left: V_n [km/h] against n, model (line) and paper (squares), the critical speed dashed.
    Right: the table, paper against model (frequency, Hz; wave speed, km/h). With ``ax`` only the
    left panel is drawn, into it.

    Args:
        tyre: the model. orders: the orders (default 1..9, the paper's).
        paper: show the paper's values.
        ax: draw the curve into this axes (no table). fig: draw into this (empty) figure.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> fig = plot.table1(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> [round(v) for v in fig.axes[0].lines[0].get_ydata()[:3]]    # km/h, orders 1-3
        [556, 324, 259]
    """
    tyre = check_tyre(tyre)
    check_ax(ax)
    rows = wave_speed_table(tyre, orders)
    if not rows:
        raise InvalidParameterError("orders is empty")
    n = np.array([r.order for r in rows])
    v = np.array([r.wave_speed_kmh for r in rows])
    fhz = np.array([r.frequency_hz for r in rows])
    v_cr = 3.6 * critical_speed(tyre)
    top = resolved_orders(tyre).stop - 1
    fig, ax, ax_tab = main_panel(ax, fig, 9.0, 4.0, 1, 2, width_ratios=[1.2, 1.0])
    ax.plot(n, v, "o-", color=COLORS["model"], linewidth=1.4, markersize=4.5, label="model", zorder=3)
    if paper:
        pn = np.array([r[0] for r in PAPER_TABLE1])
        pv = np.array([r[2] for r in PAPER_TABLE1])
        ax.plot(
            pn,
            pv,
            "s",
            color=COLORS["paper"],
            markerfacecolor="none",
            markersize=7,
            markeredgewidth=1.3,
            label="paper, Table 1",
            zorder=4,
        )
    ax.axhline(
        v_cr,
        color=COLORS["mark"],
        linestyle="--",
        linewidth=1.1,
        label=f"critical speed {v_cr:.0f} km/h (orders 1–{top})",
    )
    ax.set_xlabel("order n (waves round the tyre)", fontsize=FONT_SIZE)
    ax.set_ylabel("wave speed V_n [km/h]", fontsize=FONT_SIZE)
    ax.set_xticks(n)
    ax.set_ylim(0.9 * min(v_cr, float(v.min())), 1.05 * float(max(v.max(), 558.0 if paper else 0.0)))
    ax.legend(fontsize=SMALL_FONT_SIZE, loc="upper right")
    style_axes(ax)
    if ax_tab is not None:
        ax_tab.set_axis_off()
        paper_rows = {r[0]: r for r in PAPER_TABLE1}
        cells = []
        for k, order in enumerate(n):
            pr = paper_rows.get(int(order)) if paper else None
            cells.append(
                [
                    f"{order}",
                    f"{pr[1]:.1f}" if pr else "–",
                    f"{fhz[k]:.1f}",
                    f"{pr[2]:.1f}" if pr else "–",
                    f"{v[k]:.1f}",
                ]
            )
        table = ax_tab.table(
            cellText=cells,
            colLabels=["n", "paper\nf [Hz]", "model\nf [Hz]", "paper\nV [km/h]", "model\nV [km/h]"],
            cellLoc="center",
            bbox=(0.0, 0.02, 1.0, 0.9),  # type: ignore[arg-type]  # documented; the stub has only Bbox
        )
        table.auto_set_font_size(False)
        table.set_fontsize(SMALL_FONT_SIZE)
        for (r, _c), cell in table.get_celld().items():
            cell.set_edgecolor("#cccccc")
            if r == 0:
                cell.set_facecolor("#f2f4f6")
        ax_tab.set_title(f"{tyre.name or 'model'} against the paper's Table 1", fontsize=FONT_SIZE)
    return fig


# --------------------------------------------------------------------------------------------------
# identification
# --------------------------------------------------------------------------------------------------
def identification_fit(
    identification: Identification,
    measured_hz: Sequence[float] | npt.ArrayLike,
    *,
    max_alternatives: int = 4,
    ax: Axes | None = None,
    fig: Figure | None = None,
) -> Figure:
    """Measured peaks against the identified model's frequencies per order, alternatives shown.

    Top: the identified dispersion f_n (line) and the measured peaks at their assigned orders
    (filled); each alternative assignment that fits comparably as a dashed curve with its peaks
    (hollow), labelled with its critical speed, so an ambiguity is visible at a glance. Bottom: the
    residual of each peak (model − measured, Hz). With ``ax`` only the top panel is drawn.

    Args:
        identification: the result of :func:`tyre_ring.identify`.
        measured_hz: the frequencies given to it, Hz (any order).
        max_alternatives: at most this many alternatives drawn.
        ax: draw the top panel into this axes. fig: draw into this (empty) figure.

    Raises:
        InvalidParameterError: the number of frequencies does not match the identification.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> peaks = [82.2, 95.4, 114.6, 135.8, 160.2]
        >>> fit = tr.identify(peaks, diameter=0.6, orders=[1, 2, 3, 4, 5])
        >>> fig = plot.identification_fit(fit, peaks)
        >>> fig.axes[0].get_ylabel(), fig.axes[1].get_ylabel()
        ('frequency [Hz]', 'residual [Hz]')
    """
    if not isinstance(identification, Identification):
        raise InvalidParameterError(
            f"identification must come from tr.identify, got {type(identification).__name__}"
        )
    check_ax(ax)
    try:
        f = np.sort(np.array(measured_hz, dtype=np.float64).ravel())
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"measured_hz must be numbers: {exc}") from exc
    if f.size != len(identification.orders):
        raise InvalidParameterError(
            f"measured_hz has {f.size} frequencies but the identification assigned "
            f"{len(identification.orders)} orders"
        )
    n_el = identification.tyre.n_elements
    orders = np.array(identification.orders, dtype=np.float64)
    alts = identification.alternatives[: max(0, int(max_alternatives))]
    top_order = int(max([orders.max(), *(max(c.orders) for c in alts)])) + 2
    grid = np.linspace(0.0, top_order, 400)
    fig, ax, ax_res = main_panel(ax, fig, 7.0, 5.2, 2, 1, height_ratios=[2.4, 1.0])
    alt_colors = ("#7f8c8d", "#a569bd", "#48c9b0", "#f5b041", "#ec7063")
    for i, c in enumerate(alts):
        col = alt_colors[i % len(alt_colors)]
        ax.plot(
            grid,
            order_frequency_hz(c.s_f_per_mass, c.s_n_per_mass, grid, n_el),
            "--",
            color=col,
            linewidth=1.0,
            label=f"alternative {list(c.orders)}: V_cr {c.critical_speed_kmh:.0f} km/h, "
            f"rms {c.rms_residual_hz:.1f} Hz",
        )
        ax.plot(c.orders, f, "o", markerfacecolor="none", markeredgecolor=col, markersize=6)
    best_curve = order_frequency_hz(identification.s_f_per_mass, identification.s_n_per_mass, grid, n_el)
    rms = float(np.sqrt(np.mean(np.asarray(identification.residual_hz) ** 2)))
    ax.plot(
        grid,
        best_curve,
        color=COLORS["model"],
        linewidth=1.6,
        zorder=3,
        label=f"identified {list(identification.orders)}: V_cr {identification.critical_speed_kmh:.0f} km/h, "
        f"rms {rms:.2f} Hz",
    )
    ax.plot(orders, f, "o", color=COLORS["paper"], markersize=6, zorder=4, label="measured peaks")
    ax.set_xlabel("order n", fontsize=FONT_SIZE)
    ax.set_ylabel("frequency [Hz]", fontsize=FONT_SIZE)
    ax.set_xlim(0, top_order)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.legend(fontsize=SMALL_FONT_SIZE - 0.5, loc="upper left")
    title = "Identification: measured peaks against the model"
    if identification.ambiguous:
        title += " (AMBIGUOUS)"
    ax.set_title(title, fontsize=FONT_SIZE)
    style_axes(ax)
    if ax_res is not None:
        res = np.asarray(identification.residual_hz, dtype=np.float64)
        ax_res.axhline(0.0, color=COLORS["reference"], linewidth=0.8)
        ax_res.bar(orders, res, width=0.5, color=COLORS["model"])
        ax_res.set_xlabel("order n", fontsize=FONT_SIZE)
        ax_res.set_ylabel("residual [Hz]", fontsize=FONT_SIZE)
        ax_res.set_xlim(0, top_order)
        ax_res.xaxis.set_major_locator(MaxNLocator(integer=True))
        lim = max(1.0, 1.3 * float(np.max(np.abs(res))))
        ax_res.set_ylim(-lim, lim)
        style_axes(ax_res)
    return fig
