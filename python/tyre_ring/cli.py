"""The ``tyre-ring`` command. Every sub-command has ``--help``.

Its manners (the epilog of ``tyre-ring --help`` says the same to users): results (tables, JSON, the
paths of written files) on stdout, progress and notes on stderr; an error is one line on stderr, with
exit status 1 for bad data or a failed run, 2 for a command line that cannot run as given (argparse's
own code), 130 on Ctrl-C; a closed pipe (``tyre-ring modes | head -1``) ends quietly; ``--debug`` or
``TYRE_RING_DEBUG=1`` adds the traceback.

Each command is a ``cmd_*`` function (its docstring is the description of its ``--help``) and a small
``_add_*`` function that adds its sub-parser; what the commands share (exit statuses, flags, output
files, printing) is in :mod:`tyre_ring._cli_base`, the sweep command in :mod:`tyre_ring.cli_sweep`, the
identify command in :mod:`tyre_ring.cli_identify`,
the analysis of ``analyze`` and its text in :mod:`tyre_ring.cli_analyze`.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from . import __version__, cli_identify, cli_sweep
from ._cli_base import (
    ANIMATION_SUFFIXES,
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    PLOT_SUFFIXES,
    Subparsers,
    UsageError,
    add_depth,
    add_dt,
    add_integrator,
    add_json,
    add_output,
    add_tyre,
    int_list,
    load_tyre,
    note,
    output_file,
    print_json,
    print_table,
    subcommand,
    visual_modules,
    wrote,
)
from .errors import InvalidParameterError, TyreRingError, UnstableStepError
from .io import read_records
from .modal import critical_speed, modes, wave_speed_table
from .model import Tyre, presets
from .paper import DEFAULT_PRESET
from .rolling import SteadyWave, steady_wave
from .simulate import Hammer, MovingLoad, Run, simulate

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
    columns = (data["orders"], data["frequency_hz"], data["damping_ratio"], data["wave_speed_kmh"])
    print_table(
        ["order", "frequency Hz", "damping %", "wave speed km/h"],
        [[n, f, 100 * z, v] for n, f, z, v in zip(*columns, strict=True)],
        ["d", ".1f", ".2f", ".1f"],
    )
    print(f"critical speed over the resolved orders: {data['critical_speed_kmh']:.1f} km/h")


def _rotating_modes_data(
    tyre: Tyre,
    orders: Sequence[int],
    speed_kmh: float,
    belt_mass_fraction: float | None = None,
    centrifugal_share: float | None = None,
) -> dict[str, Any]:
    from .rotating import RotatingTyre

    rt = RotatingTyre.from_tyre(
        tyre, belt_mass_fraction=belt_mass_fraction, centrifugal_tension_share=centrifugal_share
    )
    m = rt.modes(speed_kmh / 3.6, orders)
    still = rt.replace(centrifugal_tension_share=0.0)
    return {
        "tyre": tyre.name,
        "speed_kmh": speed_kmh,
        "centrifugal_tension_share": rt.centrifugal_share,
        "belt_mass_fraction": rt.effective_belt_mass_fraction,
        "static_centrifugal_share": rt.static_centrifugal_share,
        "orders": [int(n) for n in m.order],
        "forward_hz": [float(f) for f in m.forward_hz[:, 0]],
        "backward_hz": [float(f) for f in m.backward_hz[:, 0]],
        "ground_forward_hz": [float(f) for f in m.ground_forward_hz[:, 0]],
        "ground_backward_hz": [float(f) for f in m.ground_backward_hz[:, 0]],
        "critical_speed_kmh": rt.critical_speed() * 3.6,
        "paper_critical_speed_kmh": rt.paper_critical_speed() * 3.6,
        "stationary_critical_speed_kmh": still.critical_speed() * 3.6,
        "stationary_paper_critical_speed_kmh": still.paper_critical_speed() * 3.6,
    }


def _print_rotating_modes(data: dict[str, Any]) -> None:
    print(
        f"rotating ring at {data['speed_kmh']:g} km/h (centrifugal tension share "
        f"{data['centrifugal_tension_share']:.3f}); radial branch, Hz"
    )
    keys = ("orders", "forward_hz", "backward_hz", "ground_forward_hz", "ground_backward_hz")
    print_table(
        ["order", "forward", "backward", "ground fwd", "ground bwd"],
        [list(row) for row in zip(*(data[key] for key in keys), strict=True)],
        ["d", ".1f", ".1f", ".1f", ".1f"],
        widths=[5, 9, 9, 10, 10],
    )
    share = data["centrifugal_tension_share"]
    fraction = data["belt_mass_fraction"]
    source = (
        "set directly"
        if fraction is None
        else f"belt mass fraction {fraction:.3f} × {data['static_centrifugal_share']:.4f}"
    )
    print(f"standing-wave (critical) speed, km/h ({source}):")
    print_table(
        ["centrifugal share", "every order", "orders 1-9"],
        [
            [f"α_eff = {share:.3f}", data["critical_speed_kmh"], data["paper_critical_speed_kmh"]],
            [
                "α = 0 (stationary)",
                data["stationary_critical_speed_kmh"],
                data["stationary_paper_critical_speed_kmh"],
            ],
        ],
        ["s", ".1f", ".1f"],
        align="<>>",
        widths=[18, 11, 10],
    )


def cmd_modes(args: argparse.Namespace) -> int:
    tyre = load_tyre(args.tyre)
    if not args.rotating:
        for flag, value in (
            ("--belt-mass-fraction", args.belt_mass_fraction),
            ("--centrifugal-share", args.centrifugal_share),
        ):
            if value is not None:
                raise UsageError(f"{flag} needs --rotating (the radial ring has no centrifugal share)")
    if args.rotating:
        data = _rotating_modes_data(
            tyre,
            int_list(args.orders, "--orders"),
            args.speed_kmh,
            belt_mass_fraction=args.belt_mass_fraction,
            centrifugal_share=args.centrifugal_share,
        )
        if args.json:
            print_json(data)
        else:
            _print_rotating_modes(data)
        return 0
    data = _modes_data(tyre, int_list(args.orders, "--orders"))
    if args.json:
        print_json(data)
    else:
        _print_modes(data)
    return 0


def _hammer_run(args: argparse.Namespace, snapshot_every: int | None = None) -> Run:
    tyre = load_tyre(args.tyre)
    sensors = int_list(args.sensors, "--sensors") if args.sensors else None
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
    rows = [[s, a] for s, a in zip(summary["sensors"], summary["arrival_ms"], strict=True)]
    print_table(["sensor", "arrival ms"], rows, ["d", ".3f"])
    half = summary["half_delay_ms"]
    print(f"half delay (hit to opposite point): {'-' if half is None else f'{half:.3f}'} ms")
    if summary["half_delay_speed_kmh"] is not None:
        print(f"wave speed πD/(2T): {summary['half_delay_speed_kmh']:.1f} km/h")
    if summary["front_speed_kmh"] is not None:
        print(f"front speed (least squares over the sensors): {summary['front_speed_kmh']:.1f} km/h")


def cmd_hammer(args: argparse.Namespace) -> int:
    plot_path = output_file(args.plot, PLOT_SUFFIXES, "--plot")
    anim_path = output_file(args.animate, ANIMATION_SUFFIXES, "--animate")
    if plot_path is None and anim_path is None:
        run = _hammer_run(args)
    else:
        plot, animate = visual_modules()
        # the same run with snapshots of the whole ring (they do not change the stepping), at most ~400
        tyre = load_tyre(args.tyre)
        hammer = Hammer(element=args.element, impulse=args.impulse_ns, duration=args.pulse_s)
        dt = tyre.default_dt(args.integrator, hammer) if args.dt_s is None else args.dt_s
        steps = args.duration_s / dt
        run = _hammer_run(args, snapshot_every=max(1, math.ceil(steps / 400)))
    summary = run.summary()
    if args.json:
        print_json(summary)
    else:
        _print_hammer(summary)
    if plot_path is not None:
        plot.fig2_wave_fronts(run).savefig(plot_path, dpi=150)
        wrote(plot_path, "the wave fronts (Fig. 2)", args.json)
    if anim_path is not None:
        out = animate.ring(run, anim_path, fps=25, duration_s=4.0)
        wrote(anim_path, f"the animation ({out.n_frames} frames)", args.json)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the paper's whole story on the embedded default tyre (the Pirelli 175/70 R13): Table 1
    and the modes, a hammer hit and its wave speed, the measurement analysis, the identification
    from the paper's measured peaks with and without the hammer delay, the rolling tyre at 150 and
    230 km/h, a speed sweep and three pressures. Writes DIR/report.html with its PNG figures and GIF
    animations beside it (about 20 s)."""
    visual_modules()
    from .report import build_report

    tyre = Tyre.preset(DEFAULT_PRESET)
    note(f"tyre-ring {__version__} demo: {tyre.name} ({presets()[DEFAULT_PRESET]})")
    note(f"writing the report to {args.out}/{' (quick mode)' if args.quick else ''}")
    report = build_report(args.out, quick=args.quick, log=note)
    n = report.numbers
    print(
        f"critical speed {n['critical_speed_kmh']:.0f} km/h; hammer delay {n['half_delay_ms']:.1f} ms "
        f"(paper 14-17 ms); standing waves from {n['onset_speed_kmh']:.0f} km/h"
    )
    note(f"wrote {len(report.files)} files in {report.seconds:.1f} s")
    print(f"report: {report.html.resolve()}")
    return 0


