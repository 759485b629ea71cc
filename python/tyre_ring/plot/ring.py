"""Ring pictures: any displacement drawn on the ring, the paper's Fig. 1 (the model), mode shapes,
and the drawing helpers (road, rotation, hammer, travel) that :mod:`tyre_ring.animate` shares."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Literal, TypeAlias

import numpy as np
import numpy.typing as npt
from matplotlib import patches
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .._typing import FloatArray
from ..errors import InvalidParameterError
from ..modal import modes
from ..model import Tyre
from .style import (
    COLORS,
    EXCURSION,
    FONT_SIZE,
    RIM_FRACTION,
    SMALL_FONT_SIZE,
    auto_exaggeration,
    axes_of,
    check_ax,
    check_tyre,
    corner_note,
    new_figure,
)

__all__ = [
    "Rotation",
    "circle_xy",
    "draw_contact",
    "draw_hammer",
    "draw_rotation",
    "draw_travel",
    "fig1_model",
    "mode_shapes",
    "page_angles",
    "patch_width_deg",
    "ring_axes",
    "ring_shape",
    "ring_xy",
    "road_distance",
]

Rotation: TypeAlias = Literal["ccw", "cw"] | None


# --------------------------------------------------------------------------------------------------
# ring geometry (shared with tyre_ring.animate)
# --------------------------------------------------------------------------------------------------
def page_angles(n: int, zero_angle_deg: float) -> FloatArray:
    """Page angle [rad] of each element: element 0 at ``zero_angle_deg``, counter-clockwise.

    Example:
        >>> np.degrees(page_angles(4, 90.0)).tolist()   # element 0 at the top
        [90.0, 180.0, 270.0, 360.0]
    """
    return np.asarray(math.radians(zero_angle_deg) + 2.0 * np.pi * np.arange(n) / n, dtype=np.float64)


def ring_xy(profile: FloatArray, radius: float, scale: float, zero_angle_deg: float) -> FloatArray:
    """Closed polyline (N+1, 2) of the deformed ring: radius + scale·x_i at each element's angle.

    Example:
        >>> xy = ring_xy(np.array([1e-3, 0.0, 0.0, 0.0]), 0.3, 10.0, 90.0)   # 1 mm out, drawn ×10
        >>> xy.shape, (xy[0] + 0.0).round(6).tolist(), bool((xy[-1] == xy[0]).all())
        ((5, 2), [0.0, 0.31], True)
    """
    phi = page_angles(profile.size, zero_angle_deg)
    r = radius + scale * profile
    xy = np.column_stack([r * np.cos(phi), r * np.sin(phi)])
    return np.vstack([xy, xy[:1]])


def circle_xy(radius: float, n: int = 361) -> FloatArray:
    """(n, 2) points of a closed circle of ``radius`` round the origin (the undeformed ring).

    Example:
        >>> (circle_xy(0.3, 5) + 0.0).round(6).tolist()
        [[0.3, 0.0], [0.0, 0.3], [-0.3, 0.0], [-0.0, -0.3], [0.3, -0.0]]
    """
    a = np.linspace(0.0, 2.0 * np.pi, n)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a)])


def road_distance(xy: FloatArray, page_angle_deg: float, reach_deg: float = 60.0) -> float:
    """Distance from the centre of a road tangent to the drawn ring near ``page_angle_deg``: the
    ring's farthest point toward the road within ±``reach_deg``, so the drawn ring sits on the road
    and never crosses it (an exaggerated indentation shows as a dimple above it).

    Example:
        >>> x = np.zeros(72)
        >>> x[36] = -5e-3   # the bottom element pushed in by 5 mm
        >>> round(road_distance(ring_xy(x, 0.3, 1.0, 90.0), -90.0), 4)   # the road touches its neighbours
        0.2989
    """
    a = math.radians(page_angle_deg)
    normal = np.array([math.cos(a), math.sin(a)])
    pts = xy[:-1]
    proj = pts @ normal
    near = proj >= np.hypot(pts[:, 0], pts[:, 1]) * math.cos(math.radians(reach_deg))
    return float(proj[near].max()) if np.any(near) else float(np.hypot(*pts.T).mean())


def draw_contact(ax: Axes, radius: float, page_angle_deg: float, width_deg: float | None) -> None:
    """A road line tangent to the ring at ``page_angle_deg`` (hatched on the road side).

    Example:
        >>> ax = Figure().add_subplot()
        >>> draw_contact(ax, 0.3, -90.0, patch_width_deg(0.005, 0.3))   # at the bottom, 21° wide
        >>> [t.get_text() for t in ax.texts]
        ['contact']
    """
    a = math.radians(page_angle_deg)
    normal = np.array([math.cos(a), math.sin(a)])
    tangent = np.array([-normal[1], normal[0]])
    half = radius * (math.radians(width_deg) / 2.0 if width_deg else 0.35)
    half = max(half, 0.25 * radius)
    centre = normal * radius
    ends = np.array([centre - tangent * half * 1.6, centre + tangent * half * 1.6])
    ax.plot(ends[:, 0], ends[:, 1], color=COLORS["ink"], linewidth=1.6, solid_capstyle="butt")
    for s in np.linspace(-1.5, 1.5, 11):
        p0 = centre + tangent * half * s
        p1 = p0 + normal * 0.06 * radius + tangent * 0.06 * radius
        ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=COLORS["ink"], linewidth=0.7)
    if width_deg:
        for sgn in (-1.0, 1.0):
            b = a + sgn * math.radians(width_deg) / 2.0
            ax.plot(
                [0.92 * radius * math.cos(b), 1.04 * radius * math.cos(b)],
                [0.92 * radius * math.sin(b), 1.04 * radius * math.sin(b)],
                color=COLORS["mark"],
                linewidth=1.0,
            )
    ax.annotate(
        "contact",
        xy=tuple(centre + normal * 0.16 * radius),
        ha="center",
        va="center",
        fontsize=SMALL_FONT_SIZE,
        color=COLORS["ink"],
        rotation=page_angle_deg - 90.0 if -180 < page_angle_deg - 90.0 <= 0 else page_angle_deg + 90.0,
    )


def draw_rotation(ax: Axes, radius: float, direction: Literal["ccw", "cw"], text: str = "rotation") -> None:
    """A curved arrow inside the ring showing the sense of rotation.

    Example:
        >>> ax = Figure().add_subplot()
        >>> draw_rotation(ax, 0.3, "cw")
        >>> len(ax.patches), [t.get_text() for t in ax.texts]
        (1, ['rotation'])
    """
    r = 0.42 * radius
    a0, a1 = (math.radians(200), math.radians(340))
    if direction == "cw":
        a0, a1 = a1, a0
    arrow = patches.FancyArrowPatch(
        (r * math.cos(a0), r * math.sin(a0)),
        (r * math.cos(a1), r * math.sin(a1)),
        connectionstyle=f"arc3,rad={0.45 if direction == 'ccw' else -0.45}",
        arrowstyle="-|>",
        mutation_scale=12,
        color=COLORS["ink"],
        linewidth=1.2,
    )
    ax.add_patch(arrow)
    ax.text(0, -0.12 * radius, text, ha="center", va="center", fontsize=SMALL_FONT_SIZE, color=COLORS["ink"])


def draw_hammer(ax: Axes, radius: float, page_angle_deg: float) -> None:
    """An arrow pointing at the ring from outside at ``page_angle_deg``: the hammer's hit.

    Example:
        >>> ax = Figure().add_subplot()
        >>> draw_hammer(ax, 0.3, 90.0)   # at the top
        >>> [round(float(v), 3) + 0.0 for v in ax.texts[0].xy]   # the tip, just outside the ring
        [0.0, 0.306]
    """
    a = math.radians(page_angle_deg)
    d = np.array([math.cos(a), math.sin(a)])
    ax.annotate(
        "",
        xy=tuple(d * radius * 1.02),
        xytext=tuple(d * radius * 1.3),
        arrowprops={"arrowstyle": "-|>", "color": COLORS["mark"], "linewidth": 1.4},
    )


def ring_axes(ax: Axes, limit: float) -> None:
    """Square, equal-aspect axes of ±``limit`` (m) round the ring's centre, without the frame.

    Example:
        >>> ax = Figure().add_subplot()
        >>> ring_axes(ax, 0.35)
        >>> ax.get_xlim() == ax.get_ylim() == (-0.35, 0.35), ax.axison
        (True, False)
    """
    ax.set_aspect("equal")
    ax.set_xlim(-limit, limit)
    ax.set_ylim(-limit, limit)
    ax.set_axis_off()


def patch_width_deg(depth: float, radius: float) -> float:
    """The angle a flat road's contact patch spans on the ring, degrees: 2·acos((R − δ)/R).

    Example:
        >>> round(patch_width_deg(0.005, 0.3), 1)    # 5 mm on a 0.3 m radius
        21.0
    """
    if not (math.isfinite(depth) and math.isfinite(radius) and 0 < depth < radius):
        raise InvalidParameterError(f"depth = {depth!r} m must lie between 0 and the radius {radius!r} m")
    return 2.0 * math.degrees(math.acos((radius - depth) / radius))


def draw_travel(ax: Axes, radius: float, road_y: float) -> None:
    """Below a road at the bottom (y = ``road_y``): the direction of travel and behind/ahead.

    Example:
        >>> ax = Figure().add_subplot()
        >>> draw_travel(ax, 0.3, -0.3)
        >>> [t.get_text() for t in ax.texts if t.get_text()]
        ['travel', 'behind', 'ahead']
    """
    y = road_y - 0.32 * radius
    ax.annotate(
        "",
        xy=(0.3 * radius, y),
        xytext=(-0.3 * radius, y),
        arrowprops={"arrowstyle": "-|>", "color": COLORS["ink"], "linewidth": 1.3},
    )
    ax.text(
        0.0, y - 0.04 * radius, "travel", ha="center", va="top", fontsize=SMALL_FONT_SIZE, color=COLORS["ink"]
    )
    for sgn, word in ((-1.0, "behind"), (1.0, "ahead")):
        ax.text(
            sgn * 0.58 * radius,
            y,
            word,
            ha="center",
            va="center",
            fontsize=SMALL_FONT_SIZE,
            color="#555555",
            style="italic",
        )


# --------------------------------------------------------------------------------------------------
# ring_shape: any length-N displacement on the ring
# --------------------------------------------------------------------------------------------------
def ring_shape(
    profile: npt.ArrayLike,
    tyre: Tyre | None = None,
    *,
    diameter: float | None = None,
    exaggeration: float | None = None,
    zero_angle_deg: float = 90.0,
    contact_angle_deg: float | None = None,
    contact_width_deg: float | None = None,
    rotation: Rotation = None,
    hit_element: int | None = None,
    title: str | None = None,
    color: str | None = None,
    label: str | None = None,
    markers: bool | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Draw a radial displacement of every element on the ring: a mode, a snapshot, a steady wave.

    Args:
        profile: (N,) radial displacement of each element, m (positive outward).
        tyre: gives the diameter and checks that ``len(profile) == tyre.n_elements``.
        diameter: D in m when no tyre is given (default 0.6 m).
        exaggeration: factor on the displacement (None: the largest |x| is drawn as 15 % of R).
            Written on the panel.
        zero_angle_deg: page angle of element 0 (90: top); indices increase counter-clockwise.
        contact_angle_deg: ring angle θ [deg] of a contact patch (from element 0, in the direction
            of increasing index): a road line is drawn tangent there. For a rolling tyre drawn in
            the load frame, pass the contact's θ and choose ``zero_angle_deg = -90 - θ`` to put the
            road at the bottom.
        contact_width_deg: angular width of the patch [deg], marked on the ring (optional).
        rotation: ``"ccw"`` or ``"cw"`` draws an arrow for the sense of rotation.
        hit_element: draw a hammer arrow at this element.
        title, color, label: the panel title, the line colour, a legend label.
        markers: dots at the elements (None: only when N <= 36).
        ax: draw into this axes (else a new figure).

    Returns:
        The figure (``ax.figure`` when ``ax`` is given). The deformed ring is the first line of the
        axes, whose data is R + exaggeration·x at each element (closed).

    Raises:
        InvalidParameterError: a profile that is not 1-D and finite, or not of length N.

    Example:
        >>> import numpy as np
        >>> from tyre_ring import plot
        >>> x = 1e-3 * np.cos(4 * 2 * np.pi * np.arange(72) / 72)      # the 4th mode, 1 mm
        >>> fig = plot.ring_shape(x, diameter=0.6, contact_angle_deg=180.0, rotation="ccw")
        >>> fig.axes[0].lines[0].get_xydata().shape
        (73, 2)
    """
    check_ax(ax)
    try:
        x = np.array(profile, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"profile must be an array of numbers: {exc}") from exc
    if x.ndim != 1 or x.size < 3:
        raise InvalidParameterError(
            f"profile must be 1-D with one displacement per element (N >= 3), got shape {x.shape}"
        )
    if not np.all(np.isfinite(x)):
        raise InvalidParameterError("profile contains NaN or infinite values")
    if tyre is not None:
        check_tyre(tyre)
        if x.size != tyre.n_elements:
            raise InvalidParameterError(
                f"profile has {x.size} values but the tyre has {tyre.n_elements} elements"
            )
        d = tyre.diameter
    else:
        d = 0.6 if diameter is None else float(diameter)
    if not (math.isfinite(d) and d > 0):
        raise InvalidParameterError(f"diameter = {diameter!r} m must be positive")
    if rotation not in (None, "ccw", "cw"):
        raise InvalidParameterError(f"rotation must be 'ccw', 'cw' or None, got {rotation!r}")
    radius = d / 2.0
    peak = float(np.max(np.abs(x)))
    scale = auto_exaggeration(peak, radius) if exaggeration is None else float(exaggeration)
    if not (math.isfinite(scale) and scale > 0):
        raise InvalidParameterError(f"exaggeration must be positive, got {exaggeration!r}")

    ax, fig_out = axes_of(ax, 3.6, 3.6)
    xy = ring_xy(x, radius, scale, zero_angle_deg)
    line_color = color or COLORS["model"]
    (ring_line,) = ax.plot(
        xy[:, 0], xy[:, 1], color=line_color, linewidth=1.5, label=label, zorder=3, solid_capstyle="round"
    )
    show_markers = x.size <= 36 if markers is None else markers
    if show_markers:
        ax.plot(xy[:-1, 0], xy[:-1, 1], "o", color=line_color, markersize=3, zorder=4)
    ref = circle_xy(radius)
    ax.plot(ref[:, 0], ref[:, 1], color=COLORS["reference"], linewidth=0.8, linestyle="--", zorder=2)
    rim = patches.Circle((0, 0), RIM_FRACTION * radius, facecolor="#eef0f2", edgecolor=COLORS["rim"])
    ax.add_patch(rim)
    page0 = zero_angle_deg
    if contact_angle_deg is not None:
        draw_contact(
            ax, road_distance(xy, page0 + contact_angle_deg), page0 + contact_angle_deg, contact_width_deg
        )
    if rotation is not None:
        draw_rotation(ax, radius, rotation)
    if hit_element is not None:
        draw_hammer(ax, radius + scale * float(x[hit_element % x.size]), page0 + 360.0 * hit_element / x.size)
    corner_note(ax, f"radial ×{scale:.3g}\nmax |x| {1e3 * peak:.2g} mm", gid="scale-note")
    if title:
        ax.set_title(title, fontsize=FONT_SIZE)
    reach = max(radius + scale * float(np.max(x)), radius) * 1.06
    if hit_element is not None:
        reach = max(reach, radius * 1.32)
    if contact_angle_deg is not None:
        reach = max(reach, radius * 1.2)
    ring_axes(ax, max(reach, radius * (1.0 + EXCURSION) * 1.06))
    ring_line.set_gid("ring")
    return fig_out


