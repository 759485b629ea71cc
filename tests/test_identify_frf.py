"""Identification from analyser FRF exports, with sensors anywhere, on tyres the fit did not generate
(a finer ring, the in-plane flexible ring, noise), through the command line as a user runs it."""

from __future__ import annotations

import json
import math
from pathlib import Path

import inplane_cases
import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring.cli import main
from tyre_ring.identify.positions import positions
from tyre_ring.identify.prepare import _measured_half_delay
from tyre_ring.io import Record, Records, write_records

PRESET = tr.Tyre.preset("pirelli-175-70-r13")


def hits(tyre: tr.Tyre, sensors: list[int], n_hits: int, *, hit: int = 0, seed: int = 0) -> list[Records]:
    """``n_hits`` virtual hammer hits (0.3 % noise of the largest sampled acceleration)."""
    run = tr.simulate(
        tyre,
        tr.Hammer(element=hit, impulse=1e-2, duration=3e-4),
        duration=0.5,
        sensors=sensors,
        integrator="exact",
    )
    clean = tr.measure.virtual_measurement(run, 4096.0)
    level = 0.003 * max(float(np.abs(r.values).max()) for r in clean if not r.is_force)
    return [tr.measure.virtual_measurement(run, 4096.0, noise=level, seed=seed + k) for k in range(n_hits)]


def orders_1_to_9_kmh(tyre: tr.Tyre) -> float:
    """The paper's comparison convention: the lowest wave speed over orders 1..9, km/h."""
    m = tr.modes(tyre)
    return 3.6 * min(float(m.wave_speed[m.index_of(n)]) for n in range(1, 10))


