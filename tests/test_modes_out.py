"""The identified modes as UFF dataset 55: write_modes/read_modes round trips, files of other programs,
`tyre-ring identify --records ... --modes-out`, the shapes of the preset's virtual hammer test, bad paths."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring.cli import main
from tyre_ring.dispersion import order_frequency_hz
from tyre_ring.errors import InvalidParameterError
from tyre_ring.identify import RecordsIdentification
from tyre_ring.io import Mode, Records, read_modes, write_modes, write_records

SENSORS = [0, 9, 18, 36]
#: UFF 55 keeps six significant digits (E13.5)
DIGITS = 1e-5


def _mac(a: np.ndarray, b: np.ndarray) -> float:
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


def _same_shape(got: np.ndarray, want: np.ndarray) -> None:
    scale = float(np.max(np.abs(want)))
    np.testing.assert_allclose(got, want, rtol=DIGITS, atol=DIGITS * scale)


@pytest.fixture(scope="module")
def hit_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The preset's virtual hammer test (hit at element 0, sensors at 0°, 45°, 90°, 180°) as UFF 58."""
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    run = tr.simulate(tyre, tr.Hammer(duration=3e-4), duration=0.4, integrator="exact", sensors=SENSORS)
    path = tmp_path_factory.mktemp("modes") / "hit.uff"
    write_records(path, tr.measure.virtual_measurement(run, 8192.0, pretrigger_s=0.01))
    return path


@pytest.fixture(scope="module")
def fit(hit_file: Path) -> RecordsIdentification:
    return tr.identify_records(hit_file, diameter=tr.Tyre.preset("pirelli-175-70-r13").diameter)


