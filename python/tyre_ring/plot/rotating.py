"""The rotating ring against the paper's stationary ring with a moving load (docs/rotating.md): the
figure of :func:`tyre_ring.rotating.comparison_table`."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from ..model import Tyre
from ..paper import DEFAULT_PRESET
from ..rotating import RotatingTyre, comparison_table

__all__ = ["plot_rotating_comparison"]


def plot_rotating_comparison(
    tyre: Tyre | None = None,
    *,
    speeds_kmh: Sequence[float] | npt.ArrayLike = (0, 50, 100, 150, 200, 250),
    orders: Sequence[int] = range(1, 10),
    shares: Sequence[float] = (0.0, 0.5, 1.0),
    fig: Figure | None = None,
) -> Figure:
    """The rotating ring against the paper's stationary ring with a moving load, as a figure.

    Left: the standing-wave speed of each order: the stationary model (V_n = R ω_n/n), the rotating
    ring radial only and without centrifugal tension (which agrees with it up to the centripetal
    softening μΩ²), and the full rotating ring for several shares α of the centrifugal hoop tension
    the belt carries. Right: ground-frame frequencies of the radial branch (forward and backward)
    against rolling speed; a backward wave reaching 0 Hz is a standing wave. The default tyre is the
    paper's preset. Agg-safe: uses the Figure API only and shows nothing.

    Example:
        >>> from tyre_ring import plot
        >>> fig = plot.plot_rotating_comparison()
        >>> len(fig.axes)
        2
    """
    tyre = Tyre.preset(DEFAULT_PRESET) if tyre is None else tyre
    fig = Figure(figsize=(11, 4.5)) if fig is None else fig
    ax1, ax2 = fig.subplots(1, 2)
    table = comparison_table(tyre, orders, shares)
    ks = np.array(table["orders"])
    ax1.plot(ks, 3.6 * table["stationary"], "ko-", label="stationary ring, moving load (paper)")
    ax1.plot(ks, 3.6 * table["radial_only"], "s--", color="0.5", label="rotating, radial only, α = 0")
    for a, v in table["rotating"].items():
        note = {table["default_share"]: " (default)", table["static_share"]: " (whole mass on the belt)"}
        label = f"rotating ring, α = {a:.3g}" + note.get(a, "")
        finite = np.isfinite(v)
        ax1.plot(ks[finite], 3.6 * v[finite], "^-", label=label)
    ax1.set_xlabel("order n")
    ax1.set_ylabel("standing-wave speed, km/h")
    ax1.set_ylim(0, 3.6 * 2.5 * float(np.nanmax(table["stationary"][ks >= 2])))
    ax1.set_title("critical speed of each order")
    ax1.legend(fontsize=7)
    v = np.asarray(speeds_kmh, dtype=np.float64)
    grid = np.linspace(0.0, max(float(v.max()), 1.0), 60)
    rt = RotatingTyre.from_tyre(tyre)
    show = [n for n in (2, 3, 4, 6) if n <= rt.max_order]
    data = [rt.modes(s / 3.6, orders=show) for s in grid]
    for j, n in enumerate(show):
        line = ax2.plot(grid, [d.ground_forward_hz[j, 0] for d in data], label=f"n = {n} forward")
        ax2.plot(
            grid,
            [d.ground_backward_hz[j, 0] for d in data],
            "--",
            color=line[0].get_color(),
            label="backward",
        )
    ax2.axhline(0.0, color="k", lw=0.8)
    ax2.set_xlabel("rolling speed, km/h")
    ax2.set_ylabel("ground-frame frequency, Hz")
    ax2.set_title(f"rotating ring (α_eff = {rt.centrifugal_share:.3f}), radial branch")
    ax2.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig
