"""``tyre-ring bench``: throughput of the kernel, each figure next to references run in the same process.

Throughput is counted in element-steps per second: one element of one ring advanced by one time
step. Each figure is measured next to

- ``numpy``: the same equations written in NumPy, vectorised over the batch (and over the ring), and
- ``rust_scalar``: the straightforward path of the kernel, each ring stepped alone by a plain loop
  (``kernel="scalar"``); where the figure *is* that path (one ring) the ratio is 1 by construction
  and says so;
- and once per instruction set the CPU has (``peers``), the compiled peers of the batch: the same
  loops in C built for that set, and in Numba ``njit`` (optional: the ``bench`` extra), each
  instruction set in a process of its own (:func:`~tyre_ring.bench.figures.figure_isas`).

The NumPy and C references are a second copy of the kernel's equations, so they are not in the wheel:
they are ``benches/references.py`` (with ``benches/c/``) of a source checkout or of the sdist, found by
``run_bench(references=DIR)`` (``tyre-ring bench --references DIR``) or, without it, in the checkout
beside the package (:mod:`tyre_ring.bench.references`). Without them the bench measures the kernel
against its scalar path only and says which figures it omits and how to get them
(docs/performance.md). The figures are in :mod:`tyre_ring.bench.figures`.

Speeds are reported as ratios to those references because the machine may be shared and noisy:
both sides of a ratio see the same machine at nearly the same time. Each timing is the best of a
few repeats; wall time and the process's CPU time are both kept (CPU time is what a loaded machine
distorts least for single-thread figures; scaling over threads needs wall time).

Example:
    >>> result = run_bench(quick=True)
    >>> sorted(result["ratios"])[:2]
    ['batch_vs_numpy', 'batch_vs_rust_scalar']
"""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from ..model import Tyre
from ..paper import DEFAULT_PRESET
from .figures import (
    ISAS,
    PEERS,
    SIZES,
    STEP_S,
    Size,
    figure_batch,
    figure_exact,
    figure_hammer,
    figure_isas,
    figure_moving_load,
    figure_peers,
    figure_ring,
    figure_rolling_sweep,
    figure_sweep,
)
from .references import CHECKOUT_REFERENCES, REFERENCES_HOW, References, find_references

__all__ = [
    "CHECKOUT_REFERENCES",
    "ISAS",
    "PEERS",
    "REFERENCES_HOW",
    "SIZES",
    "STEP_S",
    "References",
    "Size",
    "available_isas",
    "find_references",
    "run_bench",
    "table",
]


TARGETS = {
    "batch_rate_g": 1.0,
    "threads_speedup": 1.7,
    "batch_vs_numpy": 20.0,
    "ring_vs_numpy": 300.0,
    "python_share_max": 0.10,
    "kernel_vs_c_interleaved": 1.0,
    "kernel_vs_numba": 2.0,
    "moving_load_vs_hammer_batch": 0.8,
}


def available_isas() -> list[str]:
    """The kernel's instruction sets this CPU runs, lowest first: every one from AVX2 up to the one
    the kernel picks (only ``baseline`` on a CPU without AVX2).

    Example:
        >>> available_isas()[-1] == _core.kernel_isa()
        True
    """
    names = list(ISAS)
    best = names.index(_core.kernel_isa())
    return names[min(1, best) : best + 1]


def _target(target: float, measured: float, met: bool | None = None) -> dict[str, Any]:
    """A target, what was measured, and whether it was met (by default: measured ≥ target)."""
    return {"target": target, "measured": measured, "met": measured >= target if met is None else met}


