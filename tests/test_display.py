"""Results that read as results: text tables and summaries, their HTML for notebooks, conversions."""

from __future__ import annotations

import json

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring._display import MAX_ROWS, html_table, text_table


def test_a_long_table_is_elided_in_the_middle() -> None:
    rows = [[k, float(k) / 10] for k in range(100)]
    text = text_table(["k", "x"], rows, formats=["d", ".1f"])
    lines = text.splitlines()
    assert len(lines) == 1 + MAX_ROWS + 1
    assert lines[1].split() == ["0", "0.0"] and lines[-1].split() == ["99", "9.9"]
    assert f"{100 - MAX_ROWS} more rows" in text
    html = html_table(["k", "x"], rows, formats=["d", ".1f"])
    assert html.count("<tr>") == 1 + MAX_ROWS + 1  # header, shown rows, the elision row
    assert "<td>99</td>" in html and "<td>50</td>" not in html


def test_cells_without_a_value_show_a_dash_and_text_is_escaped() -> None:
    text = text_table(["a", "b"], [[None, float("nan")]])
    assert text.splitlines()[1].split() == ["–", "–"]
    assert "&lt;b&gt;" in html_table(["<b>"], [["x"]])


def test_modes_print_as_the_papers_table(preset: tr.Tyre) -> None:
    m = tr.modes(preset)
    text = repr(m)
    assert str(m) == text
    k = m.index_of(4)
    row = next(line for line in text.splitlines() if line.split()[:1] == ["4"])
    cells = row.split()
    assert float(cells[2]) == pytest.approx(m.frequency_hz[k], abs=0.005)
    assert float(cells[5]) == pytest.approx(3.6 * m.wave_speed[k], abs=0.05)
    assert len(text.splitlines()) < 30  # 37 modes, the middle elided
    html = m._repr_html_()
    assert html.startswith('<div class="tyre-ring">') and "<table" in html and "wave speed km/h" in html


def test_modes_to_dataframe_keeps_values_and_units(preset: tr.Tyre) -> None:
    pytest.importorskip("pandas")
    m = tr.modes(preset)
    df = m.to_dataframe()
    assert list(df.columns) == list(tr.Modes.COLUMNS)
    np.testing.assert_array_equal(df["order"].to_numpy(), m.order)
    np.testing.assert_array_equal(df["frequency_hz"].to_numpy(), m.frequency_hz)
    np.testing.assert_allclose(df["wave_speed_kmh"].to_numpy(), 3.6 * m.wave_speed)


def test_steady_wave_and_speed_sweep_summaries(preset: tr.Tyre) -> None:
    wave = tr.steady_wave(preset, 230 / 3.6)
    text = repr(wave)
    assert "standing wave   yes" in text and "dominant order  4" in text
    assert f"{1e3 * wave.amplitude:.3f} mm" in text
    assert "<table" in wave._repr_html_()
    sweep = tr.speed_sweep(preset, np.array([150.0, 230.0]) / 3.6)
    lines = repr(sweep).splitlines()
    assert lines[0].startswith("SpeedSweep: critical speed 195.9 km/h")
    assert lines[2].split() == [
        "150.0",
        "no",
        str(sweep.dominant_order[0]),
        f"{1e3 * sweep.amplitude[0]:.3f}",
    ]
    assert lines[3].split()[:3] == ["230.0", "yes", "4"]


def _measurement(preset: tr.Tyre) -> tr.io.Records:
    run = tr.simulate(preset, tr.Hammer(element=0), duration=0.05)
    return tr.measure.virtual_measurement(run, 4096.0)


def test_records_print_a_summary_with_each_channel_and_its_unit(preset: tr.Tyre) -> None:
    recs = _measurement(preset)
    text = repr(recs)
    assert str(recs) == text
    lines = text.splitlines()
    assert lines[0] == "Records: 5 time records"
    assert "source       virtual measurement" in text and "sample rate  4096 Hz" in text
    n = len(recs[0])
    assert f"length       {n} samples, {n / 4096:.4g} s" in text
    rows = {line.strip().rsplit(None, 3)[0]: line.split()[-3:] for line in lines[5:]}
    assert rows["element 18"] == ["m/s^2", "18", str(n)]
    assert rows["hammer force"] == ["N", "0", str(n)]
    html = recs._repr_html_()
    assert html.count("<table") == 2 and "<td>hammer force</td>" in html and "4096 Hz" in html


