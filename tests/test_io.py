"""Tests of tyre_ring.io: real UFF and FRF files, round trips, and every kind of bad file."""

from __future__ import annotations

import tempfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import tyre_ring.io._files as tio_files
from conftest import UFF_SAMPLES
from tyre_ring.errors import InvalidParameterError
from tyre_ring.io import Record, Records, read_frf_text, read_records, records_from_run, write_records

UFF_DIR = UFF_SAMPLES
needs_uff = pytest.mark.skipif(
    not (UFF_DIR / "Sample_UFF58b_bin.uff").is_file(),
    reason=f"the UFF samples are not at {UFF_DIR} (tests/data/uff-samples)",
)


def _n_function_sets(path: Path) -> int:
    import pyuff

    return int(np.sum(np.atleast_1d(pyuff.UFF(str(path)).get_set_types()) == 58))


def _single_record(name: str) -> tuple[Records, Record]:
    """The records read from a UFF sample that holds one function set, and that record."""
    path = UFF_DIR / name
    recs = read_records(path)
    assert len(recs) == _n_function_sets(path) == 1
    return recs, recs[0]


# ----------------------------------------------------------------------------------------------
# real files
# ----------------------------------------------------------------------------------------------
@needs_uff
def test_binary_uff58b_time_record() -> None:
    recs, r = _single_record("Sample_UFF58b_bin.uff")
    assert r.kind == "time" and r.name == "Mic 01" and r.unit == "Pa" and not r.is_complex
    assert len(r) == 79292
    assert r.fs_hz == pytest.approx(1 / 1.52588e-05)
    assert recs.stack().shape == (79292, 1)
    assert np.all(np.isfinite(r.values)) and np.ptp(r.values) > 0


@needs_uff
def test_ascii_uff58_psd_records() -> None:
    _, r = _single_record("sample_dataset58_psd.uff")
    assert r.kind == "psd" and not r.is_complex  # stored complex with zero imaginary part
    assert r.abscissa_unit == "Hz" and r.abscissa[0] == 0.0 and r.abscissa[-1] == 3200.0
    assert r.unit.startswith("g") and r.unit.endswith("/Hz")
    assert np.all(r.values >= 0.0)


@needs_uff
def test_geometry_only_uff_is_refused_clearly() -> None:
    path = UFF_DIR / "testlab-geometry-only.uff"
    with pytest.raises(InvalidParameterError, match="no function records") as info:
        read_records(path)
    assert str(path) in str(info.value) and "151" in str(info.value)


@needs_uff
@pytest.mark.parametrize("point", [1, 2, 3])
def test_frf_text_files(point: int) -> None:
    path = UFF_DIR / f"meas_point_{point}.txt"
    via_read = read_records(path)  # recognised by content
    direct = read_frf_text(path, unit="(m/s^2)/N")
    assert len(via_read) == len(direct) == 1
    r = direct[0]
    assert r.kind == "frf" and r.is_complex and len(r) == 1001 and r.unit == "(m/s^2)/N"
    np.testing.assert_array_equal(r.abscissa, np.arange(1001.0))
    expected = [complex(s) for s in path.read_text().split()]
    np.testing.assert_array_equal(via_read[0].values, expected)
    assert via_read[0].name == f"meas_point_{point}"


@needs_uff
def test_real_files_round_trip_through_every_format(tmp_path: Path) -> None:
    recs = Records(
        list(read_records(UFF_DIR / "meas_point_1.txt"))
        + list(read_records(UFF_DIR / "sample_dataset58_psd.uff"))
    )
    for suffix in (".npz", ".uff"):
        out = tmp_path / f"all{suffix}"
        write_records(out, recs)
        back = read_records(out)
        assert back.names == recs.names and back.kinds == recs.kinds
        for a, b in zip(recs, back, strict=True):
            np.testing.assert_allclose(b.values, a.values, rtol=1e-10)


