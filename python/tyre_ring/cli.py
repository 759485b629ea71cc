"""The ``tyre-ring`` command. Every sub-command has ``--help``; errors are one line and exit code 2."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from . import __version__
from .errors import InvalidParameterError, TyreRingError
from .identify import identify
from .modal import critical_speed, modes, wave_speed_table
from .model import Tyre, presets
from .simulate import Hammer, simulate

DEFAULT_TYRE = "pirelli-175-70-r13"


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
        raise InvalidParameterError(
            f"{what} must be integers like '0,18,36' or '1-9', got {text!r}"
        ) from None
    if not out:
        raise InvalidParameterError(f"{what} is empty")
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


def cmd_modes(args: argparse.Namespace) -> int:
    tyre = _tyre(args.tyre)
    data = _modes_data(tyre, _int_list(args.orders, "--orders"))
    if args.json:
        _print_json(data)
    else:
        _print_modes(data)
    return 0


def _hammer_run(args: argparse.Namespace) -> Any:
    tyre = _tyre(args.tyre)
    sensors = _int_list(args.sensors, "--sensors") if args.sensors else None
    return simulate(
        tyre,
        Hammer(element=args.element, impulse=args.impulse_ns, duration=args.pulse_s),
        duration=args.duration_s,
        dt=args.dt_s,
        integrator=args.integrator,
        sensors=sensors,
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


def cmd_hammer(args: argparse.Namespace) -> int:
    run = _hammer_run(args)
    summary = run.summary()
    if args.json:
        _print_json(summary)
    else:
        _print_hammer(summary)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    tyre = Tyre.preset(DEFAULT_TYRE)
    print(f"tyre-ring {__version__} demo: {tyre.name} ({presets()[DEFAULT_TYRE]})\n")
    print("The lowest modes and their wave speeds (the paper's Table 1):")
    _print_modes(_modes_data(tyre, range(1, 10)))
    print("\nA hammer hit on element 0 (ideal impulse 0.01 N·s), 50 ms, symplectic Euler:")
    run = simulate(tyre, Hammer(), duration=0.05)
    _print_hammer(run.summary())
    print(
        f"\nThe paper measured 14-17 ms on the real tyre, i.e. about 200 km/h; "
        f"step {run.dt:.1e} s, {run.n_steps} steps."
    )
    return 0


def _float_list(text: str, what: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidParameterError(f"{what} must be numbers like '82,114,136', got {text!r}") from None
    if not values:
        raise InvalidParameterError(f"{what} is empty")
    return values


def cmd_identify(args: argparse.Namespace) -> int:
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
        print(f"wrote {args.save}")
    return 0


def _add_tyre(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--tyre",
        default=DEFAULT_TYRE,
        metavar="PRESET|FILE",
        help=f"a preset name ({', '.join(presets())}) or a .toml/.json tyre file (default: %(default)s)",
    )


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="tyre-ring",
        description="The ring model of tyre vibration (Semsey 1992): simulate, analyse, identify.",
    )
    top.add_argument("--version", action="version", version=f"tyre-ring {__version__}")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("demo", help="the main job: the paper's story on the default tyre")
    p.add_argument(
        "--out", type=Path, default=Path("tyre-ring-demo"), help="output folder (default: %(default)s)"
    )
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("modes", help="eigenfrequencies, damping and wave speed of each order (Table 1)")
    _add_tyre(p)
    p.add_argument("--orders", default="1-9", help="orders, e.g. 1-9 or 1,2,4 (default: %(default)s)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=cmd_modes)

    p = sub.add_parser("hammer", help="a hammer hit: arrival times, half delay and wave-front speed")
    _add_tyre(p)
    p.add_argument("--duration-s", type=float, default=0.05, help="simulated time, s (default: %(default)s)")
    p.add_argument("--dt-s", type=float, default=None, help="time step, s (default: a safe step)")
    p.add_argument(
        "--integrator",
        default="symplectic_euler",
        choices=["euler", "symplectic_euler", "exact"],
        help="time integrator (default: %(default)s)",
    )
    p.add_argument("--sensors", default=None, help="sensor elements, e.g. 0,18,36,54 (default: N/4 apart)")
    p.add_argument("--element", type=int, default=0, help="the element hit (default: %(default)s)")
    p.add_argument(
        "--impulse-ns", type=float, default=1e-2, help="hammer impulse, N·s (default: %(default)s)"
    )
    p.add_argument(
        "--pulse-s", type=float, default=0.0, help="hammer pulse duration, s; 0 is an ideal impulse"
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=cmd_hammer)

    p = sub.add_parser(
        "identify",
        help="fit the ring to measured eigenfrequencies (and the hammer delay); rank order assignments",
    )
    p.add_argument("--freqs-hz", required=True, help="measured eigenfrequencies, e.g. 82,114,136,160")
    p.add_argument("--delay-ms", type=float, default=None, help="measured hit-to-opposite delay, ms")
    p.add_argument("--orders", default=None, help="the order of each frequency, if known (e.g. 1,3,4,5)")
    p.add_argument("--diameter-m", type=float, default=0.6, help="tyre diameter, m (default: %(default)s)")
    p.add_argument("--n-elements", type=int, default=72, help="elements of the model (default: %(default)s)")
    p.add_argument("--mass-kg", type=float, default=None, help="element mass, kg (default: 3.6 kg / N)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--save", type=Path, default=None, help="write the identified tyre to a .toml/.json file")
    p.set_defaults(func=cmd_identify)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except (TyreRingError, ValueError, OSError) as exc:
        message = " ".join(str(exc).split())
        print(f"tyre-ring: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("tyre-ring: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
