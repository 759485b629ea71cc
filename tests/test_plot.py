"""Figures: the right axes, labels with units and data (the model's own numbers), non-blank images,
and bad input refused with InvalidParameterError."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

import plot_helpers
import tyre_ring as tr
from conftest import UFF_SAMPLES
from tyre_ring import plot
from tyre_ring import signal as sig
from tyre_ring.errors import InvalidParameterError
from tyre_ring.io import records_from_run
from tyre_ring.pressure import pressure_table

# the fixtures this module shares with test_animate (each module gets its own)
tyre = plot_helpers.tyre
hit_run = plot_helpers.hit_run


@pytest.fixture(scope="module")
def long_run(tyre: tr.Tyre) -> tr.Run:
    """Long enough for resolved spectral peaks; a real hammer's 1 ms half-sine."""
    return tr.simulate(tyre, tr.Hammer(duration=1e-3), duration=0.2, record_every=10)


def non_blank(fig: Figure, path: Path) -> tuple[float, float]:
    """Save, read back: (fraction of non-white pixels, pixel standard deviation)."""
    fig.savefig(path, dpi=50)
    pixels = np.asarray(Image.open(path).convert("L"), dtype=np.float64)
    return float(np.mean(pixels < 245)), float(pixels.std())


def lines_with_gid(fig: Figure, gid: str) -> list[object]:
    return [ln for ax in fig.axes for ln in ax.lines if ln.get_gid() == gid]


# ---- ring_shape -------------------------------------------------------------------------------
def test_ring_shape_draws_the_profile_at_the_element_angles(tyre: tr.Tyre) -> None:
    theta = 2 * np.pi * np.arange(72) / 72
    x = 1e-3 * np.cos(3 * theta)
    fig = plot.ring_shape(x, tyre, exaggeration=20.0, zero_angle_deg=90.0)
    xy = fig.axes[0].lines[0].get_xydata()
    assert xy.shape == (73, 2)
    r = np.hypot(xy[:-1, 0], xy[:-1, 1])
    np.testing.assert_allclose(r, tyre.radius + 20.0 * x, rtol=1e-12)
    # element 0 on top, the index increasing counter-clockwise
    np.testing.assert_allclose(xy[0], [0.0, tyre.radius + 20e-3], atol=1e-12)
    assert xy[18, 0] < 0  # a quarter turn on: on the left
    note = next(t.get_text() for t in fig.axes[0].texts if t.get_gid() == "scale-note")
    assert "×20" in note and "mm" in note


def test_ring_shape_auto_exaggeration_and_marks(tyre: tr.Tyre, tmp_path: Path) -> None:
    x = -2e-3 * np.exp(-(((np.arange(72) - 36) / 4.0) ** 2))
    fig = plot.ring_shape(x, tyre, contact_angle_deg=180.0, contact_width_deg=20.0, rotation="cw")
    r = np.hypot(*fig.axes[0].lines[0].get_xydata()[:-1].T)
    assert math.isclose(np.max(np.abs(r - tyre.radius)), 0.15 * tyre.radius, rel_tol=1e-9)
    assert any(t.get_text() == "contact" for t in fig.axes[0].texts)
    assert any(t.get_text() == "rotation" for t in fig.axes[0].texts)
    frac, std = non_blank(fig, tmp_path / "ring.png")
    assert frac > 0.02 and std > 10


def test_ring_shape_into_a_given_axes(tyre: tr.Tyre) -> None:
    fig = Figure()
    ax = fig.add_subplot()
    assert plot.ring_shape(np.zeros(72), tyre, ax=ax) is fig


@pytest.mark.parametrize(
    ("profile", "match"),
    [
        (np.zeros(71), "71 values but the tyre has 72"),
        (np.zeros((2, 72)), "1-D"),
        (np.full(72, np.nan), "NaN"),
        (["a"] * 72, "numbers"),
    ],
)
def test_ring_shape_refuses_bad_profiles(tyre: tr.Tyre, profile: object, match: str) -> None:
    with pytest.raises(InvalidParameterError, match=match):
        plot.ring_shape(profile, tyre)  # type: ignore[arg-type]


