"""The table of issue 22: identification on tyres the fit did not generate, through the command line alone.

Each case writes a file the way a user has it and runs ``tyre-ring identify --records FILE --diameter-m D
--json`` (or the peaks path, ``--freqs-hz``) as a subprocess, timing it; it prints the truth, the
identification, the errors, the wall time and the exit status. The families:

a) in-plane flexible rings of issue 22's ranges (``tests/inplane_cases.py``: ``draw_ring``), FRF exports of
   3-10 averaged hits (0.3 % noise, half-sine hits of 0.2-0.5 ms) at 0/45/90/180° or off the element grid
   (0/37.5/101/180°): the default model against the radial branch's orders 2-9 and the stationary
   critical speed (min over n = 1..9 of 2π f_n R / n), and ``--model in-plane`` against orders 1-9;
b) radial rings of N = 144-576 (the continuum of a drawn 72-ring, ``Tyre.with_elements``), time records
   and FRF exports at four sensors, identified with N = 72: the critical speed against the fine ring's
   lowest wave speed over orders 1-9 (the 72-ring's convention), with ``tr.critical_speed(fine)`` (every
   order the fine lattice resolves) beside it;
c) FRF exports (5 averaged hits) of radial 72-rings: S_f/m, S_n/m and the critical speed;
d) what no ring explains (pure noise; an in-plane ring forced through ``--model radial``): must exit 1
   with ``"ok": false``;
e) the peaks path with published measured frequencies (the paper's, ``tr.paper``; a 205/60 R15 at
   1.6 bar measured free).

    python benches/identify_real_tyres.py [--cases 4] [--seed 0] [--markdown]

``--cases`` is the number of drawn tyres in each of a), b) and c). Run it once by hand (a few minutes);
tests/test_identify_frf.py and tests/test_inplane_fit.py cover a few small cases.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

import tyre_ring as tr
from tyre_ring import paper
from tyre_ring.dispersion import order_frequency_hz
from tyre_ring.io import Record, Records, write_records

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import identify_records_cases as radial_cases
import inplane_cases

GRID_DEG = (0.0, 45.0, 90.0, 180.0)
OFF_GRID_DEG = (0.0, 37.5, 101.0, 180.0)

#: issue 22's done-when targets (relative errors)
TARGET_ORDERS = 0.02
TARGET_V_INPLANE = 0.03
TARGET_V_RADIAL = 0.02
TARGET_PARAMS = 0.02
#: "one identification still under 10 s" (wall time of the command, on a shared machine)
TARGET_SECONDS = 10.0


def identify(args: Sequence[str]) -> tuple[int, dict[str, object], float]:
    """``tyre-ring identify ARGS --json`` as a subprocess: exit status, JSON, wall time."""
    cmd = [sys.executable, "-m", "tyre_ring", "identify", *args, "--json"]
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - start
    try:
        out = json.loads(done.stdout)
    except json.JSONDecodeError:
        out = {"ok": None, "message": (done.stderr or done.stdout).strip()[-300:]}
    return done.returncode, out, seconds


def angle_args(angles: Sequence[float]) -> list[str]:
    return ["--sensor-angles-deg", ",".join(f"{a:g}" for a in angles), "--hit-angle-deg", "0"]


def radial_branch_of(out: dict[str, object], orders: Sequence[int]) -> np.ndarray:
    """The identified radial-branch frequencies of ``orders``: the in-plane fit's, or the radial ring's
    (72 elements) from its S_f/m, S_n/m, S_b/m."""
    if "radial_branch_hz" in out:
        return np.asarray(out["radial_branch_hz"], dtype=float)[list(orders)]
    a, b, c = (float(out[k]) for k in ("s_f_per_mass", "s_n_per_mass", "s_b_per_mass"))  # type: ignore[arg-type]
    return np.asarray(order_frequency_hz(a, b, np.asarray(orders), 72, c), dtype=float)


def row(
    family: str,
    case: str,
    truth: str,
    identified: str,
    errors: str,
    seconds: float,
    code: int,
    out: dict[str, object],
    misses: list[str],
) -> dict[str, object]:
    return {
        "family": family,
        "case": case,
        "truth": truth,
        "identified": identified,
        "errors": errors,
        "seconds": seconds,
        "exit": f"{code} / {out.get('ok')}",
        "misses": misses,
        "message": clean(str(out.get("message", ""))),
    }


def clean(message: str) -> str:
    """The message without the temporary folder of the files."""
    return re.sub(r"\S*/(?=[\w.-]+\.uff)", "", message)


def failed(
    family: str, case: str, truth: str, code: int, out: dict[str, object], s: float
) -> dict[str, object]:
    msg = clean(str(out.get("message", "")))
    short = msg if len(msg) < 160 else msg[:157] + "…"
    return row(family, case, truth, f"FAILED: {short}", "", s, code, out, ["no identification"])


def pct(x: float) -> str:
    return f"{100 * x:+.2f} %"


def radial_params(out: dict[str, object], case: dict[str, object]) -> tuple[str, dict[str, float]]:
    """The identified S_f/m, S_n/m, S_b/m and their errors against ``case`` (none when the command
    answered with the in-plane ring: it has no S_f/m)."""
    got = {key: out.get(f"s_{key}_per_mass") for key in ("f", "n", "b")}
    if got["f"] is None or got["n"] is None:
        return f"model {out.get('model')} (no S_f/m, S_n/m)", {}
    text = f"model {out.get('model')}, S_f/m {got['f']:.4g}, S_n/m {got['n']:.4g}, S_b/m {got['b']:.3g}"
    errs = {
        "S_f/m": float(got["f"]) / float(case["a"]) - 1,  # type: ignore[arg-type]
        "S_n/m": float(got["n"]) / float(case["b"]) - 1,  # type: ignore[arg-type]
    }
    return text, errs


# ---- a) in-plane flexible rings -------------------------------------------------------------------


def family_a(rng: np.random.Generator, n_cases: int, seed: int, folder: Path) -> list[dict[str, object]]:
    """Issue 22's own ring (3 hits), then ``n_cases`` drawn rings."""
    rows = inplane_case("a-issue", inplane_cases.issue_ring(), 3, 3e-4, GRID_DEG, seed * 100 + 90, folder)
    for k in range(n_cases):
        ring = inplane_cases.draw_ring(rng)
        n_hits = int(rng.integers(3, 11))
        pulse = float(rng.uniform(2e-4, 5e-4))
        angles = OFF_GRID_DEG if k % 2 else GRID_DEG
        rows += inplane_case(f"a{k}", ring, n_hits, pulse, angles, seed * 100 + 10 * k, folder)
    return rows


