"""`tyre-ring analyze`: real measured files (shared data), a simulated hammer test written to CSV,
the JSON keys, the table, and bad files as one clear line with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import tyre_ring as tr
from conftest import DATA, UFF_SAMPLES, need
from tyre_ring.cli import main
from tyre_ring.io import write_records
from tyre_ring.measure import virtual_measurement

STEEL = DATA / "steel-frame-ambient" / "measurement_1.npy"
UFF = UFF_SAMPLES

#: The steel frame's modes as its authors published them: pyOMA's PoGER identification (SSI-cov/ref
#: over all 15 setups of this frame, measurement_1 among them), the results table printed in
#: github.com/pyOMA-dev/pyOMA, doc/_collections/multi_setup_analysis_poger.ipynb (commit ea111ee), Hz.
#: Their damping is 0.13-0.23 %, so each peak is far narrower than one Welch cell.
STEEL_PUBLISHED_HZ = [1.229, 1.436, 2.100, 4.017, 4.769, 6.683, 7.614, 9.664]


def frf_grid_maxima(path: Path, halfwidth_hz: int = 25, above_hz: int = 10) -> list[int]:
    """An estimator independent of the package: the raw 1 Hz grid points where |H| is the largest
    within ±halfwidth_hz (the modes are ~100 Hz apart), above the rigid-body end. Hz."""
    h = np.array([complex(line) for line in path.read_text().split()])
    a = np.abs(h)
    return [
        k
        for k in range(above_hz, a.size - 1)
        if a[k] > a[k - 1]
        and a[k] >= a[k + 1]
        and a[k] == a[max(0, k - halfwidth_hz) : k + halfwidth_hz + 1].max()
    ]


def analyze(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["analyze", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def analyze_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict[str, Any]:
    code, out, err = analyze(capsys, *argv, "--json")
    assert code == 0 and err == ""
    data: dict[str, Any] = json.loads(out)
    return data


def assert_one_line_error(code: int, out: str, err: str, *fragments: str, status: int = 1) -> None:
    """One line on stderr, nothing on stdout; status 1 for a bad file, 2 for a bad flag."""
    assert code == status and out == ""
    assert err.startswith("tyre-ring: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


def test_help_names_the_formats_and_the_sample_rate(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["analyze", "--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for word in ("FILE", "--fs-hz", "--json", "UFF", "CSV", "NPY", "FRF"):
        assert word in text


def test_steel_frame_record_needs_and_takes_the_sample_rate(capsys: pytest.CaptureFixture[str]) -> None:
    need("data")
    code, out, err = analyze(capsys, str(STEEL))  # a bare .npy has no time axis
    assert_one_line_error(code, out, err, str(STEEL), "--fs-hz")
    data = analyze_json(capsys, str(STEEL), "--fs-hz", "256")
    assert data["fs_hz"] == 256.0 and data["kind"] == "time" and data["n_samples"] == 61440
    assert data["channels"] == [f"channel {i}" for i in range(6)]
    assert data["spectrum_method"] == "welch" and data["resolution_hz"] == pytest.approx(0.0625)
    assert len(data["peaks_hz"]) == 6 and len(data["delays_ms"]) == 5
    cell = data["resolution_hz"]  # a refined peak lies within half a cell of the true one
    for f in STEEL_PUBLISHED_HZ:  # every published mode is a peak of some channel
        assert min(abs(p - f) for ch in data["peaks_hz"] for p in ch) < cell / 2, f
    for f in STEEL_PUBLISHED_HZ[2:]:  # the vibrometer channels see the stronger ones
        for channel_peaks in data["peaks_hz"][:3]:
            assert min(abs(p - f) for p in channel_peaks) < cell / 2, (f, channel_peaks)
    nodes = {(round(d["frequency_hz"], 1), d["channel"]) for d in data["near_nodes"]}
    assert (4.0, "channel 4") in nodes and (4.8, "channel 3") in nodes
    assert data["arrival_ms"] is None  # ambient, not a hammer record


def test_the_pooled_mode_list_holds_every_published_mode(capsys: pytest.CaptureFixture[str]) -> None:
    # the 1.436 Hz mode, 0.2 Hz above the stronger 1.229 Hz one, is a shoulder of the pooled spectrum
    # but a peak of channels 1, 4 and 5 (near the 1.229 Hz mode's node): listed from them
    need("data")
    data = analyze_json(capsys, str(STEEL), "--fs-hz", "256")
    for f in STEEL_PUBLISHED_HZ:
        assert min(abs(p - f) for p in data["mode_peaks_hz"]) < data["resolution_hz"] / 2, f
    found = data["mode_peaks_hz"]
    assert found == sorted(found) and np.all(np.diff(found) > 1.5 * data["resolution_hz"])


@pytest.mark.parametrize("point", [1, 2, 3])
def test_hammer_test_frfs(capsys: pytest.CaptureFixture[str], point: int) -> None:
    path = UFF / f"meas_point_{point}.txt"
    data = analyze_json(capsys, str(path))
    assert data["kind"] == "frf" and data["channels"] == [f"meas_point_{point}"]
    grid = frf_grid_maxima(path)
    assert len(grid) == 6
    # the refined peak lies within half a 1 Hz cell of the grid's maximum
    np.testing.assert_allclose(data["peaks_hz"][0], grid, atol=0.5)
    assert data["delays_ms"] is None and data["fs_hz"] is None
    assert data["damping_ratios"][0] == [None] * 6  # bands narrower than two 1 Hz bins
    code, out, _ = analyze(capsys, str(path))
    assert code == 0 and f"meas_point_{point}" in out
    assert f"{data['peaks_hz'][0][0]:.1f}" in out


def test_uff_files(capsys: pytest.CaptureFixture[str]) -> None:
    data = analyze_json(capsys, str(UFF / "Sample_UFF58b_bin.uff"))
    assert data["kind"] == "time" and data["channels"] == ["Mic 01"] and data["units"] == ["Pa"]
    assert data["fs_hz"] == pytest.approx(65536.0, rel=1e-5) and data["n_samples"] == 79292
    assert data["delays_ms"] == [] and data["peaks_hz"][0]
    psd = analyze_json(capsys, str(UFF / "sample_dataset58_psd.uff"))
    assert psd["kind"] == "psd" and psd["delays_ms"] is None and psd["peaks_hz"][0]
    path = UFF / "testlab-geometry-only.uff"
    assert_one_line_error(*analyze(capsys, str(path)), str(path), "no function records")


@pytest.fixture(scope="module")
def hammer_csv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A virtual hammer test of the preset tyre (0.5 s, 4096 Hz, four accelerometers and the
    force) written to CSV."""
    run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(0, 1e-2), duration=0.5)
    path = tmp_path_factory.mktemp("analyze") / "hammer.csv"
    write_records(path, virtual_measurement(run, 4096.0, noise=0.01, seed=7))
    return path