def identify_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, dict[str, object]]:
    code = main(["identify", "--json", *argv])
    return code, json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def preset_export(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("frf") / "preset-frf.uff"
    write_records(path, tr.measure.frf_export(hits(PRESET, [0, 9, 18, 36], 5)))
    return path


@pytest.fixture(scope="module")
def fine_ring_export(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The preset's continuum on 288 elements, sensors at 0°, 37.5°, 101.25° and 180° (off the 72-grid)."""
    path = tmp_path_factory.mktemp("frf") / "fine-frf.uff"
    write_records(path, tr.measure.frf_export(hits(PRESET.with_elements(288), [0, 30, 81, 144], 5)))
    return path


def test_an_analysers_frf_export_gives_the_tyre(
    capsys: pytest.CaptureFixture[str], preset_export: Path
) -> None:
    code, out = identify_cli(capsys, "--records", str(preset_export), "--diameter-m", "0.6")
    assert code == 0 and out["ok"] is True
    s_f = float(np.mean(PRESET.s_f / PRESET.mass))
    s_n = float(np.mean(PRESET.s_n / PRESET.mass))
    assert out["s_f_per_mass"] == pytest.approx(s_f, rel=0.02)
    assert out["s_n_per_mass"] == pytest.approx(s_n, rel=0.02)
    assert out["critical_speed_kmh"] == pytest.approx(3.6 * tr.critical_speed(PRESET), rel=0.02)
    assert set(out["orders"]) >= {2, 3, 4, 5, 6}  # type: ignore[arg-type]
    # the noise's interval and, apart, the spread over the bands the ring explained
    interval = out["critical_speed_interval_kmh"]
    low, high = interval["model_form"]  # type: ignore[index]
    assert low <= out["critical_speed_kmh"] <= high  # type: ignore[operator]
    assert interval["noise"][0] < out["critical_speed_kmh"] < interval["noise"][1]  # type: ignore[index]
    assert "half delay" in out["message"] and "band-limited impulse response" in out["message"]  # type: ignore[operator]


def test_a_finer_ring_with_sensors_off_the_grid(
    capsys: pytest.CaptureFixture[str], fine_ring_export: Path
) -> None:
    fine = PRESET.with_elements(288)
    code, out = identify_cli(
        capsys,
        "--records", str(fine_ring_export), "--diameter-m", "0.6",
        "--sensor-angles-deg", "0,37.5,101.25,180", "--hit-angle-deg", "0",
    )  # fmt: skip
    assert code == 0, out
    # the 72-element model resolves orders to 9: the fine ring's speeds over the same orders
    assert out["critical_speed_kmh"] == pytest.approx(orders_1_to_9_kmh(fine), rel=0.02)
    assert out["s_n_per_mass"] == pytest.approx(float(np.mean(PRESET.s_n / PRESET.mass)), rel=0.02)


def test_the_files_node_geometry_gives_the_angles(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    export = tr.measure.frf_export(hits(PRESET, [0, 9, 18, 36], 3))
    # an analyser's node numbers (1..4 for the accelerometers, 9 for the hammer), not ring elements
    nodes = {0: 1, 9: 2, 18: 3, 36: 4}
    renamed = Records(
        [
            Record(f"acc {nodes[r.node or 0]}", r.abscissa, r.values, kind=r.kind, unit=r.unit,
                   abscissa_unit="Hz", node=nodes[r.node or 0], reference="hammer", reference_node=9)
            for r in export
        ]
    )  # fmt: skip
    path = tmp_path / "with-geometry.uff"
    write_records(path, renamed)
    inplane_cases.append_geometry(path, [9, 1, 2, 3, 4], [0.0, 0.0, 45.0, 90.0, 180.0], 0.3)
    code, from_file = identify_cli(capsys, "--records", str(path), "--diameter-m", "0.6")
    assert code == 0, from_file
    code, given = identify_cli(
        capsys, "--records", str(path), "--diameter-m", "0.6", "--sensor-angles-deg", "0,45,90,180",
        "--hit-angle-deg", "0",
    )  # fmt: skip
    assert code == 0
    assert from_file["critical_speed_kmh"] == pytest.approx(given["critical_speed_kmh"], rel=1e-6)


def test_a_roving_hammer_export_is_one_hit_per_reference(tmp_path: Path) -> None:
    a = tr.measure.frf_export(hits(PRESET, [0, 9, 18, 36], 3, hit=0))
    b = tr.measure.frf_export(hits(PRESET, [0, 9, 18, 36], 3, hit=18, seed=10))
    both = Records([*a, *b], source="roving hammer")
    fit = tr.identify_records(both, diameter=0.6)
    assert len(fit.hits) == 2
    assert [h.hit_element for h in fit.hits] == [0, 18]
    assert fit.critical_speed * 3.6 == pytest.approx(3.6 * tr.critical_speed(PRESET), rel=0.02)


def test_a_mobility_export_in_g_units_reads_the_same(preset_export: Path) -> None:
    acc = tr.io.read_records(preset_export)
    per_g = Records([relabel(r, r.values / 9.80665, "g/N") for r in acc])
    w = 2 * np.pi * acc[0].abscissa
    mobility = Records([relabel(r, r.values / np.where(w > 0, 1j * w, 1.0), "(m/s)/N") for r in acc])
    base = tr.identify_records(acc, diameter=0.6)
    assert tr.identify_records(per_g, diameter=0.6).critical_speed == pytest.approx(
        base.critical_speed, rel=1e-6
    )
    assert tr.identify_records(mobility, diameter=0.6).critical_speed == pytest.approx(
        base.critical_speed, rel=0.01
    )


def test_pure_noise_is_no_tyre(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "noise.uff"
    write_records(path, inplane_cases.noise_export(np.random.default_rng(3)))
    code, out = identify_cli(capsys, "--records", str(path), "--diameter-m", "0.6")
    assert code == 1
    assert out["ok"] is False and "critical_speed_kmh" not in out
    assert out["message"] and out["reason"]


def test_pure_noise_time_records_with_a_real_hit_are_no_tyre() -> None:
    rng = np.random.default_rng(7)
    fs, n = 8192.0, 4096
    t = (np.arange(n) - 82) / fs
    force = tr.measure.hammer_force(np.maximum(t, 0.0), 1e-2, 3e-4) * (t >= 0)
    recs = Records(
        [
            Record(f"acc {j}", t, rng.normal(size=n), unit="m/s^2", node=e)
            for j, e in enumerate((0, 9, 18, 36))
        ]
        + [Record("hammer force", t, force, unit="N", node=0)]
    )
    for model in ("auto", "in-plane", "radial"):
        with pytest.raises(tr.IdentificationError):
            tr.identify_records(recs, diameter=0.6, model=model)  # type: ignore[call-overload]


def test_a_tyre_the_radial_ring_cannot_explain_is_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    ring = inplane_cases.issue_ring()
    path = tmp_path / "in-plane.uff"
    write_records(path, inplane_cases.frf_export(ring, [0, 45, 90, 180], n_hits=3))
    code, out = identify_cli(
        capsys, "--records", str(path), "--diameter-m", "0.632", "--sensor-angles-deg", "0,45,90,180",
        "--hit-angle-deg", "0", "--model", "radial",
    )  # fmt: skip
    assert code == 1 and out["ok"] is False
    assert "critical_speed_kmh" not in out
    assert "bands_tried" in out["evidence"]  # type: ignore[operator]


@pytest.fixture(scope="module")
def inplane_export(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("frf") / "in-plane.uff"
    write_records(path, inplane_cases.frf_export(inplane_cases.issue_ring(), [0, 45, 90, 180], n_hits=5))
    return path


def _radial_branch_errors(out: dict[str, object], orders: range) -> np.ndarray:
    truth = tr.inplane.radial_branch_hz(inplane_cases.issue_ring(), list(orders))
    got = np.asarray(out["radial_branch_hz"], dtype=float)[list(orders)]
    return np.abs(got / truth - 1.0)


def test_the_in_plane_ring_by_default_and_on_demand(
    capsys: pytest.CaptureFixture[str], inplane_export: Path, tmp_path: Path
) -> None:
    ring = inplane_cases.issue_ring()
    angles = ("--sensor-angles-deg", "0,45,90,180", "--hit-angle-deg", "0")
    code, auto = identify_cli(capsys, "--records", str(inplane_export), "--diameter-m", "0.632", *angles)
    assert code == 0 and auto["ok"] is True and auto["model"] == "in-plane"
    assert auto["model_comparison"]["chosen"] == "in-plane"  # type: ignore[index]
    assert np.all(_radial_branch_errors(auto, range(2, 10)) < 0.02)
    v_truth = 3.6 * inplane_cases.radial_branch_critical_speed(ring)
    assert auto["critical_speed_kmh"] == pytest.approx(v_truth, rel=0.03)
    save = tmp_path / "ring.toml"
    code, forced = identify_cli(
        capsys, "--records", str(inplane_export), "--diameter-m", "0.632", *angles, "--model", "in-plane",
        "--save", str(save),
    )  # fmt: skip
    assert code == 0 and forced["model"] == "in-plane"
    assert np.all(_radial_branch_errors(forced, range(1, 10)) < 0.02)
    try:
        import tomllib
    except ModuleNotFoundError:  # CPython 3.10
        import tomli as tomllib  # type: ignore[no-redef]

    back = tr.RotatingTyre(**tomllib.loads(save.read_text())["rotating_tyre"])
    assert tr.inplane.radial_branch_hz(back, [4])[0] == pytest.approx(forced["radial_branch_hz"][4], rel=1e-9)  # type: ignore[index]


def test_auto_keeps_the_radial_ring_for_a_radial_tyre(
    capsys: pytest.CaptureFixture[str], preset_export: Path
) -> None:
    code, out = identify_cli(capsys, "--records", str(preset_export), "--diameter-m", "0.6")
    assert code == 0 and out["model"] == "radial"
    assert out["model_comparison"]["chosen"] == "radial"  # type: ignore[index]


def test_time_records_of_the_in_plane_ring() -> None:
    recs = inplane_cases.records(inplane_cases.issue_ring(), [0, 45, 90, 180], noise=0.003, seed=4)
    fit = tr.identify_records(
        recs, diameter=0.632, sensor_angles_deg=[0, 45, 90, 180], hit_angle_deg=0, model="auto"
    )
    assert fit.model == "in-plane"
    v_truth = inplane_cases.radial_branch_critical_speed(inplane_cases.issue_ring())
    assert fit.critical_speed == pytest.approx(v_truth, rel=0.03)


def test_the_answer_does_not_hang_on_fmax(preset_export: Path) -> None:
    speeds = []
    for fmax in (300.0, 450.0, 600.0, None):
        fit = tr.identify_records(preset_export, diameter=0.6, fmax_hz=fmax)
        speeds.append(fit.critical_speed)
    assert max(speeds) / min(speeds) - 1 < 0.005, speeds


def test_the_delay_message_says_what_happened() -> None:
    t = np.arange(2048) / 4096.0
    quiet = [Record(f"element {e}", t, np.zeros(t.size), unit="m/s^2") for e in (0, 9, 18, 30)]
    where = positions("test", quiet, 0, "hammer", 72)
    _, _, note = _measured_half_delay(
        np.zeros((t.size, 4)), None, where, ["a", "b", "c", "d"], 72, 4096.0, 0.0, 0.0
    )
    assert note.startswith("no sensor opposite the hit (the nearest is 30.0° from that point)")
    opposite = [Record(f"element {e}", t, np.zeros(t.size), unit="m/s^2") for e in (0, 9, 18, 36)]
    where = positions("test", opposite, 0, "hammer", 72)
    # pure noise: the picker's ring fit lands in a chance basin, and for some draws its model's front
    # reaches the opposite point with a finite uncertainty (seeds 2, 3 and 7 of 0-7 here); this draw
    # gives no arrival
    noise = np.random.default_rng(4).normal(size=(t.size, 4))
    t_half, _, note = _measured_half_delay(noise, None, where, ["a", "b", "c", "d"], 72, 4096.0, 0.0, 0.0)
    assert math.isnan(t_half)
    assert "front picker found no clear first arrival at 'd'" in note


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(sensor_angles_deg=[0, 45, 90]), "gives 3 angles for 4 response channels"),
        (dict(sensor_angles_deg=[0, 45, 90, 180], sensor_elements=[0, 9, 18, 36]), "not both"),
        (dict(hit_angle_deg=0.0, hit_element=0), "not both"),
        (dict(sensor_angles_deg=[0, 45, 45, 180]), "two response channels at one angle"),
        (dict(sensor_angles_deg=[0, 45, float("nan"), 180]), "must be finite"),
    ],
)
def test_bad_positions_are_refused(preset_export: Path, kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(tr.InvalidParameterError, match=match):
        tr.identify_records(preset_export, diameter=0.6, **kwargs)  # type: ignore[arg-type]


def relabel(r: Record, values: np.ndarray, unit: str) -> Record:
    """The record with new FRF values and unit (other kinds kept as they are)."""
    frf = r.kind == "frf"
    return Record(
        r.name,
        r.abscissa,
        values if frf else r.values,
        kind=r.kind,
        unit=unit if frf else "",
        abscissa_unit="Hz",
        node=r.node,
        reference=r.reference,
        reference_node=r.reference_node,
    )


def test_bad_exports_are_refused(preset_export: Path) -> None:
    acc = tr.io.read_records(preset_export)
    t = np.arange(8) / 100.0
    mixed = Records([*acc, Record("hammer force", t, np.ones(8), unit="N")])
    with pytest.raises(tr.InvalidParameterError, match="both time records and FRFs"):
        tr.identify_records(mixed, diameter=0.6)
    odd = Records([relabel(r, r.values, "furlong/N") for r in acc])
    with pytest.raises(tr.InvalidParameterError, match="not an accelerance, mobility or receptance"):
        tr.identify_records(odd, diameter=0.6)
