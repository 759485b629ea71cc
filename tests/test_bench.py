"""The benchmark runs in a tiny mode and says what it measured (no timed assertions: see benches/)."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

from tyre_ring import _core, bench
from tyre_ring.bench import figures, references, run_bench, table
from tyre_ring.cli import main
from tyre_ring.model import Tyre
from tyre_ring.paper import DEFAULT_PRESET

PACKAGE = Path(bench.__file__).resolve().parent.parent

FIGURES = ("batch_symplectic_euler", "ring_end_to_end", "exact", "moving_load")
RATIOS = (
    "batch_vs_numpy",
    "batch_vs_rust_scalar",
    "threads_2_vs_1",
    "record_all_three_vs_displacement",
    "ring_vs_numpy",
    "ring_kernel_vs_numpy",
    "exact_vs_numpy",
    "moving_load_vs_numpy",
    "moving_load_vs_rust_scalar",
    "moving_load_vs_hammer_batch",
    "footprint_vs_hammer_batch",
    "rolling_sweep_vs_hammer_batch",
)


@pytest.fixture(scope="module")
def result() -> dict[str, object]:
    return run_bench(quick=True)


def test_bench_json_has_every_figure_ratio_and_target(result: dict[str, object]) -> None:
    assert set(FIGURES) <= set(result["figures"])  # type: ignore[arg-type]
    assert set(RATIOS) <= set(result["ratios"])  # type: ignore[arg-type]
    for name, fig in result["figures"].items():  # type: ignore[attr-defined]
        assert fig["element_steps"] > 0 and fig["rate"] > 0 and fig["cpu_rate"] > 0, name
        assert "what" in fig and "numpy" in fig["references"] and "rust_scalar" in fig["references"]
    for t in result["targets"].values():  # type: ignore[attr-defined]
        assert set(t) == {"target", "measured", "met"}
    json.dumps(result, allow_nan=False)


def test_bench_references_compute_the_same_numbers(result: dict[str, object]) -> None:
    figures = result["figures"]
    assert figures["batch_symplectic_euler"]["references"]["rust_scalar"]["bit_identical"]  # type: ignore[index]
    moving = figures["moving_load"]  # type: ignore[index]
    assert moving["references"]["rust_scalar"]["bit_identical"] and moving["footprint"]["bit_identical"]
    for fig in figures.values():  # type: ignore[attr-defined]
        assert fig["references"]["numpy"]["max_rel_diff"] < 1e-9


def test_bench_states_the_memory_of_a_batch(result: dict[str, object]) -> None:
    memory = result["figures"]["batch_symplectic_euler"]["memory"]  # type: ignore[index]
    # 16 tyres x 201 records x 1 sensor x displacement only
    assert memory["recorded_bytes"] == 16 * 201 * 8
    assert "peak_rss_growth_bytes" in memory


def test_bench_table_names_the_targets(result: dict[str, object]) -> None:
    text = table(result)
    assert "targets:" in text and "batch_symplectic_euler" in text and "what was measured" in text


def test_bench_command_prints_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--quick", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(RATIOS) <= set(data["ratios"])


def test_bench_finds_the_references_of_the_checkout(result: dict[str, object]) -> None:
    refs = result["references"]
    assert refs["folder"] == str(bench.CHECKOUT_REFERENCES) and refs["note"] == ""  # type: ignore[index]
    assert "numpy" not in refs["omitted"]  # type: ignore[index]


def test_bench_from_a_wheel_runs_what_it_can_and_says_what_it_omits(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # an installed wheel: no benches/ beside the package
    monkeypatch.setattr(references, "CHECKOUT_REFERENCES", tmp_path / "benches")
    assert main(["bench", "--quick", "--json"]) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["references"]["folder"] is None
    assert data["references"]["omitted"] == ["numpy", "c_reference", "numba"]
    assert "sdist" in data["references"]["note"] and "--references" in data["references"]["note"]
    assert "note: omitted numpy, c_reference, numba" in captured.err and "sdist" in captured.err
    for name, fig in data["figures"].items():
        assert set(fig["references"]["numpy"]) == {"omitted"}, name
        assert fig["cpu_rate"] > 0 and "rust_scalar" in fig["references"]
    (peers,) = [fig for isa, fig in data["peers"].items() if isa != "what"]
    assert peers["kernel"]["cpu_rate"] > 0
    assert all(set(peers[p]) == {"omitted"} for p in bench.PEERS)
    assert not [r for r in data["ratios"] if "numpy" in r or "_c_" in r or "numba" in r]
    assert {"batch_vs_rust_scalar", "threads_2_vs_1", "exact_vs_rust_scalar"} <= set(data["ratios"])
    assert "batch_vs_numpy" not in data["targets"]
    assert not [t for t in data["targets"] if t.startswith("kernel_vs_")]
    text = table(data)
    assert "omitted: numpy, c_reference, numba:" in text and "NumPy references omitted" in text


def test_bench_references_option(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--quick", "--json", "--references", str(bench.CHECKOUT_REFERENCES)]) == 0
    assert "batch_vs_numpy" in json.loads(capsys.readouterr().out)["ratios"]
    # a folder without them was asked for: an error, not a silent omission
    assert main(["bench", "--quick", "--references", str(tmp_path)]) == 1
    assert "no benchmark references in" in capsys.readouterr().err


def test_the_package_reaches_into_benches_only_through_the_lookup() -> None:
    # the wheel is the product: benches/ is found by --references or CHECKOUT_REFERENCES, nowhere else;
    # a path into it is a string "benches", "benches/..." or ".../benches..." (prose, with spaces, aside)
    paths = [
        (path.relative_to(PACKAGE).as_posix(), node.lineno)
        for path in sorted(PACKAGE.rglob("*.py"))
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and " " not in node.value
        and (node.value == "benches" or node.value.startswith("benches/") or "/benches" in node.value)
    ]
    lookup = next(
        n
        for n, line in enumerate(
            (PACKAGE / "bench" / "references.py").read_text(encoding="utf-8").splitlines(), 1
        )
        if line.startswith("CHECKOUT_REFERENCES = ")
    )
    assert paths == [("bench/references.py", lookup)]


def test_bench_peers_compute_the_kernels_bits_or_say_why_not(result: dict[str, object]) -> None:
    # the C and Numba loops are the kernel's arithmetic in the kernel's order: equal to the bit
    peers = result["peers"]
    (isa,) = [isa for isa in peers if isa != "what"]  # type: ignore[union-attr]
    assert isa == _core.kernel_isa()
    fig = peers[isa]  # type: ignore[index]
    for peer in bench.PEERS:
        assert fig[peer].get("bit_identical", False) or set(fig[peer]) == {"omitted"}, peer
        if "omitted" not in fig[peer]:
            assert result["ratios"][f"kernel_vs_{peer}_{isa}"] > 0  # type: ignore[index]


def test_bench_names_numba_as_omitted_when_it_is_not_importable(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import sys

    refs = bench.find_references()
    monkeypatch.setattr(refs.module, "_NUMBA", {})
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba raises ImportError
    fig = figures.figure_peers(Tyre.preset(DEFAULT_PRESET), bench.SIZES["c_reference"][1], refs)
    assert set(fig["numba_soa"]) == {"omitted"} and "tyre-ring[bench]" in fig["numba_soa"]["omitted"]
    assert set(fig["numba_per_ring"]) == {"omitted"} and "kernel_vs_numba_soa" not in fig
    assert fig["c_interleaved"]["bit_identical"] or set(fig["c_interleaved"]) == {"omitted"}


def test_bench_measures_each_instruction_set_in_a_process_of_its_own() -> None:
    isas = bench.available_isas()
    assert isas and isas[-1] == _core.kernel_isa() and set(isas) <= set(bench.ISAS)
    tyre = Tyre.preset(DEFAULT_PRESET)
    peers = figures.figure_isas(tyre, bench.Size(tyres=8, steps=10, repeats=1), bench.find_references(), isas)
    assert "what" in peers
    for isa in isas:
        assert peers[isa]["isa"] == isa, peers[isa]
        assert peers[isa]["c_interleaved"].get("bit_identical", "omitted" in peers[isa]["c_interleaved"])