def cmd_analyze(args: argparse.Namespace) -> int:
    """Analyse the records of a hammer test (or any measurement) as the paper did with the LMS
    software: the spectrum of each channel and its peaks (eigenfrequencies, half-power damping), the
    cross-correlation delay of each channel after the first, the first arrivals, and the channels
    near a node of a mode. Frequency records (FRFs, PSDs) give their peaks only. See
    docs/measurement.md."""
    fs = args.fs_hz
    if fs is not None and not (math.isfinite(fs) and fs > 0.0):
        raise UsageError(f"--fs-hz must be a positive number, got {fs:g}")
    plot_path = output_file(args.plot, PLOT_SUFFIXES, "--plot")
    plot = visual_modules()[0] if plot_path is not None else None
    from .cli_analyze import analyze_records, print_analysis  # here: the other commands start without scipy

    records = read_records(args.file, fs_hz=fs)
    try:
        out = analyze_records(records, fs_hz=fs)
    except InvalidParameterError as exc:
        message = str(exc).replace("give fs_hz", "give --fs-hz")
        raise InvalidParameterError(f"{args.file}: {message}") from None
    if args.json:
        print_json(out)
    else:
        print_analysis(out)
    if plot is not None and plot_path is not None:
        plot.measured_spectra(records, out).savefig(plot_path, dpi=150)
        wrote(plot_path, "the spectra and their peaks", args.json)
    return 0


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
    tyre = load_tyre(args.tyre)
    if args.pressure_mpa is not None:
        tyre = tyre.at_pressure(1e6 * args.pressure_mpa)
    plot_path = output_file(args.plot, PLOT_SUFFIXES, "--plot")
    anim_path = output_file(args.animate, ANIMATION_SUFFIXES, "--animate")
    if not (math.isfinite(args.duration_s) and args.duration_s > 0):
        raise UsageError(f"--duration-s = {args.duration_s} must be positive")
    visuals = visual_modules() if plot_path is not None or anim_path is not None else None
    wave = steady_wave(tyre, args.speed_kmh / 3.6, depth=args.depth_m)
    data = _roll_data(wave)
    if args.json:
        print_json(data)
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
            wrote(plot_path, "the steady wave (Fig. 6)", args.json)
        if anim_path is not None:
            # the same load time-stepped: the force footprint, whose steady state is the wave above
            load = MovingLoad(args.speed_kmh / 3.6, depth=args.depth_m, mode="force")
            steps = args.duration_s / tyre.default_dt("symplectic_euler", load)
            run = simulate(
                tyre, load, duration=args.duration_s, snapshot_every=max(1, math.ceil(steps / 150)),
                record_every=max(1, math.ceil(steps)),
            )  # fmt: skip
            out = animate.ring(run, anim_path, fps=25, steady_profile=wave.profile)
            wrote(anim_path, f"the rolling tyre in the load frame ({out.n_frames} frames)", args.json)
    return 0


