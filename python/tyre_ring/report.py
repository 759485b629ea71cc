"""The demo report: the paper's whole story on the embedded default tyre, as one HTML page.

:func:`build_report` runs what ``tyre-ring demo`` shows: Table 1 and the modes, a hammer hit and its
wave speed, the paper's measurement analysis (spectra, cross-correlation, time records), the
identification from the paper's measured peaks with and without the hammer delay, the rolling tyre
below and above the critical speed, a speed sweep and three inflation pressures. It writes
``report.html`` with its PNG figures and GIF animations beside it, the paper's numbers next to the
model's, and a short text for each figure.

Example (tests/test_report.py runs it, in quick mode):
    >>> from tyre_ring.report import build_report
    >>> out = build_report("tyre-ring-demo")          # doctest: +SKIP
    [1/8] the model, Table 1 and the modes ...
    ...
    >>> out.html                                      # doctest: +SKIP
    PosixPath('tyre-ring-demo/report.html')
"""

from __future__ import annotations

import datetime
import html
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import paper
from ._core import __version__
from ._extras import needs
from .errors import InvalidParameterError
from .identify import Identification, identify
from .identify.records import identify_records
from .measure import virtual_measurement
from .modal import critical_speed, modes, resolved_orders, wave_speed_table
from .model import Tyre, presets
from .pressure import pressure_table
from .rolling import SteadyWave, speed_sweep, steady_wave
from .simulate import Hammer, ModeShape, MovingLoad, Run, simulate

with needs("plot", "tyre_ring.report (tyre-ring report, demo)"):
    from matplotlib.figure import Figure

    from . import animate, plot

__all__ = ["DEFAULT_TYRE", "DemoReport", "build_report"]

#: The embedded default tyre: the paper's Pirelli 175/70 R13.
DEFAULT_TYRE = paper.DEFAULT_PRESET
#: Rolling speeds of the story, km/h: below and above the critical speed (the paper's 230 km/h).
ROLLING_KMH = (150.0, paper.STEADY_WAVE_SPEED_KMH)
#: Inflation pressures compared, Pa.
PRESSURES_PA = (1.5e5, 2.0e5, 2.5e5)


@dataclass
class DemoReport:
    """What :func:`build_report` wrote.

    Attributes:
        html: the report. files: every file written (the report last), each beside it.
        seconds: wall time of the whole build, s. steps: (step, seconds) of each part.
        numbers: the headline numbers of the model (JSON-ready), keyed by name.

    Example:
        >>> report = build_report("tyre-ring-demo", quick=True)   # doctest: +SKIP
        >>> report.numbers["rolling_230kmh"]["dominant_order"]      # doctest: +SKIP
        4
        >>> report = DemoReport(html=Path("demo/report.html"), files=[Path("demo/fig1.png")], seconds=12.5)
        >>> report.html.name, report.steps, report.numbers   # steps and numbers filled by the build
        ('report.html', [], {})
    """

    html: Path
    files: list[Path]
    seconds: float
    steps: list[tuple[str, float]] = field(default_factory=list)
    numbers: dict[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class _Settings:
    dpi: int
    gif_px: int
    hammer_frames: int
    roll_snapshot_every: int
    roll_duration_s: float
    sweep_step_kmh: float
    ground_view: bool


_FULL = _Settings(
    dpi=130,
    gif_px=440,
    hammer_frames=100,
    roll_snapshot_every=100,
    roll_duration_s=0.3,
    sweep_step_kmh=1.0,
    ground_view=True,
)
_QUICK = _Settings(
    dpi=60,
    gif_px=160,
    hammer_frames=12,
    roll_snapshot_every=1000,
    roll_duration_s=0.3,
    sweep_step_kmh=5.0,
    ground_view=False,
)


class _Builder:
    """Runs the steps, saves the files, keeps the numbers and the HTML sections."""

    def __init__(self, out: Path, settings: _Settings, log: Callable[[str], object], n_steps: int) -> None:
        self.out = out
        self.settings = settings
        self.log = log
        self.files: list[Path] = []
        self.sections: list[str] = []
        self.steps: list[tuple[str, float]] = []
        self.numbers: dict[str, object] = {}
        self.n_steps = n_steps
        self._step = 0
        self._t0 = time.perf_counter()

    def step(self, name: str) -> None:
        now = time.perf_counter()
        if self.steps:
            self.steps[-1] = (self.steps[-1][0], now - self._t0)
        self._t0 = now
        self._step += 1
        self.steps.append((name, math.nan))
        self.log(f"[{self._step}/{self.n_steps}] {name} ...")

    def done(self) -> None:
        if self.steps:
            self.steps[-1] = (self.steps[-1][0], time.perf_counter() - self._t0)

    def figure(self, fig: Figure, name: str) -> str:
        path = self.out / name
        fig.savefig(path, dpi=self.settings.dpi, facecolor="white")
        self.files.append(path)
        return name

    def gif(self, written: animate.AnimationFile) -> str:
        self.files.append(written.path)
        return written.path.name


# --------------------------------------------------------------------------------------------------
# HTML helpers
# --------------------------------------------------------------------------------------------------
def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _figure(src: str, caption: str, *, width: int | None = None, alt: str = "") -> str:
    w = f' style="max-width:{width}px"' if width else ""
    return (
        f'<figure><img src="{_e(src)}" alt="{_e(alt or caption[:120])}"{w}>'
        f"<figcaption>{caption}</figcaption></figure>"
    )


def _table(head: Sequence[str], rows: Sequence[Sequence[object]], cls: str = "") -> str:
    c = f' class="{cls}"' if cls else ""
    th = "".join(f"<th>{h}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{v}</td>" for v in row) + "</tr>" for row in rows)
    return f"<table{c}><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>"


