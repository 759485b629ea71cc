"""The ``tyre-ring identify`` command: a tyre from measured peaks (and the delay), or from hammer-test
records and analyser FRF exports (:func:`tyre_ring.identify_records`), with the radial or the in-plane
ring; a fit that does not hold is an answer too (exit 1, ``{"ok": false, ...}`` with ``--json``).
With ``--each`` every file is a tyre of its own, identified in worker processes spread over the
cores: one table row or JSON line per file, a file that fails among them.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ._cli_base import (
    EXIT_FAILED,
    PLOT_SUFFIXES,
    Subparsers,
    UsageError,
    add_json,
    add_output,
    float_list,
    int_list,
    note,
    output_file,
    print_json,
    print_table,
    subcommand,
    wrote,
)
from ._display import Cell
from .errors import IdentificationError, TyreRingError
from .identify import identify
from .io import read_records

if TYPE_CHECKING:
    from .identify.inplane_records import InPlaneIdentification


def cmd_identify(args: argparse.Namespace) -> int:
    if args.records and args.freqs_hz:
        raise UsageError("give either --records FILE ... or --freqs-hz ..., not both")
    if args.records:
        return _identify_records(args)
    if not args.freqs_hz:
        raise UsageError(
            "identify needs --records FILE [FILE ...] (hammer-test files) or --freqs-hz F1,F2,... (peaks)"
        )
    if args.plot is not None:
        raise UsageError("--plot draws the FRF fit of --records; it has nothing to draw for --freqs-hz")
    if args.modes_out is not None:
        raise UsageError("--modes-out writes the modes of --records; --freqs-hz gives frequencies only")
    fit = identify(
        float_list(args.freqs_hz, "--freqs-hz"),
        diameter=args.diameter_m,
        n_elements=args.n_elements,
        delay=None if args.delay_ms is None else 1e-3 * args.delay_ms,
        orders=int_list(args.orders, "--orders") if args.orders else None,
        mass=args.mass_kg,
    )
    if args.save:
        fit.tyre.replace(name="identified").save(args.save)
    if args.json:
        print_json({"ok": True, **fit.to_json()})
        if args.save:
            wrote(args.save, "the tyre", to_stderr=True)
        return 0
    measured = (
        sorted(float_list(args.freqs_hz, "--freqs-hz"))
        if not args.orders
        else float_list(args.freqs_hz, "--freqs-hz")
    )
    print_table(
        ["order", "measured Hz", "model Hz", "residual Hz"],
        [[n, f, f + r, r] for n, f, r in zip(fit.orders, measured, fit.residual_hz, strict=True)],
        ["d", ".1f", ".1f", ".2f"],
        widths=[5, 11, 9, 11],
    )
    print(f"S_f/m = {fit.s_f_per_mass:.6g} 1/s², S_n/m = {fit.s_n_per_mass:.6g} 1/s²")
    print(f"critical speed: {fit.critical_speed_kmh:.1f} km/h")
    if not math.isnan(fit.half_delay):
        print(f"simulated half delay: {1e3 * fit.half_delay:.2f} ms")
    for c in fit.alternatives:
        print(
            f"  alternative orders {list(c.orders)}: rms {c.rms_residual_hz:.2f} Hz, "
            f"critical speed {c.critical_speed_kmh:.0f} km/h"
        )
    print(fit.message)
    if args.save:
        wrote(args.save, "the tyre", to_stderr=False)
    return 0


def _fit_options(args: argparse.Namespace) -> dict[str, Any]:
    """The keyword arguments of :func:`tyre_ring.identify_records` the flags give (picklable)."""
    return {
        "diameter": args.diameter_m,
        "n_elements": args.n_elements,
        "hit_element": args.hit_element,
        "sensor_elements": int_list(args.sensor_elements, "--sensor-elements")
        if args.sensor_elements
        else None,
        "hit_angle_deg": args.hit_angle_deg,
        "sensor_angles_deg": float_list(args.sensor_angles_deg, "--sensor-angles-deg")
        if args.sensor_angles_deg
        else None,
        "bending": {"auto": None, "yes": True, "no": False}[args.bending],
        "fmax_hz": args.fmax_hz,
        "model": args.model,
    }


def _identify_records(args: argparse.Namespace) -> int:
    for flag in ("delay_ms", "orders", "mass_kg"):
        if getattr(args, flag) is not None:
            name = "--" + flag.replace("_", "-")
            raise UsageError(
                f"{name} applies to --freqs-hz: with --records the delay, orders and mass come from the files"
            )
    if args.each:
        return _identify_each(args)
    if args.jobs is not None:
        raise UsageError("--jobs spreads the files of --each over processes; without --each one fit runs")
    # here: the other commands start without scipy
    from .identify.inplane_records import InPlaneIdentification
    from .identify.records import identify_records
    from .io import write_modes

    plot_path = output_file(args.plot, PLOT_SUFFIXES, "--plot")
    modes_path = output_file(args.modes_out, (".uff", ".unv"), "--modes-out")
    recs = [read_records(path) for path in args.records]
    try:
        fit = identify_records(recs, **_fit_options(args))
    except IdentificationError as exc:
        if not args.json:
            raise
        # a failure is an answer too: the same facts as JSON on stdout, exit 1
        print_json({"ok": False, "message": str(exc), "reason": exc.reason, "evidence": exc.evidence})
        return EXIT_FAILED
    if isinstance(fit, InPlaneIdentification):
        if modes_path is not None:
            note(
                "tyre-ring identify: --modes-out writes the radial ring's LSFD modes; the in-plane model "
                f"has none of its own yet: {modes_path} not written"
            )
        return _print_inplane(fit, args, plot_path)
    if args.save:
        fit.tyre.save(args.save)
    if modes_path is not None:
        write_modes(modes_path, fit.identified_modes())
    if plot_path is not None:
        from .plot import identified_frfs

        identified_frfs(fit).savefig(plot_path, dpi=120)
    if args.json:
        print_json({"ok": True, **fit.to_json()})
        for path, what in ((args.save, "the tyre"), (modes_path, "the modes"), (plot_path, "the plot")):
            if path is not None:
                wrote(path, what, to_stderr=True)
        return 0
    print_table(
        ["order", "measured Hz", "model Hz", "zeta %", "MAC"],
        [[m.order, m.frequency_hz, m.model_frequency_hz, 100 * m.damping_ratio, m.mac] for m in fit.modes],
        ["d", ".2f", ".2f", ".2f", ".2f"],
        widths=[5, 11, 9, 6, 5],
    )
    err = fit.standard_errors
    print(
        f"S_f/m = {fit.s_f_per_mass:.6g} ± {err.get('s_f_per_mass', math.nan):.2g} 1/s², "
        f"S_n/m = {fit.s_n_per_mass:.6g} ± {err.get('s_n_per_mass', math.nan):.2g} 1/s², "
        f"S_b/m = {fit.s_b_per_mass:.4g} 1/s², m = {fit.tyre.uniform_value('mass'):.4g} kg"
    )
    print(
        f"critical speed: {fit.critical_speed_kmh:.1f} ± {err.get('critical_speed_kmh', math.nan):.2g} km/h"
    )
    for c in fit.alternatives:
        print(f"  alternative orders {list(c.orders)}: critical speed {c.critical_speed_kmh:.0f} km/h")
    print(fit.message)
    for path, what in ((args.save, "the tyre"), (modes_path, "the modes"), (plot_path, "the plot")):
        if path is not None:
            wrote(path, what, to_stderr=False)
    return 0


def _print_inplane(fit: InPlaneIdentification, args: argparse.Namespace, plot_path: Path | None) -> int:
    """The in-plane ring's answer: its radial branch, the critical speed, the ring's parameters."""
    if args.save:
        fit.save(args.save)
    if plot_path is not None:
        note(
            "tyre-ring identify: no --plot for the in-plane model (the figure draws the radial ring's "
            f"fit): {plot_path} not written"
        )
    if args.json:
        print_json({"ok": True, **fit.to_json()})
        if args.save:
            wrote(args.save, "the in-plane ring ([rotating_tyre] of RotatingTyre)", to_stderr=True)
        return 0
    print_table(
        ["order", "radial branch Hz", "wave speed km/h"],
        [
            [n, f, 3.6 * 2 * math.pi * f * fit.ring.radius / n if n else math.nan]
            for n, f in zip(fit.orders, fit.radial_branch_hz, strict=True)
        ],
        ["d", ".2f", ".1f"],
        widths=[5, 16, 15],
    )
    print(repr(fit))
    print(fit.message)
    if args.save:
        wrote(args.save, "the in-plane ring ([rotating_tyre] of RotatingTyre)", to_stderr=False)
    return 0


#: Environment variables that hold a worker's BLAS and OpenMP libraries to one thread: the files are
#: the parallelism, and threads of small matrix products fight over the cores.
_ONE_THREAD = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: More files than this report their progress on stderr.
_PROGRESS_FILES = 4


def _available_cores() -> int:
    """The cores this process may run on (its affinity where the system tells it)."""
    if hasattr(os, "sched_getaffinity"):
        return max(len(os.sched_getaffinity(0)), 1)
    return max(os.cpu_count() or 1, 1)


def identify_one(path: Path, options: dict[str, Any]) -> dict[str, Any]:
    """One file of ``--each``: its identification's JSON keys with ``"file"`` and ``"ok"``; a file that
    cannot be read or identified gives ``{"ok": false, "message", "reason", "evidence"}``. Runs in a
    worker process (module level, so that it pickles); the kernel's hammer runs use one thread."""
    from .identify.records import identify_records

    head: dict[str, Any] = {"file": str(path)}
    try:
        fit = identify_records(read_records(path), threads=1, **options)
    except IdentificationError as exc:
        return {**head, "ok": False, "message": str(exc), "reason": exc.reason, "evidence": exc.evidence}
    except (TyreRingError, OSError, ValueError) as exc:
        # an unreadable file, a record the checks refuse: this file's failure, not the batch's
        reason = "the file cannot be read" if isinstance(exc, OSError) else "the records are refused"
        return {**head, "ok": False, "message": str(exc), "reason": reason, "evidence": {}}
    return {**head, "ok": True, **fit.to_json()}


