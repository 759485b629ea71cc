"""The ``tyre-ring`` command. Every sub-command has ``--help``.

Its manners (the epilog of ``tyre-ring --help`` says the same to users): results (tables, JSON, the
paths of written files) on stdout, progress and notes on stderr; an error is one line on stderr, with
exit status 1 for bad data or a failed run, 2 for a command line that cannot run as given (argparse's
own code), 130 on Ctrl-C; a closed pipe (``tyre-ring modes | head -1``) ends quietly; ``--debug`` or
``TYRE_RING_DEBUG=1`` adds the traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from . import __version__
from ._extras import require
from .errors import InvalidParameterError, TyreRingError, UnstableStepError
from .identify import identify
from .io import read_records
from .modal import critical_speed, modes, wave_speed_table
from .model import Tyre, presets
from .rolling import SteadyWave, speed_sweep, steady_wave
from .simulate import Excitation, Hammer, MovingLoad, Run, simulate

DEFAULT_TYRE = "pirelli-175-70-r13"

#: Exit statuses (documented in the epilog of ``tyre-ring --help``).
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

EPILOG = """\
output:
  results (tables, JSON, the paths of written files) go to stdout, progress and notes to stderr,
  so `tyre-ring modes --json > modes.json` and `tyre-ring sweep | head` hold results only.

exit status:
  0    success
  1    bad data or a failed run: an unreadable or invalid file, a value the model refuses, an
       unstable or diverging run, a missing optional package
  2    usage error: an unknown option, a missing or malformed argument
  130  interrupted (Ctrl-C); a --config sweep keeps its finished chunks and resumes