# ----------------------------------------------------------------------------------------------
# round trips
# ----------------------------------------------------------------------------------------------
def _time_records() -> Records:
    rng = np.random.default_rng(0)
    data = rng.normal(size=(300, 3))
    return Records.from_array(
        data,
        3000.0,
        names=["element 0", "element 18", "hammer force"],
        unit=["m/s^2", "m/s^2", "N"],
        t0=-0.01,
    )


def _frf_records() -> Records:
    f = np.linspace(0.0, 500.0, 251)
    h = 1.0 / (100.0**2 - f**2 + 2j * 0.02 * 100.0 * f)
    return Records(
        [
            Record(
                "H 0",
                f,
                h,
                kind="frf",
                unit="(m/s^2)/N",
                abscissa_unit="Hz",
                reference="hammer force",
            ),
            Record(
                "H 18",
                f,
                2 * h,
                kind="frf",
                unit="(m/s^2)/N",
                abscissa_unit="Hz",
                reference="hammer force",
            ),
        ]
    )


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".uff", "binary.uff"])
@pytest.mark.parametrize("which", ["time", "frf"])
def test_round_trip(tmp_path: Path, suffix: str, which: str) -> None:
    recs = _time_records() if which == "time" else _frf_records()
    path = tmp_path / f"r{suffix}"
    write_records(path, recs, binary=suffix.startswith("binary"))
    back = read_records(path)
    assert len(back) == len(recs)
    assert back.names == recs.names and back.kinds == recs.kinds and back.units == recs.units
    uff = suffix.endswith(".uff")
    # UFF keeps the abscissa as start and step with 6 significant digits; data in full precision
    ab_tol = 1e-5 if uff else 0.0
    for a, b in zip(recs, back, strict=True):
        np.testing.assert_allclose(b.abscissa, a.abscissa, rtol=ab_tol, atol=ab_tol * 1e-2)
        np.testing.assert_allclose(b.values, a.values, rtol=1e-10 if suffix == ".uff" else 0)
        assert b.is_complex == a.is_complex
    if which == "time":
        assert back.fs_hz == pytest.approx(3000.0, rel=1e-5)
        assert back.stack().shape == (300, 3)
    if suffix in (".csv", ".npz") and which == "frf":
        assert back[0].reference == "hammer force"


@settings(max_examples=20, deadline=None)
@given(
    data=hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=2, max_dims=2, min_side=2, max_side=6),
        elements=st.floats(-1e300, 1e300, allow_nan=False),
    ),
    fs=st.floats(1.0, 1e6),
)
def test_csv_and_npz_round_trips_are_exact(data: np.ndarray, fs: float) -> None:
    recs = Records.from_array(data, fs, unit="m")
    with tempfile.TemporaryDirectory() as d:
        for name in ("a.csv", "a.npz"):
            write_records(Path(d) / name, recs)
            back = read_records(Path(d) / name)
            np.testing.assert_array_equal(back.stack(), data)
            np.testing.assert_array_equal(back.abscissa, recs.abscissa)


def test_write_a_simulated_run(tmp_path: Path) -> None:
    t = np.arange(50) * 1e-4
    acc = np.stack([np.sin(1e3 * t), np.cos(1e3 * t)], axis=1)
    run = SimpleNamespace(t=t, acceleration=acc, velocity=acc, displacement=acc, sensors=[0, 18], dt=1e-4)
    for suffix in (".csv", ".npz", ".uff"):
        path = tmp_path / f"run{suffix}"
        write_records(path, run)
        back = read_records(path)
        assert back.names == ("element 0", "element 18")
        assert back.units == ("m/s^2", "m/s^2")
        np.testing.assert_allclose(back.stack(), acc, rtol=1e-10)


@pytest.mark.parametrize(
    ("name", "unit", "expected"),
    [
        ("channel 3", "N", True),
        ("load cell", "kN", True),
        ("load cell", " lbf ", True),
        ("Hammer", "", True),
        ("impact force", "V", True),
        ("element 0", "m/s^2", False),
        ("element 0", "Nm", False),
    ],
)
def test_force_channels_are_told_by_unit_or_name(name: str, unit: str, expected: bool) -> None:
    assert Record(name, [0.0, 1.0], [0.0, 1.0], unit=unit).is_force is expected


