"""Large sweeps: chunks, Zarr results, resume after SIGKILL, Ctrl-C, Dask equals local, bad configs."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring import sweep

HAMMER = {
    "sweep": {"analysis": "hammer", "chunk_size": 3},
    "tyre": {"preset": "pirelli-175-70-r13"},
    "grid": {
        "s_n_per_mass": {"start": 3.0e6, "stop": 5.0e6, "num": 8},
        "s_f_per_mass": [1.5e5, 2.5e5, 3.5e5],
    },
    "options": {"duration_s": 0.03},
}


def write_toml(path: Path, config: dict) -> Path:
    import tomli_w

    path.write_text(tomli_w.dumps(config))
    return path


def values(path: Path) -> dict[str, np.ndarray]:
    ds = sweep.open_results(path)
    assert ds.attrs["complete"]
    return {name: ds[name].values for name in ds.data_vars if name not in ("chunk_done", sweep.CHECKSUM)}


def test_a_hammer_sweep_equals_direct_runs(tmp_path: Path) -> None:
    config = {**HAMMER, "options": {"duration_s": 0.03, "integrator": "symplectic_euler"}}
    spec = sweep.parse_config(config)
    assert spec.shape == (8, 3) and spec.n_chunks == 8 and spec.block == 1
    report = sweep.run_sweep(spec, tmp_path / "out.zarr", progress=False)
    assert report.computed == 8 and not report.interrupted
    ds = sweep.open_results(tmp_path / "out.zarr")
    assert ds["half_delay_ms"].dims == ("s_n_per_mass", "s_f_per_mass")
    assert ds["half_delay_ms"].attrs["units"] == "ms"
    assert ds["s_n_per_mass"].attrs["units"] == "1/s^2"
    base = tr.Tyre.preset("pirelli-175-70-r13")
    i, j = 5, 2
    tyre = base.replace(
        s_n=float(ds["s_n_per_mass"][i]) * base.mass, s_f=float(ds["s_f_per_mass"][j]) * base.mass
    )
    direct = tr.simulate(tyre, tr.Hammer(), duration=0.03, record_every=10**9)
    assert float(ds["half_delay_ms"][i, j]) == 1e3 * direct.half_delay
    # stiffer belts carry the front faster
    assert np.all(np.diff(ds["half_delay_ms"].values, axis=0) < 0)


def test_the_default_hammer_analysis_steps_exact_coarsely_to_the_fine_step_fronts(tmp_path: Path) -> None:
    # integrator "auto": exact at a step of 1/omega_max, the detector's crossings found inside steps
    spec = sweep.parse_config(HAMMER)
    sweep.run_sweep(spec, tmp_path / "out.zarr", progress=False)
    ds = sweep.open_results(tmp_path / "out.zarr")
    base = tr.Tyre.preset("pirelli-175-70-r13")
    for i, j in [(0, 0), (5, 2), (7, 1)]:
        tyre = base.replace(
            s_n=float(ds["s_n_per_mass"][i]) * base.mass, s_f=float(ds["s_f_per_mass"][j]) * base.mass
        )
        fine = tr.simulate(tyre, tr.Hammer(), duration=0.03, dt=5e-6, integrator="exact", record_every=10**9)
        assert float(ds["half_delay_ms"][i, j]) == pytest.approx(1e3 * fine.half_delay, rel=1e-3)
        assert float(ds["front_speed_kmh"][i, j]) == pytest.approx(3.6 * fine.front_speed, rel=1e-3)


@pytest.mark.parametrize("analysis", ["modes", "critical_speed"])
def test_closed_form_analyses_equal_the_per_tyre_ones(analysis: str) -> None:
    grid = {
        "s_n_per_mass": {"start": 2e6, "stop": 8e6, "num": 5},
        "d_n": [1.0, 5.0],
        "s_b": [0.0, 40.0],
        "diameter": [0.55, 0.6],
    }
    spec = sweep.parse_config({"sweep": {"analysis": analysis}, "grid": grid})
    assert spec.n_chunks == 1
    got = sweep.run_chunk(spec, 0)
    orders = spec.options.get("orders", [])
    for index, tyre in zip(np.ndindex(*spec.shape), spec.tyres(0, spec.shape[0]), strict=True):
        if analysis == "modes":
            m = tr.modes(tyre)
            k = [m.index_of(o) for o in orders]
            np.testing.assert_allclose(got["frequency_hz"][index], m.frequency_hz[k], rtol=1e-13)
            np.testing.assert_allclose(got["damping_ratio"][index], m.damping_ratio[k], rtol=1e-13)
        else:
            assert got["critical_speed_kmh"][index] == pytest.approx(3.6 * tr.critical_speed(tyre), rel=1e-13)


def test_modes_and_critical_speed_analyses(tmp_path: Path, preset: tr.Tyre) -> None:
    config = {
        "sweep": {"analysis": "modes"},
        "grid": {"pressure_mpa": [0.15, 0.2, 0.25]},
        "options": {"orders": [1, 4]},
    }
    sweep.run_sweep(sweep.parse_config(config), tmp_path / "m.zarr", progress=False)
    got = values(tmp_path / "m.zarr")
    m = tr.modes(preset)
    assert got["frequency_hz"][1, 1] == pytest.approx(m.frequency_hz[m.index_of(4)])
    config = {"sweep": {"analysis": "critical_speed"}, "grid": {"pressure_mpa": [0.15, 0.2, 0.25]}}
    sweep.run_sweep(sweep.parse_config(config), tmp_path / "c.zarr", progress=False)
    vcr = values(tmp_path / "c.zarr")["critical_speed_kmh"]
    assert vcr[1] == pytest.approx(3.6 * tr.critical_speed(preset))
    assert vcr[0] < vcr[1] < vcr[2]


def test_the_example_pressure_speed_map(tmp_path: Path) -> None:
    example = Path(__file__).resolve().parents[1] / "examples" / "pressure-speed-map.toml"
    spec = sweep.load_config(example)
    sweep.run_sweep(spec, tmp_path / "ps.zarr", progress=False)
    ds = sweep.open_results(tmp_path / "ps.zarr")
    onset = ds["speed_kmh"].where(ds["standing_wave"]).min("speed_kmh").values
    assert np.all(np.diff(onset) >= 0)  # lower pressure: standing waves from a lower speed
    assert np.all(onset >= ds["critical_speed_kmh"].isel(speed_kmh=0).values - 1e-9)


def test_resume_recomputes_nothing_and_a_changed_config_is_refused(tmp_path: Path) -> None:
    spec = sweep.parse_config(HAMMER)
    out = tmp_path / "out.zarr"
    first = sweep.run_sweep(spec, out, progress=False)
    again = sweep.run_sweep(spec, out, progress=False)
    assert first.computed == 8 and again.computed == 0 and again.skipped == 8
    changed = {**HAMMER, "options": {"duration_s": 0.05}}
    with pytest.raises(tr.InvalidParameterError, match="different sweep"):
        sweep.run_sweep(sweep.parse_config(changed), out, progress=False)


def test_the_chunking_is_not_part_of_the_sweep(tmp_path: Path) -> None:
    # the results do not depend on the chunking: the default written out, or any chunk_size that keeps
    # the store's layout (here one row of the first variable a chunk), resumes the same sweep
    out = tmp_path / "out.zarr"
    implicit = {**HAMMER, "sweep": {"analysis": "hammer"}}
    explicit = {**HAMMER, "sweep": {"analysis": "hammer", "chunk_size": 2000}}
    first = sweep.run_sweep(sweep.parse_config(implicit), out, progress=False)
    assert first.n_chunks == 1 and first.computed == 1
    again = sweep.run_sweep(sweep.parse_config(explicit), out, progress=False)
    assert again.computed == 0 and again.skipped == 1
    rows = tmp_path / "rows.zarr"
    sweep.run_sweep(sweep.parse_config(HAMMER), rows, progress=False)  # 3 runs a chunk = one row
    same_layout = {**HAMMER, "sweep": {"analysis": "hammer", "chunk_size": 5}}
    assert sweep.parse_config(same_layout).block == sweep.parse_config(HAMMER).block == 1
    resumed = sweep.run_sweep(sweep.parse_config(same_layout), rows, progress=False)
    assert resumed.computed == 0 and resumed.skipped == 8


def test_a_new_layout_is_refused_with_the_reason_and_the_way_out(tmp_path: Path) -> None:
    out = tmp_path / "out.zarr"
    sweep.run_sweep(sweep.parse_config(HAMMER), out, progress=False)
    before = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    wider = {**HAMMER, "sweep": {"analysis": "hammer", "chunk_size": 6}}  # two rows a chunk
    with pytest.raises(tr.InvalidParameterError) as info:
        sweep.run_sweep(sweep.parse_config(wider), out, progress=False)
    message = str(info.value)
    assert "chunks of 3 runs" in message and "chunk_size = 6" in message
    assert "To resume, set chunk_size = 3" in message and "different sweep" not in message
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*")) == before  # nothing touched


#: a sweep of 30 chunks that a hook interrupts after its third chunk is on disk: no timing involved
INTERRUPT_AFTER_CHUNK = """
import os, signal, sys
from tyre_ring import cli, sweep