def run_bench(quick: bool = False, references: Path | None = None) -> dict[str, Any]:
    """Run every figure (``quick``: tiny sizes, for tests) and return the JSON-ready result.

    ``references``: the ``benches/`` folder holding the NumPy and C references (default: the source
    checkout's, when there is one; see :func:`find_references`). Without them the figures keep their
    kernel and scalar-path numbers; ``result["references"]["omitted"]`` names what was left out.

    Example:
        >>> import json
        >>> result = run_bench(quick=True)   # rates on tiny sizes: a check that it runs, not a measurement
        >>> sorted(result["figures"])
        ['batch_symplectic_euler', 'exact', 'moving_load', 'ring_end_to_end']
        >>> json.loads(json.dumps(result))["quick"]   # JSON-ready
        True
    """
    refs = find_references(references)
    tyre = Tyre.preset(DEFAULT_PRESET)
    pick = 1 if quick else 0
    figures = {
        "batch_symplectic_euler": figure_batch(tyre, SIZES["batch"][pick], refs),
        "ring_end_to_end": figure_ring(tyre, SIZES["ring"][pick], refs),
        "exact": figure_exact(tyre, SIZES["exact"][pick], refs),
        "moving_load": figure_moving_load(tyre, SIZES["moving_load"][pick], refs),
    }
    batch = figures["batch_symplectic_euler"]
    ring = figures["ring_end_to_end"]
    if quick:  # one instruction set, in this process
        peers: dict[str, Any] = {"what": "quick: the kernel's own instruction set, in this process"}
        peers[_core.kernel_isa()] = figure_peers(tyre, SIZES["c_reference"][pick], refs)
    else:
        peers = figure_isas(tyre, SIZES["c_reference"][pick], refs, available_isas())
    by_isa = {isa: fig for isa, fig in peers.items() if isa != "what" and "omitted" not in fig}
    hammer = figure_hammer(tyre, SIZES["hammer"][pick])
    sweep = figure_sweep(SIZES["sweep"][pick])
    rolling_sweep = figure_rolling_sweep(SIZES["rolling_sweep"][pick])
    exact = figures["exact"]

    def vs(fig: dict[str, Any], ref: str, rate: float | None = None) -> float | None:
        """The figure's CPU rate (or ``rate``) over its reference's; None where that was omitted."""
        reference = fig["references"][ref]
        if "cpu_rate" not in reference:
            return None
        return float((fig["cpu_rate"] if rate is None else rate) / reference["cpu_rate"])

    measured = {
        "batch_vs_numpy": vs(batch, "numpy"),
        "batch_vs_rust_scalar": vs(batch, "rust_scalar"),
        "threads_2_vs_1": float(batch["two_threads"]["rate"] / batch["rate"]),
        "record_all_three_vs_displacement": float(batch["record_all_three"]["rate"] / batch["rate"]),
        "ring_vs_numpy": vs(ring, "numpy"),
        "ring_kernel_vs_numpy": vs(ring, "numpy", ring["kernel"]["cpu_rate"]),
        "exact_vs_numpy": vs(figures["exact"], "numpy"),
        "moving_load_vs_numpy": vs(figures["moving_load"], "numpy"),
        "moving_load_vs_rust_scalar": vs(figures["moving_load"], "rust_scalar"),
    }
    ratios = {name: value for name, value in measured.items() if value is not None}
    ratios["exact_vs_symplectic_euler"] = float(
        exact["cpu_rate"] / exact["symplectic_euler_same_run"]["cpu_rate"]
    )
    ratios["exact_vs_rust_scalar"] = float(exact["cpu_rate"] / exact["references"]["rust_scalar"]["cpu_rate"])
    moving = figures["moving_load"]
    hammer_rate = moving["hammer_same_batch"]["cpu_rate"]
    ratios["moving_load_vs_hammer_batch"] = float(moving["cpu_rate"] / hammer_rate)
    ratios["footprint_vs_hammer_batch"] = float(moving["footprint"]["cpu_rate"] / hammer_rate)
    ratios["hammer_less_work"] = float(hammer["less_work_than_fine_symplectic"])
    ratios["sweep_end_to_end_vs_kernel"] = float(sweep["end_to_end_vs_kernel"])
    ratios["rolling_sweep_vs_hammer_batch"] = float(rolling_sweep["vs_hammer_batch"])
    for isa, fig in by_isa.items():
        for peer in PEERS:
            if f"kernel_vs_{peer}" in fig:
                ratios[f"kernel_vs_{peer}_{isa}"] = float(fig[f"kernel_vs_{peer}"])
    worst = max(hammer["max_rel_diff_vs_fine_exact"].values())
    against_numpy: dict[str, dict[str, Any]] = {
        name: _target(TARGETS[name], ratios[name])
        for name in ("batch_vs_numpy", "ring_vs_numpy")
        if name in ratios
    }
    targets: dict[str, dict[str, Any]] = {
        "batch_rate_g_per_s": _target(TARGETS["batch_rate_g"], batch["cpu_rate"] / 1e9),
        "threads_2_vs_1": _target(TARGETS["threads_speedup"], ratios["threads_2_vs_1"]),
        **against_numpy,
        "python_share": _target(
            TARGETS["python_share_max"],
            ring["python_share"],
            met=ring["python_share"] < TARGETS["python_share_max"],
        ),
        "exact_vs_symplectic_euler": _target(1.0, ratios["exact_vs_symplectic_euler"]),
        "hammer_coarse_vs_fine": _target(
            1e-3, worst, met=worst <= 1e-3 and hammer["less_work_than_fine_symplectic"] >= 5.0
        ),
        "sweep_end_to_end_vs_kernel": _target(0.8, ratios["sweep_end_to_end_vs_kernel"]),
        "moving_load_vs_hammer_batch": _target(
            TARGETS["moving_load_vs_hammer_batch"], ratios["moving_load_vs_hammer_batch"]
        ),
        # issue 24: speed x pressure rolling sweeps at the moving load's pace, end to end
        "rolling_sweep_vs_hammer_batch": _target(
            TARGETS["moving_load_vs_hammer_batch"], ratios["rolling_sweep_vs_hammer_batch"]
        ),
    }
    for isa in by_isa:
        for peer, target in (
            ("c_interleaved", TARGETS["kernel_vs_c_interleaved"]),
            ("numba_per_ring", TARGETS["kernel_vs_numba"]),
            ("numba_soa", TARGETS["kernel_vs_numba"]),
        ):
            name = f"kernel_vs_{peer}_{isa}"
            if name in ratios:
                targets[name] = _target(target, ratios[name])
    reasons = {"numpy": refs.why} if refs.module is None else {}
    for family, peer in (("c_reference", "c_interleaved"), ("numba", "numba_soa")):
        whys = [fig[peer]["omitted"] for fig in by_isa.values() if "omitted" in fig[peer]]
        if not by_isa or whys:
            reasons[family] = whys[0] if whys else "no instruction set was measured"
    return {
        "unit": "element-steps per second (one element of one ring advanced one time step)",
        "quick": quick,
        "machine": {
            "cpus": os.cpu_count(),
            "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
            "kernel_isa": _core.kernel_isa(),
            "processor": platform.processor() or platform.machine(),
            "python": platform.python_version(),
            "numpy": np.__version__,
        },
        "method": (
            "best of repeats; 'rate' from wall time, 'cpu_rate' from the process's CPU time; ratios "
            "use CPU time except thread scaling (wall time); references run "
            "in the same process just before or after their figure"
        ),
        "references": {
            "folder": None if refs.where is None else str(refs.where),
            "omitted": list(reasons),
            "reasons": reasons,
            "note": refs.why,
        },
        "figures": figures,
        "peers": peers,
        "hammer_analysis": hammer,
        "sweep": sweep,
        "rolling_sweep": rolling_sweep,
        "ratios": ratios,
        "targets": targets,
    }