def inplane_case(
    key: str,
    ring: tr.RotatingTyre,
    n_hits: int,
    pulse: float,
    angles: Sequence[float],
    seed: int,
    folder: Path,
) -> list[dict[str, object]]:
    """One in-plane ring's FRF export, identified by the default model and by ``--model in-plane``."""
    path = folder / f"{key}.uff"
    write_records(path, inplane_cases.frf_export(ring, angles, n_hits=n_hits, seed=seed, pulse_s=pulse))
    d = ring.diameter
    zeta = float(
        ring.radial_damping
        / (2 * ring.mass_per_length * 2 * np.pi * tr.inplane.radial_branch_hz(ring, [3])[0])
    )
    name = (
        f"{key}: D {d:.3f}, EA {ring.membrane_stiffness:.3g}, EI {ring.bending_stiffness:.2f}, "
        f"k_r {ring.radial_stiffness:.3g}, k_t {ring.tangential_stiffness:.3g}, "
        f"T₀ {ring.pretension:.0f}, ζ₃ {100 * zeta:.1f} %, τ {1e3 * pulse:.2f} ms, "
        f"{n_hits} hits at {'/'.join(f'{a:g}' for a in angles)}°"
    )
    v_true = 3.6 * inplane_cases.radial_branch_critical_speed(ring)
    f_true = tr.inplane.radial_branch_hz(ring, list(range(1, 10)))
    base = ["--records", str(path), "--diameter-m", f"{d:.6f}", *angle_args(angles)]
    rows = []
    for model in ("auto", "in-plane"):
        code, out, s = identify(base if model == "auto" else [*base, "--model", model])
        label = f"{name}; --model {model}"
        truth = f"f₁..₉ {f_true[0]:.1f}..{f_true[-1]:.1f} Hz, V_cr {v_true:.1f} km/h"
        if code != 0 or not out.get("ok"):
            rows.append(failed("a", label, truth, code, out, s))
            continue
        orders = range(2, 10) if model == "auto" else range(1, 10)
        got = radial_branch_of(out, orders)
        err = got / f_true[orders.start - 1 :] - 1
        worst = int(np.argmax(np.abs(err)))
        v = float(out["critical_speed_kmh"])  # type: ignore[arg-type]
        v_err = v / v_true - 1
        misses = []
        if abs(err[worst]) > TARGET_ORDERS:
            misses.append(f"orders {orders.start}-9: {pct(err[worst])} at n = {orders.start + worst}")
        if model == "auto" and abs(v_err) > TARGET_V_INPLANE:
            misses.append(f"V_cr {pct(v_err)}")
        rows.append(
            row(
                "a",
                label,
                truth,
                f"model {out.get('model')}, band {out.get('band_hz')}, V_cr {v:.1f} km/h",
                f"orders {orders.start}-9 max {pct(err[worst])} (n = {orders.start + worst}); "
                f"V_cr {pct(v_err)}",
                s,
                code,
                out,
                misses,
            )
        )
    return rows