errors are one line on stderr; --debug (or TYRE_RING_DEBUG=1) adds the traceback.
"""


class UsageError(InvalidParameterError):
    """A command line that cannot run as given (a malformed or contradictory flag): exit status 2."""


def _tyre(spec: str) -> Tyre:
    path = Path(spec)
    if path.suffix in (".toml", ".json") or path.exists():
        return Tyre.load(path)
    return Tyre.preset(spec)


def _int_list(text: str, what: str) -> list[int]:
    """'0,18,36' or '1-9' or '1-3,7' as a list of integers."""
    out: list[int] = []
    try:
        for part in text.split(","):
            part = part.strip()
            if "-" in part[1:]:
                lo, hi = part.split("-", 1)
                out.extend(range(int(lo), int(hi) + 1))
            else:
                out.append(int(part))
    except ValueError:
        raise UsageError(f"{what} must be integers like '0,18,36' or '1-9', got {text!r}") from None
    if not out:
        raise UsageError(f"{what} is empty")
    return out


def _print_json(data: Any) -> None:
    print(json.dumps(data, indent=2, allow_nan=False))


def _modes_data(tyre: Tyre, orders: Sequence[int]) -> dict[str, Any]:
    m = modes(tyre)
    rows = wave_speed_table(tyre, orders)
    zeta = [float(m.damping_ratio[m.index_of(r.order)]) for r in rows]
    return {
        "tyre": tyre.name,
        "orders": [r.order for r in rows],
        "frequency_hz": [r.frequency_hz for r in rows],
        "damping_ratio": zeta,
        "wave_speed_kmh": [r.wave_speed_kmh for r in rows],
        "critical_speed_kmh": critical_speed(tyre) * 3.6,
    }


def _print_modes(data: dict[str, Any]) -> None:
    print(f"{'order':>5}  {'frequency Hz':>12}  {'damping %':>9}  {'wave speed km/h':>15}")
    for n, f, z, v in zip(
        data["orders"], data["frequency_hz"], data["damping_ratio"], data["wave_speed_kmh"], strict=True
    ):
        print(f"{n:>5}  {f:>12.1f}  {100 * z:>9.2f}  {v:>15.1f}")
    print(f"critical speed over the resolved orders: {data['critical_speed_kmh']:.1f} km/h")


def _rotating_modes_data(tyre: Tyre, orders: Sequence[int], speed_kmh: float) -> dict[str, Any]:
    from .rotating import RotatingTyre

    rt = RotatingTyre.from_tyre(tyre)
    m = rt.modes(speed_kmh / 3.6, orders)
    return {
        "tyre": tyre.name,
        "speed_kmh": speed_kmh,
        "centrifugal_tension_share": rt.centrifugal_share,
        "orders": [int(n) for n in m.order],
        "forward_hz": [float(f) for f in m.forward_hz[:, 0]],
        "backward_hz": [float(f) for f in m.backward_hz[:, 0]],
        "ground_forward_hz": [float(f) for f in m.ground_forward_hz[:, 0]],
        "ground_backward_hz": [float(f) for f in m.ground_backward_hz[:, 0]],
        "critical_speed_kmh": rt.critical_speed() * 3.6,
    }


def _print_rotating_modes(data: dict[str, Any]) -> None:
    print(
        f"rotating ring at {data['speed_kmh']:g} km/h (centrifugal tension share "
        f"{data['centrifugal_tension_share']:.3f}); radial branch, Hz"
    )
    print(f"{'order':>5}  {'forward':>9}  {'backward':>9}  {'ground fwd':>10}  {'ground bwd':>10}")
    for row in zip(
        data["orders"],
        data["forward_hz"],
        data["backward_hz"],
        data["ground_forward_hz"],
        data["ground_backward_hz"],
        strict=True,
    ):
        print(f"{row[0]:>5}  {row[1]:>9.1f}  {row[2]:>9.1f}  {row[3]:>10.1f}  {row[4]:>10.1f}")
    print(f"standing-wave (critical) speed over orders 1-9: {data['critical_speed_kmh']:.1f} km/h")


def cmd_modes(args: argparse.Namespace) -> int:
    tyre = _tyre(args.tyre)
    if getattr(args, "rotating", False):
        data = _rotating_modes_data(tyre, _int_list(args.orders, "--orders"), args.speed_kmh)
        if args.json:
            _print_json(data)
        else:
            _print_rotating_modes(data)
        return 0
    data = _modes_data(tyre, _int_list(args.orders, "--orders"))
    if args.json:
        _print_json(data)
    else:
        _print_modes(data)
    return 0


def _hammer_run(args: argparse.Namespace, snapshot_every: int | None = None) -> Run:
    tyre = _tyre(args.tyre)
    sensors = _int_list(args.sensors, "--sensors") if args.sensors else None
    return simulate(
        tyre,
        Hammer(element=args.element, impulse=args.impulse_ns, duration=args.pulse_s),
        duration=args.duration_s,
        dt=args.dt_s,
        integrator=args.integrator,
        sensors=sensors,
        snapshot_every=snapshot_every,
    )


def _print_hammer(summary: dict[str, Any]) -> None:
    print(f"{'sensor':>6}  {'arrival ms':>10}")
    for s, a in zip(summary["sensors"], summary["arrival_ms"], strict=True):
        print(f"{s:>6}  {'-' if a is None else f'{a:.3f}':>10}")
    half = summary["half_delay_ms"]
    print(f"half delay (hit to opposite point): {'-' if half is None else f'{half:.3f}'} ms")
    if summary["half_delay_speed_kmh"] is not None:
        print(f"wave speed πD/(2T): {summary['half_delay_speed_kmh']:.1f} km/h")
    if summary["front_speed_kmh"] is not None:
        print(f"front speed (least squares over the sensors): {summary['front_speed_kmh']:.1f} km/h")


#: Figure formats ``--plot`` writes (by the suffix) and animation formats of ``--animate``.
PLOT_SUFFIXES = (".png", ".pdf", ".svg")
ANIMATION_SUFFIXES = (".gif", ".mp4")


def _output(path: Path | None, suffixes: Sequence[str], flag: str) -> Path | None:
    """Check an output file's suffix before any work is done; create its folder."""
    if path is None:
        return None
    if path.suffix.lower() not in suffixes:
        raise UsageError(
            f"{flag} {path}: the name must end in {', '.join(suffixes)} (the suffix picks the format)"
        )
    if path.exists() and path.is_dir():
        raise UsageError(f"{flag} {path}: is a folder, give a file name")
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _visual_modules() -> tuple[Any, Any]:
    """tyre_ring.plot and tyre_ring.animate, or a clear error without the plot extra."""
    try:
        from . import animate, plot
    except ImportError as exc:
        raise InvalidParameterError(
            f"figures and animations need matplotlib and pillow ({exc.name} is missing): "
            "pip install 'tyre-ring[plot]'"
        ) from None
    return plot, animate


def _note(line: str) -> None:
    """Progress or a note: on stderr, so that stdout holds the results only."""
    print(line, file=sys.stderr, flush=True)


def _wrote(path: Path, what: str, to_stderr: bool) -> None:
    """Say where a file went: on stdout, or on stderr when stdout carries JSON."""
    print(f"wrote {what}: {path}", file=sys.stderr if to_stderr else sys.stdout)


def _default_dt(tyre: Tyre, excitation: Excitation, dt: float | None) -> float:
    """The step a run of this tyre and excitation takes (dt=None: the kernel's safe default)."""
    if dt is not None:
        return dt
    return simulate(tyre, excitation, duration=1e-3, record_every=10_000).dt


