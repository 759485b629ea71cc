"""The commands' text output: every table row says what the JSON of the same call says, at the printed
precision, with "-" where the JSON has null, and never a traceback (issue 18: only JSON was tested).
Properties over the commands' options run under hypothesis (seeded; the CI profile derandomises)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

import tyre_ring as tr
from conftest import UFF_SAMPLES
from tyre_ring.cli import main
from tyre_ring.io import write_records
from tyre_ring.measure import virtual_measurement

PROPERTY = settings(max_examples=12, deadline=None)


def call(*argv: str) -> tuple[str, dict[str, Any]]:
    """The text and the JSON of the same command line (run in-process; stderr holds notes only)."""
    import contextlib
    import io

    outputs = []
    for extra in ((), ("--json",)):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main([*argv, *extra])
        assert code == 0, err.getvalue()
        assert all(line.startswith("note: ") for line in err.getvalue().splitlines()), err.getvalue()
        outputs.append(out.getvalue())
    assert "Traceback" not in outputs[0]
    data: dict[str, Any] = json.loads(outputs[1])
    return outputs[0], data


def fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def table(text: str, header: str) -> list[list[str]]:
    """The whitespace-split rows under the line that starts with ``header``, up to the first line
    that does not start with a number."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith(header)) + 1
    rows = []
    for line in lines[start:]:
        cells = line.split()
        if not cells or not cells[0].lstrip("-").replace(".", "").isdigit():
            break
        rows.append(cells)
    return rows


# ---- modes --------------------------------------------------------------------------------------
def check_modes_text(text: str, data: dict[str, Any]) -> None:
    rows = table(text, "order")
    assert len(rows) == len(data["orders"])
    for cells, n, f, z, v in zip(
        rows, data["orders"], data["frequency_hz"], data["damping_ratio"], data["wave_speed_kmh"], strict=True
    ):
        assert cells == [str(n), f"{f:.1f}", f"{100 * z:.2f}", f"{v:.1f}"]
    assert text.splitlines()[-1] == (
        f"critical speed over the resolved orders: {data['critical_speed_kmh']:.1f} km/h"
    )


@seed(18)
@PROPERTY
@given(
    orders=st.lists(st.integers(1, 36), min_size=1, max_size=9, unique=True),
    preset=st.sampled_from(sorted(tr.presets())),
)
def test_modes_text_is_the_json(orders: list[int], preset: str) -> None:
    text, data = call("modes", "--tyre", preset, "--orders", ",".join(map(str, orders)))
    assert data["orders"] == orders
    check_modes_text(text, data)


def test_modes_text_holds_table_1() -> None:
    # the paper's Table 1 (orders 1-9 of the Pirelli 175/70 R13): eigenfrequencies and wave speeds; the
    # preset reproduces them within 1 % (its parameters are the paper's, rounded)
    text, data = call("modes", "--orders", "1-9")
    check_modes_text(text, data)
    table_1_hz = [82.2, 95.4, 114.6, 135.8, 160.2, 183.8, 208.3, 235.8, 260.4]
    table_1_kmh = [558.0, 323.7, 259.4, 230.4, 217.5, 207.9, 201.9, 200.0, 196.3]
    np.testing.assert_allclose(data["frequency_hz"], table_1_hz, rtol=0.01)
    np.testing.assert_allclose(data["wave_speed_kmh"], table_1_kmh, rtol=0.01)