# ---- b) finer radial rings identified with N = 72 ---------------------------------------------------


def radial_hits(
    tyre: tr.Tyre, sensors: list[int], n_hits: int, *, noise: float, pulse: float, fs: float, seed: int
) -> list[Records]:
    run = tr.simulate(
        tyre,
        tr.Hammer(element=0, impulse=1e-2, duration=pulse),
        duration=0.5,
        sensors=sensors,
        integrator="exact",
    )
    clean = tr.measure.virtual_measurement(run, fs, pretrigger_s=0.01)
    level = noise * max(float(np.abs(r.values).max()) for r in clean if not r.is_force)
    return [
        tr.measure.virtual_measurement(run, fs, noise=level, seed=seed + j, pretrigger_s=0.01)
        for j in range(n_hits)
    ]


def orders_1_to_9_kmh(tyre: tr.Tyre) -> float:
    m = tr.modes(tyre)
    return 3.6 * min(float(m.wave_speed[m.index_of(n)]) for n in range(1, 10))


def family_b(rng: np.random.Generator, n_cases: int, seed: int, folder: Path) -> list[dict[str, object]]:
    rows = []
    for k in range(n_cases):
        case = radial_cases.draw(rng, 2 * k)  # even k: no bending (issue 13's ranges)
        n = (144, 288, 576)[k % 3]
        fine = radial_cases.tyre_of(case).with_elements(n)
        angles = GRID_DEG if k % 2 == 0 else OFF_GRID_DEG
        sensors = [round(a / 360 * n) % n for a in angles]
        angles_used = [360.0 * e / n for e in sensors]
        noise = 0.003
        hits = radial_hits(
            fine, sensors, 5, noise=noise, pulse=float(case["pulse_s"]), fs=8192.0, seed=seed * 100 + k
        )  # type: ignore[arg-type]
        v19 = orders_1_to_9_kmh(fine)
        v_all = 3.6 * tr.critical_speed(fine)
        d = float(case["diameter"])  # type: ignore[arg-type]
        name = (
            f"b{k}: N = {n}, D {d:.3f}, S_f/m {case['a']:.3g}, S_n/m {case['b']:.3g}, "
            f"ζ {100 * float(case['zeta']):.1f} %, sensors at {'/'.join(f'{a:g}' for a in angles_used)}°"  # type: ignore[arg-type]
        )
        truth = f"V_cr(1-9) {v19:.1f} km/h; tr.critical_speed(fine) {v_all:.1f} km/h"
        for what in ("time records", "FRF export (5 hits)"):
            path = folder / f"b{k}-{'rec' if what.startswith('time') else 'frf'}.uff"
            write_records(path, hits[0] if what.startswith("time") else tr.measure.frf_export(hits))
            code, out, s = identify(
                ["--records", str(path), "--diameter-m", f"{d}", *angle_args(angles_used)]
            )
            label = f"{name}; {what}"
            if code != 0 or not out.get("ok"):
                rows.append(failed("b", label, truth, code, out, s))
                continue
            v = float(out["critical_speed_kmh"])  # type: ignore[arg-type]
            e19, e_all = v / v19 - 1, v / v_all - 1
            text, errs = radial_params(out, case)
            misses = [f"V_cr {pct(e19)} against orders 1-9"] if abs(e19) > TARGET_V_RADIAL else []
            rows.append(
                row(
                    "b",
                    label,
                    truth,
                    f"{text}, V_cr {v:.1f} km/h",
                    "".join(f"{key} {pct(e)}, " for key, e in errs.items())
                    + f"V_cr {pct(e19)} (orders 1-9), {pct(e_all)} (all resolved)",
                    s,
                    code,
                    out,
                    misses,
                )
            )
    return rows


# ---- c) FRF exports of radial 72-rings -------------------------------------------------------------