def _peer_lines(peers: dict[str, Any]) -> list[str]:
    """The compiled peers, one column per instruction set: G/s of CPU time, the kernel's ratio to each."""
    isas = [isa for isa in peers if isa != "what"]
    lines = [
        "compiled peers of the batch (1 thread, G/s cpu, and the kernel's ratio to each):",
        f"  {'':<16}" + "".join(f"{isa:>20}" for isa in isas),
    ]
    for row in ("kernel", *PEERS):
        cells = []
        for isa in isas:
            fig = peers[isa]
            cell = fig.get(row, fig) if "omitted" not in fig else fig
            if "omitted" in cell:
                cells.append(f"{'omitted':>20}")
            elif row == "kernel":
                cells.append(f"{_g(cell['cpu_rate']).strip():>20}")
            else:
                same = "" if cell["bit_identical"] else " (bits differ)"
                text = f"{_g(cell['cpu_rate']).strip()} ({fig[f'kernel_vs_{row}']:.2f}x){same}"
                cells.append(f"{text:>20}")
        lines.append(f"  {row:<16}" + "".join(cells))
    omitted = {
        why
        for isa in isas
        for why in [peers[isa].get("omitted")] + [peers[isa].get(p, {}).get("omitted") for p in PEERS]
        if why
    }
    lines += [f"  omitted: {why}" for why in sorted(omitted)]
    return lines


