"""The rolling tyre's sections of the report: below and above the critical speed, the speed sweep,
the inflation pressures."""

from __future__ import annotations

import math

import numpy as np

from .._extras import needs
from ..modal import critical_speed
from ..model import Tyre
from ..pressure import pressure_table
from ..rolling import SteadyWave, speed_sweep, steady_wave
from ..simulate import MovingLoad, simulate
from .page import PRESSURES_PA, ROLLING_KMH, _Builder, _figure, _p, _section, _table

with needs("plot", "tyre_ring.report (tyre-ring report, demo)"):
    from matplotlib.figure import Figure

    from .. import animate, plot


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