def family_c(rng: np.random.Generator, n_cases: int, seed: int, folder: Path) -> list[dict[str, object]]:
    rows = []
    for k in range(n_cases):
        case = radial_cases.draw(rng, k)
        tyre = radial_cases.tyre_of(case)
        sensors = list(case["sensors"])  # type: ignore[call-overload]
        hits = radial_hits(
            tyre,
            sensors,
            5,
            noise=float(case["noise"]),
            pulse=float(case["pulse_s"]),
            fs=float(case["fs"]),
            seed=seed * 100 + k,  # type: ignore[arg-type]
        )
        path = folder / f"c{k}.uff"
        write_records(path, tr.measure.frf_export(hits))
        d = float(case["diameter"])  # type: ignore[arg-type]
        code, out, s = identify(["--records", str(path), "--diameter-m", f"{d}"])
        v_true = 3.6 * tr.critical_speed(tyre)
        label = (
            f"c{k}: D {d:.3f}, S_b/m {case['c']:.3g}, ζ {100 * float(case['zeta']):.1f} %, "  # type: ignore[arg-type]
            f"noise {100 * float(case['noise']):.2f} %, fs {float(case['fs']) / 1e3:.1f} kHz, "  # type: ignore[arg-type]
            f"sensors {','.join(map(str, sensors))}"
        )
        truth = f"S_f/m {case['a']:.4g}, S_n/m {case['b']:.4g}, V_cr {v_true:.1f} km/h"
        if code != 0 or not out.get("ok"):
            rows.append(failed("c", label, truth, code, out, s))
            continue
        text, errs = radial_params(out, case)
        errs["V_cr"] = float(out["critical_speed_kmh"]) / v_true - 1  # type: ignore[arg-type]
        misses = [f"{key} {pct(v)}" for key, v in errs.items() if abs(v) > TARGET_PARAMS]
        if "S_f/m" not in errs:
            misses.append(f"answered with the {out.get('model')} model: no S_f/m, S_n/m")
        rows.append(
            row(
                "c",
                label,
                truth,
                f"{text}, V_cr {out['critical_speed_kmh']:.1f} km/h",
                ", ".join(f"{key} {pct(v)}" for key, v in errs.items()),
                s,
                code,
                out,
                misses,
            )
        )
    return rows


# ---- d) what no ring explains ----------------------------------------------------------------------


def family_d(seed: int, folder: Path) -> list[dict[str, object]]:
    rng = np.random.default_rng(seed + 7)
    cases: list[tuple[str, Path, list[str]]] = []
    write_records(folder / "d-noise-frf.uff", inplane_cases.noise_export(rng))
    cases.append(("d0: pure noise, FRF export (4 channels, 0-1600 Hz)", folder / "d-noise-frf.uff", []))
    fs, n = 8192.0, 4096
    t = (np.arange(n) - 82) / fs
    force = tr.measure.hammer_force(np.maximum(t, 0.0), 1e-2, 3e-4) * (t >= 0)
    recs = [
        Record(f"accelerometer {j + 1}", t, rng.normal(size=n), unit="m/s^2", node=e)
        for j, e in enumerate((0, 9, 18, 36))
    ]
    recs.append(Record("hammer force", t, force, unit="N", node=0))
    write_records(folder / "d-noise-rec.uff", Records(recs))
    cases.append(
        ("d1: pure-noise accelerometers, a real hammer force (time records)", folder / "d-noise-rec.uff", [])
    )
    ring = inplane_cases.issue_ring()
    write_records(
        folder / "d-inplane.uff", inplane_cases.frf_export(ring, GRID_DEG, n_hits=5, seed=seed + 50)
    )
    cases.append(
        ("d2: issue 22's in-plane ring (D 0.632), 5 hits, --model radial", folder / "d-inplane.uff",
         [*angle_args(GRID_DEG), "--model", "radial"])
    )  # fmt: skip
    drawn = inplane_cases.draw_ring(np.random.default_rng(seed + 99))
    write_records(
        folder / "d-inplane2.uff", inplane_cases.frf_export(drawn, OFF_GRID_DEG, n_hits=5, seed=seed + 60)
    )
    cases.append(
        (f"d3: a drawn in-plane ring (D {drawn.diameter:.3f}, EA {drawn.membrane_stiffness:.3g}), "
         "off-grid, --model radial",
         folder / "d-inplane2.uff", [*angle_args(OFF_GRID_DEG), "--model", "radial"])
    )  # fmt: skip
    rows = []
    for label, path, extra in cases:
        d = "0.632" if "0.632" in label else (f"{drawn.diameter:.6f}" if label.startswith("d3") else "0.6")
        code, out, s = identify(["--records", str(path), "--diameter-m", d, *extra])
        good = code == 1 and out.get("ok") is False and "critical_speed_kmh" not in out
        msg = clean(str(out.get("message", "")))
        rows.append(
            row(
                "d",
                label,
                "must exit 1, ok false, no critical speed",
                (msg if len(msg) < 200 else msg[:197] + "…"),
                "refused as it must" if good else f"NOT REFUSED (V_cr {out.get('critical_speed_kmh')})",
                s,
                code,
                out,
                [] if good else ["answered instead of refusing"],
            )
        )
    return rows