def _section(anchor: str, title: str, *parts: str) -> str:
    return f'<section id="{anchor}"><h2>{_e(title)}</h2>{"".join(parts)}</section>'


def _p(text: str) -> str:
    return f"<p>{text}</p>"


def _size(path: Path) -> str:
    n = path.stat().st_size
    return f"{n / 1e6:.1f} MB" if n >= 1e6 else f"{n / 1e3:.0f} kB"


_CSS = """
body { font: 15px/1.55 -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
       color: #222; background: #fff; margin: 0; }
main { max-width: 1020px; margin: 0 auto; padding: 24px 28px 60px; }
h1 { font-size: 26px; margin: 8px 0 4px; }
h2 { font-size: 20px; margin: 38px 0 8px; padding-top: 12px; border-top: 1px solid #e3e6ea; }
.sub { color: #555; margin: 0 0 18px; }
p { margin: 8px 0 12px; max-width: 860px; }
figure { margin: 14px 0 22px; }
figure img { max-width: 100%; height: auto; border: 1px solid #eceef1; }
figcaption { font-size: 13px; color: #555; max-width: 860px; margin-top: 4px; }
.row { display: flex; flex-wrap: wrap; gap: 18px; align-items: flex-start; }
.row figure { margin: 6px 0 14px; flex: 1 1 300px; }
table { border-collapse: collapse; margin: 10px 0 18px; font-size: 14px; }
th, td { border: 1px solid #dde1e6; padding: 4px 10px; text-align: right; vertical-align: top; }
th { background: #f2f4f6; font-weight: 600; }
td:first-child, th:first-child { text-align: left; }
table.key td { text-align: left; }
table.key td:nth-child(2) { color: #b34700; }
table.key td:nth-child(3) { color: #1f4e9c; font-weight: 600; }
.note { background: #f7f8fa; border-left: 3px solid #9aa0a6; padding: 8px 14px; max-width: 840px; }
nav { font-size: 14px; margin: 8px 0 0; }
nav a { margin-right: 12px; color: #1f4e9c; text-decoration: none; }
code { font-size: 13px; background: #f2f4f6; padding: 1px 4px; border-radius: 3px; }
footer { margin-top: 40px; font-size: 13px; color: #666; }
"""


# --------------------------------------------------------------------------------------------------
# the story
# --------------------------------------------------------------------------------------------------
def _signed(value: float, digits: int = 1) -> str:
    """+1.5, −0.3, 0.0 (never −0.0)."""
    text = f"{value:+.{digits}f}"
    return text[1:] if float(text) == 0.0 else text.replace("-", "−")


def _fmt_orders(orders: Sequence[int]) -> str:
    return ", ".join(str(o) for o in orders)


def _model_section(b: _Builder, tyre: Tyre) -> None:
    b.step("the model, Table 1 and the modes")
    m = modes(tyre)
    rows = wave_speed_table(tyre, range(1, 10))
    v_cr = 3.6 * critical_speed(tyre)
    top = resolved_orders(tyre).stop - 1
    b.numbers["critical_speed_kmh"] = v_cr
    b.numbers["table1_frequency_hz"] = [r.frequency_hz for r in rows]
    b.numbers["table1_wave_speed_kmh"] = [r.wave_speed_kmh for r in rows]
    f1 = b.figure(plot.fig1_model(tyre), "fig1_model.png")
    fig = Figure(figsize=(5.6, 4.0), layout="constrained")
    plot.table1(tyre, ax=fig.add_subplot())
    t1 = b.figure(fig, "table1.png")
    ms = b.figure(plot.mode_shapes(tyre, range(0, 6)), "mode_shapes.png")
    paper_rows = {r.order: r for r in paper.TABLE1}
    table = _table(
        [
            "order n",
            "paper f<sub>n</sub> [Hz]",
            "model f<sub>n</sub> [Hz]",
            "paper V<sub>n</sub> [km/h]",
            "model V<sub>n</sub> [km/h]",
            "model damping ζ [%]",
        ],
        [
            [
                r.order,
                f"{paper_rows[r.order].frequency_hz:.1f}",
                f"{r.frequency_hz:.1f}",
                f"{paper_rows[r.order].wave_speed_kmh:.1f}",
                f"{r.wave_speed_kmh:.1f}",
                f"{100 * float(m.damping_ratio[m.index_of(r.order)]):.2f}",
            ]
            for r in rows
        ],
    )
    mass = float(np.mean(np.asarray(tyre.mass)))
    b.sections.append(
        _section(
            "model",
            "1. The model and its eigenfrequencies (Fig. 1, Table 1)",
            _p(
                f"The tyre is a ring of N = {tyre.n_elements} masses on a circle of "
                f"D = {tyre.diameter:.2f} m that move only radially. Each is tied to the rim by a "
                "spring S<sub>f</sub> and a damper "
                "D<sub>f</sub> (side wall and inflation pressure: the tyre's radial stiffness) and to its "
                "neighbours by S<sub>n</sub>, D<sub>n</sub> (the belt's tension, which carries waves "
                "round the circumference). The dynamics depend only on S<sub>f</sub>/m and S<sub>n</sub>/m; "
                f"this preset uses m = {1e3 * mass:.0f} g per element, S<sub>f</sub>/m = "
                f"{float(np.mean(np.asarray(tyre.s_f))) / mass:,.0f} s⁻² and S<sub>n</sub>/m = "
                f"{float(np.mean(np.asarray(tyre.s_n))) / mass:,.0f} s⁻², fitted to the paper's Table 1, "
                "with 2 % damping assumed (the paper gives none)."
            ),
            _figure(
                f1,
                "Fig. 1 of the paper, redrawn from the model: the ring to scale and one sector "
                "with every spring and damper.",
                width=820,
            ),
            _p(
                "Each order n (n waves round the tyre) vibrates at its own frequency f<sub>n</sub>. Its "
                "wave speed V<sub>n</sub> = πD·f<sub>n</sub>/n is the speed at which that wave pattern "
                "runs round the tyre. It falls with n towards a floor; the lowest V<sub>n</sub> is the "
                "<b>critical speed</b>: a tyre rolling faster than it outruns waves it excites, and they "
                f"stand behind the contact patch. Over the orders the 72 masses resolve (n ≤ {top}, at "
                f"least 8 masses a wavelength) the model's critical speed is <b>{v_cr:.0f} km/h</b>; "
                "the paper's Table 1 ends at 196.3 km/h for n = 9."
            ),
            '<div class="row">',
            _figure(
                t1,
                "Table 1 of the paper against the model: the wave speed of each order. Dashed: the "
                "critical speed.",
                width=540,
            ),
            f'<div style="flex:0 1 auto">{table}</div>',
            "</div>",
            _figure(
                ms,
                "The first mode shapes (radial displacement exaggerated). Order 0 is the whole "
                "belt breathing in and out on the side walls; order 1 a rigid shift of the belt "
                "against the rim.",
                width=760,
            ),
        )
    )