@seed(18)
@PROPERTY
@given(
    orders=st.lists(st.integers(1, 12), min_size=1, max_size=6, unique=True),
    speed_kmh=st.floats(0.0, 300.0),
)
def test_rotating_modes_text_is_the_json(orders: list[int], speed_kmh: float) -> None:
    argv = ["modes", "--rotating", "--speed-kmh", repr(speed_kmh), "--orders", ",".join(map(str, orders))]
    text, data = call(*argv)
    first = text.splitlines()[0]
    assert first == (
        f"rotating ring at {speed_kmh:g} km/h (centrifugal tension share "
        f"{data['centrifugal_tension_share']:.3f}); radial branch, Hz"
    )
    rows = table(text, "order")
    assert [int(r[0]) for r in rows] == data["orders"] == orders
    for k, cells in enumerate(rows):
        keys = ("forward_hz", "backward_hz", "ground_forward_hz", "ground_backward_hz")
        assert cells[1:] == [f"{data[key][k]:.1f}" for key in keys]
    share, still = text.splitlines()[-2:]
    assert share.split()[-3:] == [
        f"{data['centrifugal_tension_share']:.3f}",
        f"{data['critical_speed_kmh']:.1f}",
        f"{data['paper_critical_speed_kmh']:.1f}",
    ]
    assert still.split()[-2:] == [
        f"{data['stationary_critical_speed_kmh']:.1f}",
        f"{data['stationary_paper_critical_speed_kmh']:.1f}",
    ]


# ---- hammer -------------------------------------------------------------------------------------
def check_hammer_text(text: str, data: dict[str, Any]) -> None:
    rows = table(text, "sensor")
    assert [int(r[0]) for r in rows] == data["sensors"]
    assert [r[1] for r in rows] == [fmt(a, ".3f") for a in data["arrival_ms"]]
    lines = text.splitlines()
    assert f"half delay (hit to opposite point): {fmt(data['half_delay_ms'], '.3f')} ms" in lines
    speed = [line for line in lines if line.startswith("wave speed πD/(2T):")]
    front = [line for line in lines if line.startswith("front speed")]
    if data["half_delay_speed_kmh"] is None:
        assert speed == []
    else:
        assert speed == [f"wave speed πD/(2T): {data['half_delay_speed_kmh']:.1f} km/h"]
    if data["front_speed_kmh"] is None:
        assert front == []
    else:
        assert front == [f"front speed (least squares over the sensors): {data['front_speed_kmh']:.1f} km/h"]


@seed(18)
@PROPERTY
@given(
    duration_ms=st.integers(2, 30),
    sensors=st.lists(st.integers(0, 71), min_size=1, max_size=6, unique=True),
    element=st.integers(0, 71),
)
def test_hammer_text_is_the_json_with_missing_arrivals(
    duration_ms: int, sensors: list[int], element: int
) -> None:
    # short runs leave far sensors without an arrival (null in JSON, "-" in the table)
    argv = ["hammer", "--duration-s", str(duration_ms / 1e3), "--element", str(element)]
    text, data = call(*argv, "--sensors", ",".join(map(str, sensors)))
    assert data["sensors"] == sensors
    check_hammer_text(text, data)


def test_hammer_text_rows_with_and_without_values() -> None:
    text, data = call("hammer", "--duration-s", "0.006")
    assert data["arrival_ms"][0] is not None and data["arrival_ms"][2] is None  # the front is on its way
    assert data["half_delay_ms"] is None
    check_hammer_text(text, data)
    assert "half delay (hit to opposite point): - ms" in text
    text, data = call("hammer", "--duration-s", "0.03")
    check_hammer_text(text, data)
    # the paper's hammer delay: 14-17 ms from the hit to the opposite point, and V_w = πD/(2T)
    assert 14.0 < data["half_delay_ms"] < 18.0
    assert data["half_delay_speed_kmh"] == pytest.approx(3.6 * math.pi * 0.6 / (2e-3 * data["half_delay_ms"]))