def test_ring_shape_refuses_bad_options(tyre: tr.Tyre) -> None:
    with pytest.raises(InvalidParameterError, match="rotation"):
        plot.ring_shape(np.zeros(72), tyre, rotation="left")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="exaggeration"):
        plot.ring_shape(np.zeros(72), tyre, exaggeration=-1.0)
    with pytest.raises(InvalidParameterError, match="Axes"):
        plot.ring_shape(np.zeros(72), tyre, ax="here")  # type: ignore[arg-type]


# ---- Fig. 1 ---------------------------------------------------------------------------------------
def test_fig1_draws_every_mass_and_the_parameters(tyre: tr.Tyre, tmp_path: Path) -> None:
    fig = plot.fig1_model(tyre)
    ring_ax, zoom_ax = fig.axes
    masses = [ln for ln in ring_ax.lines if ln.get_marker() == "o"]
    assert len(masses) == 1 and len(masses[0].get_xdata()) == tyre.n_elements
    np.testing.assert_allclose(np.hypot(*masses[0].get_xydata().T), tyre.radius)
    spokes = [ln for ln in ring_ax.lines if len(ln.get_xdata()) == 2]
    assert len(spokes) == tyre.n_elements
    texts = " ".join(t.get_text() for t in zoom_ax.texts)
    for symbol in ("$S_f$", "$D_f$", "$S_n$", "$D_n$", "$x_i$", "kN/m", "N·s/m", "D = 0.6 m"):
        assert symbol in texts
    frac, std = non_blank(fig, tmp_path / "fig1.png")
    assert frac > 0.03 and std > 10


def test_fig1_refuses_bad_input(tyre: tr.Tyre) -> None:
    with pytest.raises(InvalidParameterError, match="Tyre"):
        plot.fig1_model("pirelli")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="odd"):
        plot.fig1_model(tyre, sector_elements=4)