# ---- e) the peaks path with published measurements -------------------------------------------------


def family_e() -> list[dict[str, object]]:
    published = ",".join(f"{f:g}" for f in paper.MEASURED_PEAKS_HZ)
    cases = [
        ("e0: the paper's peaks (tr.paper), 15.5 ms, D 0.6",
         ["--freqs-hz", published, "--delay-ms", "15.5", "--diameter-m", "0.6"]),
        ("e1: the same with 184 Hz for the 5th peak",
         ["--freqs-hz", "82,114,136,160,184,216", "--delay-ms", "15.5", "--diameter-m", "0.6"]),
        ("e2: 205/60 R15, 1.6 bar, free, D 0.627, no delay",
         ["--freqs-hz", "114,137,165,196,228,260", "--diameter-m", "0.627"]),
    ]  # fmt: skip
    rows = []
    for label, args in cases:
        code, out, s = identify(args)
        truth = (
            "paper: about 200 km/h from 14-17 ms (§8)"
            if label.startswith("e0") or label.startswith("e1")
            else "unknown"
        )
        if code != 0 or not out.get("ok"):
            rows.append(failed("e", f"{label}: `{' '.join(args)}`", truth, code, out, s))
            continue
        alt = out.get("alternatives") or []
        half = "—" if out.get("half_delay_ms") is None else f"{out['half_delay_ms']:.1f} ms"
        rows.append(
            row(
                "e",
                f"{label}: `{' '.join(args)}`",
                truth,
                f"orders {out['orders']}, S_f/m {out['s_f_per_mass']:.4g}, S_n/m {out['s_n_per_mass']:.4g}, "
                f"V_cr {out['critical_speed_kmh']:.1f} km/h, T½ of the fit {half}"
                + (f"; AMBIGUOUS ({len(alt)} alternatives)" if out.get("ambiguous") else ""),  # type: ignore[arg-type]
                "—",
                s,
                code,
                out,
                [],
            )
        )
    return rows


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=4, help="drawn tyres in each of families a, b and c")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--markdown", action="store_true", help="print a markdown table (else tab-separated)")
    args = p.parse_args()
    rng = np.random.default_rng(args.seed)
    rows: list[dict[str, object]] = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for fam in (
            lambda: family_a(rng, args.cases, args.seed, folder),
            lambda: family_b(rng, args.cases, args.seed, folder),
            lambda: family_c(rng, args.cases, args.seed, folder),
            lambda: family_d(args.seed, folder),
            family_e,
        ):
            for r in fam():
                rows.append(r)
                print(f"{r['case']}: exit {r['exit']}, {float(r['seconds']):.1f} s", file=sys.stderr)  # type: ignore[arg-type]
    keys = ("case", "truth", "identified", "errors", "seconds", "exit")
    if args.markdown:
        print("| " + " | ".join(("case", "truth", "identified", "errors", "time s", "exit / ok")) + " |")
        print("|" + "---|" * len(keys))
        for r in rows:
            cells = [f"{float(r[k]):.1f}" if k == "seconds" else str(r[k]).replace("|", "/") for k in keys]  # type: ignore[arg-type]
            print("| " + " | ".join(cells) + " |")
    else:
        for r in rows:
            print("\t".join(str(r[k]) for k in keys))

    def short(case: object) -> str:
        text = str(case)
        return text.split(":")[0] + (f" ({text.split('; ')[-1]})" if "; " in text else "")

    misses = [(short(r["case"]), m) for r in rows for m in r["misses"]]  # type: ignore[attr-defined]
    slow = [(short(r["case"]), float(r["seconds"])) for r in rows if float(r["seconds"]) > TARGET_SECONDS]  # type: ignore[arg-type]
    print(
        f"\n{len(rows)} runs; slowest {max(float(r['seconds']) for r in rows):.1f} s; "  # type: ignore[arg-type]
        f"{len(misses)} done-when misses" + (":" if misses else "")
    )
    for case, m in misses:
        print(f"- {case}: {m}")
    if slow:
        print(f"\nover {TARGET_SECONDS:.0f} s: " + ", ".join(f"{c} {t:.1f} s" for c, t in slow))
    failures = [
        (short(r["case"]), r["message"])
        for r in rows
        if not str(r["exit"]).startswith("0 ") or r["family"] == "d"
    ]
    if failures:
        print("\nthe messages of the refusals (and of family d) in full:\n")
        for case, message in failures:
            print(f"- {case}: {message}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
