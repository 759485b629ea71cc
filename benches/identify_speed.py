r"""Issue 24, item 4: how long one identification of a 0.5 s four-sensor hammer file takes, in-process and
from the command, and the batch form's throughput (``tyre-ring identify --records ... --each``).

The files are issue 13's family (``identify_records_cases.py``: drawn radial 72-rings, a half-sine hit,
four sensors in the paper's kind of arrangement, 0.2-1 % noise), each 0.5 s at 8192 Hz, written as the
UFF a user has. For each file it times ``tyre_ring.identify_records`` in this process (the radial model,
the function's default, and ``model="auto"``, the command's) and prints what each found, so that two
runs on two versions of the code can be compared value by value; then ``tyre-ring identify`` on the first
file as a subprocess (start-up and imports included; its wall and CPU time, and those of its imports
alone) and ``--each`` over all the files with one and with two worker processes.

    python benches/identify_speed.py [--files 8] [--seed 0] [--json OUT.json] [--no-command]
        [--reference DIR]

The machine's load moves the wall times; the values must not move beyond their standard errors. For a
speed figure that the load moves less, ``--reference DIR`` times another version of the package in the
same process, file by file and alternating, by CPU time, and prints the ratio (the command, its
imports and ``--each`` alternate with the reference's too, ``python -m tyre_ring_ref``): DIR holds that
version as a package ``tyre_ring_ref`` (its absolute imports renamed), e.g. from main::

    git archive main python/tyre_ring | tar x -C DIR && mv DIR/python/tyre_ring DIR/tyre_ring_ref
    cp python/tyre_ring/_core.abi3.so DIR/tyre_ring_ref/
    grep -rl tyre_ring DIR/tyre_ring_ref --include=*.py \
        | xargs sed -i -E 's/(from|import) tyre_ring([. ])/\1 tyre_ring_ref\2/g'
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import tyre_ring as tr

sys.path.insert(0, str(Path(__file__).resolve().parent))
import identify_records_cases as cases

DURATION_S = 0.5
FS_HZ = 8192.0


def write_files(folder: Path, n_files: int, seed: int) -> list[tuple[Path, float]]:
    """``n_files`` hammer files of drawn tyres, (path, diameter) each."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n_files):
        case = {**cases.draw(rng, k), "duration": DURATION_S, "fs": FS_HZ}
        run = tr.simulate(
            cases.tyre_of(case),
            tr.Hammer(element=0, impulse=1e-2, duration=float(case["pulse_s"])),  # type: ignore[arg-type]
            duration=DURATION_S,
            dt=1e-5,
            integrator="exact",
            sensors=list(case["sensors"]),  # type: ignore[call-overload]
        )
        noise = float(case["noise"]) * float(np.abs(run.acceleration).max())  # type: ignore[arg-type]
        rec = tr.measure.virtual_measurement(run, FS_HZ, noise=noise, seed=seed * 1000 + k, pretrigger_s=0.01)
        path = folder / f"tyre{k:02d}.uff"
        tr.io.write_records(path, rec)
        out.append((path, float(case["diameter"])))  # type: ignore[arg-type]
    return out


def summary(fit: object) -> dict[str, object]:
    comparison = getattr(fit, "model_comparison", None)
    bic = {} if comparison is None else {"bic": comparison.bic}
    if isinstance(fit, tr.RecordsIdentification):
        err = fit.standard_errors
        return {
            **bic,
            "model": "radial",
            "orders": list(fit.orders[:8]),
            "s_f_per_mass": fit.s_f_per_mass,
            "s_f_err": err.get("s_f_per_mass"),
            "s_n_per_mass": fit.s_n_per_mass,
            "s_n_err": err.get("s_n_per_mass"),
            "s_b_per_mass": fit.s_b_per_mass,
            "critical_speed_kmh": fit.critical_speed_kmh,
            "critical_speed_err": err.get("critical_speed_kmh"),
            "measured_half_delay_ms": 1e3 * fit.measured_half_delay,
            "measured_half_delay_err": 1e3 * fit.measured_half_delay_uncertainty,
        }
    return {"model": "in-plane", "critical_speed_kmh": fit.critical_speed_kmh, **bic}  # type: ignore[attr-defined]


def against_reference(files: list[tuple[Path, float]], folder: Path) -> dict[str, float]:
    """CPU seconds of the reference package's ``identify_records`` and this one's, alternating file by
    file, per model (``"in-plane"`` alone too: a refusal counts with its cost): the medians and the ratio
    of the sums."""
    sys.path.insert(0, str(folder))
    ref = importlib.import_module("tyre_ring_ref")
    out: dict[str, float] = {}
    for model in ("radial", "auto", "in-plane"):
        times: dict[str, list[float]] = {"reference": [], "this": []}
        for path, diameter in files:
            for name, lib in (("reference", ref), ("this", tr)):
                start = time.process_time()
                try:
                    lib.identify_records(path, diameter=diameter, model=model)
                except lib.errors.IdentificationError:
                    pass  # the in-plane ring does not hold on most of these radial tyres: its refusal's cost
                times[name].append(time.process_time() - start)
        a, b = np.array(times["reference"]), np.array(times["this"])
        print(
            f"CPU, {model}: reference median {np.median(a):.2f} s, this {np.median(b):.2f} s, "
            f"ratio of the sums {b.sum() / a.sum():.3f}"
        )
        out[f"{model}_reference_cpu_s"], out[f"{model}_cpu_s"] = float(np.median(a)), float(np.median(b))
    return out