# ---- Fig. 2 ---------------------------------------------------------------------------------------
def test_fig2_rings_and_space_time(hit_run: tr.Run, tmp_path: Path) -> None:
    fig = plot.fig2_wave_fronts(hit_run)
    assert len(fig.axes) == 6  # four rings, the diagram, its colour bar
    rings, st_ax, cbar = fig.axes[:4], fig.axes[4], fig.axes[5]
    assert [ax.get_title().startswith("t = ") for ax in rings] == [True] * 4
    assert st_ax.get_xlabel() == "time after the hit [ms]"
    assert st_ax.get_ylabel() == "angle from the hit point [°]"
    assert cbar.get_ylabel() == "radial displacement x [mm]"
    # the colour map is the snapshots, hit point in the middle row, in mm
    image = st_ax.images[0].get_array()
    n = hit_run.tyre.n_elements
    assert image.shape == (n + 1, hit_run.snapshots.shape[0])
    np.testing.assert_allclose(image[n // 2], 1e3 * hit_run.snapshots[:, 0])
    # the front lines run at the run's front speed; the arrivals sit at the run's arrival times
    fronts = [ln for ln in st_ax.lines if ln.get_linestyle() == "--"]
    assert len(fronts) == 2
    t, ang = fronts[0].get_data()
    slope = (ang[1] - ang[0]) / (t[1] - t[0]) * 1e3  # °/s
    assert math.isclose(math.radians(slope) * hit_run.tyre.radius, hit_run.front_speed, rel_tol=1e-9)
    marks = [ln for ln in st_ax.lines if ln.get_marker() == "o"]
    arrival_ms = sorted({round(float(m.get_xdata()[0]), 9) for m in marks})
    assert arrival_ms == sorted({round(1e3 * a, 9) for a in hit_run.arrival_time})
    frac, std = non_blank(fig, tmp_path / "fig2.png")
    assert frac > 0.2 and std > 20


def test_fig2_ring_panels_at_the_asked_times(hit_run: tr.Run) -> None:
    fig = plot.fig2_wave_fronts(hit_run, times_s=[0.004, 0.012])
    assert [ax.get_title() for ax in fig.axes[:2]] == ["t = 4.0 ms", "t = 12.0 ms"]


def test_fig2_refuses_a_run_without_snapshots(tyre: tr.Tyre) -> None:
    run = tr.simulate(tyre, tr.Hammer(), duration=0.002)
    with pytest.raises(InvalidParameterError, match="snapshot_every"):
        plot.fig2_wave_fronts(run)
    with pytest.raises(InvalidParameterError, match="Run"):
        plot.fig2_wave_fronts(np.zeros((10, 72)))  # type: ignore[arg-type]


# ---- Fig. 3 ---------------------------------------------------------------------------------------
def test_fig3_spectra_model_lines_and_nodes(long_run: tr.Run, tmp_path: Path) -> None:
    fig = plot.fig3_spectra(long_run, fmax_hz=300.0)
    assert len(fig.axes) == 4
    assert fig.axes[-1].get_xlabel() == "frequency [Hz]"
    assert all(ax.get_ylabel() == "dB re 1 m/s²" for ax in fig.axes)
    m = tr.modes(long_run.tyre)
    expected = np.sort(m.damped_frequency_hz[m.damped_frequency_hz <= 300.0])
    marked = np.sort([ln.get_xdata()[0] for ln in fig.axes[0].lines if ln.get_linestyle() == ":"])
    np.testing.assert_allclose(marked, expected)
    # the curve is the spectrum of the record, in dB
    fs = 1.0 / (long_run.t[1] - long_run.t[0])
    s = sig.spectrum(long_run.acceleration, fs, method="transient")
    curve = next(ln for ln in fig.axes[2].lines if ln.get_linestyle() == "-")
    keep = s.frequency_hz <= 300.0
    np.testing.assert_allclose(curve.get_xdata(), s.frequency_hz[keep])
    np.testing.assert_allclose(curve.get_ydata(), 20 * np.log10(s.amplitude[keep, 2]), rtol=1e-9)
    # odd orders have nodes at 90° and 270° (cos nθ): marked there, not at 0° or 180°
    nodes = {fig.axes.index(ln.axes): ln.get_xdata() for ln in lines_with_gid(fig, "nodes")}
    assert set(nodes) == {1, 3}
    odd = [m.damped_frequency_hz[m.index_of(n)] for n in (3, 5, 7)]
    for f_odd in odd:
        assert np.min(np.abs(nodes[1] - f_odd)) < 1e-9
    frac, std = non_blank(fig, tmp_path / "fig3.png")
    assert frac > 0.05 and std > 10


def test_fig3_takes_records(long_run: tr.Run) -> None:
    fig = plot.fig3_spectra(records_from_run(long_run))
    assert len(fig.axes) == 4
    assert not any(ln.get_linestyle() == ":" for ln in fig.axes[0].lines)  # no model given


def test_fig3_refuses_bad_input(long_run: tr.Run) -> None:
    with pytest.raises(InvalidParameterError, match="Run or"):
        plot.fig3_spectra(np.zeros((100, 4)))  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="quantity"):
        plot.fig3_spectra(long_run, quantity="jerk")


# ---- Fig. 4 ---------------------------------------------------------------------------------------
def test_fig4_marks_the_correlation_extreme_and_the_half_delay(long_run: tr.Run, tmp_path: Path) -> None:
    fig = plot.fig4_cross_correlation(long_run)
    assert len(fig.axes) == 3
    assert fig.axes[-1].get_xlabel() == "delay after the hit sensor [ms]"
    assert fig.axes[0].get_ylabel() == "correlation [-]"
    fs = 1.0 / (long_run.t[1] - long_run.t[0])
    x = long_run.acceleration
    delays = [ln.get_xdata()[0] for ln in lines_with_gid(fig, "delay")]
    arrivals = [ln.get_xdata()[0] for ln in lines_with_gid(fig, "arrival")]
    max_delay = -fig.axes[-1].get_xlim()[0] * 1e-3
    for k, c in enumerate((1, 2, 3)):
        d = sig.cross_correlation_delay(x[:, 0], x[:, c], fs, max_delay_s=max_delay)
        assert math.isclose(delays[k], 1e3 * d.delay_s, rel_tol=1e-12)
    assert math.isclose(arrivals[1], 1e3 * long_run.half_delay, rel_tol=1e-12)  # the opposite point
    frac, std = non_blank(fig, tmp_path / "fig4.png")
    assert frac > 0.05 and std > 10


def test_fig4_refuses_bad_input(long_run: tr.Run) -> None:
    with pytest.raises(InvalidParameterError, match="reference"):
        plot.fig4_cross_correlation(long_run, reference=7)
    with pytest.raises(InvalidParameterError, match="max_delay_s"):
        plot.fig4_cross_correlation(long_run, max_delay_s=-1.0)


# ---- Fig. 5 ---------------------------------------------------------------------------------------
def test_fig5_marks_the_first_arrivals(hit_run: tr.Run, tmp_path: Path) -> None:
    fig = plot.fig5_time_records(hit_run)
    assert len(fig.axes) == 4
    assert fig.axes[-1].get_xlabel() == "time after the hit [ms]"
    assert all(ax.get_ylabel() == "a [m/s²]" for ax in fig.axes)
    arrivals = [ln.get_xdata()[0] for ln in lines_with_gid(fig, "arrival")]
    np.testing.assert_allclose(arrivals, 1e3 * hit_run.arrival_time, rtol=1e-12)
    assert math.isclose(arrivals[2], 1e3 * hit_run.half_delay, rel_tol=1e-12)
    record = next(ln for ln in fig.axes[1].lines if ln.get_linestyle() == "-" and len(ln.get_xdata()) > 2)
    shown = hit_run.t <= fig.axes[-1].get_xlim()[1] * 1e-3 + 1e-12
    np.testing.assert_allclose(record.get_ydata(), hit_run.acceleration[shown, 1])
    frac, std = non_blank(fig, tmp_path / "fig5.png")
    assert frac > 0.05 and std > 10


def test_fig5_displacement_in_mm_and_records(hit_run: tr.Run) -> None:
    fig = plot.fig5_time_records(hit_run, quantity="displacement")
    assert fig.axes[0].get_ylabel() == "x [mm]"
    rec_fig = plot.fig5_time_records(records_from_run(hit_run, "displacement"))
    assert rec_fig.axes[0].get_ylabel() == "x [mm]"
    arrivals = [ln.get_xdata()[0] for ln in lines_with_gid(rec_fig, "arrival")]
    # the signal module's arrivals on the displacement records: the kernel's definition, to a step
    step_ms = 1e3 * (hit_run.t[1] - hit_run.t[0])
    np.testing.assert_allclose(arrivals, 1e3 * hit_run.arrival_time, atol=step_ms)


def test_fig5_refuses_bad_input(hit_run: tr.Run) -> None:
    with pytest.raises(InvalidParameterError, match="t_max_s"):
        plot.fig5_time_records(hit_run, t_max_s=-1.0)


# ---- Table 1 --------------------------------------------------------------------------------------
def test_table1_is_the_model_beside_the_paper(tyre: tr.Tyre, tmp_path: Path) -> None:
    fig = plot.table1(tyre)
    ax, tab_ax = fig.axes
    assert ax.get_xlabel() == "order n (waves round the tyre)"
    assert ax.get_ylabel() == "wave speed V_n [km/h]"
    rows = tr.wave_speed_table(tyre)
    model, paper, critical = ax.lines[0], ax.lines[1], ax.lines[2]
    np.testing.assert_allclose(model.get_ydata(), [r.wave_speed_kmh for r in rows])
    np.testing.assert_allclose(paper.get_ydata(), [r[2] for r in plot.PAPER_TABLE1])
    assert math.isclose(critical.get_ydata()[0], 3.6 * tr.critical_speed(tyre), rel_tol=1e-12)
    cells = tab_ax.tables[0].get_celld()
    assert cells[(0, 2)].get_text().get_text() == "model\nf [Hz]"
    assert cells[(4, 1)].get_text().get_text() == "135.8"  # the paper's order 4
    assert cells[(4, 2)].get_text().get_text() == f"{rows[3].frequency_hz:.1f}"
    frac, std = non_blank(fig, tmp_path / "table1.png")
    assert frac > 0.03 and std > 10


def test_table1_into_an_axes_and_bad_orders(tyre: tr.Tyre) -> None:
    fig = Figure()
    ax = fig.add_subplot()
    assert plot.table1(tyre, ax=ax, paper=False) is fig
    assert len(fig.axes) == 1 and len(ax.lines) == 2
    with pytest.raises(InvalidParameterError):
        plot.table1(tyre, orders=[0])


# ---- identification -------------------------------------------------------------------------------
def test_identification_fit_shows_peaks_residuals_alternatives(tmp_path: Path) -> None:
    peaks = [82.0, 114.0, 136.0, 160.0, 186.0, 216.0]
    fit = tr.identify(peaks, diameter=0.6)
    fig = plot.identification_fit(fit, peaks[::-1])
    ax, res_ax = fig.axes
    assert ax.get_ylabel() == "frequency [Hz]" and res_ax.get_ylabel() == "residual [Hz]"
    measured = next(ln for ln in ax.lines if ln.get_label() == "measured peaks")
    np.testing.assert_allclose(measured.get_xdata(), fit.orders)
    np.testing.assert_allclose(measured.get_ydata(), sorted(peaks))
    heights = [p.get_height() for p in res_ax.patches]
    np.testing.assert_allclose(heights, fit.residual_hz)
    alternatives = [ln for ln in ax.lines if str(ln.get_label()).startswith("alternative")]
    assert len(alternatives) == min(4, len(fit.alternatives)) > 0
    frac, std = non_blank(fig, tmp_path / "ident.png")
    assert frac > 0.03 and std > 10


def test_identification_fit_refuses_a_count_mismatch() -> None:
    fit = tr.identify([82.2, 95.4, 114.6], diameter=0.6, orders=[1, 2, 3])
    with pytest.raises(InvalidParameterError, match="2 frequencies but the identification assigned 3"):
        plot.identification_fit(fit, [82.2, 95.4])
    with pytest.raises(InvalidParameterError, match=r"tr\.identify"):
        plot.identification_fit("fit", [82.2])  # type: ignore[arg-type]


# ---- mode shapes ----------------------------------------------------------------------------------
def test_mode_shapes_have_n_waves(tyre: tr.Tyre, tmp_path: Path) -> None:
    fig = plot.mode_shapes(tyre, [2, 3, 4, 5], ncols=2)
    assert len(fig.axes) == 4
    m = tr.modes(tyre)
    for ax, n in zip(fig.axes, (2, 3, 4, 5), strict=True):
        assert ax.get_title().startswith(f"n = {n}: {m.frequency_hz[m.index_of(n)]:.1f} Hz")
        r = np.hypot(*ax.lines[0].get_xydata()[:-1].T) - tyre.radius
        crossings = np.count_nonzero(np.signbit(r) != np.signbit(np.roll(r, 1)))
        assert crossings == 2 * n
    frac, std = non_blank(fig, tmp_path / "modes.png")
    assert frac > 0.03 and std > 10
    with pytest.raises(InvalidParameterError, match="empty"):
        plot.mode_shapes(tyre, [])


# ---- rolling: Fig. 6, the response against speed, the critical speed against pressure ----------
@pytest.fixture(scope="module")
def waves(tyre: tr.Tyre) -> list[tr.SteadyWave]:
    return [tr.steady_wave(tyre, v / 3.6) for v in (150.0, 230.0)]


def test_fig6_draws_the_steady_wave_in_the_load_frame(
    tyre: tr.Tyre, waves: list[tr.SteadyWave], tmp_path: Path
) -> None:
    below, above = waves
    fig = plot.fig6_steady_wave(above, tyre, exaggeration=2.0)
    ax = fig.axes[0]
    xy = ax.lines[0].get_xydata()
    # the model's profile at the element angles, contact centre (element 0) at the bottom
    np.testing.assert_allclose(np.hypot(*xy[:-1].T), tyre.radius + 2.0 * above.profile, rtol=1e-12)
    assert xy[0, 0] == pytest.approx(0.0, abs=1e-12) and xy[0, 1] < 0
    assert xy[1, 0] > 0  # increasing θ (the direction the load moves, "ahead") is to the right
    texts = {t.get_text() for t in ax.texts}
    assert {"contact", "rotation", "travel", "behind", "ahead"} <= texts
    title = ax.get_title()
    assert "230 km/h, above the critical 196 km/h" in title and "order 4" in title
    assert "no standing wave" in plot.fig6_steady_wave(below, tyre).axes[0].get_title()
    frac, std = non_blank(fig, tmp_path / "fig6.png")
    assert frac > 0.02 and std > 10
    with pytest.raises(InvalidParameterError, match="SteadyWave"):
        plot.fig6_steady_wave(above.profile, tyre)  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="the tyre has 71"):
        plot.fig6_steady_wave(above, tyre.with_elements(71))


