"""The ``tyre-ring sweep`` command: standing waves over rolling speeds (and pressures) with the onset
speed and the hammer delay of each tyre, or a large sweep from a TOML file (:mod:`tyre_ring.sweep`).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from ._cli_base import (
    EXIT_INTERRUPTED,
    EXIT_OK,
    Subparsers,
    UsageError,
    add_depth,
    add_json,
    add_tyre,
    float_list,
    load_tyre,
    note,
    print_json,
    print_table,
    subcommand,
)
from ._extras import require
from .errors import InvalidParameterError
from .rolling import speed_sweep
from .simulate import Hammer, simulate


def _speeds_kmh(text: str) -> list[float]:
    """'100:300:10' (start:stop:step, stop included) or '150,230'."""
    try:
        if ":" in text:
            start, stop, step = (float(v) for v in text.split(":"))
            if step <= 0 or stop < start:
                raise ValueError
            count = math.floor((stop - start) / step + 1e-9) + 1
            return [start + i * step for i in range(count)]
        return float_list(text, "--speeds-kmh")
    except ValueError:
        raise UsageError(
            f"--speeds-kmh must be like '100:300:10' (start:stop:step) or '150,230', got {text!r}"
        ) from None


def _healed(chunks: tuple[int, ...]) -> str:
    return f" ({len(chunks)} of them found damaged on disk)" if chunks else ""


def _config_sweep(args: argparse.Namespace) -> int:
    require("sweep", "tyre-ring sweep --config")
    if args.scheduler or args.local_cluster:
        require("dask", "tyre-ring sweep --scheduler or --local-cluster")
    from .sweep import load_config, run_sweep

    if args.out is None:
        raise UsageError("--config needs --out RESULTS.zarr")
    spec = load_config(args.config)
    client = None
    cluster = None
    if args.scheduler and args.local_cluster:
        raise UsageError("give --scheduler or --local-cluster, not both")
    if args.local_cluster:
        from dask.distributed import Client, LocalCluster

        cluster = LocalCluster(
            n_workers=args.local_cluster, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
        )
        client = Client(cluster)
    elif args.scheduler:
        client = args.scheduler
    if not args.quiet:
        note(
            f"sweep: {spec.analysis} over {' × '.join(f'{n} ({v.size})' for n, v in spec.grid.items())}: "
            f"{spec.n_runs} runs in {spec.n_chunks} chunks -> {args.out}"
        )
    try:
        report = run_sweep(
            spec, args.out, client=client, threads=args.threads, progress=not args.quiet and None
        )
    finally:
        if client is not None and not isinstance(client, str):
            client.close()
        if cluster is not None:
            cluster.close()
    if args.json:
        print_json(
            {
                "out": str(args.out),
                "analysis": spec.analysis,
                "grid": {name: int(values.size) for name, values in spec.grid.items()},
                "n_runs": spec.n_runs,
                "n_chunks": report.n_chunks,
                "computed": report.computed,
                "healed": list(report.healed),
                "skipped": report.skipped,
                "seconds": report.seconds,
                "complete": not report.interrupted,
            }
        )
    if report.interrupted:
        done = report.skipped + report.computed
        note(
            f"tyre-ring: interrupted: {done} of {report.n_chunks} chunks are saved in {args.out}; "
            "run the same command again to resume"
        )
        return EXIT_INTERRUPTED
    if not args.json:
        # the written store is the result: on stdout; --quiet keeps the counts off
        counts = (
            ""
            if args.quiet
            else (
                f"{report.computed} chunks computed{_healed(report.healed)}, {report.skipped} already done, "
                f"{report.seconds:.1f} s; "
            )
        )
        print(f"sweep: {counts}results in {args.out}")
    return EXIT_OK


#: Shortest simulated time of a sweep's hammer run, s; slower tyres get HAMMER_CROSSINGS times the time
#: a front at their critical speed needs to reach the opposite point.
HAMMER_MIN_DURATION_S = 0.06
HAMMER_CROSSINGS = 3.0


def _fmt(value: float | None, spec: str) -> str:
    """A number for a text table, or "-" where there is none (JSON's null)."""
    return "-" if value is None else format(value, spec)


def cmd_sweep(args: argparse.Namespace) -> int:
    if args.verify is not None:
        from .sweep import verify_results

        check = verify_results(args.verify)
        if not check.ok:
            raise InvalidParameterError(check.summary())
        if args.json:
            print_json(check.to_dict())
        else:
            print(f"sweep: {check.summary()}")
        return EXIT_OK
    if args.config is not None:
        return _config_sweep(args)
    tyre = load_tyre(args.tyre)
    speeds = _speeds_kmh(args.speeds_kmh)
    if min(speeds) <= 0:
        raise UsageError(f"--speeds-kmh must be positive, got {args.speeds_kmh!r}")
    pressures = float_list(args.pressures_mpa, "--pressures-mpa") if args.pressures_mpa else [None]
    rows: list[dict[str, Any]] = []
    for p in pressures:
        t = tyre if p is None else tyre.at_pressure(1e6 * p)
        sweep = speed_sweep(t, [v / 3.6 for v in speeds], depth=args.depth_m)
        half_round = math.pi * t.diameter / 2
        duration = max(HAMMER_MIN_DURATION_S, HAMMER_CROSSINGS * half_round / sweep.critical_speed)
        delay = simulate(t, Hammer(), duration=duration, sensors=[t.n_elements // 2]).half_delay
        row: dict[str, Any] = {
            "pressure_mpa": p,
            "critical_speed_kmh": 3.6 * sweep.critical_speed,
            "onset_speed_kmh": None if math.isnan(sweep.onset_speed) else 3.6 * sweep.onset_speed,
            "half_delay_ms": None if math.isnan(delay) else 1e3 * delay,
            "speeds_kmh": speeds,
            "standing_wave": [bool(b) for b in sweep.standing_wave],
            "dominant_order": [int(o) for o in sweep.dominant_order],
            "amplitude_m": [float(a) for a in sweep.amplitude],
        }
        rows.append(row)
    if args.json:
        print_json({"sweeps": rows})
        return 0
    for row in rows:
        label = "" if row["pressure_mpa"] is None else f" at {row['pressure_mpa']} MPa"
        onset = row["onset_speed_kmh"]
        print(
            f"tyre{label}: critical speed {_fmt(row['critical_speed_kmh'], '.1f')} km/h, standing waves "
            f"from {_fmt(onset, '.0f')} km/h, hammer half delay {_fmt(row['half_delay_ms'], '.2f')} ms"
        )
        columns = (speeds, row["standing_wave"], row["dominant_order"], row["amplitude_m"])
        print_table(
            ["km/h", "standing", "order", "amplitude mm"],
            [[v, s, o, 1e3 * a] for v, s, o, a in zip(*columns, strict=True)],
            [".1f", "", "d", ".3f"],
            widths=[7, 8, 5, 12],
        )
    return 0


def add_parser(sub: Subparsers) -> None:
    """The ``sweep`` sub-command and its flags."""
    p = subcommand(
        sub, "sweep", cmd_sweep, help="standing waves over rolling speeds (and pressures); the onset speed"
    )
    add_tyre(p)
    p.add_argument(
        "--speeds-kmh", default="100:300:10", help="start:stop:step or a list (default: %(default)s)"
    )
    p.add_argument("--pressures-mpa", default=None, help="pressures to compare, e.g. 0.15,0.2,0.25")
    add_depth(p)
    add_json(p, "tables")
    p.add_argument(
        "--config",
        type=Path,
        default=None,
        help="a large sweep from a TOML file (see examples/): chunked, resumable, written to --out",
    )
    p.add_argument("--out", type=Path, default=None, help="results folder (Zarr) of a --config sweep")
    p.add_argument("--verify", type=Path, default=None, metavar="OUT", help="check every chunk of a store")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run chunks on a Dask scheduler")
    p.add_argument("--local-cluster", type=int, default=None, metavar="N", help="start N local Dask workers")
    p.add_argument("--threads", type=int, default=None, help="kernel threads per chunk (default: every core)")
    p.add_argument("--quiet", action="store_true", help="no progress bar or messages")
