"""The benchmark runs in a tiny mode and says what it measured (no timed assertions: see benches/)."""

from __future__ import annotations

import json

import pytest

from tyre_ring.bench import run_bench, table
from tyre_ring.cli import main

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