def test_records_of_many_channels_or_kinds_stay_short() -> None:
    many = tr.io.Records.from_array(np.zeros((8, 100)), 100.0, unit="m")
    assert "more rows" in repr(many) and len(repr(many).splitlines()) < 30
    f = np.arange(4.0)
    mixed = tr.io.Records(
        [
            tr.io.Record("H <1>", f, np.ones(4) * 1j, kind="frf", unit="m/N", abscissa_unit="Hz"),
            tr.io.Record("coherence", f[:3], np.ones(3), kind="coherence", abscissa_unit="Hz"),
        ]
    )
    text = repr(mixed)
    assert text.splitlines()[0] == "Records: 2 records (coherence, frf)" and "not shared" in text
    assert "H &lt;1&gt;" in mixed._repr_html_()


def test_time_records_to_xarray_and_back_keep_values_units_and_nodes(preset: tr.Tyre) -> None:
    pytest.importorskip("xarray")
    recs = _measurement(preset)
    da = recs.to_xarray()
    assert da.dims == ("time", "channel") and da.name == "records"  # m/s^2 and N: no one quantity
    assert da["time"].attrs["units"] == "s" and "units" not in da.attrs
    assert da.attrs == {"kind": "time", "source": "virtual measurement"}
    assert list(da["channel"].values) == list(recs.names)
    assert list(da["unit"].values) == list(recs.units)
    assert da["node"].values.tolist() == [0, 18, 36, 54, 0]
    np.testing.assert_array_equal(da.values, recs.stack())
    np.testing.assert_array_equal(da["time"].values, recs.abscissa)
    back = tr.io.Records.from_xarray(da)
    assert (back.names, back.units, back.kinds, back.source) == (
        recs.names,
        recs.units,
        recs.kinds,
        recs.source,
    )
    assert [r.node for r in back] == [r.node for r in recs]
    assert back.fs_hz == recs.fs_hz
    np.testing.assert_array_equal(back.stack(), recs.stack())
    sensors = recs.select(unit="m/s^2").to_xarray()
    assert sensors.name == "acceleration" and sensors.attrs["units"] == "m/s^2"


def test_frequency_records_to_xarray_keep_complex_values_and_reference() -> None:
    pytest.importorskip("xarray")
    f = np.linspace(0.0, 500.0, 11)
    h = np.exp(1j * f / 100.0)
    recs = tr.io.Records(
        [
            tr.io.Record(
                f"H {k}",
                f,
                (k + 1) * h,
                kind="frf",
                unit="(m/s^2)/N",
                abscissa_unit="Hz",
                node=k,
                reference="hammer",
            )
            for k in range(2)
        ],
        source="hits.uff",
    )
    da = recs.to_xarray()
    assert da.dims == ("frequency", "channel") and da["frequency"].attrs["units"] == "Hz"
    assert da.attrs["kind"] == "frf" and da.attrs["units"] == "(m/s^2)/N"
    np.testing.assert_array_equal(da.sel(channel="H 1").values, 2 * h)
    back = tr.io.Records.from_xarray(da)
    assert back.kinds == ("frf", "frf") and back[1].reference == "hammer" and back[1].node == 1
    assert back[0].abscissa_unit == "Hz" and back[0].is_complex
    np.testing.assert_array_equal(back.stack(), recs.stack())


def test_records_that_do_not_stack_are_refused_by_to_xarray() -> None:
    pytest.importorskip("xarray")
    recs = tr.io.Records(
        [tr.io.Record("a", [0.0, 1.0], [1.0, 2.0]), tr.io.Record("b", [0.0, 1.0, 2.0], [1.0, 2.0, 3.0])]
    )
    with pytest.raises(tr.InvalidParameterError, match="different lengths"):
        recs.to_xarray()
    with pytest.raises(tr.InvalidParameterError, match="channel"):
        tr.io.Records.from_xarray(np.zeros(3))