def run_child(cmd: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall and CPU seconds of one command (its user and system time, and that of the children it
    waited for: not a forkserver's workers)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, capture_output=True, check=False, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def time_commands(files: list[tuple[Path, float]], reference: Path | None) -> dict[str, object]:
    """The command on the first file, its imports alone, and ``--each`` over all files with one and two
    worker processes; with ``reference`` the reference package's command and imports alternate with
    this one's, three runs each."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    path, diameter = files[0]
    versions = {"this": ("tyre_ring", env)}
    if reference is not None:
        ref_path = os.pathsep.join([str(reference), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
        versions["reference"] = ("tyre_ring_ref", {**env, "PYTHONPATH": ref_path})
    out: dict[str, object] = {}
    runs: dict[str, list[tuple[float, float]]] = {
        f"{v} {what}": [] for v in versions for what in ("command", "imports")
    }
    for _ in range(3):
        for name, (package, version_env) in versions.items():
            cmd = [sys.executable, "-m", package, "identify", "--records", str(path)]
            runs[f"{name} command"].append(
                run_child([*cmd, "--diameter-m", str(diameter), "--json"], version_env)
            )
            imports = f"import {package}.cli_identify, {package}.identify.records"
            runs[f"{name} imports"].append(run_child([sys.executable, "-c", imports], version_env))
    for key, values in runs.items():
        walls, cpus = (np.array(v) for v in zip(*values, strict=True))
        what = key.replace("command", "command on one file")
        print(f"{what}: wall best of 3 {walls.min():.2f} s, CPU median {np.median(cpus):.2f} s")
        out[f"{key.replace(' ', '_')}_wall_s"] = walls.tolist()
        out[f"{key.replace(' ', '_')}_cpu_s"] = cpus.tolist()
    for jobs in (1, 2):
        for name, (package, version_env) in versions.items():
            each = [sys.executable, "-m", package, "identify", "--records", *(str(f) for f, _ in files)]
            each += ["--diameter-m", "0.6", "--each", "--json", "--jobs", str(jobs)]
            wall, cpu = run_child(each, version_env)
            # one job runs in the command's own process, so its CPU time is known; the workers' is not
            cpu_note = f", CPU {cpu / len(files):.2f} s a file" if jobs == 1 else ""
            print(
                f"{name} --each --jobs {jobs} over {len(files)} files: {wall:.2f} s, "
                f"{len(files) / wall:.2f} files/s, {len(files) / wall / jobs:.2f} files/s per worker"
                f"{cpu_note}"
            )
            key = "each" if name == "this" else f"{name}_each"
            out[f"{key}_jobs{jobs}_s"] = wall
            if jobs == 1:
                out[f"{key}_jobs1_cpu_s"] = cpu
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--files", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", type=Path, default=None, help="write every value and time here")
    p.add_argument("--no-command", action="store_true", help="only the in-process timings")
    p.add_argument("--reference", type=Path, default=None, help="a folder with a package tyre_ring_ref")
    args = p.parse_args()
    report: dict[str, object] = {"files": []}
    with tempfile.TemporaryDirectory() as tmp:
        files = write_files(Path(tmp), args.files, args.seed)
        rows = []
        for path, diameter in files:
            row: dict[str, object] = {"file": path.name, "diameter_m": diameter}
            for model in ("radial", "auto"):
                start = time.perf_counter()
                try:
                    fit = tr.identify_records(path, diameter=diameter, model=model)
                    row[model] = summary(fit)
                except tr.errors.IdentificationError as exc:
                    row[model] = {"failed": str(exc)[:120]}
                row[f"{model}_s"] = time.perf_counter() - start
            rows.append(row)
            print(
                f"{path.name}: radial {row['radial_s']:.2f} s, auto {row['auto_s']:.2f} s; "
                f"radial {json.dumps(row['radial'])}; auto {json.dumps(row['auto'])}",
                flush=True,
            )
        report["files"] = rows
        for model in ("radial", "auto"):
            times = np.array([float(r[f"{model}_s"]) for r in rows])  # type: ignore[arg-type]
            print(f"in-process {model}: median {np.median(times):.2f} s, max {times.max():.2f} s")
            report[f"{model}_median_s"] = float(np.median(times))
        if args.reference is not None:
            report["cpu"] = against_reference(files, args.reference)
        if not args.no_command:
            report.update(time_commands(files, args.reference))
    if args.json is not None:
        args.json.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
