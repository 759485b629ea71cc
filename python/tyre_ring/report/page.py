"""The report's page: the story's settings and constants, the builder that runs the steps and keeps the
files, numbers and sections, the HTML pieces and style, the key table and the limits."""

from __future__ import annotations

import html
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .. import paper
from .._extras import needs

with needs("plot", "tyre_ring.report (tyre-ring report, demo)"):
    from matplotlib.figure import Figure

    from .. import animate


#: The embedded default tyre: the paper's Pirelli 175/70 R13.
DEFAULT_TYRE = paper.DEFAULT_PRESET
#: Rolling speeds of the story, km/h: below and above the critical speed (the paper's 230 km/h).
ROLLING_KMH = (150.0, paper.STEADY_WAVE_SPEED_KMH)
#: Inflation pressures compared, Pa.
PRESSURES_PA = (1.5e5, 2.0e5, 2.5e5)


@dataclass(frozen=True)
class _Settings:
    dpi: int
    gif_px: int
    hammer_frames: int
    roll_snapshot_every: int
    roll_duration_s: float
    sweep_step_kmh: float
    ground_view: bool
    rotating_duration_s: float


_FULL = _Settings(
    dpi=130,
    gif_px=440,
    hammer_frames=100,
    roll_snapshot_every=100,
    roll_duration_s=0.3,
    sweep_step_kmh=1.0,
    ground_view=True,
    rotating_duration_s=0.5,
)
_QUICK = _Settings(
    dpi=60,
    gif_px=160,
    hammer_frames=12,
    roll_snapshot_every=1000,
    roll_duration_s=0.3,
    sweep_step_kmh=5.0,
    ground_view=False,
    rotating_duration_s=0.25,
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
# numbers in the text, and the page's own tables
# --------------------------------------------------------------------------------------------------
def _signed(value: float, digits: int = 1) -> str:
    """+1.5, −0.3, 0.0 (never −0.0)."""
    text = f"{value:+.{digits}f}"
    return text[1:] if float(text) == 0.0 else text.replace("-", "−")


def _fmt_orders(orders: Sequence[int]) -> str:
    return ", ".join(str(o) for o in orders)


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
        [
            "critical speed of the rotating ring",
            "left for later",
            f"{n['rotating']['critical_speed_kmh']:.0f} km/h",  # type: ignore[index]
            f"every order, centrifugal share {n['rotating']['centrifugal_tension_share']:.3f} "  # type: ignore[index]
            "(section 8)",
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
        "9. What the model leaves out",
        _p(
            "As the paper says of its own results, these numbers come from a <i>non-rotating</i> ring: "
            "the centripetal and Coriolis effects of a real rolling tyre are not in it (they stiffen "
            "the belt and split each mode into a forward and a backward wave; section 8 adds them with "
            "the rotating ring, whose centrifugal share is assumed, not measured). The ring is linear and "
            "moves only radially; 72 masses resolve orders up to 9, so higher orders (and the lattice's "
            "own slow short waves) are left out of the critical speed; the damping is assumed; the "
            "pressure mapping is an assumption stated in section 7. The steady-state amplitudes are for "
            "a force footprint, not a flat road; the time-stepped model also has a prescribed and a "
            'penalty contact (<code>tr.MovingLoad(mode="prescribed"|"penalty")</code>).'
        ),
    )