def _results(paths: list[Path], options: dict[str, Any], jobs: int) -> Iterator[dict[str, Any]]:
    """Each file's result, in the files' order: in this process for one job, else from a pool of
    ``jobs`` worker processes (started from a server process that has imported the package once)."""
    if jobs <= 1 or len(paths) <= 1:
        for path in paths:
            yield identify_one(path, options)
        return
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    if "forkserver" in methods:
        context.set_forkserver_preload(["tyre_ring.cli_identify", "tyre_ring.identify.records"])
    saved = {name: os.environ.get(name) for name in _ONE_THREAD}
    for name in _ONE_THREAD:
        os.environ.setdefault(name, "1")  # read by the workers' libraries when they load
    try:
        with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
            futures = [pool.submit(identify_one, path, options) for path in paths]
            try:
                for future in futures:
                    yield future.result()
            except BaseException:
                for future in futures:
                    future.cancel()
                raise
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _identify_each(args: argparse.Namespace) -> int:
    """``--records A B ... --each``: one tyre per file, a table row or a JSON line each, in the files'
    order; exit 1 when any file failed."""
    for flag, value in (("--save", args.save), ("--plot", args.plot), ("--modes-out", args.modes_out)):
        if value is not None:
            raise UsageError(f"{flag} writes one tyre's file; with --each every file is a tyre: leave it out")
    if args.jobs is not None and args.jobs < 1:
        raise UsageError(f"--jobs must be at least 1, got {args.jobs}")
    options = _fit_options(args)
    paths = list(args.records)
    jobs = min(args.jobs if args.jobs is not None else _available_cores(), len(paths))
    start = time.perf_counter()
    rows: list[list[Cell]] = []
    failed = 0
    for k, result in enumerate(_results(paths, options, jobs), start=1):
        failed += not result["ok"]
        if args.json:
            print(json.dumps(result, allow_nan=False), flush=True)
        else:
            rows.append(_each_row(result))
        if len(paths) > _PROGRESS_FILES:
            note(
                f"tyre-ring identify: {k}/{len(paths)} files, {failed} failed, "
                f"{time.perf_counter() - start:.1f} s ({jobs} process{'es' if jobs > 1 else ''})"
            )
    if not args.json:
        print_table(
            ["file", "ok", "model", "critical speed km/h", "± km/h", "orders", "note"],
            rows,
            ["", "", "", ".1f", ".2g", "", ""],
            align="<<<>><<",
        )
    return EXIT_FAILED if failed else 0