def test_steady_wave_profiles_show_the_run_settled_on_the_wave(
    tyre: tr.Tyre, waves: list[tr.SteadyWave], tmp_path: Path
) -> None:
    run = tr.simulate(
        tyre, tr.MovingLoad(230 / 3.6, mode="force"), duration=0.3, snapshot_every=500, record_every=10_000
    )
    fig = plot.steady_wave_profiles(waves, runs=[None, run])
    ax = fig.axes[0]
    steady = lines_with_gid(fig, "steady")
    assert len(steady) == 2 and len(lines_with_gid(fig, "run")) == 1
    x_deg, y_mm = steady[1].get_xydata().T
    np.testing.assert_allclose(y_mm, 1e3 * waves[1].evaluate(np.radians(x_deg)), rtol=1e-12)
    a_run, x_run = lines_with_gid(fig, "run")[0].get_xydata().T
    assert np.max(np.abs(x_run - 1e3 * waves[1].evaluate(np.radians(a_run)))) < 0.1 * 1e3 * waves[1].amplitude
    assert ax.get_ylabel() == "radial displacement x [mm]" and "[°]" in ax.get_xlabel()
    frac, _ = non_blank(fig, tmp_path / "profiles.png")
    assert frac > 0.02
    with pytest.raises(InvalidParameterError, match="one run per wave"):
        plot.steady_wave_profiles(waves, runs=[run])