# ---- roll ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("speed_kmh", [150.0, 230.0])
def test_roll_text_is_the_json(speed_kmh: float) -> None:
    text, data = call("roll", "--speed-kmh", str(speed_kmh))
    verdict = "a standing wave" if data["standing_wave"] else "no standing wave"
    assert text.splitlines() == [
        f"rolling at {data['speed_kmh']:.1f} km/h: {verdict}",
        f"critical speed: {data['critical_speed_kmh']:.1f} km/h",
        f"dominant order {data['dominant_order']} (wavelength {data['wavelength_m']:.3f} m), "
        f"amplitude {1e3 * data['amplitude_m']:.2f} mm for a {1e3 * data['depth_m']:.1f} mm deep load",
    ]
    assert data["standing_wave"] is (speed_kmh > data["critical_speed_kmh"])
    assert data["wavelength_m"] == pytest.approx(math.pi * 0.6 / data["dominant_order"], rel=1e-12)


# ---- identify -----------------------------------------------------------------------------------
TABLE_1_HZ = "82,114,136,160,186,216,230,245,260"


@pytest.mark.parametrize(
    "extra",
    [
        ("--orders", "1-9"),
        ("--orders", "1-9", "--delay-ms", "15.5"),
        (),  # the order search (with the delay it simulates every candidate: ~20 s, left to test_identify)
    ],
)
def test_identify_text_is_the_json(extra: tuple[str, ...]) -> None:
    freqs = "136,82,114,160,186,216" if not extra else TABLE_1_HZ
    text, data = call("identify", "--freqs-hz", freqs, *extra)
    measured = [float(f) for f in freqs.split(",")]
    if "--orders" not in extra:
        measured.sort()
    rows = table(text, "order")
    assert [int(r[0]) for r in rows] == data["orders"]
    for cells, f, r in zip(rows, measured, data["residual_hz"], strict=True):
        assert cells[1:] == [f"{f:.1f}", f"{f + r:.1f}", f"{r:.2f}"]
    lines = text.splitlines()
    assert f"S_f/m = {data['s_f_per_mass']:.6g} 1/s², S_n/m = {data['s_n_per_mass']:.6g} 1/s²" in lines
    assert f"critical speed: {data['critical_speed_kmh']:.1f} km/h" in lines
    delay = [line for line in lines if line.startswith("simulated half delay")]
    if data["half_delay_ms"] is None:
        assert delay == []
    else:
        assert delay == [f"simulated half delay: {data['half_delay_ms']:.2f} ms"]
    alternatives = [line.strip() for line in lines if line.startswith("  alternative orders")]
    assert alternatives == [
        f"alternative orders {a['orders']}: rms {a['rms_residual_hz']:.2f} Hz, "
        f"critical speed {a['critical_speed_kmh']:.0f} km/h"
        for a in data["alternatives"]
    ]
    assert data["message"] in lines


# ---- analyze ------------------------------------------------------------------------------------
def check_analysis_text(text: str, data: dict[str, Any]) -> None:
    lines = text.splitlines()
    channels = data["channels"]
    width = max(len("channel"), *(len(c) for c in channels))
    start = lines.index(f"{'channel':<{width}}  {'unit':<10}  peaks Hz (damping %)") + 1
    for k, c in enumerate(channels):
        peaks = ", ".join(
            f"{f:.1f}" + ("" if z is None else f" ({100 * z:.1f})")
            for f, z in zip(data["peaks_hz"][k], data["damping_ratios"][k], strict=True)
        )
        assert lines[start + k] == f"{c:<{width}}  {data['units'][k] or '-':<10}  {peaks or '-'}"
    if data["delays_ms"] is not None and len(channels) > 1:
        head = lines.index(f"{'channel':<{width}}  {'delay ms':>9}  {'inverted':>8}  {'coefficient':>11}")
        for k, c in enumerate(channels[1:]):
            d, inv, r = data["delays_ms"][k], data["inverted"][k], data["correlation"][k]
            cells = ["-", "-", "-"] if d is None else [f"{d:.3f}", "yes" if inv else "no", f"{r:.3f}"]
            assert lines[head + 1 + k].split()[-3:] == cells
            assert lines[head + 1 + k].startswith(c)
    if data["arrival_ms"] is not None:
        expect = ", ".join(fmt(a, ".3f") for a in data["arrival_ms"])
        assert f"first arrival after {channels[0]!r}, ms: {expect}" in lines
    if data["frf_peaks_hz"] is not None:
        for c, fr in zip(channels, data["frf_peaks_hz"], strict=True):
            assert f"FRF peaks {c}, Hz: {', '.join(f'{f:.1f}' for f in fr) or '-'}" in lines


