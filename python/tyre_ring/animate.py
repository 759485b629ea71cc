"""Ring animations ("moving pictures", as the paper calls them) from snapshots: GIF and MP4.

:func:`ring` draws the deformed ring frame by frame from a run's snapshots (or any array of
snapshots): a hammer hit and its two fronts, an eigenmode vibrating (a :class:`~tyre_ring.ModeShape`
run), and a rolling tyre seen in the load frame (pass ``speed_kmh`` and ``contact_angle_deg``). The
time, and the speed when given, is written on every frame.

One figure is drawn once; each frame restores the static background and redraws only the moving
artists (blitting on the Agg canvas), so memory stays flat: a GIF keeps each frame as 8-bit palette
pixels (about 0.2 MB a frame at the default 480 px), an MP4 streams the frames to ``ffmpeg`` and keeps
none. GIFs are written with Pillow; MP4 needs ``ffmpeg`` on the PATH (else a clear error).

Example:
    >>> import tyre_ring as tr
    >>> from tyre_ring import animate
    >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=0.004,
    ...                   snapshot_every=50)
    >>> import tempfile, pathlib
    >>> out = animate.ring(run, pathlib.Path(tempfile.mkdtemp()) / "hit.gif", size_px=160)
    >>> out.n_frames
    5
"""

from __future__ import annotations

import math
import shutil
import subprocess
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._checks import integer
from ._extras import needs
from ._typing import FloatArray
from .errors import InvalidParameterError
from .model import Tyre
from .simulate import MovingLoad, Run

with needs("plot", "tyre_ring.animate (animations, --animate)"):
    from matplotlib import patches
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    from .plot import (
        COLORS,
        EXCURSION,
        FONT_SIZE,
        RIM_FRACTION,
        SMALL_FONT_SIZE,
        auto_exaggeration,
        circle_xy,
        draw_contact,
        draw_hammer,
        draw_rotation,
        draw_travel,
        patch_width_deg,
        ring_axes,
        ring_xy,
        road_distance,
    )
    from .plot.style import check_tyre, hit_element

__all__ = ["FORMATS", "AnimationFile", "frame_plan", "ring"]


#: File suffixes :func:`ring` writes.
FORMATS = (".gif", ".mp4")


@dataclass(frozen=True)
class AnimationFile:
    """What :func:`ring` wrote.

    Attributes:
        path: the file. n_frames: frames written. fps: frames per second.
        width_px, height_px: frame size in pixels. duration_s: playing time, s.

    Example:
        >>> from pathlib import Path
        >>> out = AnimationFile(Path("hit.gif"), n_frames=50, fps=25.0, width_px=480, height_px=480)
        >>> out.duration_s   # 50 frames at 25 frames a second
        2.0
    """

    path: Path
    n_frames: int
    fps: float
    width_px: int
    height_px: int

    @property
    def duration_s(self) -> float:
        return self.n_frames / self.fps