def test_speed_response_is_the_sweep(tyre: tr.Tyre, tmp_path: Path) -> None:
    sweep = tr.speed_sweep(tyre, np.arange(100.0, 301.0, 2.0) / 3.6)
    fig = plot.speed_response(sweep, tyre=tyre)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "rolling speed [km/h]" and ax.get_ylabel() == "amplitude [mm]"
    (amp,) = lines_with_gid(fig, "amplitude")
    np.testing.assert_allclose(amp.get_xdata(), 3.6 * sweep.speeds)
    np.testing.assert_allclose(amp.get_ydata(), 1e3 * sweep.amplitude)
    (behind,) = lines_with_gid(fig, "behind")
    np.testing.assert_allclose(behind.get_ydata(), 1e3 * sweep.amplitude_behind)
    v_cr = [ln.get_xdata()[0] for ln in ax.lines if ln.get_linestyle() == "--"]
    assert v_cr == [pytest.approx(3.6 * tr.critical_speed(tyre))]
    (onset,) = lines_with_gid(fig, "onset")
    assert onset.get_xdata()[0] == pytest.approx(3.6 * sweep.onset_speed)
    labels = {t.get_text() for t in ax.texts if t.get_gid() == "order-label"}
    assert "n = 4" in labels and "n = 3" in labels  # the humps at 230 and 259 km/h
    (top,) = ax.child_axes  # the wave speeds V_n of the orders, where each one resonates
    assert top.get_xlabel() == "wave speed V_n of order n"
    rows = [r for r in tr.wave_speed_table(tyre, range(2, 10)) if r.wave_speed_kmh <= 300]
    np.testing.assert_allclose(top.get_xticks(), [r.wave_speed_kmh for r in rows])
    frac, std = non_blank(fig, tmp_path / "speed.png")
    assert frac > 0.02 and std > 10
    with pytest.raises(InvalidParameterError, match="SpeedSweep"):
        plot.speed_response([1.0, 2.0])  # type: ignore[arg-type]