# ---- runs, batches and tyres ------------------------------------------------------------------------
def test_a_run_prints_what_was_run_and_what_it_holds(preset: tr.Tyre) -> None:
    run = tr.simulate(preset, tr.Hammer(element=0, duration=1e-3), duration=0.03, snapshot_every=100)
    text = repr(run)
    assert str(run) == text
    lines = text.splitlines()
    assert lines[0] == "Run: hammer on element 0, 0.01 N s, 1 ms pulse, on pirelli-175-70-r13 (72 elements)"
    fields = {line[:20].strip(): line[20:].strip() for line in lines[1:]}
    assert fields["integrator"] == "symplectic_euler"
    assert fields["dt"] == f"{1e6 * run.dt:.4g} µs"
    assert fields["duration"] == f"{1e3 * run.n_steps * run.dt:.4g} ms ({run.n_steps} steps)"
    assert fields["sensors"] == "0, 18, 36, 54"
    assert fields["half delay"] == f"{1e3 * run.half_delay:.4g} ms"
    assert fields["front speed"] == f"{3.6 * run.front_speed:.4g} km/h"
    size = (run.displacement.nbytes + run.velocity.nbytes + run.acceleration.nbytes) / 1e3
    assert (
        fields["recorded"] == f"displacement, velocity, acceleration: {run.t.size} × 4 each ({size:.3g} kB)"
    )
    assert fields["snapshots"].startswith(f"{run.snapshot_t.size} × 72 ")
    html = run._repr_html_()
    assert "<table" in html and "<td>symplectic_euler</td>" in html


def test_a_rolling_run_says_so_and_shows_no_hammer_figures(preset: tr.Tyre) -> None:
    run = tr.simulate(preset, tr.MovingLoad(speed=40.0), duration=0.01, record=["displacement"])
    text = repr(run)
    assert text.splitlines()[0].startswith("Run: moving load at 144.0 km/h (prescribed)")
    assert "half delay" not in text
    assert any(
        line.split() == ["recorded", "displacement:", "501", "×", "4", "(16", "kB)"]
        for line in text.splitlines()
    )


def test_a_batch_prints_its_varied_parameters_and_a_row_per_tyre(preset: tr.Tyre) -> None:
    s_n = preset.s_n * np.array([0.8, 1.0, 1.25])
    runs = tr.simulate_batch(tr.TyreBatch.from_tyre(preset, s_n=s_n), tr.Hammer(), duration=0.03)
    lines = repr(runs).splitlines()
    assert lines[0] == "BatchRun: 3 tyres of 72 elements, hammer on element 0, 0.01 N s, ideal impulse"
    assert f"  varied s_n   {s_n.min():.4g} to {s_n.max():.4g} N/m" in lines
    header = lines.index("tyre        s_n  half delay ms  front speed km/h")
    for k, line in enumerate(lines[header + 1 :]):
        assert line.split() == [
            str(k),
            f"{s_n[k]:.4g}",
            f"{1e3 * runs.half_delay[k]:.4g}",
            f"{3.6 * runs.front_speed[k]:.4g}",
        ]
    html = runs._repr_html_()
    assert html.count("<table") == 2 and "varied s_n" in html