def cmd_hammer(args: argparse.Namespace) -> int:
    plot_path = _output(args.plot, PLOT_SUFFIXES, "--plot")
    anim_path = _output(args.animate, ANIMATION_SUFFIXES, "--animate")
    if plot_path is None and anim_path is None:
        run = _hammer_run(args)
    else:
        plot, animate = _visual_modules()
        # the same run with snapshots of the whole ring (they do not change the stepping), at most ~400
        tyre = _tyre(args.tyre)
        hammer = Hammer(element=args.element, impulse=args.impulse_ns, duration=args.pulse_s)
        steps = args.duration_s / _default_dt(tyre, hammer, args.dt_s)
        run = _hammer_run(args, snapshot_every=max(1, math.ceil(steps / 400)))
    summary = run.summary()
    if args.json:
        _print_json(summary)
    else:
        _print_hammer(summary)
    if plot_path is not None:
        plot.fig2_wave_fronts(run).savefig(plot_path, dpi=150)
        _wrote(plot_path, "the wave fronts (Fig. 2)", args.json)
    if anim_path is not None:
        out = animate.ring(run, anim_path, fps=25, duration_s=4.0)
        _wrote(anim_path, f"the animation ({out.n_frames} frames)", args.json)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the paper's whole story on the embedded default tyre (the Pirelli 175/70 R13): Table 1
    and the modes, a hammer hit and its wave speed, the measurement analysis, the identification
    from the paper's measured peaks with and without the hammer delay, the rolling tyre at 150 and
    230 km/h, a speed sweep and three pressures. Writes DIR/report.html with its PNG figures and GIF
    animations beside it (about 20 s)."""
    _visual_modules()
    from .report import build_report

    tyre = Tyre.preset(DEFAULT_TYRE)
    _note(f"tyre-ring {__version__} demo: {tyre.name} ({presets()[DEFAULT_TYRE]})")
    _note(f"writing the report to {args.out}/{' (quick mode)' if args.quick else ''}")
    report = build_report(args.out, quick=args.quick, log=_note)
    n = report.numbers
    print(
        f"critical speed {n['critical_speed_kmh']:.0f} km/h; hammer delay {n['half_delay_ms']:.1f} ms "
        f"(paper 14-17 ms); standing waves from {n['onset_speed_kmh']:.0f} km/h"
    )
    _note(f"wrote {len(report.files)} files in {report.seconds:.1f} s")
    print(f"report: {report.html.resolve()}")
    return 0


def _float_list(text: str, what: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"{what} must be numbers like '82,114,136', got {text!r}") from None
    if not values:
        raise UsageError(f"{what} is empty")
    return values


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
    fit = identify(
        _float_list(args.freqs_hz, "--freqs-hz"),
        diameter=args.diameter_m,
        n_elements=args.n_elements,
        delay=None if args.delay_ms is None else 1e-3 * args.delay_ms,
        orders=_int_list(args.orders, "--orders") if args.orders else None,
        mass=args.mass_kg,
    )
    if args.save:
        fit.tyre.replace(name="identified").save(args.save)
    if args.json:
        _print_json(fit.to_json())
        if args.save:
            _wrote(args.save, "the tyre", to_stderr=True)
        return 0
    print(f"{'order':>5}  {'measured Hz':>11}  {'model Hz':>9}  {'residual Hz':>11}")
    measured = (
        sorted(_float_list(args.freqs_hz, "--freqs-hz"))
        if not args.orders
        else _float_list(args.freqs_hz, "--freqs-hz")
    )
    for n, f, r in zip(fit.orders, measured, fit.residual_hz, strict=True):
        print(f"{n:>5}  {f:>11.1f}  {f + r:>9.1f}  {r:>11.2f}")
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
        _wrote(args.save, "the tyre", to_stderr=False)
    return 0


def _identify_records(args: argparse.Namespace) -> int:
    for flag in ("delay_ms", "orders", "mass_kg"):
        if getattr(args, flag) is not None:
            name = "--" + flag.replace("_", "-")
            raise UsageError(
                f"{name} applies to --freqs-hz: with --records the delay, orders and mass come from the files"
            )
    from .frf_fit import identify_records  # here: the other commands start without scipy

    plot_path = _output(args.plot, (".png", ".pdf", ".svg"), "--plot")
    recs = [read_records(path) for path in args.records]
    fit = identify_records(
        recs,
        diameter=args.diameter_m,
        n_elements=args.n_elements,
        hit_element=args.hit_element,
        sensor_elements=_int_list(args.sensor_elements, "--sensor-elements")
        if args.sensor_elements
        else None,
        bending={"auto": None, "yes": True, "no": False}[args.bending],
        fmax_hz=args.fmax_hz,
    )
    if args.save:
        fit.tyre.save(args.save)
    if plot_path is not None:
        from .plot import identified_frfs

        identified_frfs(fit).savefig(plot_path, dpi=120)
    if args.json:
        _print_json(fit.to_json())
        for path, what in ((args.save, "the tyre"), (plot_path, "the plot")):
            if path is not None:
                _wrote(path, what, to_stderr=True)
        return 0
    print(f"{'order':>5}  {'measured Hz':>11}  {'model Hz':>9}  {'zeta %':>6}  {'MAC':>5}")
    for m in fit.modes:
        print(
            f"{m.order:>5}  {m.frequency_hz:>11.2f}  {m.model_frequency_hz:>9.2f}  "
            f"{100 * m.damping_ratio:>6.2f}  {m.mac:>5.2f}"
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
    for path, what in ((args.save, "the tyre"), (plot_path, "the plot")):
        if path is not None:
            _wrote(path, what, to_stderr=False)
    return 0


def _fmt_list(values: Sequence[float | None], digits: int = 1) -> str:
    if not values:
        return "-"
    return ", ".join("-" if v is None else f"{v:.{digits}f}" for v in values)


def _print_analysis(out: dict[str, Any]) -> None:
    channels: list[str] = out["channels"]
    if out["kind"] == "time":
        n = out["n_samples"]
        print(
            f"{out['source']}: {len(channels)} time records, {n} samples at {out['fs_hz']:g} Hz "
            f"({n / out['fs_hz']:g} s)"
        )
        print(f"spectrum: {out['spectrum_method']}, resolution {out['resolution_hz']:.4g} Hz")
    else:
        print(f"{out['source']}: {len(channels)} {out['kind']} records")
    if out["force_channel"] is not None:
        print(f"force channel (not analysed as a response): {out['force_channel']}")
    width = max(len("channel"), *(len(c) for c in channels))
    print(f"{'channel':<{width}}  {'unit':<10}  peaks Hz (damping %)")
    for c, u, fr, z in zip(channels, out["units"], out["peaks_hz"], out["damping_ratios"], strict=True):
        peaks = ", ".join(
            f"{f:.1f}" + ("" if d is None else f" ({100 * d:.1f})") for f, d in zip(fr, z, strict=True)
        )
        print(f"{c:<{width}}  {u or '-':<10}  {peaks or '-'}")
    if out["delays_ms"] is not None and len(channels) > 1:
        print(f"cross-correlation delay after {channels[0]!r}:")
        print(f"{'channel':<{width}}  {'delay ms':>9}  {'inverted':>8}  {'coefficient':>11}")
        for c, d, inv, r in zip(
            channels[1:], out["delays_ms"], out["inverted"], out["correlation"], strict=True
        ):
            if d is None:
                print(f"{c:<{width}}  {'-':>9}  {'-':>8}  {'-':>11}")
            else:
                print(f"{c:<{width}}  {d:>9.3f}  {'yes' if inv else 'no':>8}  {r:>11.3f}")
    if out["arrival_ms"] is not None:
        print(f"first arrival after {channels[0]!r}, ms: {_fmt_list(out['arrival_ms'], 3)}")
    if len(channels) > 1:
        print(f"mode peaks (all channels), Hz: {_fmt_list(out['mode_peaks_hz'])}")
        nodes = [f"{d['frequency_hz']:.1f} Hz at {d['channel']}" for d in out["near_nodes"]]
        print(f"near a node (peak almost disappears): {', '.join(nodes) or '-'}")
    if out["frf_peaks_hz"] is not None:
        for c, fr in zip(channels, out["frf_peaks_hz"], strict=True):
            print(f"FRF peaks {c}, Hz: {_fmt_list(fr)}")
    for note in out["notes"]:
        _note(f"note: {note}")


def cmd_analyze(args: argparse.Namespace) -> int:
    """Analyse the records of a hammer test (or any measurement) as the paper did with the LMS
    software: the spectrum of each channel and its peaks (eigenfrequencies, half-power damping), the
    cross-correlation delay of each channel after the first, the first arrivals, and the channels
    near a node of a mode. Frequency records (FRFs, PSDs) give their peaks only. See
    docs/measurement.md."""
    fs = args.fs_hz
    if fs is not None and not (math.isfinite(fs) and fs > 0.0):
        raise UsageError(f"--fs-hz must be a positive number, got {fs:g}")
    plot_path = _output(args.plot, PLOT_SUFFIXES, "--plot")
    plot = _visual_modules()[0] if plot_path is not None else None
    from .cli_analyze import analyze_records  # here: the other commands start without scipy

    records = read_records(args.file, fs_hz=fs)
    try:
        out = analyze_records(records, fs_hz=fs)
    except InvalidParameterError as exc:
        message = str(exc).replace("give fs_hz", "give --fs-hz")
        raise InvalidParameterError(f"{args.file}: {message}") from None
    if args.json:
        _print_json(out)
    else:
        _print_analysis(out)
    if plot is not None and plot_path is not None:
        plot.measured_spectra(records, out).savefig(plot_path, dpi=150)
        _wrote(plot_path, "the spectra and their peaks", args.json)
    return 0


def _speeds_kmh(text: str) -> list[float]:
    """'100:300:10' (start:stop:step, stop included) or '150,230'."""
    try:
        if ":" in text:
            start, stop, step = (float(v) for v in text.split(":"))
            if step <= 0 or stop < start:
                raise ValueError
            count = math.floor((stop - start) / step + 1e-9) + 1
            return [start + i * step for i in range(count)]
        return _float_list(text, "--speeds-kmh")
    except ValueError:
        raise UsageError(
            f"--speeds-kmh must be like '100:300:10' (start:stop:step) or '150,230', got {text!r}"
        ) from None


def _roll_data(wave: SteadyWave) -> dict[str, Any]:
    return {
        "speed_kmh": wave.speed_kmh,
        "standing_wave": wave.standing_wave,
        "dominant_order": wave.dominant_order,
        "wavelength_m": wave.wavelength,
        "amplitude_m": wave.amplitude,
        "amplitude_behind_m": wave.amplitude_behind,
        "amplitude_ahead_m": wave.amplitude_ahead,
        "load_n": wave.load,
        "depth_m": wave.depth,
        "critical_speed_kmh": 3.6 * wave.critical_speed,
    }


def cmd_roll(args: argparse.Namespace) -> int:
    if not args.speed_kmh > 0:
        raise UsageError(f"--speed-kmh = {args.speed_kmh} must be positive")
    tyre = _tyre(args.tyre)
    if args.pressure_mpa is not None:
        tyre = tyre.at_pressure(1e6 * args.pressure_mpa)
    plot_path = _output(args.plot, PLOT_SUFFIXES, "--plot")
    anim_path = _output(args.animate, ANIMATION_SUFFIXES, "--animate")
    if not (math.isfinite(args.duration_s) and args.duration_s > 0):
        raise UsageError(f"--duration-s = {args.duration_s} must be positive")
    visuals = _visual_modules() if plot_path is not None or anim_path is not None else None
    wave = steady_wave(tyre, args.speed_kmh / 3.6, depth=args.depth_m)
    data = _roll_data(wave)
    if args.json:
        _print_json(data)
    else:
        verdict = "a standing wave" if wave.standing_wave else "no standing wave"
        print(f"rolling at {wave.speed_kmh:.1f} km/h: {verdict}")
        print(f"critical speed: {data['critical_speed_kmh']:.1f} km/h")
        print(
            f"dominant order {wave.dominant_order} (wavelength {wave.wavelength:.3f} m), "
            f"amplitude {1e3 * wave.amplitude:.2f} mm for a {1e3 * wave.depth:.1f} mm deep load"
        )
    if visuals is not None:
        plot, animate = visuals
        if plot_path is not None:
            plot.fig6_steady_wave(wave, tyre).savefig(plot_path, dpi=150)
            _wrote(plot_path, "the steady wave (Fig. 6)", args.json)
        if anim_path is not None:
            # the same load time-stepped: the force footprint, whose steady state is the wave above
            load = MovingLoad(args.speed_kmh / 3.6, depth=args.depth_m, mode="force")
            steps = args.duration_s / _default_dt(tyre, load, None)
            run = simulate(
                tyre, load, duration=args.duration_s, snapshot_every=max(1, math.ceil(steps / 150)),
                record_every=max(1, math.ceil(steps)),
            )  # fmt: skip
            out = animate.ring(run, anim_path, fps=25, steady_profile=wave.profile)
            _wrote(anim_path, f"the rolling tyre in the load frame ({out.n_frames} frames)", args.json)
    return 0


def _healed(chunks: tuple[int, ...]) -> str:
    return f" ({len(chunks)} of them found damaged on disk)" if chunks else ""


def _config_sweep(args: argparse.Namespace) -> int:
    from .sweep import load_config, run_sweep

    if args.out is None:
        raise UsageError("--config needs --out RESULTS.zarr")
    require("sweep", "tyre-ring sweep --config")
    if args.scheduler or args.local_cluster:
        require("dask", "tyre-ring sweep --scheduler or --local-cluster")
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
        _note(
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
        _print_json(
            {
                "out": str(args.out),
                "analysis": spec.analysis,
                "grid": {name: int(values.size) for name, values in spec.grid.items()},
                "n_runs": spec.n_runs,
                "n_chunks": report.n_chunks,
                "computed": report.computed,
                "skipped": report.skipped,
                "healed": list(report.healed),
                "seconds": report.seconds,
                "complete": not report.interrupted,
            }
        )
    if report.interrupted:
        done = report.skipped + report.computed
        _note(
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
            _print_json(check.to_dict())
        else:
            print(f"sweep: {check.summary()}")
        return EXIT_OK
    if args.config is not None:
        return _config_sweep(args)
    tyre = _tyre(args.tyre)
    speeds = _speeds_kmh(args.speeds_kmh)
    if min(speeds) <= 0:
        raise UsageError(f"--speeds-kmh must be positive, got {args.speeds_kmh!r}")
    pressures = _float_list(args.pressures_mpa, "--pressures-mpa") if args.pressures_mpa else [None]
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
        _print_json({"sweeps": rows})
        return 0
    for row in rows:
        label = "" if row["pressure_mpa"] is None else f" at {row['pressure_mpa']} MPa"
        onset = row["onset_speed_kmh"]
        print(
            f"tyre{label}: critical speed {_fmt(row['critical_speed_kmh'], '.1f')} km/h, standing waves "
            f"from {_fmt(onset, '.0f')} km/h, hammer half delay {_fmt(row['half_delay_ms'], '.2f')} ms"
        )
        print(f"{'km/h':>7}  {'standing':>8}  {'order':>5}  {'amplitude mm':>12}")
        for v, s, o, a in zip(
            speeds, row["standing_wave"], row["dominant_order"], row["amplitude_m"], strict=True
        ):
            print(f"{v:>7.1f}  {'yes' if s else 'no':>8}  {o:>5}  {1e3 * a:>12.3f}")
    return 0


def _add_tyre(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--tyre",
        default=DEFAULT_TYRE,
        metavar="PRESET|FILE",
        help=f"a preset name ({', '.join(presets())}) or a .toml/.json tyre file (default: %(default)s)",
    )


def _add_json(p: argparse.ArgumentParser, instead_of: str = "a table") -> None:
    p.add_argument("--json", action="store_true", help=f"print JSON instead of {instead_of}")


def _add_output(p: argparse.ArgumentParser, flag: str, help: str) -> None:
    """A file to write (a figure or an animation), by its suffix: see :func:`_output`."""
    p.add_argument(flag, type=Path, default=None, metavar="PATH", help=help)


def _add_integrator(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--integrator",
        default="symplectic_euler",
        choices=["euler", "symplectic_euler", "exact"],
        help="time integrator (default: %(default)s)",
    )


def _add_dt(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dt-s", type=float, default=None, help="time step, s (default: a safe step)")


def _add_depth(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--depth-m", type=float, default=None, help="static deflection of the load, m (default 0.005)"
    )


def cmd_live(args: argparse.Namespace) -> int:
    """Serve a local web page (printed URL) that draws the ring stepped live in the kernel: click to
    hit it and time the wave fronts, start an eigenmode, roll it past the critical speed and watch
    the standing wave, move the sliders for S_f/m, S_n/m, damping and pressure. Ctrl-C stops it.
    docs/live.md."""
    from .live import serve

    serve(
        _tyre(args.tyre),
        host=args.host,
        port=args.port,
        integrator=args.integrator,
        dt=args.dt_s,
        allow_unstable=args.allow_unstable,
        open_browser=args.open,
        allow_hosts=args.allow_host,
    )
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """Time the kernel (batched symplectic Euler, one ring end to end, exact, a moving load, 1
    against 2 threads) next to references run in the same process: NumPy doing the same equations
    vectorised over the batch, and the straightforward ring-by-ring Rust path. Prints a table, or
    JSON of the figures and their ratios. The full run takes about a minute."""
    from .bench import run_bench, table

    result = run_bench(quick=args.quick)
    if args.json:
        _print_json(result)
    else:
        print(table(result))
    return 0


def _command(
    sub: argparse._SubParsersAction[argparse.ArgumentParser],
    name: str,
    run: Callable[[argparse.Namespace], int],
    **options: Any,
) -> argparse.ArgumentParser:
    """The subcommand ``name`` that calls ``run``; run's docstring (one paragraph) is its description."""
    about = None if run.__doc__ is None else " ".join(run.__doc__.split())
    p = sub.add_parser(name, description=about, **options)
    p.set_defaults(func=run)
    return p


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="tyre-ring",
        description="The ring model of tyre vibration (Semsey 1992): simulate, analyse, identify.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    top.add_argument("--version", action="version", version=f"tyre-ring {__version__}")
    top.add_argument(
        "--debug", action="store_true", help="show the traceback of an error (or TYRE_RING_DEBUG=1)"
    )
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = _command(
        sub,
        "demo",
        cmd_demo,
        help="the main job: the paper's story on the default tyre, as an HTML report",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("tyre-ring-demo"),
        metavar="DIR",
        help="output folder, created if needed (default: %(default)s)",
    )
    p.add_argument(
        "--quick", action="store_true", help="small, few-frame animations and coarse figures (a few seconds)"
    )

    p = _command(
        sub, "modes", cmd_modes, help="eigenfrequencies, damping and wave speed of each order (Table 1)"
    )
    _add_tyre(p)
    p.add_argument("--orders", default="1-9", help="orders, e.g. 1-9 or 1,2,4 (default: %(default)s)")
    _add_json(p)
    p.add_argument(
        "--rotating",
        action="store_true",
        help="the rotating ring (radial + tangential, Coriolis): forward/backward waves, docs/rotating.md",
    )
    p.add_argument(
        "--speed-kmh", type=float, default=0.0, help="rolling speed for --rotating, km/h (default: 0)"
    )

    p = _command(
        sub, "hammer", cmd_hammer, help="a hammer hit: arrival times, half delay and wave-front speed"
    )
    _add_tyre(p)
    p.add_argument("--duration-s", type=float, default=0.05, help="simulated time, s (default: %(default)s)")
    _add_dt(p)
    _add_integrator(p)
    p.add_argument("--sensors", default=None, help="sensor elements, e.g. 0,18,36,54 (default: N/4 apart)")
    p.add_argument("--element", type=int, default=0, help="the element hit (default: %(default)s)")
    p.add_argument(
        "--impulse-ns", type=float, default=1e-2, help="hammer impulse, N·s (default: %(default)s)"
    )
    p.add_argument(
        "--pulse-s", type=float, default=0.0, help="hammer pulse duration, s; 0 is an ideal impulse"
    )
    _add_json(p)
    _add_output(p, "--plot", "also draw the wave fronts (the paper's Fig. 2) to PATH (.png, .pdf or .svg)")
    _add_output(
        p, "--animate", "also animate the hit to PATH (.gif, or .mp4 with ffmpeg): 4 s at 25 frames/s"
    )

    p = _command(
        sub,
        "identify",
        cmd_identify,
        help="identify the tyre: from hammer-test files (--records, the FRF fit) or from measured "
        "eigenfrequencies (--freqs-hz, and the hammer delay); rank order assignments",
    )
    p.add_argument("--freqs-hz", default=None, help="measured eigenfrequencies, e.g. 82,114,136,160")
    p.add_argument(
        "--records", nargs="+", type=Path, default=None, metavar="FILE",
        help="hammer-test files (UFF 58/58b, CSV, NPZ: force and accelerometers) of one tyre: fit the "
        "ring's FRF to them (several files, e.g. with the sensors moved, enter one fit)",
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
    p.add_argument("--fmax-hz", type=float, default=None, help="with --records: top of the fitted band, Hz")
    _add_output(
        p,
        "--plot",
        "with --records: draw the measured FRFs against the fitted model's and the measured mode "
        "shapes to PATH (.png, .pdf, .svg)",
    )
    p.add_argument("--delay-ms", type=float, default=None, help="measured hit-to-opposite delay, ms")
    p.add_argument("--orders", default=None, help="the order of each frequency, if known (e.g. 1,3,4,5)")
    p.add_argument("--diameter-m", type=float, default=0.6, help="tyre diameter, m (default: %(default)s)")
    p.add_argument("--n-elements", type=int, default=72, help="elements of the model (default: %(default)s)")
    p.add_argument("--mass-kg", type=float, default=None, help="element mass, kg (default: 3.6 kg / N)")
    _add_json(p)
    p.add_argument("--save", type=Path, default=None, help="write the identified tyre to a .toml/.json file")

    p = _command(
        sub,
        "analyze",
        cmd_analyze,
        help="spectra, peaks, damping and delays of measured records (the paper's LMS analysis)",
        epilog=(
            "examples:  tyre-ring analyze hit.uff --json\n"
            "           tyre-ring analyze measurement.npy --fs-hz 256\n"
            "           tyre-ring analyze meas_point_1.txt"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "file",
        type=Path,
        metavar="FILE",
        help="the records: UFF 58/58b (.uff, .unv), CSV, NPZ, NPY, or an FRF text file "
        "(one complex number per line); the format is recognised by the content",
    )
    p.add_argument(
        "--fs-hz",
        type=float,
        default=None,
        help="sample rate, Hz, for files without a time axis (a bare .npy, a CSV without a time column); "
        "overrides the file's own",
    )
    _add_json(p)
    _add_output(p, "--plot", "also draw each channel's spectrum with its peaks to PATH (.png, .pdf or .svg)")
    p = _command(
        sub, "roll", cmd_roll, help="a rolling tyre: is there a standing wave, of which order (steady state)"
    )
    _add_tyre(p)
    p.add_argument("--speed-kmh", type=float, required=True, help="rolling speed, km/h")
    _add_depth(p)
    p.add_argument("--pressure-mpa", type=float, default=None, help="inflate the tyre to this pressure, MPa")
    _add_json(p, "text")
    _add_output(
        p,
        "--plot",
        "also draw the steady wave in the load frame (the paper's Fig. 6) to PATH (.png, .pdf, .svg)",
    )
    _add_output(
        p,
        "--animate",
        "also time-step the rolling load and animate it in the load frame to PATH (.gif or .mp4)",
    )
    p.add_argument(
        "--duration-s", type=float, default=0.3,
        help="simulated time of the --animate run, s (default: %(default)s; the load ramps on in 50 ms)",
    )  # fmt: skip

    p = _command(
        sub, "sweep", cmd_sweep, help="standing waves over rolling speeds (and pressures); the onset speed"
    )
    _add_tyre(p)
    p.add_argument(
        "--speeds-kmh", default="100:300:10", help="start:stop:step or a list (default: %(default)s)"
    )
    p.add_argument("--pressures-mpa", default=None, help="pressures to compare, e.g. 0.15,0.2,0.25")
    _add_depth(p)
    _add_json(p, "tables")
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
    p = _command(
        sub,
        "live",
        cmd_live,
        help="the paper's real-time program in the browser: hit the ring, start modes, roll it",
    )
    _add_tyre(p)
    p.add_argument("--port", type=int, default=8016, help="port, 0 for any free one (default: %(default)s)")
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to bind (default: %(default)s, this machine only; another one warns)",
    )
    p.add_argument(
        "--allow-host", action="append", default=[], metavar="HOST",
        help="also answer requests for this host name (repeatable; default: the bound address and loopback)",
    )  # fmt: skip
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    _add_integrator(p)
    _add_dt(p)
    p.add_argument(
        "--allow-unstable",
        action="store_true",
        help="keep the step when a slider makes it unstable, to watch the integrator blow up (it resets)",
    )

    p = _command(
        sub,
        "bench",
        cmd_bench,
        help="kernel throughput in element-steps/s, against NumPy and the scalar path in the same process",
    )
    _add_json(p)
    p.add_argument("--quick", action="store_true", help="tiny sizes: a smoke test, not a measurement")
    for command in sub.choices.values():
        # after the command too (tyre-ring modes --debug); SUPPRESS keeps the top-level value otherwise
        command.add_argument(
            "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )
        if command.epilog is None:
            command.epilog = "exit status: 0 success, 1 bad data or a failed run, 2 usage error, 130 Ctrl-C"
    return top


def _debug_wanted(argv: Sequence[str]) -> bool:
    return "--debug" in argv or os.environ.get("TYRE_RING_DEBUG", "") not in ("", "0")


def _error(message: str, debug: bool) -> None:
    if debug:
        traceback.print_exc()
    print(f"tyre-ring: error: {' '.join(message.split())}", file=sys.stderr)


def _quiet_stdout() -> None:
    """After a closed pipe: send what is left for stdout to /dev/null (no second error at exit)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns the exit status (see :data:`EPILOG`)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = _debug_wanted(argv)
    command = "tyre-ring"
    try:
        args = parser().parse_args(argv)  # a usage error exits 2 here (argparse)
        command = f"tyre-ring {args.command}"
        func: Callable[[argparse.Namespace], int] = args.func
        status = func(args)
        sys.stdout.flush()  # a closed pipe shows here, inside the handlers, not at exit
        return status
    except BrokenPipeError:
        # the reader has gone (`tyre-ring modes | head -1`): what it read is what it wanted
        _quiet_stdout()
        return EXIT_OK
    except UsageError as exc:
        _error(f"{exc} (see {command} --help)", debug)
        return EXIT_USAGE
    except UnstableStepError as exc:
        # the kernel's advice names Python arguments: give the command's own, from the facts
        stable = f"give --dt-s below {exc.limit:.3e} or leave it out" if exc.limit > 0 else "add damping"
        _error(
            f"dt = {exc.dt:.3e} s is above the stability limit ({exc.limit:.3e} s) of "
            f"{exc.integrator} for this tyre; {stable}, or use --integrator exact",
            debug,
        )
        return EXIT_FAILED
    except (TyreRingError, ValueError, OSError, MemoryError) as exc:
        _error(str(exc), debug)
        return EXIT_FAILED
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        print("tyre-ring: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:
        # a bug of ours: say so in one line; --debug shows where
        _error(
            f"unexpected {type(exc).__name__}: {exc}"
            + ("" if debug else " (run with --debug or TYRE_RING_DEBUG=1 for the traceback)"),
            debug,
        )
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
