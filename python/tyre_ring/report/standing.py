"""The standing tyre's sections of the report: the model (Table 1 and the modes), the hammer hit and
its wave, the paper's measurement analysis."""

from __future__ import annotations

import numpy as np

from .. import paper
from .._extras import needs
from ..modal import critical_speed, modes, resolved_orders, wave_speed_table
from ..model import Tyre
from ..simulate import Hammer, ModeShape, Run, simulate
from .page import _Builder, _figure, _p, _section, _signed, _table

with needs("plot", "tyre_ring.report (tyre-ring report, demo)"):
    from matplotlib.figure import Figure

    from .. import animate, plot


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