# --------------------------------------------------------------------------------------------------
# Fig. 1: the model
# --------------------------------------------------------------------------------------------------
def _zigzag(p0: FloatArray, p1: FloatArray, width: float, coils: int = 6) -> FloatArray:
    """A spring from p0 to p1: straight leads, then ``coils`` zigzags of half-width ``width``."""
    d = p1 - p0
    length = float(np.hypot(*d))
    u = d / length
    nrm = np.array([-u[1], u[0]])
    s = np.concatenate([[0.0, 0.2], 0.2 + 0.6 * (np.arange(2 * coils) + 0.5) / (2 * coils), [0.8, 1.0]])
    off = np.concatenate([[0.0, 0.0], width * np.where(np.arange(2 * coils) % 2 == 0, 1.0, -1.0), [0.0, 0.0]])
    return np.asarray(p0 + np.outer(s * length, u) + np.outer(off, nrm), dtype=np.float64)


def _dashpot(p0: FloatArray, p1: FloatArray, width: float) -> list[FloatArray]:
    """A damper from p0 to p1 as polylines: rod, open cylinder, piston plate, rod."""
    d = p1 - p0
    u = d / float(np.hypot(*d))
    nrm = np.array([-u[1], u[0]])

    def at(s: float, o: float = 0.0) -> FloatArray:
        return np.asarray(p0 + s * d + o * width * nrm, dtype=np.float64)

    cylinder = np.array([at(0.72, 1.0), at(0.38, 1.0), at(0.38, -1.0), at(0.72, -1.0)])
    return [
        np.array([at(0.0), at(0.38)]),
        cylinder,
        np.array([at(0.56, 0.75), at(0.56, -0.75)]),
        np.array([at(0.56), at(1.0)]),
    ]