def frame_plan(
    snapshot_t: npt.ArrayLike,
    *,
    fps: float = 25.0,
    duration_s: float | None = None,
    every: int = 1,
) -> tuple[FloatArray, npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray]:
    """Which instants the frames show: (frame times [s], the snapshots before and after each,
    the interpolation weight of the one after).

    With ``duration_s=None`` every ``every``-th snapshot is one frame (weight 0: exact snapshots).
    With ``duration_s`` there are ``round(duration_s * fps)`` frames at evenly spaced instants over
    the (thinned) snapshots' span, linearly interpolated between the two snapshots around each.

    Example:
        >>> t, lo, hi, w = frame_plan([0.0, 1.0, 2.0, 3.0, 4.0], fps=2.0, duration_s=2.5, every=2)
        >>> t.tolist(), lo.tolist(), hi.tolist(), w.tolist()
        ([0.0, 1.0, 2.0, 3.0, 4.0], [0, 0, 2, 2, 4], [2, 2, 4, 4, 4], [0.0, 0.5, 0.0, 0.5, 0.0])
    """
    st = np.asarray(snapshot_t, dtype=np.float64)
    if st.ndim != 1 or st.size < 1:
        raise InvalidParameterError("snapshot_t must be a 1-D array of at least one time")
    if st.size > 1 and not np.all(np.diff(st) > 0):
        raise InvalidParameterError("snapshot_t must increase strictly")
    every = integer(every, "every", minimum=1)
    if not (isinstance(fps, int | float) and math.isfinite(fps) and fps > 0):
        raise InvalidParameterError(f"fps must be a positive number, got {fps!r}")
    index = np.arange(0, st.size, every, dtype=np.int64)
    if duration_s is None:
        return st[index], index, index.copy(), np.zeros(index.size)
    if not (isinstance(duration_s, int | float) and math.isfinite(duration_s) and duration_s > 0):
        raise InvalidParameterError(f"duration_s must be a positive number of seconds, got {duration_s!r}")
    n = round(duration_s * fps)
    if n < 1:
        raise InvalidParameterError(f"duration_s = {duration_s} s at {fps} fps gives no frame")
    ts = st[index]
    times = np.linspace(ts[0], ts[-1], n) if n > 1 else ts[:1].copy()
    pos = np.interp(times, ts, np.arange(ts.size, dtype=np.float64))
    lower = np.minimum(np.floor(pos).astype(np.int64), ts.size - 1)
    weight = pos - lower
    upper = np.minimum(lower + 1, ts.size - 1)
    weight[upper == lower] = 0.0
    return times, index[lower], index[upper], weight


