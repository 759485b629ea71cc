"""The time-stepped rolling sweep: moving loads stepped in the lanes, measured in the load's frame,
against the frequency domain's steady waves of the same grid; its store resumes and heals like the
others."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring import sweep

GRID = {"pressure_mpa": [0.18, 0.22], "speed_kmh": [100, 150, 180, 200, 215, 230, 260, 300]}
ROLLING = {"sweep": {"analysis": "rolling", "chunk_size": 8}, "grid": GRID}
DEPTH = 0.005  # m, the default of both analyses


def values(path: Path) -> dict[str, np.ndarray]:
    ds = sweep.open_results(path)
    assert ds.attrs["complete"]
    return {name: ds[name].values for name in ds.data_vars if name not in ("chunk_done", sweep.CHECKSUM)}


@pytest.fixture(scope="module")
def rolling_map(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, np.ndarray]]:
    out = tmp_path_factory.mktemp("rolling") / "rolling.zarr"
    report = sweep.run_sweep(sweep.parse_config(ROLLING), out, progress=False)
    assert report.computed == 2  # one pressure a chunk
    return out, values(out)


def test_the_rolling_sweep_settles_on_the_frequency_domain_steady_wave(
    tmp_path: Path, rolling_map: tuple[Path, dict[str, np.ndarray]]
) -> None:
    out, rolled = rolling_map
    ds = sweep.open_results(out)
    assert ds["amplitude_behind_m"].dims == ("pressure_mpa", "speed_kmh")
    units = {name: ds[name].attrs["units"] for name in sweep.ANALYSES["rolling"]["outputs"]}
    assert units["peak_deflection_m"] == units["amplitude_behind_m"] == units["amplitude_m"] == "m"
    assert ds["settled"].dtype == bool and ds["ringing_order"].dtype == np.int64
    steady_spec = sweep.parse_config({"sweep": {"analysis": "steady_wave"}, "grid": GRID})
    steady = sweep.run_chunk(steady_spec, 0)  # the frequency domain's analysis of the same grid
    assert rolled["settled"].all() and np.all(rolled["settle_change"] < 0.02)
    # the same standing waves, the same order, the same amplitude (to 2 % of the depth where small)
    np.testing.assert_array_equal(rolled["standing_wave"], steady["standing_wave"])
    np.testing.assert_array_equal(rolled["ringing_order"], steady["dominant_order"])
    np.testing.assert_allclose(rolled["amplitude_m"], steady["amplitude_m"], rtol=0.01, atol=0.002 * DEPTH)
    assert steady["standing_wave"].any() and not steady["standing_wave"].all()  # both kinds are here
    # the wave behind the contact (ground frame) and the deepest point of the patch, from the closed form
    tyres = list(steady_spec.tyres(0, 2))
    for i, tyre in enumerate(tyres):
        waves = tr.speed_sweep(tyre, np.array(GRID["speed_kmh"]) / 3.6, depth=DEPTH)
        half = tr.MovingLoad(speed=1.0, depth=DEPTH).patch_half_angle(tyre.radius)
        patch = np.linspace(-half, half, 65)
        peak = [-float(w.evaluate(patch).min()) for w in waves.waves]
        np.testing.assert_allclose(
            rolled["amplitude_behind_m"][i], waves.amplitude_behind, rtol=0.01, atol=0.002 * DEPTH
        )
        np.testing.assert_allclose(rolled["peak_deflection_m"][i], peak, rtol=0.01, atol=0.002 * DEPTH)


def test_the_onset_near_the_critical_speed_is_the_frequency_domain_one() -> None:
    grid = {"pressure_mpa": [0.2], "speed_kmh": {"start": 180, "stop": 230, "step": 2.5}}
    spec = sweep.parse_config({"sweep": {"analysis": "rolling"}, "grid": grid})
    rolled = sweep.run_chunk(spec, 0)
    speeds = spec.grid["speed_kmh"]
    tyre = next(spec.tyres(0, 1))
    steady = tr.speed_sweep(tyre, speeds / 3.6)
    critical = 3.6 * tr.critical_speed(tyre)
    onset = speeds[rolled["standing_wave"][0]].min()
    assert onset == pytest.approx(3.6 * steady.onset_speed) and onset > critical
    assert not rolled["standing_wave"][0][speeds < critical].any()
    np.testing.assert_array_equal(rolled["standing_wave"][0], steady.standing_wave)
    np.testing.assert_array_equal(rolled["ringing_order"][0], steady.dominant_order)


def test_a_short_run_is_not_settled() -> None:
    # 0.1 s (0.05 s of ramp, then one window of 0.02 s and another): the start transient still rings
    config = {**ROLLING, "grid": {"pressure_mpa": [0.2], "speed_kmh": [230]}}
    config["options"] = {"duration_s": 0.1, "settle_window_s": 0.02}
    short = sweep.run_chunk(sweep.parse_config(config), 0)
    assert not short["settled"].any() and np.all(short["settle_change"] > 0.02)


def test_the_chunking_and_a_resume_leave_the_bits(
    tmp_path: Path, rolling_map: tuple[Path, dict[str, np.ndarray]]
) -> None:
    reference, expected = rolling_map
    whole = {**ROLLING, "sweep": {"analysis": "rolling", "chunk_size": 16}}  # both pressures at once
    in_one = sweep.run_chunk(sweep.parse_config(whole), 0)
    for name, ref in expected.items():
        np.testing.assert_array_equal(in_one[name], ref)
    out = tmp_path / "rolling.zarr"
    shutil.copytree(reference, out)
    report = sweep.run_sweep(sweep.parse_config(ROLLING), out, progress=False)
    assert (report.computed, report.skipped) == (0, 2)
    (chunk,) = [p for p in (out / "settled").iterdir() if p.name.split(".")[0] == "1"]
    chunk.write_bytes(chunk.read_bytes()[: len(chunk.read_bytes()) // 2])
    check = sweep.verify_results(out)
    assert set(check.damaged) == {1} and "settled" in check.damaged[1]
    report = sweep.run_sweep(sweep.parse_config(ROLLING), out, progress=False)
    assert report.healed == (1,)
    for name, ref in expected.items():
        np.testing.assert_array_equal(values(out)[name], ref)


def test_a_non_uniform_tyre_rolls_near_its_mean_and_is_not_stationary(tmp_path: Path) -> None:
    # the closed form takes no non-uniform tyre; the time-stepped run does, given the force
    base = tr.Tyre.preset("pirelli-175-70-r13")
    theta = 2 * np.pi * np.arange(base.n_elements) / base.n_elements
    base.replace(s_n=base.s_n * (1 + 0.03 * np.cos(theta))).save(tmp_path / "uneven.toml")
    force = tr.MovingLoad(speed=1.0, depth=DEPTH, mode="force").force_for(base)
    grid = {"speed_kmh": [150, 230]}
    uneven = sweep.run_chunk(
        sweep.parse_config(
            {
                "sweep": {"analysis": "rolling"},
                "tyre": {"file": str(tmp_path / "uneven.toml")},
                "grid": grid,
                "options": {"load_n": force},
            }
        ),
        0,
    )
    even = sweep.run_chunk(sweep.parse_config({"sweep": {"analysis": "rolling"}, "grid": grid}), 0)
    np.testing.assert_array_equal(uneven["standing_wave"], even["standing_wave"])
    np.testing.assert_array_equal(uneven["ringing_order"], even["ringing_order"])
    np.testing.assert_allclose(uneven["amplitude_m"], even["amplitude_m"], rtol=0.05)
    # in the load's frame its response turns with the ring, so it does not settle as the even one does
    assert even["settled"].all() and uneven["settle_change"][0, 1] > 3 * even["settle_change"][0, 1]


def test_a_non_uniform_tyre_without_its_force_is_refused_before_any_work(tmp_path: Path) -> None:
    base = tr.Tyre.preset("pirelli-175-70-r13")
    base.replace(s_n=base.s_n * np.linspace(0.95, 1.05, base.n_elements)).save(tmp_path / "uneven.toml")
    config = {"sweep": {"analysis": "rolling"}, "tyre": {"file": str(tmp_path / "uneven.toml")}}
    with pytest.raises(tr.InvalidParameterError, match="needs option load_n"):
        sweep.parse_config({**config, "grid": {"speed_kmh": [150]}})


def test_a_settle_window_under_two_steps_is_refused_before_a_store(tmp_path: Path) -> None:
    options = {"dt_s": 1e-4, "settle_window_s": 1.5e-4, "duration_s": 0.06}
    spec = sweep.parse_config({**ROLLING, "grid": {"speed_kmh": [150]}, "options": options})
    with pytest.raises(tr.InvalidParameterError, match="shorter than two steps"):
        sweep.run_sweep(spec, tmp_path / "never.zarr", progress=False)
    assert not (tmp_path / "never.zarr").exists()


@pytest.mark.parametrize("integrator", ["symplectic_euler", "euler"])
def test_the_grids_step_is_the_smallest_of_its_tyres(integrator: str) -> None:
    # the oracle: every tyre's own default step at the top speed. The largest diameter does not give
    # the smallest step (the load passes an element of a small ring sooner), nor does the largest
    # damping for explicit Euler (its limit grows with damping while lightly damped): no one corner
    # is the worst for every rule
    from tyre_ring.sweep.rolling import rolling_load, rolling_step

    grid = {
        "diameter": [0.4, 0.5, 0.6, 0.8],
        "d_f": [0.5, 2.0, 8.0],
        "d_n": [0.2, 1.0, 4.0],
        "speed_kmh": [100, 300],
    }
    options = {"integrator": integrator, "duration_s": 0.2, "settle_window_s": 0.02}
    spec = sweep.parse_config({"sweep": {"analysis": "rolling"}, "grid": grid, "options": options})
    load = rolling_load(spec.options, 300 / 3.6)
    every = [t.ring.default_dt(integrator, load._to_core(t)) for t in spec.tyres(0, spec.shape[0])]
    assert rolling_step(spec) == min(every)
    assert max(every) > min(every)  # the grid's tyres do differ in their steps


def test_the_example_writes_out_the_defaults() -> None:
    example = Path(__file__).resolve().parents[1] / "examples" / "rolling-pressure-speed.toml"
    spec = sweep.load_config(example)
    assert spec.analysis == "rolling" and spec.dims == ("pressure_mpa",) and spec.n_runs == 11 * 41
    assert spec.options == sweep.ANALYSES["rolling"]["options"]
    assert spec.block == 5 and spec.n_chunks == 3


def test_the_command_runs_and_verifies_a_rolling_sweep(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    import tomli_w

    from tyre_ring.cli import main

    config = {**ROLLING, "grid": {"pressure_mpa": [0.2], "speed_kmh": [150, 230]}}
    (tmp_path / "rolling.toml").write_text(tomli_w.dumps(config))
    out = tmp_path / "rolling.zarr"
    assert main(["sweep", "--config", str(tmp_path / "rolling.toml"), "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert (report["analysis"], report["n_runs"], report["complete"]) == ("rolling", 2, True)
    assert main(["sweep", "--verify", str(out)]) == 0
    ds = sweep.open_results(out)
    assert ds["standing_wave"].values.tolist() == [[False, True]]  # 150 and 230 km/h: the paper's