def _parameter_text(tyre: Tyre) -> str:
    def show(name: str, scale: float, unit: str, fmt: str = ".4g") -> str:
        v = np.asarray(getattr(tyre, name), dtype=np.float64) * scale
        if v.ndim == 0 or float(v.min()) == float(v.max()):
            return f"{float(v.max()):{fmt}} {unit}"
        return f"{float(v.min()):{fmt}}…{float(v.max()):{fmt}} {unit}"

    lines = [
        f"N = {tyre.n_elements} elements,  D = {tyre.diameter:.3g} m",
        f"m = {show('mass', 1e3, 'g')}",
        f"S_f = {show('s_f', 1e-3, 'kN/m')},  D_f = {show('d_f', 1.0, 'N·s/m', '.3g')}",
        f"S_n = {show('s_n', 1e-3, 'kN/m')},  D_n = {show('d_n', 1.0, 'N·s/m', '.3g')}",
    ]
    if tyre.s_b:
        lines.append(f"S_b = {tyre.s_b:.4g} N/m")
    return "\n".join(lines)


def fig1_model(tyre: Tyre, *, sector_elements: int = 3, fig: Figure | None = None) -> Figure:
    """The paper's Fig. 1: the ring of N masses, springs and dampers to the rim and between neighbours.

    Left: the whole ring to scale (masses at radius R = D/2, the rim springs as spokes, the belt
    links). Right: a zoomed sector of ``sector_elements`` elements round element 0 with every spring
    and damper drawn (S_f, D_f to the rim; S_n, D_n between neighbours; x_i radial, outward), not to
    scale radially, and the tyre's parameters.

    Args:
        tyre: the ring.
        sector_elements: elements shown in the zoom (odd, 3..9).
        fig: draw into this (empty) figure.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> fig = plot.fig1_model(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> [ax.get_title() for ax in fig.axes]
        ['ring of 72 elements (to scale)', 'the marked sector: 3 elements (schematic)']
    """
    tyre = check_tyre(tyre)
    if not (isinstance(sector_elements, int) and 3 <= sector_elements <= 9 and sector_elements % 2 == 1):
        raise InvalidParameterError(f"sector_elements must be odd, 3..9, got {sector_elements!r}")
    fig = new_figure(fig, 9.0, 4.6)
    ax_ring, ax_zoom = fig.subplots(1, 2, width_ratios=[1.0, 1.15])
    n = tyre.n_elements
    radius = tyre.radius
    rim_r = RIM_FRACTION * radius
    phi = page_angles(n, 90.0)
    ink = COLORS["ink"]

    # the whole ring
    ax_ring.add_patch(
        patches.Circle((0, 0), rim_r, facecolor="#eef0f2", edgecolor=COLORS["rim"], linewidth=2)
    )
    for a in phi:
        ax_ring.plot(
            [rim_r * math.cos(a), radius * math.cos(a)],
            [rim_r * math.sin(a), radius * math.sin(a)],
            color="#7f8c8d",
            linewidth=0.5,
        )
    closed = np.append(phi, phi[0])
    ax_ring.plot(radius * np.cos(closed), radius * np.sin(closed), color=ink, linewidth=0.8)
    ax_ring.plot(radius * np.cos(phi), radius * np.sin(phi), "o", color=COLORS["model"], markersize=3.2)
    half = (sector_elements / 2.0 + 0.6) * 360.0 / n
    ax_ring.add_patch(
        patches.Wedge(
            (0, 0),
            radius * 1.08,
            90 - half,
            90 + half,
            width=radius * (1.08 - RIM_FRACTION * 0.95),
            facecolor="none",
            edgecolor=COLORS["mark"],
            linewidth=1.0,
        )
    )
    ax_ring.annotate(
        f"D = {tyre.diameter:.3g} m",
        xy=(0, -radius * 1.14),
        ha="center",
        va="top",
        fontsize=SMALL_FONT_SIZE,
    )
    ax_ring.annotate("rim", xy=(0, 0), ha="center", va="center", fontsize=SMALL_FONT_SIZE, color="#555555")
    ax_ring.set_title(f"ring of {n} elements (to scale)", fontsize=FONT_SIZE)
    ring_axes(ax_ring, radius * 1.25)

    # the zoom: a schematic of the sector (unrolled, slightly curved), every spring and damper drawn
    k_half = sector_elements // 2
    spacing = 2.0
    mass_r = 0.36
    rim_y = -2.7

    def centre(j: float) -> FloatArray:
        return np.array([spacing * j, -0.04 * (spacing * j) ** 2])

    lw = 0.9
    for j in range(-k_half, k_half + 1):
        c = centre(j)
        base = np.array([c[0], rim_y - 0.04 * c[0] ** 2 * 0.3])
        sp = _zigzag(base + np.array([-0.32, 0.0]), c + np.array([-0.32, -mass_r * 0.93]), 0.14, coils=5)
        ax_zoom.plot(sp[:, 0], sp[:, 1], color=ink, linewidth=lw)
        for seg in _dashpot(base + np.array([0.32, 0.0]), c + np.array([0.32, -mass_r * 0.93]), 0.13):
            ax_zoom.plot(seg[:, 0], seg[:, 1], color=ink, linewidth=lw)
        ax_zoom.add_patch(
            patches.Circle(tuple(c), mass_r, facecolor=COLORS["model"], edgecolor=ink, zorder=4)
        )
        name = "m_i" if j == 0 else (f"m_{{i+{j}}}" if j > 0 else f"m_{{i-{-j}}}")
        ax_zoom.text(
            c[0],
            c[1],
            f"${name}$",
            color="white",
            fontsize=SMALL_FONT_SIZE,
            ha="center",
            va="center",
            zorder=5,
        )
    for j in range(-k_half - 1, k_half + 1):
        a, b = centre(j), centre(j + 1)
        u = (b - a) / np.hypot(*(b - a))
        nrm = np.array([-u[1], u[0]])
        a_pt = a + u * mass_r if j >= -k_half else a + u * (spacing * 0.45)
        b_pt = b - u * mass_r if j + 1 <= k_half else b - u * (spacing * 0.45)
        off = nrm * 0.2
        sp = _zigzag(a_pt + off, b_pt + off, 0.1, coils=4)
        ax_zoom.plot(sp[:, 0], sp[:, 1], color=ink, linewidth=lw)
        for seg in _dashpot(a_pt - off, b_pt - off, 0.09):
            ax_zoom.plot(seg[:, 0], seg[:, 1], color=ink, linewidth=lw)
    xs = np.linspace(-spacing * (k_half + 0.75), spacing * (k_half + 0.75), 50)
    rim_curve = rim_y - 0.012 * xs**2
    ax_zoom.fill_between(
        xs, rim_curve, rim_curve - 0.35, facecolor="#eef0f2", edgecolor=COLORS["rim"], hatch="///"
    )
    ax_zoom.plot(xs, rim_curve, color="#7f8c8d", linewidth=1.6)
    ax_zoom.text(
        0.0, rim_y - 0.5, "rim (fixed)", fontsize=SMALL_FONT_SIZE, ha="center", va="top", color="#555555"
    )
    c0 = centre(0)
    ax_zoom.annotate(
        "",
        xy=(c0[0], c0[1] + 1.25),
        xytext=(c0[0], c0[1] + mass_r + 0.05),
        arrowprops={"arrowstyle": "-|>", "color": COLORS["mark"], "linewidth": 1.3},
    )
    ax_zoom.text(
        c0[0] + 0.12, c0[1] + 1.05, "$x_i$ (radial, outward)", color=COLORS["mark"], fontsize=SMALL_FONT_SIZE
    )
    mid = 0.5 * (centre(0) + centre(1))
    ax_zoom.text(mid[0], mid[1] + 0.36, "$S_n$", fontsize=FONT_SIZE, ha="center", va="bottom")
    ax_zoom.text(mid[0], mid[1] - 0.36, "$D_n$", fontsize=FONT_SIZE, ha="center", va="top")
    ax_zoom.text(c0[0] - 0.55, 0.5 * (c0[1] + rim_y), "$S_f$", fontsize=FONT_SIZE, ha="right", va="center")
    ax_zoom.text(c0[0] + 0.55, 0.5 * (c0[1] + rim_y), "$D_f$", fontsize=FONT_SIZE, ha="left", va="center")
    ax_zoom.text(
        0.5,
        0.0,
        _parameter_text(tyre),
        transform=ax_zoom.transAxes,
        fontsize=SMALL_FONT_SIZE,
        va="bottom",
        ha="center",
        family="monospace",
        multialignment="left",
        bbox={"boxstyle": "round,pad=0.4", "facecolor": "white", "edgecolor": "#cccccc"},
    )
    ax_zoom.set_aspect("equal")
    ax_zoom.set_xlim(-spacing * (k_half + 0.8), spacing * (k_half + 0.8))
    ax_zoom.set_ylim(rim_y - 2.3, 1.6)
    ax_zoom.set_axis_off()
    ax_zoom.set_title(f"the marked sector: {sector_elements} elements (schematic)", fontsize=FONT_SIZE)
    return fig