def _analysis_lines(result: dict[str, Any]) -> list[str]:
    e = result["figures"]["exact"]
    h, sw, rs = result["hammer_analysis"], result["sweep"], result["rolling_sweep"]
    diff = h["max_rel_diff_vs_fine_exact"]
    return [
        f"exact (batched modal kernel) {_g(e['cpu_rate']).strip()} G/s cpu against symplectic Euler "
        f"{_g(e['symplectic_euler_same_run']['cpu_rate']).strip()} on the same batch: "
        f"{result['ratios']['exact_vs_symplectic_euler']:.2f}x",
        f"hammer analysis, exact at 1/omega_max: {h['less_work_than_fine_symplectic']:.1f}x less CPU than "
        f"symplectic Euler at {STEP_S} s ({h['less_work_than_fine_exact']:.1f}x less than exact there); "
        f"half delay and front speed within {diff['half_delay']:.1e} and {diff['front_speed']:.1e} "
        "of the fine exact run",
        f"sweep chunk end to end {sw['end_to_end']['runs_per_s']:.0f} runs/s against the kernel's "
        f"{sw['kernel']['runs_per_s']:.0f}: {sw['end_to_end_vs_kernel']:.2f}; peak RSS grew "
        f"{sw['peak_rss_growth_bytes'] / 1e6:.1f} MB",
        f"rolling sweep end to end (store included) {_g(rs['cpu_rate']).strip()} G/s cpu: "
        f"{rs['vs_kernel_call_alone']:.2f}x its kernel call alone, {rs['vs_hammer_batch']:.2f}x a hammer "
        f"on its tyres ({_g(rs['hammer_same_batch']['cpu_rate']).strip()} G/s)",
    ]


def _g(rate: float) -> str:
    return f"{rate / 1e9:8.3f}"