def test_critical_speed_vs_pressure_is_the_model(tyre: tr.Tyre, tmp_path: Path) -> None:
    pressures = [2.5e5, 1.5e5, 2.0e5]  # drawn from the lowest pressure up
    fig = plot.critical_speed_vs_pressure(pressure_table(tyre, pressures))
    pressures.sort()
    ax_v, ax_t = fig.axes[:2]
    assert ax_v.get_xlabel() == "inflation pressure [MPa]" and ax_v.get_ylabel() == "speed [km/h]"
    assert ax_t.get_ylabel() == "hammer half delay T [ms]"
    (crit,) = lines_with_gid(fig, "critical")
    np.testing.assert_allclose(crit.get_xdata(), [0.15, 0.2, 0.25])
    expected = [3.6 * tr.critical_speed(tyre.at_pressure(p)) for p in pressures]
    np.testing.assert_allclose(crit.get_ydata(), expected, rtol=1e-12)
    (half,) = lines_with_gid(fig, "half-delay")
    delays = [
        1e3 * tr.simulate(tyre.at_pressure(p), tr.Hammer(), duration=0.06, sensors=[36]).half_delay
        for p in pressures
    ]
    np.testing.assert_allclose(half.get_ydata(), delays, rtol=1e-9)
    assert np.all(np.diff(crit.get_ydata()) > 0) and np.all(np.diff(half.get_ydata()) < 0)
    assert len(lines_with_gid(fig, "paper")) == 2  # the paper's 14-17 ms and what it implies
    frac, std = non_blank(fig, tmp_path / "pressure.png")
    assert frac > 0.02 and std > 10
    with pytest.raises(InvalidParameterError, match="pressure_table"):
        plot.critical_speed_vs_pressure(tyre)  # type: ignore[arg-type]  # the table, not the tyre