# --------------------------------------------------------------------------------------------------
# mode shapes
# --------------------------------------------------------------------------------------------------
def mode_shapes(
    tyre: Tyre,
    orders: Iterable[int] = range(0, 6),
    *,
    ncols: int = 3,
    fig: Figure | None = None,
) -> Figure:
    """The first mode shapes on rings: order, eigenfrequency and wave speed on each panel.

    Uses :func:`tyre_ring.modes` (the cosine shape of each order, for a uniform ring), drawn with
    :func:`ring_shape` at one common exaggeration.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import plot
        >>> fig = plot.mode_shapes(tr.Tyre.preset("pirelli-175-70-r13"), [1, 2, 3])
        >>> [ax.get_title() for ax in fig.axes][0]
        'n = 1: 81.9 Hz, 556 km/h'
    """
    tyre = check_tyre(tyre)
    wanted = [int(o) for o in orders]
    if not wanted:
        raise InvalidParameterError("orders is empty")
    m = modes(tyre)
    idx = [m.index_of(o) for o in wanted]
    ncols = max(1, min(int(ncols), len(wanted)))
    nrows = math.ceil(len(wanted) / ncols)
    fig = new_figure(fig, 2.7 * ncols, 2.8 * nrows)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, o, k in zip(axes, wanted, idx, strict=False):
        shape = m.shapes[:, k] * 1e-3  # drawn as 1 mm peak
        speed = m.wave_speed[k]
        label = f"n = {o}: {m.frequency_hz[k]:.1f} Hz"
        label += f", {3.6 * speed:.0f} km/h" if np.isfinite(speed) else " (breathing)"
        ring_shape(shape, tyre, exaggeration=EXCURSION * tyre.radius / 1e-3, title=label, ax=ax)
    for ax in axes[len(wanted) :]:
        ax.set_axis_off()
    fig.suptitle(
        f"Mode shapes of {tyre.name or 'the tyre'} (cosine shape of each order)", fontsize=FONT_SIZE + 1
    )
    return fig
