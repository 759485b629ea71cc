"""The rotating ring against the paper's stationary ring with a moving load (docs/rotating.md): the
figure of :func:`tyre_ring.rotating.comparison_table`, and the ring rolled for real beside the paper's
picture."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from ..errors import InvalidParameterError
from ..modal import critical_speed
from ..model import Tyre
from ..paper import DEFAULT_PRESET
from ..rolling import steady_wave
from ..rotating import RotatingRolling, RotatingTyre, comparison_table

__all__ = ["plot_rotating_comparison", "plot_rotating_rolling"]

#: The critical speeds (km/h, orders 1..9) whose effective shares the rolling figure shows beside the
#: default: standing waves from 250 and from 300 km/h.
ROLLING_CRITICAL_KMH = (250.0, 300.0)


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


def rolling_comparison_rings(ring: RotatingTyre) -> list[RotatingTyre]:
    """The rings :func:`plot_rotating_rolling` compares: ``ring`` at its own share, then at the shares
    whose critical speeds (orders 1..9) are :data:`ROLLING_CRITICAL_KMH`."""
    return [
        ring,
        *(
            ring.replace(centrifugal_tension_share=ring.share_for_critical_speed(v / 3.6))
            for v in ROLLING_CRITICAL_KMH
        ),
    ]


def plot_rotating_rolling(
    tyre: Tyre | None = None,
    *,
    speeds_kmh: Sequence[float] = (250.0, 300.0),
    rolled: Sequence[Sequence[RotatingRolling]] | None = None,
    fig: Figure | None = None,
) -> Figure:
    """The rotating ring rolled for real beside the paper's stationary picture, one panel per speed.

    Each panel, in the ground frame against the angle from the contact centre (negative: behind):
    the paper's stationary ring with the load moving round it (black, :func:`tyre_ring.steady_wave`),
    and the rotating ring (:meth:`RotatingTyre.rolling`, time-stepped, lines; its frequency-domain
    steady wave as dots) at the default centrifugal share and at the shares that put its critical
    speed (orders 1..9) at 250 and 300 km/h. The legend gives each model's critical speed. ``rolled``
    (one sequence per speed, in that order of shares) reuses runs made already.

    Example:
        >>> from tyre_ring import plot
        >>> fig = plot.plot_rotating_rolling(speeds_kmh=[250])   # doctest: +SKIP
        >>> len(fig.axes)                                          # doctest: +SKIP
        1
    """
    tyre = Tyre.preset(DEFAULT_PRESET) if tyre is None else tyre
    if rolled is None:
        rings = rolling_comparison_rings(RotatingTyre.from_tyre(tyre))
        rolled = [[r.rolling(v / 3.6) for r in rings] for v in speeds_kmh]
    if len(rolled) != len(speeds_kmh) or any(len(r) != 1 + len(ROLLING_CRITICAL_KMH) for r in rolled):
        raise InvalidParameterError("rolled needs one run per share (default, 250, 300 km/h) for each speed")
    fig = Figure(figsize=(11, 3.6 * len(speeds_kmh))) if fig is None else fig
    axes = np.atleast_1d(fig.subplots(len(speeds_kmh), 1, squeeze=False)[:, 0])
    still = 3.6 * critical_speed(tyre)
    for ax, v, runs in zip(axes, speeds_kmh, rolled, strict=True):
        paper = steady_wave(tyre, v / 3.6, depth=runs[0].steady.depth)
        deg = np.degrees(runs[0].alpha)
        ax.plot(deg, 1e3 * paper.evaluate(runs[0].alpha), "k-", lw=1.6,
                label=f"stationary ring, moving load (paper): V_cr {still:.0f} km/h")  # fmt: skip
        for j, r in enumerate(runs):
            share = r.tyre.centrifugal_share
            name = "default" if j == 0 else f"critical at {ROLLING_CRITICAL_KMH[j - 1]:.0f}"
            v_all, v_paper = 3.6 * r.tyre.critical_speed(), 3.6 * r.tyre.paper_critical_speed()
            label = (
                f"rotating ring, α = {share:.2f} ({name}): V_cr {v_all:.0f} km/h (orders 1-9: {v_paper:.0f})"
            )
            line = ax.plot(deg, 1e3 * r.radial, lw=1.2, label=label)
            ax.plot(deg[::12], 1e3 * r.steady.radial[::12], "o", ms=2.5, mfc="white",
                    color=line[0].get_color())  # fmt: skip
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlim(-180, 180)
        ax.set_ylabel("radial displacement, mm")
        ax.set_title(
            f"rolling at {v:.0f} km/h, ground frame (lines: time-stepped for {1e3 * runs[0].time:.0f} ms; "
            "dots: steady state)",
            fontsize=9,
        )
        ax.legend(fontsize=7, loc="lower left")
    axes[-1].set_xlabel("angle from the contact centre, ° (negative: behind)")
    fig.tight_layout()
    return fig