def test_run_to_xarray_shares_the_arrays_and_names_every_unit(preset: tr.Tyre, tmp_path) -> None:
    xr = pytest.importorskip("xarray")
    run = tr.simulate(preset, tr.Hammer(element=0), duration=0.02, sensors=[0, 36], snapshot_every=100)
    ds = run.to_xarray()
    assert ds["acceleration"].dims == ("time", "sensor")
    for name in ("displacement", "velocity", "acceleration"):
        assert np.shares_memory(ds[name].values, getattr(run, name))  # a view, no copy
        assert ds[name].attrs["units"] == tr.units.UNITS[name]
    np.testing.assert_array_equal(ds["time"].values, run.t)
    assert ds["time"].attrs["units"] == "s" and ds["sensor"].values.tolist() == [0, 36]
    np.testing.assert_allclose(ds["angle"].values, [0.0, np.pi])
    assert float(ds["half_delay_ms"]) == 1e3 * run.half_delay and ds["half_delay_ms"].attrs["units"] == "ms"
    assert float(ds["front_speed_kmh"]) == 3.6 * run.front_speed
    np.testing.assert_array_equal(ds["arrival_time_ms"].values, 1e3 * run.arrival_time)
    np.testing.assert_array_equal(ds["snapshots"].values, run.snapshots)
    np.testing.assert_array_equal(ds["snapshot_time"].values, run.snapshot_t)
    assert tr.Tyre.from_dict(json.loads(ds.attrs["tyre"])) == preset
    excitation = json.loads(ds.attrs["excitation"])
    assert excitation.pop("type") == "Hammer" and tr.Hammer(**excitation) == run.excitation
    assert (ds.attrs["integrator"], ds.attrs["dt_s"], ds.attrs["n_steps"]) == (
        run.integrator,
        run.dt,
        run.n_steps,
    )
    # the same names and units after a trip through Zarr, as the sweep's results are stored
    ds.to_zarr(tmp_path / "run.zarr", consolidated=False)
    back = xr.open_zarr(tmp_path / "run.zarr", consolidated=False)
    assert back["displacement"].attrs["units"] == "m" and back["time"].attrs["units"] == "s"
    np.testing.assert_array_equal(back["displacement"].values, run.displacement)


def test_batch_to_xarray_puts_the_varied_parameters_on_the_batch_dimension(preset: tr.Tyre) -> None:
    pytest.importorskip("xarray")
    s_n = preset.s_n * np.array([0.8, 1.25])
    mass = np.full((2, 72), preset.mass)
    mass[1, 10] *= 1.5  # a heavy valve side on the second tyre
    runs = tr.simulate_batch(tr.TyreBatch.from_tyre(preset, s_n=s_n, mass=mass), tr.Hammer(), duration=0.02)
    ds = runs.to_xarray()
    assert ds["displacement"].dims == ("batch", "time", "sensor")
    np.testing.assert_array_equal(ds["s_n"].values, s_n)
    assert ds["s_n"].dims == ("batch",) and ds["s_n"].attrs["units"] == "N/m"
    assert ds["mass"].dims == ("batch", "element") and ds["mass"].attrs["units"] == "kg"
    np.testing.assert_array_equal(ds["mass"].values, mass)
    np.testing.assert_array_equal(ds["half_delay_ms"].values, 1e3 * runs.half_delay)
    one = runs[1].to_xarray()
    assert float(one["s_n"]) == s_n[1] and "batch" not in one.dims
    assert tr.Tyre.from_dict(json.loads(one.attrs["tyre"])) == runs[1].tyre
    # a batch of listed tyres: the parameters that differ are found
    listed = tr.simulate_batch([preset, preset.replace(d_f=2.0)], tr.Hammer(), duration=0.01)
    assert list(listed.varied()) == ["d_f"]
    np.testing.assert_array_equal(listed.to_xarray()["d_f"].values, [preset.d_f, 2.0])


def test_moving_loads_per_tyre_give_a_speed_coordinate_and_the_road_force(preset: tr.Tyre) -> None:
    pytest.importorskip("xarray")
    loads = [tr.MovingLoad(speed=40.0, mode="penalty"), tr.MovingLoad(speed=60.0, mode="penalty")]
    runs = tr.simulate_batch([preset, preset], loads, duration=0.01, record=["displacement"])
    ds = runs.to_xarray()
    np.testing.assert_allclose(ds["speed_kmh"].values, [144.0, 216.0])
    assert ds["speed_kmh"].attrs["units"] == "km/h"
    assert set(ds.data_vars) == {"displacement", "load_angle", "contact_force", "stability_limit"}
    np.testing.assert_array_equal(ds["contact_force"].values, runs.contact_force)
    assert ds["contact_force"].attrs["units"] == "N" and ds["load_angle"].attrs["units"] == "rad"
    assert [e["speed"] for e in json.loads(ds.attrs["excitation"])] == [40.0, 60.0]


