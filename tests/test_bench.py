"""The benchmark runs in a tiny mode and says what it measured (no timed assertions: see benches/)."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

from tyre_ring import bench
from tyre_ring.bench import references, run_bench, table
from tyre_ring.cli import main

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
    assert data["references"]["omitted"] == ["numpy", "c_reference"]
    assert "sdist" in data["references"]["note"] and "--references" in data["references"]["note"]
    assert "note: omitted numpy, c_reference" in captured.err and "sdist" in captured.err
    for name, fig in data["figures"].items():
        assert set(fig["references"]["numpy"]) == {"omitted"}, name
        assert fig["cpu_rate"] > 0 and "rust_scalar" in fig["references"]
    assert "omitted" in data["c_reference"]
    assert not [r for r in data["ratios"] if "numpy" in r or "_c_" in r]
    assert {"batch_vs_rust_scalar", "threads_2_vs_1", "exact_vs_rust_scalar"} <= set(data["ratios"])
    assert "batch_vs_numpy" not in data["targets"] and "kernel_vs_c_interleaved" not in data["targets"]
    text = table(data)
    assert "omitted: numpy, c_reference:" in text and "NumPy references omitted" in text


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