def test_measured_spectra_mark_the_peaks_analyze_found(tmp_path: Path) -> None:
    from tyre_ring.cli_analyze import analyze_records
    from tyre_ring.io import read_records

    recs = read_records(UFF_SAMPLES / "meas_point_1.txt")
    out = analyze_records(recs)
    fig = plot.measured_spectra(recs, out)
    (peaks,) = lines_with_gid(fig, "peaks")
    np.testing.assert_allclose(peaks.get_xdata(), out["peaks_hz"][0])
    assert fig.axes[-1].get_xlabel() == "frequency [Hz]" and fig.axes[0].get_ylabel().startswith("dB re 1")
    frac, std = non_blank(fig, tmp_path / "measured.png")
    assert frac > 0.01 and std > 5
    with pytest.raises(InvalidParameterError, match="Records"):
        plot.measured_spectra(np.zeros(10), out)  # type: ignore[arg-type]


# ---- the package: every name of the former module, and animate on public helpers only ------------
FORMER_NAMES = (
    "COLORS NODE_DROP_DB PAPER_PEAKS_HZ PAPER_TABLE1 PressureRow auto_exaggeration "
    "critical_speed_vs_pressure "
    "fig1_model fig2_wave_fronts fig3_spectra fig4_cross_correlation fig5_time_records fig6_steady_wave "
    "identification_fit measured_spectra mode_shapes patch_width_deg pressure_table ring_shape space_time "
    "speed_response steady_wave_profiles table1"
).split()


def test_the_package_keeps_every_name_of_the_former_module() -> None:
    import tyre_ring.pressure

    missing = [n for n in FORMER_NAMES if not hasattr(plot, n)]
    assert missing == []
    assert set(plot.__all__) >= set(FORMER_NAMES) and all(hasattr(plot, n) for n in plot.__all__)
    assert plot.pressure_table is tyre_ring.pressure.pressure_table


def test_animate_and_the_families_import_no_private_name_of_another_module() -> None:
    import ast

    package = Path(plot.__file__).parent
    for path in [package.parent / "animate.py", *sorted(package.glob("*.py"))]:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level:
                private = [a.name for a in node.names if a.name.startswith("_")]
                assert private == [], f"{path.name} imports {private} from {node.module}"
