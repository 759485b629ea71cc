"""The identification sections of the report: the tyre from the paper's measured peaks (with and
without the hammer delay) and a held-out tyre found again from its records."""

from __future__ import annotations

import math

import numpy as np

from .. import paper
from .._extras import needs
from ..identify import Identification, identify
from ..identify.records import identify_records
from ..measure import virtual_measurement
from ..modal import critical_speed
from ..model import Tyre
from ..simulate import Hammer, simulate
from .page import _QUICK, _Builder, _e, _figure, _fmt_orders, _p, _section, _signed, _table

with needs("plot", "tyre_ring.report (tyre-ring report, demo)"):
    from .. import plot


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