def test_simulated_hammer_test_from_csv(capsys: pytest.CaptureFixture[str], hammer_csv: Path) -> None:
    data = analyze_json(capsys, str(hammer_csv))
    assert data["channels"] == ["element 0", "element 18", "element 36", "element 54"]
    assert data["force_channel"] == "hammer force" and data["fs_hz"] == 4096.0
    assert data["spectrum_method"] == "transient" and len(data["delays_ms"]) == 3
    m = tr.modes(tr.Tyre.preset("pirelli-175-70-r13"))
    for order in range(2, 9):  # the hit point sees every order
        f = m.damped_frequency_hz[m.index_of(order)]
        assert min(abs(p - f) for p in data["peaks_hz"][0]) < 1.0, order
        assert min(abs(p - f) for p in data["frf_peaks_hz"][0]) < 1.0, order
    # the two quarter points are symmetric; the opposite point is later
    d18, d36, d54 = data["delays_ms"]
    assert d18 == pytest.approx(d54, abs=0.25) and d36 > d18 > 0.0
    a = data["arrival_ms"]
    assert a[0] == 0.0 and a[1] == pytest.approx(a[3], abs=0.25) and a[2] > a[1]
    # orders 0 and 1, 5 Hz apart (2.5 resolution cells of the 0.5 s record), are two modes: the quarter
    # points, at order 1's nodes, see order 0 alone
    modes = data["mode_peaks_hz"]
    for order in range(0, 9):
        f = m.damped_frequency_hz[m.index_of(order)]
        assert min(abs(p - f) for p in modes) < 0.5 * data["resolution_hz"] + 0.5, (order, modes)
    code, out, _ = analyze(capsys, str(hammer_csv))  # the table
    assert code == 0 and "peaks Hz" in out and "cross-correlation delay" in out
    assert "force channel" in out and "first arrival" in out