def test_a_tyre_prints_its_parameters_with_units_and_draws_its_ring(preset: tr.Tyre) -> None:
    text = repr(preset)
    assert text.startswith("Tyre(name='pirelli-175-70-r13', n_elements=72, diameter=0.6 m, mass=0.05 kg, ")
    assert f"s_n={preset.s_n:.6g} N/m" in text and f"d_n={preset.d_n:.6g} N s/m" in text
    html = preset._repr_html_()
    assert "<svg" in html and html.count("<circle") == 1 + 72 and "(uniform)" in html
    mass = np.full(72, preset.mass)
    mass[[5, 40]] = 0.08
    odd = preset.replace(mass=mass)
    assert f"mass={preset.mass:.4g}..0.08 kg" in repr(odd)
    html = odd._repr_html_()
    assert "(2 elements differ)" in html and html.count('fill="#c0392b"') == 2


def test_one_vocabulary_of_names_and_units() -> None:
    from tyre_ring import sweep
    from tyre_ring.io import QUANTITY_UNITS

    units = tr.units.UNITS
    assert {k: v for k, v in sweep.UNITS.items()} == {k: units[k] for k in sweep.UNITS}
    for analysis in sweep.ANALYSES.values():
        for name, (unit, _) in analysis["outputs"].items():
            if name in units:
                assert units[name] == unit, name
    assert all(units[k] == v for k, v in QUANTITY_UNITS.items())


def test_a_record_prints_one_line_not_its_arrays() -> None:
    r = tr.io.Record("a", np.arange(10_000) / 4096.0, np.zeros(10_000), unit="m/s^2", node=18)
    assert repr(r) == "Record('a': time, 10000 samples at 4096 Hz, m/s^2, node 18)"
    f = tr.io.Record("H", [0.0, 0.5, 1.0], [1j, 1j, 1j], kind="frf", abscissa_unit="Hz", reference="hammer")
    assert repr(f) == "Record('H': frf (complex), 3 points, 0 to 1 Hz, reference 'hammer')"


def test_an_identification_prints_its_orders_stiffnesses_and_alternatives() -> None:
    from dataclasses import fields

    from tyre_ring import paper
    from tyre_ring.identify import RecordsIdentification

    fit = tr.identify(
        paper.MEASURED_PEAKS_HZ, paper.TABLE1_DIAMETER_M, delay=paper.IDENTIFICATION_HALF_DELAY_S
    )
    text = repr(fit)
    lines = text.splitlines()
    assert lines[0].startswith("Identification: orders 1, 3, 4, 5, 6, 7; critical speed ")
    assert f"{fit.critical_speed_kmh:.1f} km/h" in lines[0]
    err = fit.standard_errors["s_n_per_mass"]
    assert f"  S_n/m           {fit.s_n_per_mass:.4g} ± {err:.2g} 1/s^2" in lines
    assert f"  half delay      {1e3 * fit.half_delay:.4g} ms (measured 15.5 ms)" in lines
    peaks = lines[lines.index("order  measured Hz  model Hz  model − measured Hz  ζ") + 1 :]
    assert [row.split()[:3] for row in peaks[:2]] == [
        ["1", "82.00", f"{fit.model_frequencies_hz[0]:.2f}"],
        ["3", "114.00", f"{fit.model_frequencies_hz[1]:.2f}"],
    ]
    assert "<table" in fit._repr_html_()
    without = tr.identify(paper.MEASURED_PEAKS_HZ, paper.TABLE1_DIAMETER_M)
    text = repr(without)
    assert f"ambiguous: {len(without.alternatives)} other assignments fit" in text.splitlines()[0]
    assert "1, 3, 4, 5, 6, 7" in text  # the delay's choice is among the alternatives
    # the records' identification keeps the summary (its dataclass does not make a new repr)
    records = RecordsIdentification(**{f.name: getattr(fit, f.name) for f in fields(fit)})
    assert repr(records) == repr(fit) and records._repr_html_() == fit._repr_html_()


def test_a_batch_whose_front_never_came_says_so_without_a_warning(preset: tr.Tyre) -> None:
    # 5 ms: the front has not reached the opposite point (it takes ~15 ms) on any tyre
    runs = tr.simulate_batch([preset, preset.replace(s_n=1.2 * preset.s_n)], tr.Hammer(), duration=0.005)
    assert np.isnan(runs.half_delay).all()
    lines = repr(runs).splitlines()
    assert "  half delay   none in the record" in lines