def _each_row(result: dict[str, Any]) -> list[Cell]:
    """A table row of one ``--each`` result: the speed and its noise interval, or the reason it failed."""
    name = Path(str(result["file"])).name
    if not result["ok"]:
        return [name, "no", None, None, None, None, str(result["reason"])]
    low, high = result["critical_speed_interval_kmh"]["noise"]
    spread = 0.5 * (high - low) if low is not None and high is not None else None
    orders = list(result["orders"])
    shown = ",".join(map(str, orders[:6])) + ("…" if len(orders) > 6 else "")
    return [name, "yes", result["model"], result["critical_speed_kmh"], spread, shown, _each_note(result)]


def _each_note(result: dict[str, Any]) -> str:
    if result.get("ambiguous"):
        return "ambiguous: see the JSON's alternatives"
    return ""


def add_parser(sub: Subparsers) -> None:
    p = subcommand(
        sub,
        "identify",
        cmd_identify,
        help="identify the tyre: from hammer-test files (--records, the FRF fit) or from measured "
        "eigenfrequencies (--freqs-hz, and the hammer delay); rank order assignments",
    )
    p.add_argument("--freqs-hz", default=None, help="measured eigenfrequencies, e.g. 82,114,136,160")
    p.add_argument(
        "--records", nargs="+", type=Path, default=None, metavar="FILE",
        help="hammer-test files of one tyre: time records (UFF 58/58b, CSV, NPZ: force and "
        "accelerometers) or an analyser's FRF export (UFF 58 function type 4, with coherence where "
        "present); fit the ring's FRF to them (several files, e.g. with the sensors moved, enter one fit)",
    )  # fmt: skip
    p.add_argument(
        "--each", action="store_true",
        help="with --records: every file is a tyre of its own (a production line's hits), identified in "
        "worker processes over the cores; a table row, or with --json a JSON line, per file in the files' "
        "order, a failed one with its reason (exit 1 when any failed)",
    )  # fmt: skip
    p.add_argument(
        "--jobs", type=int, default=None, metavar="N",
        help="with --each: worker processes (default: the cores this process may use, at most one per file)",
    )  # fmt: skip
    p.add_argument(
        "--hit-element", type=int, default=None,
        help="with --records: the element hit, where the files do not say (force record's node or name)",
    )  # fmt: skip
    p.add_argument(
        "--sensor-elements", default=None,
        help="with --records: the element of each response channel in file order (e.g. 0,9,18,36), where "
        "the files do not say ('element <i>' names or UFF response nodes)",
    )  # fmt: skip
    p.add_argument(
        "--bending", choices=("auto", "yes", "no"), default="auto",
        help="with --records: fit S_b (yes), not (no), or when the data support it (auto, an F-test)",
    )  # fmt: skip
    p.add_argument(
        "--model", choices=("radial", "in-plane", "auto"), default="auto",
        help="with --records: the paper's radial ring, the in-plane flexible ring (tangential motion, "
        "membrane, bending), or auto: both, the one the evidence (BIC) favours (default: %(default)s)",
    )  # fmt: skip
    p.add_argument(
        "--hit-angle-deg", type=float, default=None,
        help="with --records: the hit's angle round the ring, degrees, instead of --hit-element",
    )  # fmt: skip
    p.add_argument(
        "--sensor-angles-deg", default=None,
        help="with --records: each response channel's angle round the ring in file order, degrees "
        "(e.g. 0,37.5,101,180: anywhere, not rounded to elements), instead of --sensor-elements; "
        "without either, a UFF file's node geometry (dataset 15/2411) gives them",
    )  # fmt: skip
    p.add_argument(
        "--fmax-hz", type=float, default=None,
        help="with --records: the highest the fitted band may reach, Hz (the band itself is where the "
        "ring explains the data)",
    )  # fmt: skip
    add_output(
        p,
        "--plot",
        "with --records: draw the measured FRFs against the fitted model's and the measured mode "
        "shapes to PATH (.png, .pdf, .svg)",
    )
    add_output(
        p,
        "--modes-out",
        "with --records: write the identified modes (frequency, damping ratio, complex shape at the "
        "sensors' UFF nodes, else their elements) to PATH as UFF dataset 55 (.uff or .unv)",
    )
    p.add_argument("--delay-ms", type=float, default=None, help="measured hit-to-opposite delay, ms")
    p.add_argument("--orders", default=None, help="the order of each frequency, if known (e.g. 1,3,4,5)")
    p.add_argument("--diameter-m", type=float, default=0.6, help="tyre diameter, m (default: %(default)s)")
    p.add_argument("--n-elements", type=int, default=72, help="elements of the model (default: %(default)s)")
    p.add_argument("--mass-kg", type=float, default=None, help="element mass, kg (default: 3.6 kg / N)")
    add_json(p)
    p.add_argument("--save", type=Path, default=None, help="write the identified tyre to a .toml/.json file")