# --------------------------------------------------------------------------------------------------
# write_modes / read_modes
# --------------------------------------------------------------------------------------------------
def test_modes_round_trip_through_uff_55(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    modes = [
        Mode(81.8813, 0.0201491, (0, 9, 18, 36), rng.normal(size=4) + 1j * rng.normal(size=4), 1, "order 1"),
        Mode(136.327, 0.0172237, (101, 102, 103), [1.0, -0.997 + 1e-3j, 2e-4j], order=4),
        Mode(1234.5, -1e-4, (7,), [3.5e-7 - 1.2e-9j], name="a membrane mode"),
    ]
    path = tmp_path / "modes.unv"
    write_modes(path, modes)
    back = read_modes(path)
    assert len(back) == len(modes)
    for got, want in zip(back, modes, strict=True):
        assert got.frequency_hz == pytest.approx(want.frequency_hz, rel=DIGITS)
        assert got.damping_ratio == pytest.approx(want.damping_ratio, rel=DIGITS)
        assert got.nodes == want.nodes
        assert (got.order, got.name) == (want.order, want.name)
        _same_shape(got.shape, want.shape)
        assert not got.shape.flags.writeable


def test_other_programs_modes_are_read(tmp_path: Path) -> None:
    import pyuff

    shape = np.array([0.5, -1.0, 0.25])
    zero = np.zeros(3)
    common = {"model_type": 1, "data_ch": 2, "spec_data_type": 8, "node_nums": np.array([4, 5, 6])}
    # the datasets as pyuff.prepare_55 builds them (up to pyuff 2.5 it refuses a complex shape)
    normal = dict(
        type=55, analysis_type=2, r1=zero, r2=zero, r3=shape, load_case=1, mode_n=1, freq=42.0,
        modal_m=0.0, modal_damp_vis=0.03, modal_damp_his=0.0, id1="first bending", **common,
    )  # fmt: skip
    zeta, f = 0.02, 100.0
    w = 2 * np.pi * f
    eig = complex(-zeta * w, w * np.sqrt(1 - zeta**2))
    complex_mode = dict(
        type=55, analysis_type=3, r1=shape + 0j, r2=zero + 0j, r3=zero + 0j, load_case=1, mode_n=2, eig=eig,
        **common,
    )  # fmt: skip
    path = tmp_path / "test-lab.uff"
    pyuff.UFF(str(path)).write_sets([normal, complex_mode], mode="overwrite")
    first, second = read_modes(path)
    assert (first.name, first.order, first.nodes) == ("first bending", None, (4, 5, 6))
    assert (first.frequency_hz, first.damping_ratio) == (42.0, 0.03)
    _same_shape(first.shape, shape)
    assert second.frequency_hz == pytest.approx(f, rel=DIGITS)
    assert second.damping_ratio == pytest.approx(zeta, rel=1e-4)
    _same_shape(second.shape, shape)

    both = tmp_path / "tri-axial.uff"
    pyuff.UFF(str(both)).write_sets(dict(normal, r1=shape), mode="overwrite")
    with pytest.raises(InvalidParameterError, match="more than one direction") as exc:
        read_modes(both)
    assert str(both) in str(exc.value)


def test_bad_modes_and_files_are_refused_naming_the_file(tmp_path: Path, hit_file: Path) -> None:
    good = Mode(100.0, 0.02, (1, 2), [1.0, -1.0])
    with pytest.raises(InvalidParameterError, match="missing"):
        write_modes(tmp_path / "missing" / "modes.uff", [good])
    with pytest.raises(InvalidParameterError, match="no modes"):
        write_modes(tmp_path / "none.uff", [])
    with pytest.raises(InvalidParameterError, match="80 ASCII"):
        write_modes(tmp_path / "long.uff", [replace(good, name="x" * 81)])
    with pytest.raises(InvalidParameterError, match="no such file"):
        read_modes(tmp_path / "absent.uff")
    with pytest.raises(InvalidParameterError, match="no dataset 55") as exc:
        read_modes(hit_file)  # records (dataset 58), not modes
    assert str(hit_file) in str(exc.value)
    text = tmp_path / "text.uff"
    text.write_text("not a UFF file\n")
    with pytest.raises(InvalidParameterError, match=str(text)):
        read_modes(text)
    for bad in (
        {"nodes": (1, 1)},
        {"nodes": (1, -2)},
        {"shape": [1.0]},
        {"shape": [1.0, np.nan]},
        {"frequency_hz": -1.0},
        {"damping_ratio": np.inf},
        {"order": -1},
    ):
        with pytest.raises(InvalidParameterError):
            replace(good, **bad)  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------------------
# the identification's modes, the command
# --------------------------------------------------------------------------------------------------
def test_the_order_4_shape_of_the_preset_is_cos_4_theta(fit: RecordsIdentification) -> None:
    modes = {m.order: m for m in fit.identified_modes()}
    assert 4 in modes, fit.orders
    mode = modes[4]
    assert mode.nodes == tuple(
        SENSORS
    )  # the records' UFF nodes: the elements, as virtual_measurement names them
    theta = 2.0 * np.pi * np.asarray(mode.nodes) / 72
    assert _mac(mode.shape, np.cos(4.0 * theta)) > 0.95
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    truth = order_frequency_hz(tyre.s_f / tyre.mass, tyre.s_n / tyre.mass, 4, tyre.n_elements)
    assert mode.frequency_hz == pytest.approx(float(truth), rel=0.01)


def test_the_nodes_are_the_elements_where_the_records_have_none(fit: RecordsIdentification) -> None:
    hit = replace(fit.hits[0], sensor_nodes=(101, None, 103, 104))
    assert replace(fit, hits=(hit,)).identified_modes()[0].nodes == hit.sensor_elements
    hit = replace(fit.hits[0], sensor_nodes=(101, 102, 103, 104))
    assert replace(fit, hits=(hit,)).identified_modes()[0].nodes == (101, 102, 103, 104)


def test_an_frf_export_s_own_node_numbers_are_the_modes_nodes() -> None:
    """An analyser numbers its nodes its own way (here 100 + the element): the modes keep its numbers."""
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    run = tr.simulate(tyre, tr.Hammer(duration=3e-4), duration=0.4, integrator="exact", sensors=SENSORS)
    noise = 0.003 * float(np.abs(run.acceleration).max())
    hits = [
        tr.measure.virtual_measurement(run, 8192.0, noise=noise, seed=k, pretrigger_s=0.01) for k in range(3)
    ]
    export = tr.measure.frf_export(hits)
    renumbered = Records(
        [replace(r, node=None if r.node is None else 100 + r.node) for r in export], "export"
    )
    modes = tr.identify_records(renumbered, diameter=tyre.diameter).identified_modes()
    assert modes and all(m.nodes == tuple(100 + e for e in SENSORS) for m in modes)


def test_the_command_writes_modes_another_program_reads(
    tmp_path: Path, hit_file: Path, fit: RecordsIdentification, capsys: pytest.CaptureFixture[str]
) -> None:
    import pyuff

    out = tmp_path / "new folder" / "modes.uff"
    diameter = str(tr.Tyre.preset("pirelli-175-70-r13").diameter)
    code = main(
        ["identify", "--records", str(hit_file), "--diameter-m", diameter, "--json", "--modes-out", str(out)]
    )
    assert code == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert f"wrote the modes: {out}" in captured.err
    uff = pyuff.UFF(str(out))
    types = np.atleast_1d(uff.get_set_types())
    assert list(types) == [55] * len(data["modes"])
    sets = uff.read_sets()
    sets = sets if isinstance(sets, list) else [sets]
    for d, m, mode in zip(sets, data["modes"], fit.identified_modes(), strict=True):
        assert int(d["analysis_type"]) == 2
        assert float(d["freq"]) == pytest.approx(m["model_frequency_hz"], rel=DIGITS)
        assert float(d["modal_damp_vis"]) == pytest.approx(m["damping_ratio"], rel=DIGITS)
        assert list(d["node_nums"]) == SENSORS
        by_node = dict(zip(mode.nodes, mode.shape, strict=True))
        _same_shape(np.asarray(d["r1"]), np.array([by_node[int(n)] for n in d["node_nums"]]))
        assert not np.any(d["r2"]) and not np.any(d["r3"])


def test_the_command_refuses_bad_modes_paths_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "modes.uff"
    folder.mkdir()
    absent = str(tmp_path / "no-such-records.uff")  # never read: the path is checked first
    for path, words in ((tmp_path / "modes.txt", "must end in .uff, .unv"), (folder, "is a folder")):
        assert main(["identify", "--records", absent, "--modes-out", str(path)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("tyre-ring: error: --modes-out") and words in err, err
        assert err.count("\n") == 0