@pytest.fixture(scope="module")
def hammer_csv_with_a_dead_channel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A virtual hammer test (four accelerometers and the force) plus a channel that recorded nothing:
    its peaks, delay and arrival are missing."""
    run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(0, 1e-2), duration=0.25)
    path = tmp_path_factory.mktemp("text") / "hammer.csv"
    write_records(path, virtual_measurement(run, 4096.0, noise=0.01, seed=18))
    lines = path.read_text().splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("time"))
    lines = [
        line + (",dead [m/s^2]" if i == header else ",0.0" if i > header else "")
        for i, line in enumerate(lines)
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_analyze_text_is_the_json_with_a_dead_channel(hammer_csv_with_a_dead_channel: Path) -> None:
    text, data = call("analyze", str(hammer_csv_with_a_dead_channel))
    assert data["channels"][-1] == "dead" and data["units"][-1] == "m/s^2"
    assert data["peaks_hz"][-1] == [] and data["delays_ms"][-1] is None and data["arrival_ms"][-1] is None
    check_analysis_text(text, data)
    assert text.splitlines()[0].endswith(
        f"5 time records, {data['n_samples']} samples at 4096 Hz (0.250244 s)"
    )


@pytest.mark.parametrize("name", ["meas_point_1.txt", "sample_dataset58_psd.uff", "Sample_UFF58b_bin.uff"])
def test_analyze_text_of_real_files(name: str) -> None:
    text, data = call("analyze", str(UFF_SAMPLES / name))
    check_analysis_text(text, data)


# ---- sweep --------------------------------------------------------------------------------------
def check_sweep_text(text: str, data: dict[str, Any]) -> None:
    lines = text.splitlines()
    heads = [i for i, line in enumerate(lines) if line.startswith("tyre")]
    assert len(heads) == len(data["sweeps"])
    for i, row in zip(heads, data["sweeps"], strict=True):
        label = "" if row["pressure_mpa"] is None else f" at {row['pressure_mpa']} MPa"
        onset, delay = fmt(row["onset_speed_kmh"], ".0f"), fmt(row["half_delay_ms"], ".2f")
        assert lines[i] == (
            f"tyre{label}: critical speed {fmt(row['critical_speed_kmh'], '.1f')} km/h, standing waves from "
            f"{onset} km/h, hammer half delay {delay} ms"
        )
        body = [line.split() for line in lines[i + 2 : i + 2 + len(row["speeds_kmh"])]]
        for cells, v, s, o, a in zip(
            body,
            row["speeds_kmh"],
            row["standing_wave"],
            row["dominant_order"],
            row["amplitude_m"],
            strict=True,
        ):
            assert cells == [f"{v:.1f}", "yes" if s else "no", str(o), f"{1e3 * a:.3f}"]


@pytest.mark.parametrize(
    "argv",
    [
        ("--speeds-kmh", "100,150"),  # no standing wave: the onset is missing
        ("--speeds-kmh", "100", "--pressures-mpa", "0.01"),  # no hammer delay either (issue 18's traceback)
        ("--speeds-kmh", "150:300:50", "--pressures-mpa", "0.15,0.25"),
    ],
)
def test_sweep_text_is_the_json(argv: tuple[str, ...]) -> None:
    text, data = call("sweep", *argv)
    check_sweep_text(text, data)
    for row in data["sweeps"]:
        standing = [v for v, s in zip(row["speeds_kmh"], row["standing_wave"], strict=True) if s]
        assert row["onset_speed_kmh"] is None if not standing else row["onset_speed_kmh"] <= min(standing)