def _hammer_section(b: _Builder, tyre: Tyre) -> Run:
    b.step("a hammer hit and its wave fronts")
    s = b.settings
    hit = simulate(tyre, Hammer(), duration=0.03, snapshot_every=10, record_every=2)
    half = hit.half_delay
    v_half = 3.6 * hit.half_delay_speed
    v_front = 3.6 * hit.front_speed
    b.numbers.update(half_delay_ms=1e3 * half, half_delay_speed_kmh=v_half, front_speed_kmh=v_front)
    f2 = b.figure(plot.fig2_wave_fronts(hit), "fig2_wave_fronts.png")
    f5 = b.figure(plot.fig5_time_records(hit), "fig5_time_records.png")
    b.log(f"      half delay {1e3 * half:.1f} ms (paper 14-17 ms), πD/(2T) = {v_half:.0f} km/h; animating")
    gif = b.gif(
        animate.ring(
            hit,
            b.out / "hammer_hit.gif",
            fps=25 if s.hammer_frames >= 50 else 12,
            duration_s=s.hammer_frames / (25 if s.hammer_frames >= 50 else 12),
            size_px=s.gif_px,
            title="hammer hit on element 0 (top)",
        )
    )
    order4 = float(modes(tyre).damped_frequency_hz[modes(tyre).index_of(4)])
    mode4 = simulate(tyre, ModeShape(order=4), duration=2.0 / order4, snapshot_every=5, record_every=1000)
    g4 = b.gif(
        animate.ring(
            mode4,
            b.out / "mode4.gif",
            fps=25 if s.hammer_frames >= 50 else 12,
            duration_s=2.0 if s.hammer_frames >= 50 else 1.0,
            size_px=s.gif_px,
            title=f"the 4th mode, {order4:.1f} Hz (two periods)",
        )
    )
    b.sections.append(
        _section(
            "hammer",
            "2. A hammer hit: two wave fronts and the wave speed (Figs. 2 and 5)",
            _p(
                "The paper's experiment in the model: an ideal hammer impulse of 0.01 N·s on element 0. "
                "Two fronts leave the hit point in opposite directions and meet at the opposite point. "
                f"The front reaches it after <b>T = {1e3 * half:.1f} ms</b> (the first time the "
                "displacement there exceeds 5 % of the hit point's peak); the paper measured "
                f"<b>14–17 ms</b> on the real tyre at 0.2 MPa. The paper's wave speed V<sub>w</sub> = "
                f"πD/(2T) gives {v_half:.0f} km/h (the paper: about 200 km/h); the least-squares speed "
                f"of the front over the sensors is {v_front:.0f} km/h. Both lie next to the critical "
                "speed from Table 1: the hammer test on a standing tyre measures the speed at which "
                "standing waves appear when it rolls."
            ),
            '<div class="row">',
            _figure(
                gif,
                "The hit as the paper's “moving picture” (radial displacement exaggerated; "
                "the red arrow is the hammer).",
                width=s.gif_px,
            ),
            _figure(
                g4,
                "For comparison, one eigenmode on its own: order 4, the shape the rolling tyre takes "
                "at 230 km/h (section 5), slowed down.",
                width=s.gif_px,
            ),
            "</div>",
            _figure(
                f2,
                "Fig. 2: the ring at four instants (dotted: where fronts at the measured front "
                "speed would be) and the whole ring against time: the two fronts form a V from "
                "the hit point to ±180°; dots are the four sensors' first arrivals.",
            ),
            _figure(
                f5,
                "Fig. 5: acceleration records at the paper's four sensors (0°, 90°, 180°, "
                "270° from the hit) with their first arrivals (dashed).",
            ),
        )
    )
    return hit


