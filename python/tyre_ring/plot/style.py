"""The house style of the figures: palette, font sizes, the figure factory, the argument checks.

Public so that :mod:`tyre_ring.animate` and every figure family share one style.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .._typing import FloatArray
from ..errors import InvalidParameterError
from ..model import Tyre
from ..simulate import Hammer, Run

__all__ = [
    "COLORS",
    "EXCURSION",
    "FONT_SIZE",
    "RIM_FRACTION",
    "SMALL_FONT_SIZE",
    "FloatArray",
    "angle_from",
    "auto_exaggeration",
    "axes_of",
    "check_ax",
    "check_run",
    "check_tyre",
    "corner_note",
    "figure_of",
    "hit_element",
    "label_points",
    "main_panel",
    "new_figure",
    "panel_label",
    "sensor_color",
    "style_axes",
]


#: The house palette: sensors (in order), the model, the paper, marks (critical speed, delays).
COLORS = {
    "sensors": ("#1f4e9c", "#c0392b", "#1e8449", "#8e44ad", "#d68910", "#17a589"),
    "model": "#1f4e9c",
    "paper": "#d35400",
    "mark": "#c0392b",
    "reference": "#9aa0a6",
    "rim": "#bfc5cc",
    "ink": "#222222",
}
FONT_SIZE = 9.0
SMALL_FONT_SIZE = 8.0
#: Default largest radial excursion on ring pictures, as a fraction of the radius.
EXCURSION = 0.15
#: The rim's radius on the model picture, as a fraction of the tyre radius (13" rim of a 0.6 m
#: tyre); illustrative only, the model has no rim size.
RIM_FRACTION = 0.55


def new_figure(fig: Figure | None, width: float, height: float) -> Figure:
    """A new figure of ``width`` × ``height`` inches with the constrained layout, or ``fig`` itself
    (checked) when given: every figure function takes an optional ``fig`` to draw into.

    Example:
        >>> new_figure(None, 4.0, 3.0).get_size_inches().tolist()
        [4.0, 3.0]
        >>> fig = Figure()
        >>> new_figure(fig, 4.0, 3.0) is fig
        True
    """
    if fig is None:
        return Figure(figsize=(width, height), layout="constrained")
    if not isinstance(fig, Figure):
        raise InvalidParameterError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    return fig


def check_ax(ax: Axes | None) -> None:
    """Refuse an ``ax`` that is neither None nor a matplotlib Axes, with a message that says so.

    Example:
        >>> check_ax(None)   # None: the figure function makes its own axes
        >>> check_ax("left")
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: ax must be a matplotlib Axes, got str
    """
    if ax is not None and not isinstance(ax, Axes):
        raise InvalidParameterError(f"ax must be a matplotlib Axes, got {type(ax).__name__}")


def figure_of(ax: Axes) -> Figure:
    """The (root) figure an axes belongs to: what a figure function returns when given ``ax``.

    Example:
        >>> fig = Figure()
        >>> figure_of(fig.add_subplot()) is fig
        True
    """
    fig = ax.get_figure(root=True)
    if not isinstance(fig, Figure):
        raise InvalidParameterError("ax belongs to no figure")
    return fig


def axes_of(ax: Axes | None, width: float, height: float) -> tuple[Axes, Figure]:
    """``ax`` and its figure, or the one axes of a new ``width`` × ``height`` inch figure when ``ax``
    is None: the figures that draw into a given axes.

    Example:
        >>> ax, fig = axes_of(None, 4.0, 3.0)
        >>> fig.axes == [ax], fig.get_size_inches().tolist()
        (True, [4.0, 3.0])
        >>> axes_of(ax, 1.0, 1.0) == (ax, fig)
        True
    """
    if ax is None:
        ax = new_figure(None, width, height).add_subplot()
    return ax, figure_of(ax)


def main_panel(
    ax: Axes | None, fig: Figure | None, width: float, height: float, nrows: int, ncols: int, **grid: Any
) -> tuple[Figure, Axes, Axes | None]:
    """(figure, main axes, second axes) of a two-panel figure: a new (or the given empty) figure of
    ``width`` × ``height`` inches with ``nrows`` × ``ncols`` = 2 panels (``grid``: their ratios); or,
    when ``ax`` is given, only the main panel, drawn into it (no second axes).

    Example:
        >>> fig, main, side = main_panel(None, None, 6.0, 3.0, 1, 2, width_ratios=[2.0, 1.0])
        >>> fig.axes == [main, side]
        True
        >>> main_panel(main, None, 6.0, 3.0, 1, 2) == (fig, main, None)
        True
    """
    if ax is not None:
        return figure_of(ax), ax, None
    fig = new_figure(fig, width, height)
    main, second = fig.subplots(nrows, ncols, **grid)
    return fig, main, second


def panel_label(ax: Axes, text: str, color: str, *, right: bool = False, bold: bool = True) -> None:
    """What a panel shows (a sensor, a channel), in its upper left (or right) corner, in the colour
    of its curve.

    Example:
        >>> ax = Figure().add_subplot()
        >>> panel_label(ax, "sensor 1", sensor_color(0), right=True)
        >>> ax.texts[0].get_text(), ax.texts[0].get_horizontalalignment()
        ('sensor 1', 'right')
    """
    ax.text(
        0.995 if right else 0.005,
        0.95,
        text,
        transform=ax.transAxes,
        fontsize=SMALL_FONT_SIZE,
        va="top",
        ha="right" if right else "left",
        color=color,
        fontweight="bold" if bold else "normal",
    )


def corner_note(ax: Axes, text: str, *, right: bool = False, gid: str | None = None) -> None:
    """A small grey note (a scale, a load) in the lower left (or right) corner of an axes, left out
    of the layout.

    Example:
        >>> ax = Figure().add_subplot()
        >>> corner_note(ax, "radial ×20", gid="scale-note")
        >>> ax.texts[0].get_gid(), ax.texts[0].get_in_layout()
        ('scale-note', False)
    """
    ax.text(
        1.0 if right else 0.0,
        0.0,
        text,
        transform=ax.transAxes,
        fontsize=SMALL_FONT_SIZE - 1.5,
        color="#555555",
        ha="right" if right else "left",
        va="bottom",
        gid=gid,
    ).set_in_layout(False)


def label_points(
    ax: Axes,
    x: npt.ArrayLike,
    y: npt.ArrayLike,
    labels: list[str],
    *,
    offset_pt: tuple[float, float],
    ha: str,
    va: str,
    fontsize: float = SMALL_FONT_SIZE,
    **text: Any,
) -> None:
    """Write ``labels[i]`` beside the point (x[i], y[i]), ``offset_pt`` (right, up) points away
    (``text``: more text properties, e.g. ``color``).

    Example:
        >>> ax = Figure().add_subplot()
        >>> label_points(ax, [1.0, 2.0], [3.0, 4.0], ["a", "b"], offset_pt=(0, 4), ha="center", va="bottom")
        >>> [t.get_text() for t in ax.texts]
        ['a', 'b']
    """
    for xi, yi, label in zip(np.asarray(x), np.asarray(y), labels, strict=True):
        ax.annotate(
            label,
            (xi, yi),
            xytext=offset_pt,
            textcoords="offset points",
            ha=ha,
            va=va,
            fontsize=fontsize,
            **text,
        )


def style_axes(ax: Axes, *, grid: bool = True) -> None:
    """The house style of a data axes: light grid, no top/right spines, small ticks.

    Example:
        >>> ax = Figure().add_subplot()
        >>> style_axes(ax)
        >>> ax.spines["top"].get_visible(), ax.spines["left"].get_visible()
        (False, True)
    """
    ax.tick_params(labelsize=SMALL_FONT_SIZE, length=3)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    if grid:
        ax.grid(True, alpha=0.3, linewidth=0.5)
    ax.set_axisbelow(True)


def sensor_color(k: int) -> str:
    """The colour of the k-th sensor of a figure (the house palette, repeating after six).

    Example:
        >>> sensor_color(0) == COLORS["sensors"][0] == sensor_color(6)
        True
    """
    palette = COLORS["sensors"]
    return palette[k % len(palette)]


def check_tyre(tyre: object) -> Tyre:
    """``tyre`` itself if it is a :class:`~tyre_ring.Tyre`; anything else is refused.

    Example:
        >>> check_tyre(0.6)
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: tyre must be a Tyre, got float
    """
    if not isinstance(tyre, Tyre):
        raise InvalidParameterError(f"tyre must be a Tyre, got {type(tyre).__name__}")
    return tyre


def check_run(run: object, what: str) -> Run:
    """``run`` itself if it is a :class:`~tyre_ring.Run`; anything else is refused in the name of
    the figure ``what``.

    Example:
        >>> check_run([0.0, 1.0], "time_series")
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: time_series takes a Run from tr.simulate, got list
    """
    if not isinstance(run, Run):
        raise InvalidParameterError(f"{what} takes a Run from tr.simulate, got {type(run).__name__}")
    return run


def auto_exaggeration(max_abs_displacement: float, radius: float, fraction: float = EXCURSION) -> float:
    """The factor that draws the largest radial displacement [m] as ``fraction`` of the radius [m].

    Returns 1 for a ring at rest.

    Example:
        >>> auto_exaggeration(1e-3, 0.3)   # 1 mm on a 0.3 m ring drawn as 45 mm
        45.0
    """
    if not (math.isfinite(max_abs_displacement) and max_abs_displacement > 0):
        return 1.0
    return fraction * radius / max_abs_displacement


def hit_element(run: Run) -> int | None:
    """The element a run's hammer hit, or None when the run was not a hammer hit (a moving load,
    a mode shape).

    Example:
        >>> import tyre_ring as tr
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(element=9), duration=1e-3)
        >>> hit_element(run)
        9
    """
    exc = run.excitation
    return int(exc.element) if isinstance(exc, Hammer) else None


def angle_from(element: int | float, origin: int, n: int) -> float:
    """Angle of an element from ``origin`` in degrees, in [-180, 180).

    Example:
        >>> angle_from(18, 0, 72), angle_from(0, 18, 72), angle_from(36, 0, 72)
        (90.0, -90.0, -180.0)
    """
    return float(((element - origin) * 360.0 / n + 180.0) % 360.0 - 180.0)
