"""The tyre-ring command: sub-commands, JSON values and units, and errors as one clear line."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from conftest import UFF_SAMPLES
from tyre_ring.cli import main


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def order_by_hand(tyre, n: int) -> tuple[float, float]:
    """Undamped frequency (Hz) and damping ratio of order n of a uniform ring without bending, from
    x_i = cos(nθ_i) q(t) in the equation of motion (docs/physics.md §1, §2), written out here."""
    c = 1 - math.cos(2 * math.pi * n / tyre.n_elements)
    m = tyre.uniform_value("mass")
    k = tyre.uniform_value("s_f") + 2 * tyre.uniform_value("s_n") * c
    d = tyre.uniform_value("d_f") + 2 * tyre.uniform_value("d_n") * c
    omega = math.sqrt(k / m)
    return omega / (2 * math.pi), d / (2 * m * omega)


def test_modes_json_values_and_units(capsys: pytest.CaptureFixture[str], preset) -> None:
    code, out, _ = run_cli(capsys, "modes", "--orders", "1-9", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["tyre"] == preset.name and data["orders"] == list(range(1, 10))
    for n, f, zeta, v in zip(
        data["orders"], data["frequency_hz"], data["damping_ratio"], data["wave_speed_kmh"], strict=True
    ):
        f_hand, zeta_hand = order_by_hand(preset, n)
        assert f == pytest.approx(f_hand, rel=1e-12)  # Hz, not rad/s
        assert zeta == pytest.approx(zeta_hand, rel=1e-12)  # a ratio, not a percentage
        assert v == pytest.approx(3.6 * math.pi * preset.diameter * f / n, rel=1e-12)  # km/h: V_n = πDf_n/n
    assert data["frequency_hz"][3] == pytest.approx(135.8, rel=0.01)  # Table 1, order 4
    assert data["critical_speed_kmh"] == pytest.approx(min(data["wave_speed_kmh"]), rel=1e-12)


def test_hammer_json_values_and_units(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(capsys, "hammer", "--json", "--duration-s", "0.03", "--sensors", "0,18,36,54")
    assert code == 0
    data = json.loads(out)
    assert data["sensors"] == [0, 18, 36, 54] and data["integrator"] == "symplectic_euler"
    assert data["dt_s"] == 2e-5  # s: the default safe step of the preset
    assert data["arrival_ms"][0] < 0.01  # ms: the hit point at once
    assert data["arrival_ms"][1] == data["arrival_ms"][3]  # the two quarter points, mirrored
    assert data["half_delay_ms"] == data["arrival_ms"][2]  # the opposite point
    assert 14.0 < data["half_delay_ms"] < 18.0  # the paper's 14-17 ms (ms, not s)
    speed = 3.6 * math.pi * 0.6 / (2e-3 * data["half_delay_ms"])  # km/h from πD/(2T)
    assert data["half_delay_speed_kmh"] == pytest.approx(speed, rel=1e-12)
    # the front runs at one speed: the least-squares front speed agrees with the half delay's
    assert data["front_speed_kmh"] == pytest.approx(speed, rel=0.1)


def test_tables_without_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(capsys, "modes")
    assert code == 0 and "critical speed" in out and "wave speed km/h" in out
    code, out, _ = run_cli(capsys, "hammer", "--duration-s", "0.03")
    assert code == 0 and "half delay" in out


def test_tyre_from_a_file(capsys: pytest.CaptureFixture[str], tmp_path, preset) -> None:
    path = preset.replace(s_n=2 * preset.s_n).save(tmp_path / "stiff.toml")
    _, out, _ = run_cli(capsys, "hammer", "--json", "--duration-s", "0.03", "--tyre", str(path))
    _, ref, _ = run_cli(capsys, "hammer", "--json", "--duration-s", "0.03")
    assert json.loads(out)["half_delay_ms"] < json.loads(ref)["half_delay_ms"]


@pytest.mark.parametrize(
    ("argv", "status", "match"),
    [
        (["modes", "--tyre", "no-such-tyre"], 1, "unknown preset"),
        (["modes", "--orders", "a-b"], 2, "--orders"),
        (["hammer", "--dt-s", "1e-3"], 1, "stability limit"),
        (["hammer", "--sensors", "0,99"], 1, "out of range"),
        (["hammer", "--duration-s", "-1"], 1, "duration"),
        (["modes", "--tyre", "missing.toml"], 1, "cannot read"),
    ],
)
def test_errors_are_one_line(
    capsys: pytest.CaptureFixture[str], argv: list[str], status: int, match: str
) -> None:
    code, out, err = run_cli(capsys, *argv)
    assert code == status  # 1: the model or the data refuse, 2: the command line is malformed
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("tyre-ring: error:") and match in err
    assert "Traceback" not in err


def test_demo_runs_and_prints_the_story(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    code, out, err = run_cli(capsys, "demo", "--quick", "--out", str(tmp_path / "demo"))
    assert code == 0
    assert "[1/10]" in err and "half delay" in err  # the steps, as progress
    assert "hammer delay" in out and "report:" in out and "[1/10]" not in out  # the results


def test_the_installed_command_and_python_m() -> None:
    for cmd in (["tyre-ring", "--help"], [sys.executable, "-m", "tyre_ring", "--help"]):
        if cmd[0] == "tyre-ring":
            cmd[0] = str(__import__("pathlib").Path(sys.executable).with_name("tyre-ring"))
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        assert done.returncode == 0, done.stderr
        assert "demo" in done.stdout and "hammer" in done.stdout
    done = subprocess.run(
        [sys.executable, "-m", "tyre_ring", "hammer", "--integrator", "rk4"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr


def test_identify_json_and_save(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    path = tmp_path / "fit.toml"
    code, out, _ = run_cli(
        capsys,
        "identify",
        "--freqs-hz",
        "82,114,136,160,186,216",
        "--delay-ms",
        "15.5",
        "--json",
        "--save",
        str(path),
    )
    assert code == 0
    data = json.loads(out)
    assert data["orders"] == [1, 3, 4, 5, 6, 7]
    measured = [82, 114, 136, 160, 186, 216]
    a, b = data["s_f_per_mass"], data["s_n_per_mass"]  # 1/s²: f_n = √(a + 2b(1 − cos 2πn/N))/2π
    for n, f, r in zip(data["orders"], measured, data["residual_hz"], strict=True):
        model = math.sqrt(a + 2 * b * (1 - math.cos(2 * math.pi * n / 72))) / (2 * math.pi)
        assert f + r == pytest.approx(model, rel=1e-9)
    assert data["half_delay_ms"] == pytest.approx(15.5, abs=1.0)  # the fit honours the delay, in ms
    import tyre_ring as tr

    saved = tr.Tyre.load(path)
    assert saved.uniform_value("s_n") / saved.uniform_value("mass") == pytest.approx(b, rel=1e-12)
    assert saved.uniform_value("s_f") / saved.uniform_value("mass") == pytest.approx(a, rel=1e-12)
    assert 3.6 * tr.critical_speed(saved) == pytest.approx(data["critical_speed_kmh"], rel=1e-9)


def test_identify_table_warns_of_ambiguity(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(capsys, "identify", "--freqs-hz", "82,114,136,160,186,216")
    assert code == 0 and "AMBIGUOUS" in out and "alternative" in out
    code, _, err = run_cli(capsys, "identify", "--freqs-hz", "82,x")
    assert code == 2 and "--freqs-hz" in err


def test_roll_json_values_and_the_paper_observation(capsys: pytest.CaptureFixture[str], preset) -> None:
    code, out, _ = run_cli(capsys, "roll", "--speed-kmh", "230", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["speed_kmh"] == pytest.approx(230.0, rel=1e-12)
    assert data["standing_wave"] is True and data["dominant_order"] == 4  # the paper: the 4th mode
    assert data["wavelength_m"] == pytest.approx(math.pi * 0.6 / 4, rel=1e-12)  # m
    assert data["depth_m"] == 0.005  # m, the default load
    import tyre_ring as tr

    assert data["critical_speed_kmh"] == pytest.approx(3.6 * tr.critical_speed(preset), rel=1e-12)
    # m, not mm: the wave is a few times the 5 mm depth, and larger behind the contact than ahead
    assert 0.005 < data["amplitude_m"] < 0.05 and data["amplitude_behind_m"] > data["amplitude_ahead_m"]
    # N: the force that presses the ring 5 mm in is of the order S_f·δ times the patch's elements
    assert preset.uniform_value("s_f") * 0.005 < data["load_n"] < 72 * preset.uniform_value("s_f") * 0.005
    code, out, _ = run_cli(capsys, "roll", "--speed-kmh", "150", "--json")
    assert json.loads(out)["standing_wave"] is False
    code, out, _ = run_cli(capsys, "roll", "--speed-kmh", "150")
    assert code == 0 and "no standing wave" in out


def test_sweep_over_speeds_and_pressures(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(
        capsys, "sweep", "--speeds-kmh", "150:300:50", "--pressures-mpa", "0.15,0.25", "--json"
    )
    assert code == 0
    low, high = json.loads(out)["sweeps"]
    assert low["speeds_kmh"] == [150.0, 200.0, 250.0, 300.0]
    assert (low["pressure_mpa"], high["pressure_mpa"]) == (0.15, 0.25)
    assert low["critical_speed_kmh"] < high["critical_speed_kmh"]
    assert low["half_delay_ms"] > high["half_delay_ms"]
    import tyre_ring as tr

    base = tr.Tyre.preset("pirelli-175-70-r13")
    for row in (low, high):
        tyre = base.at_pressure(1e6 * row["pressure_mpa"])  # MPa
        assert row["critical_speed_kmh"] == pytest.approx(3.6 * tr.critical_speed(tyre), rel=1e-12)
        onset = [v for v, s in zip(row["speeds_kmh"], row["standing_wave"], strict=True) if s]
        assert onset and row["critical_speed_kmh"] <= row["onset_speed_kmh"] <= min(onset)
        assert all(0 < a < 0.05 for a in row["amplitude_m"])  # m
    code, _, err = run_cli(capsys, "sweep", "--speeds-kmh", "300:100:10")
    assert code == 2 and "start:stop:step" in err
    code, _, err = run_cli(capsys, "roll", "--speed-kmh", "-5")
    assert code == 2 and "--speed-kmh" in err


# ---- --plot and --animate ------------------------------------------------------------------------
def _image_ok(path, min_frames: int = 1) -> None:
    import numpy as np
    from PIL import Image

    assert path.is_file() and path.stat().st_size > 0
    with Image.open(path) as im:
        assert getattr(im, "n_frames", 1) >= min_frames
        pixels = np.asarray(im.convert("L"), dtype=np.float64)
    assert np.mean(pixels < 245) > 0.01 and pixels.std() > 5  # not blank


def test_sweep_text_with_a_missing_half_delay(capsys: pytest.CaptureFixture[str]) -> None:
    # regression: a row whose hammer front never reached the opposite point ended in a traceback
    code, out, _ = run_cli(capsys, "sweep", "--speeds-kmh", "100", "--pressures-mpa", "0.01", "--json")
    assert code == 0
    (row,) = json.loads(out)["sweeps"]
    assert row["half_delay_ms"] is None
    code, out, err = run_cli(capsys, "sweep", "--speeds-kmh", "100", "--pressures-mpa", "0.01")
    assert code == 0 and err == ""
    header = out.splitlines()[0]
    assert header.startswith("tyre at 0.01 MPa: critical speed ")
    assert header.endswith("hammer half delay - ms")
    assert f"critical speed {row['critical_speed_kmh']:.1f} km/h" in header


def test_hammer_plot_and_animate_keep_the_json(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    png, gif = tmp_path / "fronts.png", tmp_path / "sub" / "hit.gif"
    argv = ["hammer", "--json", "--duration-s", "0.025"]
    code, out, err = run_cli(capsys, *argv, "--plot", str(png), "--animate", str(gif))
    assert code == 0
    _, plain, _ = run_cli(capsys, *argv)
    assert json.loads(out) == json.loads(plain)  # the JSON is unchanged; the file notes go to stderr
    assert str(png) in err and str(gif) in err
    _image_ok(png)
    _image_ok(gif, min_frames=100)


def test_roll_plot_and_animate(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    png, gif = tmp_path / "fig6.png", tmp_path / "roll.gif"
    code, out, _ = run_cli(
        capsys,
        "roll",
        "--speed-kmh",
        "230",
        "--plot",
        str(png),
        "--animate",
        str(gif),
        "--duration-s",
        "0.06",
    )
    assert code == 0 and "a standing wave" in out and f"wrote the steady wave (Fig. 6): {png}" in out
    _image_ok(png)
    _image_ok(gif, min_frames=100)
    code, out, _ = run_cli(capsys, "roll", "--speed-kmh", "230", "--json")
    assert code == 0 and json.loads(out)["dominant_order"] == 4


def test_analyze_plot(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    png = tmp_path / "spectra.png"
    code, out, _ = run_cli(capsys, "analyze", str(UFF_SAMPLES / "meas_point_1.txt"), "--plot", str(png))
    assert code == 0 and "wrote the spectra" in out
    _image_ok(png)


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["hammer", "--plot", "x.txt"], "--plot x.txt: the name must end in .png, .pdf, .svg"),
        (["hammer", "--animate", "x.png"], "--animate x.png: the name must end in .gif, .mp4"),
        (["roll", "--speed-kmh", "230", "--animate", "x.avi"], "must end in .gif, .mp4"),
        (["roll", "--speed-kmh", "230", "--animate", "x.gif", "--duration-s", "0"], "--duration-s"),
    ],
)
def test_plot_and_animate_refuse_bad_paths(
    capsys: pytest.CaptureFixture[str], tmp_path, monkeypatch: pytest.MonkeyPatch, argv: list[str], match: str
) -> None:
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(capsys, *argv)
    assert code == 2 and match in err and "Traceback" not in err
    assert not any(tmp_path.iterdir())  # refused before anything was written
