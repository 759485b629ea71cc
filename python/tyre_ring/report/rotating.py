"""The report's rotating-ring section: the ring rolled for real, in the ground frame, beside the paper's
stationary picture (docs/rotating.md)."""

from __future__ import annotations

from .._extras import needs
from ..modal import critical_speed
from ..model import Tyre
from ..rotating import RotatingTyre
from .page import _Builder, _figure, _p, _section, _table

with needs("plot", "tyre_ring.report (tyre-ring report, demo)"):
    from .. import plot
    from ..plot.rotating import ROLLING_CRITICAL_KMH, rolling_comparison_rings

#: Rolling speeds of the section's figure, km/h: above the default ring's critical speed.
ROTATING_KMH = (250.0, 300.0)


def _rotating_section(b: _Builder, tyre: Tyre) -> None:
    b.step("rolling for real: the rotating ring at 250 and 300 km/h")
    ring = RotatingTyre.from_tyre(tyre)
    rings = rolling_comparison_rings(ring)
    duration = b.settings.rotating_duration_s
    rolled = [[r.rolling(v / 3.6, duration=duration) for r in rings] for v in ROTATING_KMH]
    fig = b.figure(
        plot.plot_rotating_rolling(tyre, speeds_kmh=ROTATING_KMH, rolled=rolled), "rotating_rolling.png"
    )
    still = ring.replace(centrifugal_tension_share=0.0)
    paper_kmh = 3.6 * critical_speed(tyre)
    default_kmh = 3.6 * ring.critical_speed()
    still_kmh = 3.6 * still.critical_speed()
    b.numbers["rotating"] = {
        "belt_mass_fraction": ring.effective_belt_mass_fraction,
        "centrifugal_tension_share": ring.centrifugal_share,
        "critical_speed_kmh": default_kmh,
        "paper_critical_speed_kmh": 3.6 * ring.paper_critical_speed(),
        "stationary_critical_speed_kmh": still_kmh,
        "settled_within": max(r.settled_within for runs in rolled for r in runs),
    }
    rows = []
    labels = ["default", *(f"critical at {v:.0f} km/h (orders 1–9)" for v in ROLLING_CRITICAL_KMH)]
    for label, r, runs in zip(labels, rings, zip(*rolled, strict=True), strict=True):
        stands = ", ".join(
            f"{v:.0f}: order {w.steady.dominant_order}" if w.steady.standing_wave else f"{v:.0f}: none"
            for v, w in zip(ROTATING_KMH, runs, strict=True)
        )
        rows.append([
            f"rotating, {label}", f"{r.centrifugal_share:.3f}", f"{3.6 * r.critical_speed():.1f}",
            f"{3.6 * r.paper_critical_speed():.1f}", stands,
        ])  # fmt: skip
    rows.append(["rotating, α = 0", "0", f"{still_kmh:.1f}", f"{3.6 * still.paper_critical_speed():.1f}", ""])
    rows.append(["stationary ring, moving load (paper)", "–", "–", f"{paper_kmh:.1f}", ""])
    b.sections.append(
        _section(
            "rotating",
            "8. Rolling for real: the rotating ring",
            _p(
                "The paper kept the ring still and moved the load round it, and named what that leaves "
                "out: the centripetal and Coriolis accelerations of a tyre that turns. The rotating ring "
                "has them: a belt with radial and tangential motion on the side walls' foundation, in the "
                "frame turning at V/R, under a road footprint fixed in the ground. The centrifugal load "
                "loads the belt with a hoop tension that stiffens it; how much of it the belt carries is "
                f"a tyre's property, the share α = f<sub>b</sub>·α<sub>static</sub>: the belt mass "
                f"fraction f<sub>b</sub> = {ring.effective_belt_mass_fraction:.1f} "
                "(side walls and shoulders hang on radial cords) times "
                f"{ring.static_centrifugal_share:.4f}, so α = {ring.centrifugal_share:.3f}."
            ),
            _p(
                f"The critical speed of the rotating ring is <b>{default_kmh:.0f} km/h</b> over every order "
                f"(α = 0 gives {still_kmh:.0f} km/h; the paper's stationary ring {paper_kmh:.0f} km/h over "
                f"orders 1–9). The share raises it by 1/√(1 − α) = "
                f"{(1 - ring.centrifugal_share) ** -0.5:.3f}, "
                f"{default_kmh - still_kmh:.0f} km/h: the point on which the rotating-ring literature "
                "disagrees with the stationary-ring shortcut, which is the α → 0 limit. A tyre whose belt "
                "carries more of its mass stands later: the shares that put the standing wave at 250 and "
                "300 km/h are shown too."
            ),
            _table(
                [
                    "model",
                    "α",
                    "V<sub>cr</sub>, every order (km/h)",
                    "orders 1–9 (km/h)",
                    "standing wave at 250, 300 km/h",
                ],
                rows,
                cls="key",
            ),
            _figure(
                fig,
                "The rotating ring rolled for real, seen from the ground (negative angles: behind the "
                "contact): time-stepped from rest under the footprint (lines) and its exact steady state "
                "(dots), beside the paper's stationary ring with the load moving round it (black). The "
                "standing wave trails the contact; the larger the belt's share, the higher the speed "
                "it needs.",
            ),
        )
    )