def _measurement_section(b: _Builder, tyre: Tyre) -> None:
    b.step("measuring the hit as the paper did (spectra, cross-correlation)")
    long = simulate(tyre, Hammer(duration=1e-3), duration=0.3, record_every=5)
    f3 = b.figure(plot.fig3_spectra(long), "fig3_spectra.png")
    f4 = b.figure(plot.fig4_cross_correlation(long), "fig4_cross_correlation.png")
    m = modes(tyre)
    measured_orders = (1, 3, 4, 5, 6, 7)
    rows = [
        [
            n,
            f"{p:.0f}",
            f"{float(m.damped_frequency_hz[m.index_of(n)]):.1f}",
            _signed(float(m.damped_frequency_hz[m.index_of(n)]) - p),
        ]
        for n, p in zip(measured_orders, paper.MEASURED_PEAKS_HZ, strict=True)
    ]
    b.sections.append(
        _section(
            "measurement",
            "3. Measuring it like the paper: spectra and cross-correlation (Figs. 3 and 4)",
            _p(
                "A 0.3 s record of a 1 ms hammer pulse (a real hammer tip), analysed as the paper did "
                "with the LMS software. The spectrum of each accelerometer shows the eigenfrequencies "
                "as peaks; a sensor near a node of a mode hardly sees it: with the sensors at 0°, 90°, "
                "180° and 270° the odd orders (shape cos nθ) vanish at 90° and 270°, which is how the "
                "peaks can be assigned to orders. The paper read six peaks off its spectra at 0.2 MPa; "
                "the model's eigenfrequencies of the orders they belong to (section 4) are beside them."
            ),
            _table(
                ["order n", "paper, measured peak [Hz]", "model f<sub>n</sub> [Hz]", "model − paper [Hz]"],
                rows,
            ),
            _figure(
                f3,
                "Fig. 3: amplitude spectra at the four sensors; dotted: the model's damped "
                "eigenfrequencies by order; triangles: a sensor near a node of that mode.",
            ),
            _p(
                "The paper also took the delay from the cross-correlation of two records. On this "
                "dispersive ring (each order has its own speed) the correlation's extreme follows the "
                "strongest wave packet, which is slower than the first front: it lies a few "
                "milliseconds later than the first arrival. Both marks are drawn; for the wave speed "
                "use the first arrival (Fig. 5)."
            ),
            _figure(
                f4,
                "Fig. 4: normalised cross-correlation of the hit sensor with each other one; "
                "its extreme, and dashed the first-arrival delay.",
            ),
        )
    )


def _alternatives_rows(fit: Identification, limit: int) -> list[list[object]]:
    rows: list[list[object]] = [
        [
            "<b>best</b>",
            _fmt_orders(fit.orders),
            f"{float(np.sqrt(np.mean(np.asarray(fit.residual_hz) ** 2))):.2f}",
            f"<b>{fit.critical_speed_kmh:.0f}</b>",
            "–" if math.isnan(fit.half_delay) else f"{1e3 * fit.half_delay:.1f}",
        ]
    ]
    for c in fit.alternatives[:limit]:
        rows.append(
            [
                "alternative",
                _fmt_orders(c.orders),
                f"{c.rms_residual_hz:.2f}",
                f"{c.critical_speed_kmh:.0f}",
                "–" if math.isnan(c.half_delay) else f"{1e3 * c.half_delay:.1f}",
            ]
        )
    return rows


def _identification_section(b: _Builder) -> Identification:
    b.step("identification from the paper's measured peaks, with and without the delay")
    peaks = list(paper.MEASURED_PEAKS_HZ)
    with_delay = identify(peaks, paper.TABLE1_DIAMETER_M, delay=paper.IDENTIFICATION_HALF_DELAY_S)
    without = identify(peaks, paper.TABLE1_DIAMETER_M)
    speeds = [without.critical_speed_kmh, *(c.critical_speed_kmh for c in without.alternatives)]
    b.numbers.update(
        identified_orders=list(with_delay.orders),
        identified_critical_speed_kmh=with_delay.critical_speed_kmh,
        identified_half_delay_ms=1e3 * with_delay.half_delay,
        without_delay_ambiguous=without.ambiguous,
        without_delay_critical_speeds_kmh=speeds,
    )
    b.log(
        f"      with the delay: orders {_fmt_orders(with_delay.orders)} -> "
        f"{with_delay.critical_speed_kmh:.0f} km/h; without: {len(speeds)} assignments, critical speeds "
        f"{min(speeds):.0f}-{max(speeds):.0f} km/h"
    )
    fa = b.figure(plot.identification_fit(with_delay, peaks), "identification_with_delay.png")
    fb = b.figure(plot.identification_fit(without, peaks), "identification_without_delay.png")
    head = ["", "orders of the six peaks", "rms residual [Hz]", "critical speed [km/h]"]
    rows_without = [r[:4] for r in _alternatives_rows(without, 10)]
    for r in rows_without:
        if r[1] == _fmt_orders(with_delay.orders):
            r[0] = f"{r[0]} ← the delay's choice"
    rows_with = _alternatives_rows(with_delay, 10)
    b.sections.append(
        _section(
            "identification",
            "4. Identification: which orders did the paper measure?",
            _p(
                "The model has two parameters, S<sub>f</sub>/m and S<sub>n</sub>/m; six measured peaks "
                f"({', '.join(f'{p:.0f}' for p in peaks)} Hz) over-determine them, <i>if</i> one knows "
                "which order each peak is. The spectra do not say: the paper's list has no peak near "
                "the second order, and a peak may be any order. "
                f"<b>Without the delay</b> {len(speeds)} assignments fit the six frequencies within "
                f"3 Hz rms, and their critical speeds range from <b>{min(speeds):.0f} to "
                f"{max(speeds):.0f} km/h</b>: the frequencies alone cannot tell a tyre that is safe to "
                f"{max(speeds):.0f} km/h from one in trouble at {min(speeds):.0f} km/h."
            ),
            _table(head, rows_without),
            _p(
                f"<b>With the measured delay</b> (the middle of the paper's 14–17 ms, "
                f"{1e3 * paper.IDENTIFICATION_HALF_DELAY_S:.1f} ms) each candidate is hammered in "
                "simulation and must also "
                f"reproduce the delay: one assignment is left, orders {_fmt_orders(with_delay.orders)} "
                f"(so the real tyre's second order did not show), with a simulated delay of "
                f"{1e3 * with_delay.half_delay:.1f} ms and a critical speed of "
                f"<b>{with_delay.critical_speed_kmh:.0f} km/h</b> – the paper's 200 km/h. One hammer "
                "delay removes an ambiguity of a factor of two in the dangerous speed."
            ),
            _table([*head, "simulated delay [ms]"], rows_with),
            '<div class="row">',
            _figure(
                fb,
                "Without the delay: the best assignment (solid) and the alternatives that fit "
                "comparably (dashed), each with its critical speed.",
            ),
            _figure(
                fa,
                "With the delay: the identified dispersion f<sub>n</sub> through the measured "
                "peaks at their orders, and the residuals.",
            ),
            "</div>",
        )
    )
    return with_delay