def cmd_live(args: argparse.Namespace) -> int:
    """Serve a local web page (printed URL) that draws the ring stepped live in the kernel: click to
    hit it and time the wave fronts, start an eigenmode, roll it past the critical speed and watch
    the standing wave, move the sliders for S_f/m, S_n/m, damping and pressure. Ctrl-C stops it.
    docs/live.md."""
    from .live import serve

    serve(
        load_tyre(args.tyre),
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
    vectorised over the batch, and the straightforward ring-by-ring Rust path; and the batch against
    its compiled peers (C, and Numba when installed) on each instruction set the CPU has. Prints a
    table, or JSON of the figures and their ratios. The full run takes about a minute."""
    from .bench import run_bench, table

    result = run_bench(quick=args.quick, references=args.references)
    refs = result["references"]
    if refs["omitted"]:
        why = refs["note"] or "; ".join(refs["reasons"].values())
        note(f"note: omitted {', '.join(refs['omitted'])}: {why}")
    if args.json:
        print_json(result)
    else:
        print(table(result))
    return 0


def _add_demo(sub: Subparsers) -> None:
    p = subcommand(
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


def _add_modes(sub: Subparsers) -> None:
    p = subcommand(
        sub, "modes", cmd_modes, help="eigenfrequencies, damping and wave speed of each order (Table 1)"
    )
    add_tyre(p)
    p.add_argument("--orders", default="1-9", help="orders, e.g. 1-9 or 1,2,4 (default: %(default)s)")
    add_json(p)
    p.add_argument(
        "--rotating",
        action="store_true",
        help="the rotating ring (radial + tangential, Coriolis): forward/backward waves, docs/rotating.md",
    )
    p.add_argument(
        "--speed-kmh", type=float, default=0.0, help="rolling speed for --rotating, km/h (default: 0)"
    )
    share = p.add_mutually_exclusive_group()
    share.add_argument(
        "--belt-mass-fraction",
        type=float,
        default=None,
        help="for --rotating: the share of the moving mass whose centrifugal load the belt carries "
        "(default 0.2; the centrifugal share is this × the static share)",
    )
    share.add_argument(
        "--centrifugal-share",
        type=float,
        default=None,
        help="for --rotating: the share of the centrifugal hoop tension the belt carries, set directly",
    )


def _add_hammer(sub: Subparsers) -> None:
    p = subcommand(
        sub, "hammer", cmd_hammer, help="a hammer hit: arrival times, half delay and wave-front speed"
    )
    add_tyre(p)
    p.add_argument("--duration-s", type=float, default=0.05, help="simulated time, s (default: %(default)s)")
    add_dt(p)
    add_integrator(p)
    p.add_argument("--sensors", default=None, help="sensor elements, e.g. 0,18,36,54 (default: N/4 apart)")
    p.add_argument("--element", type=int, default=0, help="the element hit (default: %(default)s)")
    p.add_argument(
        "--impulse-ns", type=float, default=1e-2, help="hammer impulse, N·s (default: %(default)s)"
    )
    p.add_argument(
        "--pulse-s", type=float, default=0.0, help="hammer pulse duration, s; 0 is an ideal impulse"
    )
    add_json(p)
    add_output(p, "--plot", "also draw the wave fronts (the paper's Fig. 2) to PATH (.png, .pdf or .svg)")
    add_output(p, "--animate", "also animate the hit to PATH (.gif, or .mp4 with ffmpeg): 4 s at 25 frames/s")


def _add_analyze(sub: Subparsers) -> None:
    p = subcommand(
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
    add_json(p)
    add_output(p, "--plot", "also draw each channel's spectrum with its peaks to PATH (.png, .pdf or .svg)")


def _add_roll(sub: Subparsers) -> None:
    p = subcommand(
        sub, "roll", cmd_roll, help="a rolling tyre: is there a standing wave, of which order (steady state)"
    )
    add_tyre(p)
    p.add_argument("--speed-kmh", type=float, required=True, help="rolling speed, km/h")
    add_depth(p)
    p.add_argument("--pressure-mpa", type=float, default=None, help="inflate the tyre to this pressure, MPa")
    add_json(p, "text")
    add_output(
        p,
        "--plot",
        "also draw the steady wave in the load frame (the paper's Fig. 6) to PATH (.png, .pdf, .svg)",
    )
    add_output(
        p,
        "--animate",
        "also time-step the rolling load and animate it in the load frame to PATH (.gif or .mp4)",
    )
    p.add_argument(
        "--duration-s", type=float, default=0.3,
        help="simulated time of the --animate run, s (default: %(default)s; the load ramps on in 50 ms)",
    )  # fmt: skip


def _add_live(sub: Subparsers) -> None:
    p = subcommand(
        sub,
        "live",
        cmd_live,
        help="the paper's real-time program in the browser: hit the ring, start modes, roll it",
    )
    add_tyre(p)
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
    add_integrator(p)
    add_dt(p)
    p.add_argument(
        "--allow-unstable",
        action="store_true",
        help="keep the step when a slider makes it unstable, to watch the integrator blow up (it resets)",
    )


def _add_bench(sub: Subparsers) -> None:
    p = subcommand(
        sub,
        "bench",
        cmd_bench,
        help="kernel throughput in element-steps/s, against NumPy and the scalar path in the same process",
    )
    add_json(p)
    p.add_argument("--quick", action="store_true", help="tiny sizes: a smoke test, not a measurement")
    p.add_argument(
        "--references",
        type=Path,
        default=None,
        metavar="DIR",
        help="the benches/ folder with the NumPy and C references (default: the source checkout's; "
        "from an installed wheel, the unpacked sdist's: docs/performance.md)",
    )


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
    _add_demo(sub)
    _add_modes(sub)
    _add_hammer(sub)
    cli_identify.add_parser(sub)
    _add_analyze(sub)
    _add_roll(sub)
    cli_sweep.add_parser(sub)
    _add_live(sub)
    _add_bench(sub)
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