def test_records_from_array_refuses_complex_and_non_numeric_values() -> None:
    with pytest.raises(InvalidParameterError, match="real"):
        Records.from_array(np.ones(4) * 1j, 10.0)
    with pytest.raises(InvalidParameterError, match="not an array of numbers"):
        Records.from_array([["a", "b"]], 10.0)
    assert Records.from_array([[1, 2], [3, 4]], 10.0).stack().tolist() == [[1.0, 2.0], [3.0, 4.0]]


def test_simulated_records_carry_the_si_units_of_their_quantity() -> None:
    t = np.arange(3) * 1e-3
    run = SimpleNamespace(
        t=t,
        acceleration=np.zeros((3, 1)),
        velocity=np.zeros((3, 1)),
        displacement=np.zeros((3, 1)),
        sensors=[5],
    )
    units = {q: records_from_run(run, q).units for q in ("acceleration", "velocity", "displacement")}
    assert units == {"acceleration": ("m/s^2",), "velocity": ("m/s",), "displacement": ("m",)}
    with pytest.raises(InvalidParameterError, match="quantity must be one of"):
        records_from_run(run, "force")


def test_headerless_csv_npy_and_generic_npz(tmp_path: Path) -> None:
    data = np.arange(12.0).reshape(6, 2)
    (tmp_path / "plain.csv").write_text("\n".join(f"{a} {b}" for a, b in data))
    recs = read_records(tmp_path / "plain.csv")
    assert recs[0].abscissa_unit == "sample" and recs.fs_hz_or_none() is None
    assert read_records(tmp_path / "plain.csv", fs_hz=10.0).fs_hz == pytest.approx(10.0)
    np.save(tmp_path / "a.npy", data)
    recs = read_records(tmp_path / "a.npy", fs_hz=256.0)
    np.testing.assert_array_equal(recs.stack(), data)
    np.savez(tmp_path / "g.npz", t=np.arange(6) / 100.0, acceleration=data, label=np.array("x"))
    recs = read_records(tmp_path / "g.npz")
    assert recs.names == ("acceleration 0", "acceleration 1") and recs.fs_hz == pytest.approx(100)


def test_records_api() -> None:
    recs = _time_records()
    assert len(recs) == 3 and recs["element 18"] is recs[1]
    assert recs.select(unit="N").names == ("hammer force",)
    assert recs[1:].names == ("element 18", "hammer force")
    with pytest.raises(KeyError):
        recs["nope"]
    mixed = Records([recs[0], Record("short", np.arange(3.0), np.ones(3))])
    assert not mixed.can_stack()
    with pytest.raises(InvalidParameterError, match="different lengths"):
        mixed.stack()
    with pytest.raises(InvalidParameterError):
        Record("bad", np.arange(3.0), np.ones(4))
    with pytest.raises(InvalidParameterError):
        Record("bad", np.arange(3.0), np.ones(3), kind="nonsense")
    with pytest.raises(InvalidParameterError):
        Record("bad", np.array([0.0, 2.0, 1.0]), np.ones(3))
    assert not recs[0].values.flags.writeable