def table(result: dict[str, Any]) -> str:
    """The result as a table for people.

    Example:
        >>> text = table(run_bench(quick=True))
        >>> text.splitlines()[0].startswith("tyre-ring bench (element-steps per second")
        True
        >>> "bit-identical to the scalar path: True" in text
        True
    """
    f = result["figures"]
    lines = [
        f"tyre-ring bench ({result['unit']}; G = 1e9/s)",
        f"machine: {result['machine']['cpus']} CPUs, kernel ISA {result['machine']['kernel_isa']}, "
        f"load average {result['machine']['load_average']}",
    ]
    omitted = result["references"]["omitted"]
    if omitted:
        why = result["references"]["note"] or "; ".join(result["references"]["reasons"].values())
        lines.append(f"omitted: {', '.join(omitted)}: {why}")
    lines += [
        "",
        f"{'figure':<34} {'G/s wall':>8} {'G/s cpu':>8} {'NumPy G/s':>9} {'ratio':>8} "
        f"{'scalar G/s':>10} {'ratio':>7}",
    ]
    for name, fig in f.items():
        refs = fig["references"]
        np_rate = refs["numpy"].get("cpu_rate")
        sc = refs["rust_scalar"]
        sc_rate = sc.get("cpu_rate")
        lines.append(
            f"{name:<34} {_g(fig['rate'])} {_g(fig['cpu_rate'])} "
            + (f"{_g(np_rate):>9} {fig['cpu_rate'] / np_rate:8.1f} " if np_rate else f"{'-':>9} {'-':>8} ")
            + (
                f"{_g(sc_rate):>10} {fig['cpu_rate'] / sc_rate:7.2f}"
                if sc_rate
                else f"{'(itself)':>10} {'1':>7}"
            )
        )
    b = f["batch_symplectic_euler"]
    lines.append(
        f"{'  batch on 2 threads':<34} {_g(b['two_threads']['rate'])} {'':>8} "
        f"{'':>9} {result['ratios']['threads_2_vs_1']:8.2f}x vs 1 thread (wall)"
    )
    lines.append(
        f"{'  batch recording x, v and a':<34} {_g(b['record_all_three']['rate'])} {'':>8} "
        f"{'':>9} {result['ratios']['record_all_three_vs_displacement']:8.2f}x vs x only (wall)"
    )
    ml = f["moving_load"]
    for label, fig, ratio in (
        ("  moving load: hammer, same batch", ml["hammer_same_batch"], None),
        ("  moving load: force footprint", ml["footprint"], "footprint_vs_hammer_batch"),
    ):
        lines.append(
            f"{label:<34} {_g(fig['rate'])} {_g(fig['cpu_rate'])} "
            + (f"{'':>9} {result['ratios'][ratio]:8.2f}x the hammer batch (cpu)" if ratio else "")
        )
    lines.append(
        f"{'  moving load (prescribed)':<34} {'':>8} {'':>8} {'':>9} "
        f"{result['ratios']['moving_load_vs_hammer_batch']:8.2f}x the hammer batch (cpu)"
    )
    r = f["ring_end_to_end"]
    lines.append(
        f"{'  ring: kernel call alone':<34} {_g(r['kernel']['rate'])} {_g(r['kernel']['cpu_rate'])}"
        f"   Python's share of simulate(): {100 * r['python_share']:.1f} %"
    )
    m = b["memory"]
    numpy_diffs = [fig["references"]["numpy"].get("max_rel_diff") for fig in f.values()]
    agree = (
        f"NumPy references agree to {max(numpy_diffs):.1e} (relative)"
        if None not in numpy_diffs
        else "NumPy references omitted"
    )
    identical = all(fig["references"]["rust_scalar"]["bit_identical"] for fig in (b, ml))
    lines += [
        "",
        f"memory of the batch: records {m['recorded_bytes'] / 1e6:.1f} MB, other outputs "
        f"{m['other_output_bytes'] / 1e6:.2f} MB, kernel state {m['state_bytes_per_thread'] / 1e3:.1f} kB "
        f"per thread; peak RSS grew {m['peak_rss_growth_bytes'] / 1e6:.1f} MB",
        f"bit-identical to the scalar path: {identical}; {agree}",
        "",
        *_peer_lines(result["peers"]),
        *_analysis_lines(result),
        "",
        "targets:",
    ]
    for name, t in result["targets"].items():
        lines.append(
            f"  {name:<20} target {t['target']:<6g} measured {t['measured']:<10.4g} "
            f"{'met' if t['met'] else 'NOT met'}"
        )
    lines += ["", "what was measured:"]
    lines += [f"  {name}: {fig['what']}" for name, fig in f.items()]
    return "\n".join(lines)