#: The held-out tyre the report identifies from its virtual hammer test (not the paper's).
HELD_OUT = {"diameter": 0.632, "s_f_per_mass": 3.1e5, "s_n_per_mass": 5.4e6, "zeta": 0.02}


def _records_section(b: _Builder) -> None:
    b.step("identifying a held-out tyre from its hammer-test records")
    m = 0.05
    a, bb, zeta = HELD_OUT["s_f_per_mass"], HELD_OUT["s_n_per_mass"], HELD_OUT["zeta"]
    d_f = 2.0 * zeta * math.sqrt(a)
    truth = Tyre(
        diameter=HELD_OUT["diameter"], mass=m, s_f=m * a, s_n=m * bb, d_f=m * d_f, d_n=m * 0.02 * d_f
    )
    quick = b.settings is _QUICK
    duration, fs = (0.25, 4096.0) if quick else (0.5, 8192.0)
    sensors = [0, 9, 18, 36]
    run = simulate(truth, Hammer(duration=3e-4), duration=duration, integrator="exact", sensors=sensors)
    noise = 0.002 * float(np.abs(run.acceleration).max())
    records = virtual_measurement(run, fs, noise=noise, seed=1, pretrigger_s=0.01)
    fit = identify_records(records, diameter=truth.diameter)
    v_true = 3.6 * critical_speed(truth)
    b.numbers.update(
        records_orders=list(fit.orders),
        records_critical_speed_kmh=fit.critical_speed_kmh,
        records_true_critical_speed_kmh=v_true,
    )
    b.log(
        f"      from the records: S_n/m {fit.s_n_per_mass:.4g} (true {bb:.4g}), critical speed "
        f"{fit.critical_speed_kmh:.1f} km/h (true {v_true:.1f})"
    )
    fig = b.figure(plot.identified_frfs(fit), "identification_from_records.png")
    err = fit.standard_errors
    rows = [
        ["S<sub>f</sub>/m [1/s²]", f"{a:.4g}", f"{fit.s_f_per_mass:.4g} ± {err['s_f_per_mass']:.2g}",
         _signed(100 * (fit.s_f_per_mass / a - 1), 3)],
        ["S<sub>n</sub>/m [1/s²]", f"{bb:.4g}", f"{fit.s_n_per_mass:.5g} ± {err['s_n_per_mass']:.2g}",
         _signed(100 * (fit.s_n_per_mass / bb - 1), 3)],
        ["mass per element [kg]", f"{m:.4g}", f"{fit.tyre.uniform_value('mass'):.4g}",
         _signed(100 * (fit.tyre.uniform_value("mass") / m - 1), 2)],
        ["critical speed [km/h]", f"{v_true:.1f}", f"{fit.critical_speed_kmh:.1f}",
         _signed(100 * (fit.critical_speed_kmh / v_true - 1), 3)],
        ["half delay [ms]", f"{1e3 * run.half_delay:.2f}",
         f"{1e3 * fit.measured_half_delay:.2f} measured, {1e3 * fit.half_delay:.2f} model", ""],
    ]  # fmt: skip
    b.sections.append(
        _section(
            "records",
            "4b. Identification from the hammer-test file itself",
            _p(
                "Section 4 starts from peaks a person read off the spectra. Here the tyre is identified "
                "from the records alone, as <code>tyre-ring identify --records FILE</code> does: a tyre "
                f"not from the paper (D = {truth.diameter} m, S<sub>f</sub>/m = {a:.3g}, "
                f"S<sub>n</sub>/m = {bb:.3g} 1/s², ζ ≈ {100 * zeta:.0f} %), hit with a 0.3 ms hammer "
                f"pulse, recorded for {duration} s at {fs:.0f} Hz at elements "
                f"{', '.join(map(str, sensors))} (0°, 45°, 90°, 180°) with sensor noise of 0.2 % of the "
                "peak acceleration. The ring's closed-form FRF (every order at the sensors' angles, the "
                "record's truncation included) is fitted to the measured complex FRFs of all four "
                "channels; the orders come out of the fit, each mode's shape across the sensors is "
                "checked against cos(n(θ − θ<sub>hit</sub>)), and the measured half delay enters the fit "
                f"with its uncertainty. Orders found: {_fmt_orders(fit.orders)}."
            ),
            _table(["", "truth", "identified", "error [%]"], rows),
            _figure(
                fig,
                "Measured H1 accelerance of each channel (solid) against the fitted ring's (dashed), the "
                "identified orders marked; below, the measured mode shapes (dots: the LSFD residue at "
                "each sensor) beside the model's cos(nθ).",
            ),
            _p(_e(fit.message)),
        )
    )