def test_a_failed_ring_fit_says_so_without_a_negative_share(
    capsys: pytest.CaptureFixture[str], hammer_csv: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # a fit whose residual is 147.5 times the records' energy: its share explained is -146.5, which
    # the note once printed as "explains only -14650 %"
    import dataclasses

    from tyre_ring import cli_analyze

    real = cli_analyze.front_arrivals

    def failed_fit(*args: Any, **kwargs: Any) -> Any:
        fa = real(*args, **kwargs)
        return dataclasses.replace(fa, model=dataclasses.replace(fa.model, explained=-146.5))

    monkeypatch.setattr(cli_analyze, "front_arrivals", failed_fit)
    data = analyze_json(capsys, str(hammer_csv))
    assert data["arrival_method"] == "threshold"
    (note,) = [n for n in data["notes"] if "ring fit" in n]
    assert note.startswith(
        "the ring fit explains none of the records (its residual is 148 times their energy)"
    )
    assert "-" not in note.split(":")[0] and "%" not in note


@pytest.mark.parametrize("share", [0.62, 0.0])
def test_a_poor_ring_fit_says_how_much_it_explains(share: float) -> None:
    from tyre_ring.cli_analyze import ring_fit_shortfall

    expected = {0.62: "explains only 62% of the records", 0.0: "explains none of the records"}[share]
    assert ring_fit_shortfall(share) == f"the ring fit {expected}"


def test_sensors_at_one_element_and_a_silent_first_channel_are_named(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    run = tr.simulate(
        tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(0, 1e-2), duration=0.2, sensors=[18, 18]
    )
    rec = virtual_measurement(run, 4096.0, noise=0.01, seed=7)
    assert rec.names[:2] == ("element 18", "element 18")
    from tyre_ring.cli_analyze import analyze_records
    from tyre_ring.io import Records

    out = analyze_records(rec)
    assert any(
        n.startswith("every sensor sits at element 18: the front needs sensors at two places")
        for n in out["notes"]
    )
    assert not any("positions unknown" in n for n in out["notes"])
    silent = rec.stack()
    silent[:, 0] = 0.0
    quiet = Records.from_array(silent, rec.fs_hz, names=list(rec.names), unit=list(rec.units))
    notes = analyze_records(quiet)["notes"]
    assert "the first response channel (element 18) is all zeros: no hit to time the arrivals from" in notes
    assert not any("hammer (transient) records only" in n for n in notes)


def test_fs_hz_overrides_the_file(capsys: pytest.CaptureFixture[str], hammer_csv: Path) -> None:
    data = analyze_json(capsys, str(hammer_csv), "--fs-hz", "8192")
    assert data["fs_hz"] == 8192.0 and any("overrides" in n for n in data["notes"])


@pytest.mark.parametrize(
    ("name", "content", "fragment"),
    [
        ("empty.csv", b"", "empty"),
        ("ragged.csv", b"time [s],a [m]\n0.0,1.0\n0.1\n", "ragged"),
        ("words.csv", b"time [s],a [m]\n0.0,abc\n", "not a number"),
        ("noise.bin", bytes(range(256)) * 8, "not a text file"),
        ("fake.uff", b"    -1\n  151\ngarbage\n    -1\n", "no function records"),
    ],
)
def test_bad_files_give_one_line_and_exit_1(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str, content: bytes, fragment: str
) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    assert_one_line_error(*analyze(capsys, str(path)), str(path), fragment)


def test_missing_file_directory_and_bad_rate(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    missing = tmp_path / "missing.uff"
    assert_one_line_error(*analyze(capsys, str(missing)), str(missing), "no such file")
    assert_one_line_error(*analyze(capsys, str(tmp_path)), str(tmp_path), "not a regular file")
    path = tmp_path / "x.npy"
    np.save(path, np.zeros((16, 2)))
    assert_one_line_error(*analyze(capsys, str(path), "--fs-hz", "-5"), "--fs-hz", status=2)
    assert_one_line_error(*analyze(capsys, str(path), "--fs-hz", "nan"), "--fs-hz", status=2)


def test_the_installed_command_prints_no_traceback(tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text("time [s],a [m]\n0.0,1.0\n0.1\n")
    proc = subprocess.run(
        [sys.executable, "-m", "tyre_ring", "analyze", str(path)], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 1 and proc.stdout == ""
    assert proc.stderr.startswith("tyre-ring: error: ") and proc.stderr.count("\n") == 1
