"""Figures of the ring tyre: the paper's Figs. 1-5 and Table 1, mode shapes, identification fits.

Every function takes the project's own objects (a :class:`~tyre_ring.model.Tyre`, a
:class:`~tyre_ring.simulate.Run`, :class:`~tyre_ring.io.Records`, an
:class:`~tyre_ring.identify.Identification`) and returns a :class:`matplotlib.figure.Figure`. The
figures are built on :class:`~matplotlib.figure.Figure` directly, never through ``pyplot``: nothing
is shown, no global figure list grows, and any backend (Agg on a server) works. Save with
``fig.savefig("fig2.png")``.

The figures take results, never run a simulation: the pressure figure takes the table of
:func:`tyre_ring.pressure.pressure_table`. One sub-module per family: :mod:`~tyre_ring.plot.style`
(palette, fonts, figure factory), :mod:`~tyre_ring.plot.ring` (ring pictures: Fig. 1, any shape, mode
shapes), :mod:`~tyre_ring.plot.time_domain` (Figs. 2 and 5, space-time), :mod:`~tyre_ring.plot.spectra`
(Figs. 3 and 4, measured spectra), :mod:`~tyre_ring.plot.modal` (Table 1, identification),
:mod:`~tyre_ring.plot.rolling` (Fig. 6, speed response, pressure) and :mod:`~tyre_ring.plot.rotating`
(the rotating ring against the stationary one); every name is re-exported here.

Conventions: element i sits at ring angle θ_i = 2πi/N; on the page, element 0 is at the top
(``zero_angle_deg=90``) and the index increases counter-clockwise. Radial displacements are
exaggerated on ring pictures (the factor is written on the panel); axes carry SI units except where
the paper's own units read better (ms, mm, km/h, dB), always named in the label.

Example:
    >>> import tyre_ring as tr
    >>> from tyre_ring import plot
    >>> fig = plot.table1(tr.Tyre.preset("pirelli-175-70-r13"))
    >>> fig.axes[0].get_ylabel()
    'wave speed V_n [km/h]'
"""

from __future__ import annotations

from .._extras import needs
from ..paper import MEASURED_PEAKS_HZ as PAPER_PEAKS_HZ
from ..paper import TABLE1 as PAPER_TABLE1
from ..pressure import PressureRow, PressureTable, pressure_table

with needs("plot", "tyre_ring.plot (figures, --plot)"):
    from .modal import identification_fit, table1
    from .ring import (
        Rotation,
        circle_xy,
        draw_contact,
        draw_hammer,
        draw_rotation,
        draw_travel,
        fig1_model,
        mode_shapes,
        page_angles,
        patch_width_deg,
        ring_axes,
        ring_shape,
        ring_xy,
        road_distance,
    )
    from .rolling import critical_speed_vs_pressure, fig6_steady_wave, speed_response, steady_wave_profiles
    from .rotating import plot_rotating_comparison, plot_rotating_rolling
    from .spectra import NODE_DROP_DB, fig3_spectra, fig4_cross_correlation, identified_frfs, measured_spectra
    from .style import COLORS, EXCURSION, FONT_SIZE, RIM_FRACTION, SMALL_FONT_SIZE, auto_exaggeration
    from .time_domain import fig2_wave_fronts, fig5_time_records, space_time

__all__ = [
    "COLORS",
    "EXCURSION",
    "FONT_SIZE",
    "NODE_DROP_DB",
    "PAPER_PEAKS_HZ",
    "PAPER_TABLE1",
    "RIM_FRACTION",
    "SMALL_FONT_SIZE",
    "PressureRow",
    "PressureTable",
    "Rotation",
    "auto_exaggeration",
    "circle_xy",
    "critical_speed_vs_pressure",
    "draw_contact",
    "draw_hammer",
    "draw_rotation",
    "draw_travel",
    "fig1_model",
    "fig2_wave_fronts",
    "fig3_spectra",
    "fig4_cross_correlation",
    "fig5_time_records",
    "fig6_steady_wave",
    "identification_fit",
    "identified_frfs",
    "measured_spectra",
    "mode_shapes",
    "page_angles",
    "patch_width_deg",
    "plot_rotating_comparison",
    "plot_rotating_rolling",
    "pressure_table",
    "ring_axes",
    "ring_shape",
    "ring_xy",
    "road_distance",
    "space_time",
    "speed_response",
    "steady_wave_profiles",
    "table1",
]