def _source(
    source: object, tyre: Tyre | None, snapshot_t: npt.ArrayLike | None
) -> tuple[FloatArray, FloatArray, float, int | None]:
    """(snapshots (n, N), times (n,), diameter, hit element or None)."""
    if isinstance(source, Run):
        snaps = np.asarray(source.snapshots, dtype=np.float64)
        if snaps.ndim != 2 or snaps.shape[0] < 1:
            raise InvalidParameterError(
                "the run has no snapshots to animate: simulate(..., snapshot_every=k)"
            )
        times = np.asarray(source.snapshot_t, dtype=np.float64)
        return snaps, times, source.tyre.diameter, hit_element(source)
    try:
        snaps = np.array(source, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(
            f"animate.ring takes a Run or an array of snapshots (n_frames, N), got {type(source).__name__}"
        ) from exc
    if snaps.ndim != 2 or snaps.shape[0] < 1 or snaps.shape[1] < 3:
        raise InvalidParameterError(f"snapshots must have shape (n_frames, N >= 3), got {snaps.shape}")
    if not np.all(np.isfinite(snaps)):
        raise InvalidParameterError("snapshots contain NaN or infinite values")
    if snapshot_t is None:
        raise InvalidParameterError("an array of snapshots needs snapshot_t (the time of each, s)")
    st = np.asarray(snapshot_t, dtype=np.float64)
    if st.shape != (snaps.shape[0],):
        raise InvalidParameterError(f"snapshot_t has shape {st.shape}, expected ({snaps.shape[0]},)")
    if tyre is not None:
        check_tyre(tyre)
        if tyre.n_elements != snaps.shape[1]:
            raise InvalidParameterError(
                f"snapshots have {snaps.shape[1]} elements but the tyre has {tyre.n_elements}"
            )
    diameter = tyre.diameter if tyre is not None else 0.6
    return snaps, st, diameter, None


def _time_format(times: FloatArray) -> str:
    """Enough decimals (in ms) that consecutive frames never show the same time."""
    if times.size < 2:
        return "{:.1f}"
    step_ms = 1e3 * float(np.min(np.diff(times)))
    decimals = min(6, max(1, math.ceil(-math.log10(step_ms)) if step_ms > 0 else 6))
    return "{:." + str(decimals) + "f}"


class _Writer:
    """GIF (Pillow, palette frames in memory) or MP4 (streamed to ffmpeg)."""

    def __init__(self, path: Path, fps: float, width: int, height: int) -> None:
        self.path = path
        self.fps = fps
        self.frames: list[Image.Image] = []
        self.palette: Image.Image | None = None
        self.proc: subprocess.Popen[bytes] | None = None
        if path.suffix.lower() == ".mp4":
            ffmpeg = shutil.which("ffmpeg")
            if ffmpeg is None:
                raise InvalidParameterError(
                    f"cannot write {path.name}: MP4 needs ffmpeg on the PATH and there is none "
                    "(install ffmpeg, or write a .gif instead)"
                )
            cmd = [
                ffmpeg, "-y", "-loglevel", "error",
                "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{width}x{height}", "-r", f"{fps:g}",
                "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                str(path),
            ]  # fmt: skip
            self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def add(self, rgba: npt.NDArray[np.uint8]) -> None:
        if self.proc is not None:
            assert self.proc.stdin is not None
            try:
                self.proc.stdin.write(rgba.tobytes())
            except BrokenPipeError:
                self._fail()
            return
        image = Image.fromarray(rgba[:, :, :3].copy(), mode="RGB")
        if self.palette is None:
            self.palette = image.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
        self.frames.append(image.quantize(palette=self.palette, dither=Image.Dither.NONE))

    def _fail(self) -> None:
        assert self.proc is not None
        err = self.proc.stderr.read().decode(errors="replace").strip() if self.proc.stderr else ""
        self.proc.wait()
        self._close_pipes()
        raise InvalidParameterError(f"ffmpeg could not write {self.path}: {err or 'unknown error'}")

    def _close_pipes(self) -> None:
        assert self.proc is not None
        for pipe in (self.proc.stdin, self.proc.stderr):
            if pipe is not None and not pipe.closed:
                try:
                    pipe.close()
                except BrokenPipeError:
                    pass

    def finish(self) -> None:
        if self.proc is not None:
            assert self.proc.stdin is not None
            try:
                self.proc.stdin.close()
            except BrokenPipeError:
                pass
            if self.proc.wait() != 0:
                self._fail()
            self._close_pipes()
            return
        first, rest = self.frames[0], self.frames[1:]
        first.save(
            self.path,
            save_all=True,
            append_images=rest,
            duration=1000.0 / self.fps,
            loop=0,
            optimize=False,
            disposal=1,
        )

    def abort(self) -> None:
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
            self._close_pipes()


def _frames(
    snaps: FloatArray, lower: npt.NDArray[np.int64], upper: npt.NDArray[np.int64], weight: FloatArray
) -> Iterator[FloatArray]:
    for k, k2, w in zip(lower, upper, weight, strict=True):
        yield snaps[k] if w == 0.0 else (1.0 - w) * snaps[k] + w * snaps[k2]


def ring(
    source: Run | npt.ArrayLike,
    path: str | Path,
    *,
    fps: float = 25.0,
    duration_s: float | None = None,
    exaggeration: float | None = None,
    title: str | None = None,
    speed_kmh: float | None = None,
    every: int = 1,
    tyre: Tyre | None = None,
    snapshot_t: npt.ArrayLike | None = None,
    contact_angle_deg: float | None = None,
    contact_width_deg: float | None = None,
    rotation: str | None = None,
    zero_angle_deg: float | None = None,
    size_px: int = 480,
    view: str | None = None,
    steady_profile: npt.ArrayLike | None = None,
) -> AnimationFile:
    """Animate the ring from snapshots into a GIF or MP4 (chosen by the suffix of ``path``).

    Args:
        source: a Run with snapshots (``simulate(..., snapshot_every=k)``), or an array
            (n_snapshots, N) of radial displacements, m (then give ``snapshot_t`` and, for the
            diameter and a length check, ``tyre``).
        path: ``*.gif`` (Pillow) or ``*.mp4`` (ffmpeg on the PATH).
        fps: frames per second of the file.
        duration_s: playing time, s: ``round(duration_s * fps)`` frames evenly spread over the
            snapshots (interpolated). None: one frame per ``every``-th snapshot.
        exaggeration: factor on the displacement (None: the largest |x| over all frames is drawn
            as 15 % of the radius). Written on the frame.
        title: a title on every frame (default: what the run is).
        speed_kmh: a rolling speed, km/h, written on every frame (for rolling in the load frame).
        every: take every ``every``-th snapshot.
        tyre: for an array source: diameter and element count.
        snapshot_t: for an array source: the time of each snapshot, s (increasing).
        contact_angle_deg, contact_width_deg, rotation, zero_angle_deg: as in
            :func:`tyre_ring.plot.ring_shape` (a road line at the contact, a rotation arrow, where
            element 0 sits on the page; None: 90, the top, and -90 for a rolling run's ground view).
        size_px: width and height of the frames, pixels (even, 64..2000).
        view: for a :class:`~tyre_ring.MovingLoad` run: ``"load"`` (default; the road fixed at the
            bottom, the tyre turning clockwise through it and travelling to the right: a standing
            wave stands still behind the contact) or ``"ground"`` (the paper's view: the ring still,
            the contact running round it counter-clockwise). Four material points of the ring are
            dots, so the turning shows; the current speed (the load ramps up) is on every frame.
            A rolling run is best shown one frame per snapshot (``duration_s=None``): interpolating
            between snapshots blurs a wave that moves with the load.
        steady_profile: load view only: a steady profile (N,) in the load frame (contact centre at
            element 0, e.g. ``tr.steady_wave(tyre, v).profile``) drawn dashed, for comparison.

    Returns:
        :class:`AnimationFile` (path, n_frames, fps, size).

    Raises:
        InvalidParameterError: no snapshots, bad arguments, an unknown suffix, or MP4 without
            ffmpeg (the message says so).

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import animate
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> run = tr.simulate(tyre, tr.ModeShape(order=4), duration=0.0074, snapshot_every=37)
        >>> import tempfile, pathlib
        >>> out = animate.ring(run, pathlib.Path(tempfile.mkdtemp()) / "mode4.gif", fps=10,
        ...                    duration_s=0.8, size_px=160)
        >>> out.n_frames
        8
    """
    target = Path(path)
    if target.suffix.lower() not in FORMATS:
        raise InvalidParameterError(
            f"cannot tell the format of {target.name!r}: use a name ending in {' or '.join(FORMATS)}"
        )
    size_px = integer(size_px, "size_px", minimum=64, maximum=2000)
    size_px += size_px % 2  # even, for yuv420p video
    if rotation not in (None, "ccw", "cw"):
        raise InvalidParameterError(f"rotation must be 'ccw', 'cw' or None, got {rotation!r}")
    if speed_kmh is not None and not (isinstance(speed_kmh, int | float) and math.isfinite(speed_kmh)):
        raise InvalidParameterError(f"speed_kmh must be a number, got {speed_kmh!r}")
    snaps, st, diameter, hit = _source(source, tyre, snapshot_t)
    load = (
        source.excitation if isinstance(source, Run) and isinstance(source.excitation, MovingLoad) else None
    )
    if view is not None and view not in ("load", "ground"):
        raise InvalidParameterError(f"view must be 'load' or 'ground', got {view!r}")
    if view is not None and load is None:
        raise InvalidParameterError("view applies to a rolling run (a Run of tr.MovingLoad) only")
    if load is not None and view is None:
        view = "load"
    times, lower, upper, weight = frame_plan(st, fps=fps, duration_s=duration_s, every=every)
    radius = diameter / 2.0
    used = np.unique(np.concatenate([lower, upper]))
    peak = float(np.max(np.abs(snaps[used])))
    scale = auto_exaggeration(peak, radius) if exaggeration is None else float(exaggeration)
    if not (math.isfinite(scale) and scale > 0):
        raise InvalidParameterError(f"exaggeration must be positive, got {exaggeration!r}")
    if zero_angle_deg is None:
        zero_angle_deg = -90.0 if view == "ground" else 90.0
    steady: FloatArray | None = None
    if steady_profile is not None:
        if view != "load":
            raise InvalidParameterError("steady_profile is drawn in the load view of a rolling run only")
        steady = np.asarray(steady_profile, dtype=np.float64)
        if steady.shape != (snaps.shape[1],) or not np.all(np.isfinite(steady)):
            raise InvalidParameterError(
                f"steady_profile must be {snaps.shape[1]} finite displacements, got shape {steady.shape}"
            )
    # a rolling run: the contact's angle and the speed at each frame
    contact_deg = np.zeros(times.size)
    speed_now = np.zeros(times.size)
    if load is not None:
        assert isinstance(source, Run)
        phi = np.asarray(source.snapshot_load_angle, dtype=np.float64)
        rate = np.gradient(phi, st) if st.size > 1 else np.full(st.size, load.speed / radius)
        contact_deg = np.degrees((1.0 - weight) * phi[lower] + weight * phi[upper])
        speed_now = 3.6 * radius * ((1.0 - weight) * rate[lower] + weight * rate[upper])
    if title is None and isinstance(source, Run):
        exc = source.excitation
        if load is not None:
            title = (
                f"rolling at {3.6 * load.speed:.0f} km/h: road fixed, tyre turning"
                if view == "load"
                else f"rolling at {3.6 * load.speed:.0f} km/h: ring still, contact moving"
            )
        else:
            title = {
                "Hammer": f"hammer hit on element {hit}",
                "ModeShape": f"mode of order {getattr(exc, 'order', '?')}",
            }.get(type(exc).__name__, "ring")

    dpi = 100
    fig = Figure(figsize=(size_px / dpi, size_px / dpi), dpi=dpi)
    canvas: Any = FigureCanvasAgg(fig)  # its blitting methods are untyped
    ax = fig.add_axes((0.0, 0.0, 1.0, 0.9 if title else 1.0))
    if title:
        fig.text(0.5, 0.95, title, ha="center", va="center", fontsize=FONT_SIZE + 1)
    ref = circle_xy(radius)
    ax.plot(ref[:, 0], ref[:, 1], color=COLORS["reference"], linewidth=0.8, linestyle="--")
    ax.add_patch(patches.Circle((0, 0), RIM_FRACTION * radius, facecolor="#eef0f2", edgecolor=COLORS["rim"]))
    road_line = None
    if load is not None:
        width = patch_width_deg(load.depth_for(radius), radius)
        if view == "load":
            # the road tangent to the drawn ring at its farthest reach toward the road over all frames
            road = max(
                road_distance(ring_xy(prof, radius, scale, -90.0 - contact_deg[k]), -90.0)
                for k, prof in enumerate(_frames(snaps, lower, upper, weight))
            )
            draw_contact(ax, road, -90.0, width)
            draw_rotation(ax, radius, "cw")
            draw_travel(ax, radius, -road)
            if steady is not None:
                sxy = ring_xy(steady, radius, scale, -90.0)
                ax.plot(sxy[:, 0], sxy[:, 1], color=COLORS["paper"], linewidth=1.0, linestyle="--")
                ax.text(
                    0.98,
                    0.91,
                    "dashed: steady state",
                    transform=ax.transAxes,
                    fontsize=SMALL_FONT_SIZE - 1,
                    ha="right",
                    va="top",
                    color=COLORS["paper"],
                )
        else:
            draw_rotation(ax, radius, "ccw", text="contact moves")
            (road_line,) = ax.plot([], [], color=COLORS["ink"], linewidth=2.2, solid_capstyle="butt",
                                   animated=True)  # fmt: skip
    elif contact_angle_deg is not None:
        draw_contact(ax, radius, zero_angle_deg + contact_angle_deg, contact_width_deg)
    if rotation is not None:
        draw_rotation(ax, radius, "ccw" if rotation == "ccw" else "cw")
    if hit is not None:
        draw_hammer(ax, radius * (1.0 + EXCURSION), zero_angle_deg + 360.0 * hit / snaps.shape[1])
    ax.text(0.02, 0.91 if view == "load" else 0.02, f"radial ×{scale:.3g}", transform=ax.transAxes,
            fontsize=SMALL_FONT_SIZE, color="#555555",
            va="top" if view == "load" else "baseline")  # fmt: skip
    ring_axes(ax, radius * (1.0 + EXCURSION) * (1.36 if view == "load" else 1.25))
    (line,) = ax.plot([], [], color=COLORS["model"], linewidth=2.0, solid_capstyle="round", animated=True)
    n_el = snaps.shape[1]
    marked = np.arange(4) * n_el // 4
    dots = touch = None
    if view == "load":  # four material points: the tyre turns through the standing wave
        (dots,) = ax.plot([], [], "o", color=COLORS["ink"], markersize=4.5, animated=True)
    elif view == "ground":  # the contact point
        (touch,) = ax.plot([], [], "o", color=COLORS["mark"], markersize=5, animated=True)
    clock = ax.text(0.02, 0.98, "", transform=ax.transAxes, fontsize=FONT_SIZE, va="top", animated=True)
    speed_text = None
    if speed_kmh is not None:
        ax.text(
            0.98, 0.98, f"V = {speed_kmh:.0f} km/h", transform=ax.transAxes, fontsize=FONT_SIZE,
            va="top", ha="right", color=COLORS["mark"],
        )  # fmt: skip
    elif load is not None:
        speed_text = ax.text(0.98, 0.98, "", transform=ax.transAxes, fontsize=FONT_SIZE, va="top", ha="right",
                             color=COLORS["mark"], animated=True)  # fmt: skip
    progress = ax.plot([0.0, 0.0], [0.004, 0.004], transform=ax.transAxes, color=COLORS["mark"],
                       linewidth=2.0, animated=True)[0]  # fmt: skip
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    width_px, height_px = canvas.get_width_height()
    fmt = _time_format(times)
    writer = _Writer(target, float(fps), width_px, height_px)
    n_frames = 0
    span = float(times[-1] - times[0]) if times.size > 1 else 0.0
    moving: list[Any] = [
        a for a in (line, dots, road_line, touch, clock, speed_text, progress) if a is not None
    ]
    try:
        for k, profile in enumerate(_frames(snaps, lower, upper, weight)):
            canvas.restore_region(background)
            zero = -90.0 - contact_deg[k] if view == "load" else zero_angle_deg
            xy = ring_xy(profile, radius, scale, zero)
            line.set_data(xy[:, 0], xy[:, 1])
            if dots is not None:
                dots.set_data(xy[marked, 0], xy[marked, 1])
            if road_line is not None:
                a = math.radians(zero_angle_deg + contact_deg[k])
                normal = np.array([math.cos(a), math.sin(a)])
                centre = normal * road_distance(xy, zero_angle_deg + contact_deg[k])
                tangent = np.array([-normal[1], normal[0]]) * 0.3 * radius
                road_line.set_data([centre[0] - tangent[0], centre[0] + tangent[0]],
                                   [centre[1] - tangent[1], centre[1] + tangent[1]])  # fmt: skip
                if touch is not None:
                    touch.set_data([centre[0]], [centre[1]])
            clock.set_text(f"t = {fmt.format(1e3 * times[k])} ms")
            if speed_text is not None:
                speed_text.set_text(f"V = {speed_now[k]:.0f} km/h")
            frac = (float(times[k] - times[0]) / span) if span > 0 else 1.0
            progress.set_xdata([0.0, frac])
            for artist in moving:
                fig.draw_artist(artist)
            writer.add(np.asarray(canvas.buffer_rgba()))
            n_frames += 1
        writer.finish()
    except BaseException:
        writer.abort()
        raise
    return AnimationFile(
        path=target, n_frames=n_frames, fps=float(fps), width_px=width_px, height_px=height_px
    )