how, config, out = sys.argv[1:]
original = sweep.run_sweep

def run_sweep(*args, **kwargs):
    def on_chunk(chunk):
        if chunk == 2:
            os.kill(os.getpid(), getattr(signal, how))
    return original(*args, on_chunk=on_chunk, **kwargs)

sweep.run_sweep = run_sweep
sys.exit(cli.main(["sweep", "--config", config, "--out", out, "--quiet"]))
"""


def chunks_done(out: Path) -> int:
    return int(sweep.open_results(out)["chunk_done"].values.sum())


SLOW = {
    "sweep": {"analysis": "hammer", "chunk_size": 4},
    "grid": {"s_n_per_mass": {"start": 3.0e6, "stop": 5.0e6, "num": 120}},
    "options": {"duration_s": 0.1},
}


@pytest.mark.parametrize("how", ["SIGKILL", "SIGINT"])
def test_an_interrupted_sweep_resumes_to_the_uninterrupted_result(tmp_path: Path, how: str) -> None:
    config = write_toml(tmp_path / "slow.toml", SLOW)
    reference = tmp_path / "reference.zarr"
    sweep.run_sweep(sweep.load_config(config), reference, progress=False)
    out = tmp_path / "out.zarr"
    proc = subprocess.run(
        [sys.executable, "-c", INTERRUPT_AFTER_CHUNK, how, str(config), str(out)],
        capture_output=True,
        timeout=120,
        check=False,
    )
    done = chunks_done(out)
    if how == "SIGINT":
        # Ctrl-C during chunk 2's hook: that chunk is saved, the loop stops before the next one
        assert proc.returncode == 130, proc.stderr
        assert done == 3
        assert b"interrupted: 3 of 30 chunks are saved" in proc.stderr and b"resume" in proc.stderr
        assert b"Traceback" not in proc.stderr
    else:
        assert proc.returncode == -signal.SIGKILL
        assert done == 3  # chunks 0-2 were on disk before the kill
    report = sweep.run_sweep(sweep.load_config(config), out, progress=False)
    assert report.skipped == 3 and report.computed == 27
    for name, ref in values(reference).items():
        np.testing.assert_array_equal(values(out)[name], ref)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.filterwarnings("ignore::ResourceWarning")
@pytest.mark.filterwarnings("ignore::UserWarning")
def test_dask_local_cluster_gives_the_bits_of_the_local_run(tmp_path: Path) -> None:
    from dask.distributed import Client, LocalCluster

    rolling = {
        "sweep": {"analysis": "rolling", "chunk_size": 2},
        "grid": {"pressure_mpa": [0.18, 0.2, 0.22], "speed_kmh": [150, 230]},
        "options": {"duration_s": 0.2},
    }
    specs = {"hammer": (sweep.parse_config(HAMMER), 8), "rolling": (sweep.parse_config(rolling), 3)}
    for name, (spec, _) in specs.items():
        sweep.run_sweep(spec, tmp_path / f"local-{name}.zarr", progress=False)
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        for name, (spec, chunks) in specs.items():
            report = sweep.run_sweep(spec, tmp_path / f"dask-{name}.zarr", client=client, progress=False)
            assert report.computed == chunks
    for name in specs:
        local, remote = values(tmp_path / f"local-{name}.zarr"), values(tmp_path / f"dask-{name}.zarr")
        for var in local:
            np.testing.assert_array_equal(local[var], remote[var])


@pytest.mark.parametrize(
    ("config", "match"),
    [
        ({"grid": {"s_n": [1e5]}}, "analysis is missing"),
        ({"sweep": {"analysis": "fourier"}, "grid": {"s_n": [1e5]}}, "unknown sweep.analysis"),
        ({"sweep": {"analysis": "hammer"}, "grid": {"colour": [1]}}, "unknown grid variable 'colour'"),
        ({"sweep": {"analysis": "hammer"}, "grid": {}}, "grid"),
        ({"sweep": {"analysis": "hammer"}, "grid": {"s_n": []}}, "empty"),
        ({"sweep": {"analysis": "hammer"}, "grid": {"s_n": {"start": 2, "stop": 1, "step": 1}}}, "step"),
        ({"sweep": {"analysis": "hammer"}, "grid": {"s_n": {"start": 1, "stop": 2}}}, "exactly one"),
        ({"sweep": {"analysis": "hammer"}, "grid": {"s_n": ["a"]}}, "numbers"),
        ({"sweep": {"analysis": "hammer"}, "grid": {"s_n": "lots"}}, "list of values"),
        ({"sweep": {"analysis": "hammer"}, "grid": {"s_n": [-1.0]}}, "s_n"),
        ({"sweep": {"analysis": "hammer", "chunk_size": 0}, "grid": {"s_n": [1e5]}}, "chunk_size"),
        (
            {"sweep": {"analysis": "hammer"}, "grid": {"s_n": [1e5]}, "options": {"depth_m": 1.0}},
            "unknown option",
        ),
        (
            {"sweep": {"analysis": "hammer"}, "grid": {"s_n": [1e5]}, "options": {"duration_s": "x"}},
            "must be a",
        ),
        ({"sweep": {"analysis": "steady_wave"}, "grid": {"s_n": [1e5]}}, "needs grid.speed_kmh"),
        ({"sweep": {"analysis": "hammer"}, "grid": {"speed_kmh": [100.0]}}, "steady_wave' or 'rolling"),
        ({"sweep": {"analysis": "rolling"}, "grid": {"s_n": [1e5]}}, "'rolling' needs grid.speed_kmh"),
        (
            {"sweep": {"analysis": "rolling"}, "grid": {"speed_kmh": [100.0]}, "options": {"mode": "x"}},
            "option mode = 'x': choose one of",
        ),
        (
            {
                "sweep": {"analysis": "rolling"},
                "grid": {"speed_kmh": [100.0]},
                "options": {"integrator": "rk4"},
            },
            "option integrator = 'rk4'",
        ),
        (
            {
                "sweep": {"analysis": "rolling"},
                "grid": {"speed_kmh": [100.0]},
                "options": {"duration_s": 0.1},
            },
            "no room to settle",
        ),
        (
            {"sweep": {"analysis": "rolling"}, "grid": {"speed_kmh": [100.0]}, "options": {"dt_s": -1e-5}},
            "dt_s = -1e-05 must be positive",
        ),
        (
            {"sweep": {"analysis": "rolling"}, "grid": {"n_elements": [36, 72], "speed_kmh": [100.0]}},
            "a rolling sweep runs one element count",
        ),
        (
            {
                "sweep": {"analysis": "rolling"},
                "grid": {"speed_kmh": [100.0]},
                "options": {"mode": "prescribed", "load_n": 3000.0},
            },
            "load_n is the footprint's force",
        ),
        (
            {"sweep": {"analysis": "hammer"}, "grid": {"s_n": [1e5]}, "tyre": {"preset": "x"}},
            "unknown preset",
        ),
        ({"sweep": {"analysis": "hammer"}, "grid": {"s_n": [1e5]}, "extra": {}}, "unknown section"),
    ],
)
def test_bad_configs_are_refused_clearly(config: dict, match: str) -> None:
    with pytest.raises(tr.InvalidParameterError, match=match):
        sweep.parse_config(config)


def test_bad_config_files_and_the_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from tyre_ring.cli import main

    (tmp_path / "bad.toml").write_text("[sweep\n")
    with pytest.raises(tr.InvalidParameterError, match=r"bad\.toml: not valid TOML"):
        sweep.load_config(tmp_path / "bad.toml")
    assert main(["sweep", "--config", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "o.zarr")]) == 1
    config = write_toml(tmp_path / "ok.toml", HAMMER)
    assert main(["sweep", "--config", str(config)]) == 2  # a usage error: --out is missing
    assert "--out" in capsys.readouterr().err
    not_a_sweep = tmp_path / "plain"
    not_a_sweep.mkdir()
    assert main(["sweep", "--config", str(config), "--out", str(not_a_sweep), "--quiet"]) == 1
    assert os.listdir(not_a_sweep) == []


# ---- stores that check themselves ----------------------------------------------------------------
#: three chunks (one pressure each) of every output type: bool, int, float
SMALL_MAP = {
    "sweep": {"analysis": "steady_wave", "chunk_size": 5},
    "grid": {"pressure_mpa": [0.15, 0.2, 0.25], "speed_kmh": {"start": 100, "stop": 300, "step": 50}},
}
DAMAGED_CHUNK = 1


@pytest.fixture(scope="module")
def small_map(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, np.ndarray]]:
    out = tmp_path_factory.mktemp("reference") / "map.zarr"
    sweep.run_sweep(sweep.parse_config(SMALL_MAP), out, progress=False)
    return out, values(out)


def _chunk_file(out: Path, name: str, chunk: int) -> Path:
    """The file of one chunk of a variable (Zarr format 2: "1.0" for chunk 1 of a 2-d array)."""
    (path,) = [p for p in (out / name).iterdir() if p.name.split(".")[0] == str(chunk)]
    return path


def _damage(path: Path, how: str) -> None:
    data = path.read_bytes()
    if how == "flip":  # a disk error: bytes in the middle and at the end turned over
        damaged = bytearray(data)
        for i in (len(data) // 2, len(data) - 1):
            damaged[i] ^= 0xFF
        path.write_bytes(bytes(damaged))
    elif how == "truncate":  # a copy cut short
        path.write_bytes(data[: len(data) // 2])
    else:
        path.unlink()


OUTPUTS = list(sweep.ANALYSES["steady_wave"]["outputs"])


@pytest.mark.parametrize("how", ["flip", "truncate", "delete"])
@pytest.mark.parametrize("name", [*OUTPUTS, sweep.CHECKSUM])
def test_a_damaged_chunk_is_found_and_recomputed_to_the_bit(
    tmp_path: Path, small_map: tuple[Path, dict[str, np.ndarray]], name: str, how: str
) -> None:
    reference, expected = small_map
    out = tmp_path / "map.zarr"
    shutil.copytree(reference, out)
    _damage(_chunk_file(out, name, DAMAGED_CHUNK), how)
    check = sweep.verify_results(out)
    assert not check.ok and set(check.damaged) == {DAMAGED_CHUNK} and check.intact == (0, 2)
    assert name in check.damaged[DAMAGED_CHUNK] or name == sweep.CHECKSUM
    assert f"chunk {DAMAGED_CHUNK}: " in check.summary() and "again to recompute" in check.summary()
    report = sweep.run_sweep(sweep.parse_config(SMALL_MAP), out, progress=False)
    assert (report.computed, report.skipped, report.healed) == (1, 2, (DAMAGED_CHUNK,))
    for var, ref in expected.items():
        np.testing.assert_array_equal(values(out)[var], ref)
    assert sweep.verify_results(out).complete


@pytest.mark.parametrize("how", ["flip", "truncate", "delete"])
def test_a_damaged_done_flag_makes_its_chunk_computed_again(
    tmp_path: Path, small_map: tuple[Path, dict[str, np.ndarray]], how: str
) -> None:
    reference, expected = small_map
    out = tmp_path / "map.zarr"
    shutil.copytree(reference, out)
    _damage(_chunk_file(out, "chunk_done", DAMAGED_CHUNK), how)
    check = sweep.verify_results(out)
    assert check.intact == (0, 2) and not check.complete
    report = sweep.run_sweep(sweep.parse_config(SMALL_MAP), out, progress=False)
    assert (report.computed, report.skipped) == (1, 2)
    for var, ref in expected.items():
        np.testing.assert_array_equal(values(out)[var], ref)


def test_a_chunk_whose_inputs_changed_is_refused_naming_it(
    tmp_path: Path, small_map: tuple[Path, dict[str, np.ndarray]]
) -> None:
    import zarr

    out = tmp_path / "map.zarr"
    shutil.copytree(small_map[0], out)
    zarr.open_array(str(out / "pressure_mpa"), mode="r+")[DAMAGED_CHUNK] = 0.3
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    with pytest.raises(tr.InvalidParameterError) as info:
        sweep.run_sweep(sweep.parse_config(SMALL_MAP), out, progress=False)
    message = str(info.value)
    assert f"chunk {DAMAGED_CHUNK}: pressure_mpa holds [0.3], not [0.2]" in message
    assert "cannot be recomputed in place" in message and "chunk 0" not in message
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # nothing touched
    assert set(sweep.verify_results(out).changed) == {DAMAGED_CHUNK}


def test_a_store_without_checksums_is_recomputed_whole(
    tmp_path: Path, small_map: tuple[Path, dict[str, np.ndarray]]
) -> None:
    out = tmp_path / "map.zarr"
    shutil.copytree(small_map[0], out)
    shutil.rmtree(out / sweep.CHECKSUM)  # as written before stores had checksums
    with pytest.raises(tr.InvalidParameterError, match="cannot be verified"):
        sweep.verify_results(out)
    report = sweep.run_sweep(sweep.parse_config(SMALL_MAP), out, progress=False)
    assert report.computed == 3 and report.healed == (0, 1, 2)
    assert sweep.verify_results(out).complete
    for var, ref in small_map[1].items():
        np.testing.assert_array_equal(values(out)[var], ref)


def test_the_command_verifies_and_heals(
    tmp_path: Path, small_map: tuple[Path, dict[str, np.ndarray]], capsys: pytest.CaptureFixture[str]
) -> None:
    from tyre_ring.cli import main

    out = tmp_path / "map.zarr"
    shutil.copytree(small_map[0], out)
    config = write_toml(tmp_path / "map.toml", SMALL_MAP)
    assert main(["sweep", "--verify", str(out)]) == 0
    assert capsys.readouterr().out == f"sweep: {out}: 3 of 3 chunks verified (complete)\n"
    _damage(_chunk_file(out, "amplitude_m", DAMAGED_CHUNK), "flip")
    assert main(["sweep", "--verify", str(out)]) == 1
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert "1 of 3 chunks are damaged: chunk 1: amplitude_m" in captured.err
    assert main(["sweep", "--config", str(config), "--out", str(out)]) == 0
    assert "1 chunks computed (1 of them found damaged on disk), 2 already done" in capsys.readouterr().out
    assert main(["sweep", "--verify", str(out), "--json"]) == 0
    assert '"complete": true' in capsys.readouterr().out


def test_a_store_of_another_analysis_or_missing_a_variable_says_so(
    tmp_path: Path, small_map: tuple[Path, dict[str, np.ndarray]]
) -> None:
    out = tmp_path / "map.zarr"
    shutil.copytree(small_map[0], out)
    other = sweep.parse_config({"sweep": {"analysis": "critical_speed"}, "grid": {"pressure_mpa": [0.2]}})
    with pytest.raises(tr.InvalidParameterError) as info:
        sweep.run_sweep(other, out, progress=False)
    assert "holds a different sweep (analysis 'steady_wave', not 'critical_speed')" in str(info.value)
    shutil.rmtree(out / "amplitude_m")
    with pytest.raises(tr.InvalidParameterError, match=r"variable\(s\) amplitude_m \(deleted\?\)"):
        sweep.run_sweep(sweep.parse_config(SMALL_MAP), out, progress=False)