def _rolling_section(b: _Builder, tyre: Tyre) -> list[SteadyWave]:
    b.step("rolling at 150 and 230 km/h")
    s = b.settings
    waves = [steady_wave(tyre, v / 3.6) for v in ROLLING_KMH]
    runs = [
        simulate(
            tyre,
            MovingLoad(v / 3.6, mode="force"),
            duration=s.roll_duration_s,
            snapshot_every=s.roll_snapshot_every,
            record_every=1000,
        )
        for v in ROLLING_KMH
    ]
    for w in waves:
        b.numbers[f"rolling_{w.speed_kmh:.0f}kmh"] = {
            "standing_wave": w.standing_wave,
            "dominant_order": w.dominant_order,
            "amplitude_mm": 1e3 * w.amplitude,
        }
    fig = Figure(figsize=(8.6, 4.7), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, w in zip(axes, waves, strict=True):
        plot.fig6_steady_wave(w, tyre, ax=ax)
    fig.suptitle("Fig. 6: the rolling tyre in the load frame (road fixed, tyre turning)", fontsize=10)
    f6 = b.figure(fig, "fig6_steady_waves.png")
    fp = b.figure(plot.steady_wave_profiles(waves, runs=runs), "steady_wave_profiles.png")
    gifs = []
    for v, run, w in zip(ROLLING_KMH, runs, waves, strict=True):
        b.log(f"      animating {v:.0f} km/h ({run.snapshots.shape[0]} frames)")
        gifs.append(
            b.gif(
                animate.ring(
                    run, b.out / f"rolling_{v:.0f}kmh.gif", fps=25, size_px=s.gif_px, steady_profile=w.profile
                )
            )
        )
    ground = ""
    if s.ground_view:
        b.log(f"      animating {ROLLING_KMH[1]:.0f} km/h in the ground frame")
        g = b.gif(
            animate.ring(
                runs[1],
                b.out / f"rolling_{ROLLING_KMH[1]:.0f}kmh_ground.gif",
                fps=25,
                size_px=s.gif_px,
                view="ground",
            )
        )
        ground = _figure(
            g,
            f"{ROLLING_KMH[1]:.0f} km/h as the paper simulated it: the ring still, the contact running "
            "round it (red dot); the wave pattern travels with the contact.",
            width=s.gif_px,
        )
    w_lo, w_hi = waves
    v_cr = 3.6 * critical_speed(tyre)
    b.sections.append(
        _section(
            "rolling",
            "5. The rolling tyre below and above the critical speed (Fig. 6)",
            _p(
                "The paper kept the ring still and moved the road's disturbance round it at the rolling "
                "speed. Here the road is a smooth force footprint whose static deflection is 5 mm "
                f"({w_lo.load:.0f} N over a {plot.patch_width_deg(w_lo.depth, tyre.radius):.0f}° patch); "
                "the steady state is computed exactly, order by order, and a time-stepped run of the "
                "same load settles on it (the dots in the profile plot)."
            ),
            _p(
                f"At <b>{w_lo.speed_kmh:.0f} km/h</b>, below the critical {v_cr:.0f} km/h, the "
                "deformation is the standing tyre's bowl round the contact, slightly dragged behind it: "
                f"no standing wave. At <b>{w_hi.speed_kmh:.0f} km/h</b> a wave of order "
                f"<b>{w_hi.dominant_order}</b> stands behind the contact (wavelength "
                f"{w_hi.wavelength:.2f} m, amplitude {1e3 * w_hi.amplitude:.0f} mm for the 5 mm "
                "footprint): the paper's “rolling at a speed of 230 km/h, the wave form is similar to "
                "the 4th eigenmode”. In the load frame the wave is fixed in space while the tread "
                "runs through it: every element is flexed at (tread speed)/(wavelength) = "
                f"{w_hi.speed / w_hi.wavelength:.0f} Hz, the heat build-up and fatigue the paper warns of."
            ),
            _figure(
                f6,
                "The steady wave in the load frame, contact at the bottom, travel to the right "
                "(radial displacement exaggerated, factor in the corner).",
            ),
            _figure(
                fp,
                "The same waves unrolled, to scale, against the angle from the contact centre "
                "(negative: behind). Lines: the exact steady state; dots: the time-stepped ring "
                f"after {1e3 * s.roll_duration_s:.0f} ms.",
            ),
            '<div class="row">',
            *(
                _figure(
                    g,
                    f"{v:.0f} km/h, load frame: the load ramps on, the speed rises to {v:.0f} km/h "
                    "in 50 ms; the black dots are four points of the tread. Dashed: the steady "
                    "state.",
                    width=s.gif_px,
                )
                for g, v in zip(gifs, ROLLING_KMH, strict=True)
            ),
            ground,
            "</div>",
        )
    )
    return waves


def _sweep_section(b: _Builder, tyre: Tyre) -> None:
    b.step("the speed sweep")
    step = b.settings.sweep_step_kmh
    kmh = np.arange(100.0, 300.0 + step / 2, step)
    sweep = speed_sweep(tyre, kmh / 3.6)
    onset = 3.6 * sweep.onset_speed
    b.numbers["onset_speed_kmh"] = None if math.isnan(onset) else onset
    fs = b.figure(plot.speed_response(sweep, tyre=tyre), "speed_response.png")
    standing = sweep.standing_wave
    orders = sorted(
        {int(o) for o, st in zip(sweep.dominant_order, standing, strict=True) if st}, reverse=True
    )
    b.sections.append(
        _section(
            "sweep",
            "6. Sweeping the speed: where the standing waves start",
            _p(
                f"The steady response from {kmh[0]:.0f} to {kmh[-1]:.0f} km/h in steps of {step:g} km/h. "
                f"Below about {onset:.0f} km/h the response is the quasi-static bowl and grows only "
                f"slowly; the first standing wave appears at <b>{onset:.0f} km/h</b>, at the critical "
                f"speed {3.6 * sweep.critical_speed:.0f} km/h. Above it each order resonates where the "
                "rolling speed equals its own wave speed V<sub>n</sub> (ticks on the top axis), and the "
                f"dominant order falls as the speed rises ({', '.join(map(str, orders))}): “first a very "
                "dense steady wave shape appears, and increasing the speed, the steady wave peaks spread "
                "apart” (the paper). The amplitudes are those of a linear model with 2 % damping and a "
                "5 mm footprint: read them as relative, the speeds as the result."
            ),
            _figure(
                fs,
                "Amplitude of the dominant order (thick) and largest displacement behind the "
                "contact (thin) against rolling speed; shaded where a standing wave is present.",
            ),
        )
    )


def _pressure_section(b: _Builder, tyre: Tyre) -> None:
    b.step("inflation pressure 0.15 / 0.2 / 0.25 MPa")
    rows = pressure_table(tyre, PRESSURES_PA)
    fp = b.figure(plot.critical_speed_vs_pressure(rows), "pressure.png")
    b.numbers["pressure"] = [
        {
            "pressure_mpa": 1e-6 * r.pressure,
            "critical_speed_kmh": 3.6 * r.critical_speed,
            "half_delay_ms": 1e3 * r.half_delay,
        }
        for r in rows
    ]
    lo, hi = rows[0], rows[-1]
    b.sections.append(
        _section(
            "pressure",
            "7. Inflation pressure",
            _p(
                "The paper: “increasing the tyre pressure, the time delay was getting shorter” and “if "
                "the tyre pressure decreases, then this speed limit also decreases”. In the model the "
                "belt tension (S<sub>n</sub>) is proportional to the pressure and half of the radial "
                "stiffness S<sub>f</sub> is (the other half is the side walls' own), with the preset "
                "taken to be at 0.2 MPa. From "
                f"{1e-6 * hi.pressure:.2f} to {1e-6 * lo.pressure:.2f} MPa the critical speed drops from "
                f"<b>{3.6 * hi.critical_speed:.0f} to {3.6 * lo.critical_speed:.0f} km/h</b> and the "
                f"hammer delay grows from {1e3 * hi.half_delay:.1f} to {1e3 * lo.half_delay:.1f} ms. "
                "An under-inflated tyre meets its standing waves at a speed many cars reach."
            ),
            _table(
                ["pressure [MPa]", "critical speed [km/h]", "hammer half delay T [ms]", "πD/(2T) [km/h]"],
                [
                    [
                        f"{1e-6 * r.pressure:.2f}",
                        f"{3.6 * r.critical_speed:.0f}",
                        f"{1e3 * r.half_delay:.1f}",
                        f"{3.6 * r.half_delay_speed:.0f}",
                    ]
                    for r in rows
                ],
            ),
            _figure(
                fp,
                "Critical speed and hammer delay against pressure; the paper's measurement at "
                "0.2 MPa in orange.",
            ),
        )
    )


def _key_table(b: _Builder) -> str:
    n = b.numbers
    r230 = n["rolling_230kmh"]
    assert isinstance(r230, dict)
    press = n["pressure"]
    assert isinstance(press, list)
    rows = [
        [
            "hammer delay, hit to the opposite point",
            "{:.0f}–{:.0f} ms".format(*(1e3 * t for t in paper.MEASURED_HALF_DELAY_RANGE_S)),
            f"{n['half_delay_ms']:.1f} ms",
            "first arrival, 5 % threshold",
        ],
        [
            "wave speed πD/(2T)",
            f"about {paper.DELAY_WAVE_SPEED_KMH:.0f} km/h",
            f"{n['half_delay_speed_kmh']:.0f} km/h",
            f"front speed over the sensors {n['front_speed_kmh']:.0f} km/h",
        ],
        [
            "lowest wave speed of Table 1 (order 9)",
            f"{paper.TABLE1[-1].wave_speed_kmh:.1f} km/h",
            f"{n['table1_wave_speed_kmh'][8]:.1f} km/h",  # type: ignore[index]
            "preset fitted to Table 1",
        ],
        [
            "critical speed",
            "≈ 200 km/h",
            f"{n['critical_speed_kmh']:.0f} km/h",
            "lowest V<sub>n</sub>, orders 1–9",
        ],
        ["standing waves start at", "≈ 200 km/h", f"{n['onset_speed_kmh']:.0f} km/h", "speed sweep"],
        [
            "wave form at 230 km/h",
            "like the 4th mode",
            f"order {r230['dominant_order']}",
            "dominant order of the steady wave",
        ],
        [
            "orders of the measured peaks",
            "–",
            _fmt_orders(n["identified_orders"]),  # type: ignore[arg-type]
            f"identified with the {1e3 * paper.IDENTIFICATION_HALF_DELAY_S:.1f} ms delay: "
            f"{n['identified_critical_speed_kmh']:.0f} km/h",
        ],
        [
            "pressure 0.15 → 0.25 MPa",
            "delay shorter, speed limit higher",
            f"{press[0]['half_delay_ms']:.1f} → {press[-1]['half_delay_ms']:.1f} ms, "
            f"{press[0]['critical_speed_kmh']:.0f} → {press[-1]['critical_speed_kmh']:.0f} km/h",
            "",
        ],
    ]
    return _table(["", "paper (Semsey 1992)", "model", "how"], rows, cls="key")


def _limits() -> str:
    return _section(
        "limits",
        "8. What the model leaves out",
        _p(
            "As the paper says of its own results, these numbers come from a <i>non-rotating</i> ring: "
            "the centripetal and Coriolis effects of a real rolling tyre are not in it (they stiffen "
            "the belt and split each mode into a forward and a backward wave). The ring is linear and "
            "moves only radially; 72 masses resolve orders up to 9, so higher orders (and the lattice's "
            "own slow short waves) are left out of the critical speed; the damping is assumed; the "
            "pressure mapping is an assumption stated in section 7. The steady-state amplitudes are for "
            "a force footprint, not a flat road; the time-stepped model also has a prescribed and a "
            'penalty contact (<code>tr.MovingLoad(mode="prescribed"|"penalty")</code>).'
        ),
    )


def build_report(
    out_dir: str | Path,
    *,
    quick: bool = False,
    tyre: Tyre | None = None,
    log: Callable[[str], object] = print,
) -> DemoReport:
    """Run the demo and write ``out_dir/report.html`` with its figures and animations beside it.

    Args:
        out_dir: the folder (created if needed; files of the same names are overwritten).
        quick: small, few-frame animations, coarse figures and sweep (for tests: a few seconds).
        tyre: the tyre (default: the embedded preset, the paper's Pirelli 175/70 R13). It is taken
            to be at 0.2 MPa, the paper's pressure.
        log: called with one progress line at a time (default: print).

    Returns:
        :class:`DemoReport` (the report, the files, the time it took, the headline numbers).

    Raises:
        InvalidParameterError: ``out_dir`` is a file, or ``tyre`` is not a Tyre.

    Example (the whole build takes several seconds even in quick mode: tests/test_report.py runs it):
        >>> out = build_report("tyre-ring-demo", quick=True)   # doctest: +SKIP
        >>> out.html                                            # doctest: +SKIP
        PosixPath('tyre-ring-demo/report.html')
        >>> import tempfile
        >>> with tempfile.NamedTemporaryFile(suffix=".html") as file:
        ...     build_report(file.name)   # a folder is wanted  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: ... exists and is not a folder
    """
    started = time.perf_counter()
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"{out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    tyre = Tyre.preset(DEFAULT_TYRE) if tyre is None else tyre
    if not isinstance(tyre, Tyre):
        raise InvalidParameterError(f"tyre must be a Tyre, got {type(tyre).__name__}")
    b = _Builder(out, _QUICK if quick else _FULL, log, n_steps=9)
    _model_section(b, tyre)
    _hammer_section(b, tyre)
    _measurement_section(b, tyre)
    _identification_section(b)
    _records_section(b)
    _rolling_section(b, tyre)
    _sweep_section(b, tyre)
    _pressure_section(b, tyre)
    b.step("writing report.html")
    seconds = time.perf_counter() - started
    name = tyre.name or "the tyre"
    description = presets().get(name, "")
    files = "".join(f"<li><code>{_e(p.name)}</code> ({_size(p)})</li>" for p in b.files)
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>tyre-ring demo: {_e(name)}</title><style>{_CSS}</style></head>
<body><main>
<h1>Standing waves on a rolling tyre: the ring model of Semsey (1992)</h1>
<p class="sub">{_e(name)}{" – " + _e(description) if description else ""} · tyre-ring {_e(__version__)} ·
{_e(stamp)}{" · quick mode (small animations)" if quick else ""}</p>
<nav><a href="#model">model</a><a href="#hammer">hammer hit</a><a href="#measurement">measurement</a>
<a href="#identification">identification</a><a href="#records">from the records</a>
<a href="#rolling">rolling</a><a href="#sweep">speed sweep</a>
<a href="#pressure">pressure</a><a href="#limits">limits</a></nav>
<p>Á. Semsey, <i>Experimental and numerical investigation into non-rolling tyre</i> (TU Budapest, 1992),
hammer-tested a standing Pirelli 175/70 R13 and modelled it as a ring of masses and springs. The question
for a vehicle: at what speed does the tyre start to carry a standing wave behind its contact patch, the
strong, heat-building deformation that limits its safe speed? The paper's answer: at the speed of the
waves round the tyre, about 200 km/h, and that speed can be measured on a tyre that does not roll, by
timing a hammer hit's wave to the opposite side. This report reruns the whole argument on the model and
puts the paper's numbers beside the model's.</p>
{_key_table(b)}
{"".join(b.sections)}
{_limits()}
<footer><p>Made by <code>tyre-ring demo</code> in {seconds:.1f} s. Files beside this page:</p>
<ul>{files}</ul></footer>
</main></body></html>
"""
    html_path = out / "report.html"
    html_path.write_text(page, encoding="utf-8")
    b.files.append(html_path)
    b.done()
    total = time.perf_counter() - started
    return DemoReport(html=html_path, files=b.files, seconds=total, steps=b.steps, numbers=b.numbers)