# ----------------------------------------------------------------------------------------------
# bad files
# ----------------------------------------------------------------------------------------------
BAD_FILES: dict[str, bytes] = {
    "empty.csv": b"",
    "blank.csv": b"\n\n   \n",
    "ragged.csv": b"time [s],a [m]\n0,1\n0.1,2,3\n",
    "non_numeric.csv": b"time [s],a [m]\n0,1\n0.1,abc\n",
    "header_only.csv": b"time [s],a [m]\n",
    "nan.csv": b"time [s],a [m]\n0,1\n0.1,nan\n",
    "unsorted_time.csv": b"time [s],a [m]\n0,1\n0.2,2\n0.1,3\n",
    "lone_imag.csv": b"frequency [Hz],H [m] (im)\n0,1\n1,2\n",
    "bad_complex.txt": b"(1+2j)\n(3+4j)\nnot a number\n",
    "random.uff": bytes(np.random.default_rng(0).integers(0, 256, 3000, dtype=np.uint8)),
    "random.csv": bytes(np.random.default_rng(1).integers(0, 256, 3000, dtype=np.uint8)),
    "random.npz": b"PK\x03\x04" + bytes(np.random.default_rng(2).integers(0, 256, 500, dtype=np.uint8)),
    "random.npy": b"\x93NUMPY" + bytes(np.random.default_rng(3).integers(0, 256, 500, dtype=np.uint8)),
    "random.bin": bytes(np.random.default_rng(4).integers(0, 256, 5000, dtype=np.uint8)),
    "no_sets.uff": b"    -1\n    -1\n",
    "broken58.uff": b"    -1\n    58\nid1\nid2\n    -1\n",
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_files_raise_invalid_parameter_naming_the_file(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    path.write_bytes(BAD_FILES[name])
    with pytest.raises(InvalidParameterError) as info:
        read_records(path)
    assert str(path) in str(info.value)


def test_pickled_npz_and_object_npy_are_refused(tmp_path: Path) -> None:
    np.savez(tmp_path / "obj.npz", a=np.array([{"x": 1}], dtype=object))
    with pytest.raises(InvalidParameterError, match=r"obj\.npz"):
        read_records(tmp_path / "obj.npz")
    np.save(tmp_path / "obj.npy", np.array([{"x": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(InvalidParameterError, match=r"obj\.npy"):
        read_records(tmp_path / "obj.npy")
    good = tmp_path / "trunc.npy"
    np.save(good, np.ones((1000, 4)))
    good.write_bytes(good.read_bytes()[:2000])
    with pytest.raises(InvalidParameterError, match=r"trunc\.npy"):
        read_records(good)


def test_missing_path_and_directory(tmp_path: Path) -> None:
    with pytest.raises(InvalidParameterError, match="no such file"):
        read_records(tmp_path / "missing.csv")
    with pytest.raises(InvalidParameterError, match="not a regular file"):
        read_records(tmp_path)


def test_file_too_big_for_memory_is_refused_before_reading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "big.csv"
    write_records(path, _time_records())
    monkeypatch.setattr(tio_files, "_available_memory_bytes", lambda: 1000)
    with pytest.raises(InvalidParameterError, match="too big") as info:
        read_records(path)
    assert str(path) in str(info.value)
    npz = tmp_path / "big.npz"
    monkeypatch.undo()
    write_records(npz, _time_records())
    monkeypatch.setattr(tio_files, "_available_memory_bytes", lambda: 1000)
    with pytest.raises(InvalidParameterError, match="too big"):
        read_records(npz)


def test_bad_writes(tmp_path: Path) -> None:
    mixed = Records([Record("a", np.arange(3.0), np.ones(3)), Record("b", np.arange(4.0), np.ones(4))])
    with pytest.raises(InvalidParameterError, match="different lengths"):
        write_records(tmp_path / "m.csv", mixed)
    write_records(tmp_path / "m.npz", mixed)  # NPZ and UFF hold records of any abscissa
    assert len(read_records(tmp_path / "m.npz")) == 2
    with pytest.raises(InvalidParameterError, match="unknown output format"):
        write_records(tmp_path / "m.xlsx", mixed)
    with pytest.raises(InvalidParameterError, match="does not exist"):
        write_records(tmp_path / "nodir" / "m.csv", mixed)
    with pytest.raises(InvalidParameterError):
        write_records(tmp_path / "m.csv", "not records")
    with pytest.raises(InvalidParameterError):
        write_records(tmp_path / "m.uff", Records([Record("x" * 81, np.arange(3.0), np.ones(3))]))
