"""From hammer-test records to the tyre: the ring's closed-form FRF, its fit to virtual measurements of tyres
not from the paper, the sensor pattern, the command line and every bad record."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring.cli import main
from tyre_ring.dispersion import order_frequency_hz, order_response, ring_frf
from tyre_ring.io import Record, Records, write_records
from tyre_ring.measure import virtual_measurement

N = 72


@dataclass(frozen=True)
class Case:
    """A tyre not from the paper, virtually measured like the paper's hammer test."""

    diameter: float
    a: float  # S_f/m
    b: float  # S_n/m
    c: float  # S_b/m
    zeta: float  # damping ratio of the lowest orders (D_f only) and D_n for the high ones
    sensors: tuple[int, ...]
    noise: float  # of the peak acceleration
    pulse_s: float
    duration: float
    fs: float
    seed: int
    dt: float = 1e-5  # the simulation's step

    @property
    def tyre(self) -> tr.Tyre:
        m = 0.05
        d_f = 2.0 * self.zeta * math.sqrt(self.a)
        return tr.Tyre(
            n_elements=N,
            diameter=self.diameter,
            mass=m,
            s_f=m * self.a,
            s_n=m * self.b,
            s_b=m * self.c,
            d_f=m * d_f,
            d_n=m * 0.02 * d_f,
        )

    def measure(self, hit: int = 0, sensors: tuple[int, ...] | None = None) -> tuple[Records, tr.Run]:
        run = tr.simulate(
            self.tyre,
            tr.Hammer(element=hit, impulse=1e-2, duration=self.pulse_s),
            duration=self.duration,
            dt=self.dt,
            integrator="exact",
            sensors=list(sensors or self.sensors),
        )
        noise = self.noise * float(np.abs(run.acceleration).max())
        return virtual_measurement(run, self.fs, noise=noise, seed=self.seed, pretrigger_s=0.01), run


def family(seed: int) -> Case:
    """A seeded member of the issue's family: D 0.55-0.70 m, S_f/m 1.5e5-4e5, S_n/m 2e6-8e6, ζ 1-4 %,
    0.2-1 % noise, four sensors in the paper's arrangements, 0.2-0.5 ms hits, 0.25-0.3 s at 4-8 kHz."""
    rng = np.random.default_rng(seed)
    return Case(
        diameter=float(rng.uniform(0.55, 0.70)),
        a=float(rng.uniform(1.5e5, 4e5)),
        b=float(rng.uniform(2e6, 8e6)),
        c=0.0,
        zeta=float(rng.uniform(0.01, 0.04)),
        sensors=((0, 9, 18, 36), (0, 18, 36, 54))[seed % 2],
        noise=float(rng.uniform(0.002, 0.01)),
        pulse_s=float(rng.uniform(2e-4, 5e-4)),
        duration=float(rng.uniform(0.25, 0.3)),
        fs=float(rng.choice([4096.0, 8192.0])),
        seed=seed,
    )


# --------------------------------------------------------------------------------------------------
# the closed form
# --------------------------------------------------------------------------------------------------
def test_the_closed_form_frf_is_the_fft_of_an_exact_hammer_run() -> None:
    """The FFT of a noiseless exact run that has rung out, over the spectrum of the force the kernel
    applied (held over each step), is the closed form: the oracle of the whole fit."""
    m, a, b, c = 0.05, 3.1e5, 5.4e6, 2e5
    tyre = tr.Tyre(diameter=0.632, mass=m, s_f=m * a, s_n=m * b, s_b=m * c, d_f=m * 40.0, d_n=m * 0.5)
    tau, dt = 3e-4, 1e-5
    sensors = [0, 9, 18, 36]
    run = tr.simulate(
        tyre,
        tr.Hammer(duration=tau),
        duration=1.0,
        dt=dt,
        integrator="exact",
        sensors=sensors,
        record=["acceleration"],
    )
    f = np.linspace(60.0, 500.0, 89)
    w = 2 * np.pi * f
    response = np.exp(-1j * np.outer(w, run.t)) @ run.acceleration * dt
    tk = run.t[run.t <= tau]
    held = np.pi * 1e-2 / (2 * tau) * np.sin(np.pi * tk / tau)
    force = (np.exp(-1j * np.outer(w, tk)) @ held) * (1 - np.exp(-1j * w * dt)) / (1j * w)
    measured = response / force[:, None]
    model = ring_frf(
        f,
        2 * np.pi * np.array(sensors) / N,
        N,
        a,
        b,
        s_b_per_mass=c,
        d_f_per_mass=40.0,
        d_n_per_mass=0.5,
        mass=m,
    )
    error = np.abs(measured - model).max(axis=0) / np.abs(model).max(axis=0)
    assert np.all(error[1:] < 1e-4), error
    # the hit element's record samples the step's force at its start, not the held force: O(ω dt)
    assert error[0] < 1e-2


def test_the_static_receptance_is_the_inverse_stiffness_matrix() -> None:
    m, s_f, s_n, s_b = 0.05, 1.2e4, 2.4e5, 6e3
    tyre = tr.Tyre(mass=m, s_f=s_f, s_n=s_n, s_b=s_b)
    k = np.zeros((N, N))
    for i in range(N):
        k[i, i] = s_f + 2 * s_n + 6 * s_b
        for j, v in ((1, -s_n - 4 * s_b), (2, s_b)):
            k[i, (i + j) % N] += v
            k[i, (i - j) % N] += v
    flexibility = np.linalg.inv(k)[0]
    theta = 2 * np.pi * np.arange(N) / N
    h = ring_frf([0.0], theta, N, s_f / m, s_n / m, s_b_per_mass=s_b / m, mass=m, quantity="receptance")
    assert np.allclose(h[0].real, flexibility, rtol=1e-10, atol=1e-14)
    assert tyre.n_elements == N


def test_accelerance_mobility_and_receptance_differ_by_i_omega() -> None:
    w = np.array([100.0, 700.0])
    r = order_response(w, [3e5, 5e5], [10.0, 20.0], "receptance")
    assert np.allclose(order_response(w, [3e5, 5e5], [10.0, 20.0], "mobility"), 1j * w[:, None] * r)
    assert np.allclose(order_response(w, [3e5, 5e5], [10.0, 20.0], "accelerance"), -(w[:, None] ** 2) * r)
    with pytest.raises(tr.InvalidParameterError, match="quantity"):
        ring_frf([1.0], [0.0], N, 1.0, 1.0, quantity="jerk")  # type: ignore[arg-type]


def _noiseless_hit(bending: float = 0.0) -> tuple[Case, object]:
    """A prepared hit (identify.prepare's) of a noiseless record of a tyre with bending ``bending``."""
    from tyre_ring.identify.prepare import PositionArguments
    from tyre_ring.identify.records import _hits_of

    case = Case(0.632, 3.1e5, 5.4e6, bending, 0.02, (0, 9, 18, 36), 0.0, 3e-4, 0.3, 8192.0, 0)
    records, _ = case.measure()
    return case, _hits_of(records, N, PositionArguments())[0]


def _truth(case: Case) -> object:
    from tyre_ring.identify.model import FitParams

    t = case.tyre
    m = t.uniform_value("mass")
    return FitParams(
        s_f=case.a,
        s_n=case.b,
        s_b=case.c,
        d_f=t.uniform_value("d_f") / m,
        d_n=t.uniform_value("d_n") / m,
        inverse_mass=1.0 / m,
    )


def test_the_models_jacobian_is_its_central_difference() -> None:
    from dataclasses import replace

    from tyre_ring.identify.model import FitParams, _model, _model_jacobian

    case, hit = _noiseless_hit(bending=2e5)
    band = (hit.frequency_hz > 60.0) & (hit.frequency_hz < 600.0)
    p = replace(_truth(case), skew=2e-5)  # type: ignore[type-var]
    h, dh = _model_jacobian(p, hit, band, N, bending=True)
    assert np.array_equal(h, _model(p, hit, band, N))
    for k, name in enumerate(FitParams.fields(bending=True)):
        step = 1e-6 * abs(getattr(p, name))
        plus = _model(replace(p, **{name: getattr(p, name) + step}), hit, band, N)
        minus = _model(replace(p, **{name: getattr(p, name) - step}), hit, band, N)
        numeric = (plus - minus) / (2.0 * step)
        assert np.abs(dh[k] - numeric).max() <= 1e-6 * np.abs(numeric).max(), name


def test_the_kernels_order_sum_is_the_order_response() -> None:
    """Without a tail the kernel's loop is dispersion.order_response times the gain, summed over the
    orders with the weights: the one formula, held equal to its copy in the kernel."""
    from tyre_ring import _core

    rng = np.random.default_rng(3)
    w = np.linspace(300.0, 4000.0, 33)
    wn2, beta = rng.uniform(1e5, 1e7, 6), rng.uniform(1.0, 60.0, 6)
    weights = rng.standard_normal((4, 6))
    zeros = np.zeros(12, dtype=np.complex128)
    for power, quantity in enumerate(("receptance", "mobility", "accelerance")):
        out = np.empty((1, w.size, 4), dtype=np.complex128)
        _core.radial_truncated_frf(
            w, np.exp(-1j * w / 8192.0), np.ones(w.size, complex), wn2, beta, zeros + 1.0, zeros, zeros,
            20.0, power, 1.0 / 8192.0, weights, np.zeros((0, 4, 6)), np.zeros((0, 4, 6)), out,
        )  # fmt: skip
        want = 20.0 * order_response(w, wn2, beta, quantity) @ weights.T  # type: ignore[arg-type]
        assert np.allclose(out[0], want, rtol=1e-13, atol=0.0)


_ISA_CASE = """
import sys
import numpy as np
from tyre_ring import _core

rng = np.random.default_rng(11)
o, c, f = 37, 4, 77
w = np.linspace(300.0, 4000.0, f)
poles = rng.standard_normal(2 * o) + 1j * rng.standard_normal(2 * o)
weights = rng.standard_normal((c, o))
out = np.empty((6, f, c), dtype=np.complex128)
_core.radial_truncated_frf(
    w, np.exp(-1j * w / 8192.0), 1.0 + 1e-4j * w, rng.uniform(1e5, 1e7, o), rng.uniform(1.0, 60.0, o),
    poles, 0.99 * np.exp(1j * poles.real), poles[::-1].copy(), 20.0, 2, 1.0 / 8192.0, weights,
    np.stack([weights] * 3), np.stack([weights] * 2), out, poles * 1e-3,
)
sys.stdout.write(_core.kernel_isa() + " " + out.tobytes().hex())
"""


def test_the_kernels_loop_gives_the_same_bits_on_every_instruction_set() -> None:
    """The loop is compiled for each instruction set and picked at run time (``TYRE_RING_ISA``): the
    same operations in the same order, so the same bits in a child process of each set this CPU runs."""
    import subprocess
    import sys

    runs = {}
    for isa in ("", "avx2", "baseline"):
        env = {k: v for k, v in os.environ.items() if k != "TYRE_RING_ISA"}
        if isa:
            env["TYRE_RING_ISA"] = isa
        done = subprocess.run([sys.executable, "-c", _ISA_CASE], env=env, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        name, bits = done.stdout.split()
        runs[name] = bits
    assert "baseline" in runs
    assert len(set(runs.values())) == 1, sorted(runs)


def test_the_kernels_loop_refuses_bad_buffers() -> None:
    from tyre_ring import _core

    w = np.linspace(300.0, 4000.0, 5)
    c = np.ones(w.size, dtype=np.complex128)
    poles = np.ones(4, dtype=np.complex128)
    good = (w, c, c, np.ones(2), np.ones(2), poles, poles, poles, 1.0, 2, 1e-4, np.ones((3, 2)))
    none = np.zeros((0, 3, 2))
    _core.radial_truncated_frf(*good, none, none, np.empty((1, 5, 3), complex))
    with pytest.raises(tr.InvalidParameterError, match="shape"):
        _core.radial_truncated_frf(*good, none, none, np.empty((1, 5, 4), complex))
    with pytest.raises(tr.InvalidParameterError, match="complex128"):
        _core.radial_truncated_frf(*good[:1], w, *good[2:], none, none, np.empty((1, 5, 3), complex))
    with pytest.raises(tr.InvalidParameterError, match="slope"):
        _core.radial_truncated_frf(*good, np.ones((1, 3, 2)), none, np.empty((2, 5, 3), complex))
    with pytest.raises(tr.InvalidParameterError, match="power"):
        _core.radial_truncated_frf(*good[:9], 3, *good[10:], none, none, np.empty((1, 5, 3), complex))
    with pytest.raises(tr.InvalidParameterError, match="a pole"):
        _core.radial_truncated_frf(*good[:5], poles[:3], *good[6:], none, none, np.empty((1, 5, 3), complex))
    force = np.ones(9)
    _core.radial_force_sums(poles, force, force, 0.1, 1e-4, np.empty((4, 2), complex))
    with pytest.raises(tr.InvalidParameterError, match="shape"):
        _core.radial_force_sums(poles, force, force, 0.1, 1e-4, np.empty((4, 3), complex))
    with pytest.raises(tr.InvalidParameterError, match="a force sample"):
        _core.radial_force_sums(poles, force, force[:3], 0.1, 1e-4, np.empty((4, 2), complex))


# --------------------------------------------------------------------------------------------------
# the fit
# --------------------------------------------------------------------------------------------------
def test_noiseless_records_give_back_the_tyre_to_1e_4() -> None:
    case = Case(0.632, 3.1e5, 5.4e6, 0.0, 0.02, (0, 9, 18, 36), 0.0, 3e-4, 0.3, 8192.0, 0)
    records, run = case.measure()
    fit = tr.identify_records(records, diameter=case.diameter)
    assert fit.s_f_per_mass == pytest.approx(case.a, rel=1e-4)
    assert fit.s_n_per_mass == pytest.approx(case.b, rel=1e-4)
    assert fit.tyre.uniform_value("mass") == pytest.approx(
        0.05, rel=5e-3
    )  # the kernel's force is held per step
    assert fit.critical_speed == pytest.approx(tr.critical_speed(case.tyre), rel=1e-4)
    assert fit.half_delay == pytest.approx(run.half_delay, rel=1e-3)
    truth_hz = order_frequency_hz(case.a, case.b, np.array(fit.orders), N)
    assert np.allclose(fit.model_frequencies_hz, truth_hz, rtol=1e-4)
    assert not fit.ambiguous


@pytest.mark.parametrize("seed", range(3))
def test_a_seeded_family_of_tyres_is_identified_from_noisy_records(seed: int) -> None:
    case = family(seed)
    records, run = case.measure()
    fit = tr.identify_records(records, diameter=case.diameter)
    err = fit.standard_errors
    for value, truth, name in (
        (fit.s_f_per_mass, case.a, "s_f_per_mass"),
        (fit.s_n_per_mass, case.b, "s_n_per_mass"),
    ):
        assert abs(value - truth) < max(5 * err[name], 1e-4 * truth), (name, value, truth, err[name])
        assert value == pytest.approx(truth, rel=0.02)
    assert fit.critical_speed == pytest.approx(tr.critical_speed(case.tyre), rel=0.02)
    # the orders: the true frequencies of the orders the fit names are the measured peaks
    truth_hz = order_frequency_hz(case.a, case.b, np.array(fit.orders), N)
    resolution = 1.0 / case.duration
    assert np.all(
        np.abs(fit.frequencies_hz - truth_hz) < np.maximum(1.5 * resolution, 0.05 * truth_hz * case.zeta * 4)
    )
    assert len(fit.orders) >= 6
    if 36 in case.sensors:
        assert fit.measured_half_delay == pytest.approx(run.half_delay, rel=0.03)
    else:
        assert math.isnan(fit.measured_half_delay)


def test_bending_is_fitted_when_the_data_support_it() -> None:
    # a fine step: the kernel holds the force over each step, an O(dt) error the high orders (which fix
    # S_b) feel beyond the noise at dt = 1e-5 s
    case = Case(0.6, 2.5e5, 4e6, 4e5, 0.015, (0, 9, 18, 36), 0.003, 3e-4, 0.3, 8192.0, 5, dt=2e-6)
    records, _ = case.measure()
    fit = tr.identify_records(records, diameter=case.diameter)
    assert fit.bending_p_value < 0.01
    assert fit.s_b_per_mass == pytest.approx(case.c, rel=0.05)
    assert abs(fit.s_b_per_mass - case.c) < 5 * fit.standard_errors["s_b_per_mass"]
    assert fit.s_n_per_mass == pytest.approx(case.b, rel=0.02)
    assert fit.critical_speed == pytest.approx(tr.critical_speed(case.tyre), rel=0.02)
    plain = tr.identify_records(records, diameter=case.diameter, bending=False)
    assert plain.s_b_per_mass == 0.0
    assert plain.fit_rms > fit.fit_rms


def test_files_with_the_sensors_moved_enter_one_fit() -> None:
    case = Case(0.65, 2e5, 6e6, 0.0, 0.02, (0, 9, 18, 36), 0.004, 3e-4, 0.25, 4096.0, 3)
    first, _ = case.measure(sensors=(0, 9, 18, 36))
    second, _ = case.measure(hit=0, sensors=(5, 27, 45, 63))
    fit = tr.identify_records([first, second], diameter=case.diameter)
    assert len(fit.hits) == 2
    assert fit.hits[1].sensor_elements == (5, 27, 45, 63)
    assert fit.s_n_per_mass == pytest.approx(case.b, rel=0.02)
    # every channel of both hits carries each mode's shape
    assert all(m.shape.size == 8 for m in fit.modes)


def test_the_pattern_order_is_the_lowest_of_exact_aliases() -> None:
    # sensors at 0°, 45°, 90°, 180°: cos(nθ) and cos((8 − n)θ) agree there to rounding, and the
    # pattern's order is the lowest of the tied ones whichever way the rounding falls
    case = family(0)
    records, _ = case.measure()
    fit = tr.identify_records(records, diameter=case.diameter)
    orders = np.arange(72 // 2 + 1)  # the default N
    ties = 0
    for m in fit.modes:
        phi = np.cos(np.outer(orders, m.angles))
        macs = np.abs(phi @ m.shape.conj()) ** 2 / (np.vdot(m.shape, m.shape).real * np.sum(phi**2, axis=1))
        tied = np.flatnonzero(macs >= np.max(macs) - 1e-9)
        ties += tied.size > 1
        assert m.pattern_order == tied[0], (m.order, tied)
    assert ties > 0


def test_the_sensor_pattern_names_the_orders_and_the_aliases() -> None:
    case = family(0)
    records, _ = case.measure()
    fit = tr.identify_records(records, diameter=case.diameter)
    angles = fit.modes[0].angles
    for m in fit.modes[:6]:
        assert m.mac > 0.9, (m.order, m.mac)
        # the pattern's best order is the fit's or one the arrangement cannot tell from it
        assert m.pattern_order == m.order or m.pattern_order in m.aliases
        for alias in m.aliases:
            assert np.allclose(np.abs(np.cos(alias * angles)), np.abs(np.cos(m.order * angles)), atol=1e-9)
    # sensors at 0°, 45°, 90°, 180° see n and 8 − n alike; the suggested sensors tell them apart
    assert case.sensors == (0, 9, 18, 36)
    assert any(5 in m.aliases for m in fit.modes if m.order == 3)
    extra = np.append(angles, 2 * np.pi * np.array(fit.suggested_elements) / N)
    orders = [m.order for m in fit.modes]
    for n in orders:
        for k in orders:
            if n < k:
                a, b = np.cos(n * extra), np.cos(k * extra)
                assert (a @ b) ** 2 / ((a @ a) * (b @ b)) < 0.99, (n, k)


def test_the_json_has_every_key_of_the_issue() -> None:
    records, _ = family(1).measure()
    out = tr.identify_records(records, diameter=family(1).diameter).to_json()
    for key in (
        "orders",
        "frequencies_hz",
        "model_frequencies_hz",
        "s_f_per_mass",
        "s_n_per_mass",
        "s_b_per_mass",
        "damping_ratios",
        "uncertainty",
        "critical_speed_kmh",
        "half_delay_ms",
        "measured_half_delay_ms",
        "fit_rms",
        "ambiguous",
        "alternatives",
        "message",
    ):
        assert key in out, key
    json.dumps(out, allow_nan=False)
    assert len(out["orders"]) == len(out["frequencies_hz"]) == len(out["damping_ratios"])


# --------------------------------------------------------------------------------------------------
# the command line
# --------------------------------------------------------------------------------------------------
def test_the_command_line_identifies_a_uff_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = family(0)
    records, run = case.measure()
    path = tmp_path / "hit.uff"
    write_records(path, records)
    saved = tmp_path / "tyre.toml"
    code = main(
        [
            "identify",
            "--records",
            str(path),
            "--diameter-m",
            str(case.diameter),
            "--json",
            "--save",
            str(saved),
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["s_n_per_mass"] == pytest.approx(case.b, rel=0.02)
    assert out["critical_speed_kmh"] == pytest.approx(3.6 * tr.critical_speed(case.tyre), rel=0.02)
    assert out["measured_half_delay_ms"] == pytest.approx(1e3 * run.half_delay, rel=0.03)
    tyre = tr.Tyre.load(saved)
    assert tyre.s_n / tyre.mass == pytest.approx(out["s_n_per_mass"], rel=1e-9)


def _fails(argv: list[str], capsys: pytest.CaptureFixture[str], match: str, status: int = 2) -> None:
    assert main(argv) == status  # 2: a malformed command line, 1: data the fit refuses
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("tyre-ring: error:"), err
    assert match in err, err


def test_the_command_line_refuses_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    records, _ = family(0).measure()
    no_force = tmp_path / "no_force.uff"
    write_records(no_force, records.select(names=[r.name for r in records if r.unit != "N"]))
    _fails(["identify", "--records", str(no_force)], capsys, "no force channel", status=1)
    _fails(["identify"], capsys, "--records")
    _fails(["identify", "--records", str(no_force), "--freqs-hz", "80,90"], capsys, "not both")
    _fails(["identify", "--records", str(no_force), "--delay-ms", "15"], capsys, "--delay-ms")


def test_each_file_is_a_tyre_and_a_failed_file_keeps_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = family(0)
    records, _ = case.measure()
    good, no_force, garbage = tmp_path / "good.uff", tmp_path / "no_force.uff", tmp_path / "garbage.uff"
    write_records(good, records)
    write_records(no_force, records.select(names=[r.name for r in records if r.unit != "N"]))
    garbage.write_text("not a record\n")
    files = [str(no_force), str(good), str(garbage)]
    common = ["identify", "--records", *files, "--diameter-m", str(case.diameter), "--model", "radial"]
    # two worker processes: every file gets its line, in the files' order, and the exit code says one failed
    assert main([*common, "--each", "--json", "--jobs", "2"]) == 1
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [line["file"] for line in lines] == files
    assert [line["ok"] for line in lines] == [False, True, False]
    assert lines[1]["s_n_per_mass"] == pytest.approx(case.b, rel=0.02)
    assert lines[1]["critical_speed_kmh"] == pytest.approx(3.6 * tr.critical_speed(case.tyre), rel=0.02)
    assert "force" in lines[0]["message"] and lines[0]["reason"]
    assert "garbage.uff" in lines[2]["message"]
    # the table, in this process: a row per file, the reason where it failed
    assert main(["identify", "--records", str(no_force), str(garbage), "--each", "--jobs", "1"]) == 1
    table = capsys.readouterr().out.splitlines()
    assert len(table) == 3 and table[1].startswith("no_force.uff") and table[2].startswith("garbage.uff")
    assert all(" no " in row for row in table[1:])
    _fails([*common, "--each", "--save", str(tmp_path / "t.toml")], capsys, "--each")
    _fails([*common, "--jobs", "2"], capsys, "--each")


# --------------------------------------------------------------------------------------------------
# bad records
# --------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def short_hit() -> Records:
    return family(0).measure()[0]


def _renamed(records: Records, names: dict[str, str], **fields: object) -> Records:
    out = []
    for r in records:
        kw: dict[str, object] = {"kind": r.kind, "unit": r.unit, "node": r.node, **fields}
        out.append(Record(names.get(r.name, r.name), r.abscissa, r.values, **kw))  # type: ignore[arg-type]
    return Records(out, source="test")


def test_unknown_sensor_positions_are_refused_naming_the_flag(short_hit: Records) -> None:
    anonymous = _renamed(
        short_hit, {f"element {e}": f"accelerometer {k}" for k, e in enumerate((0, 9, 18, 36))}, node=None
    )
    with pytest.raises(tr.InvalidParameterError, match="--sensor-elements"):
        tr.identify_records(anonymous, diameter=0.6)
    fit = tr.identify_records(
        anonymous, diameter=family(0).diameter, sensor_elements=[0, 9, 18, 36], hit_element=0
    )
    assert fit.hits[0].sensor_elements == (0, 9, 18, 36)
    with pytest.raises(tr.InvalidParameterError, match="4 response channels"):
        tr.identify_records(anonymous, diameter=0.6, sensor_elements=[0, 9], hit_element=0)


def test_an_unknown_hit_position_is_refused_naming_the_flag(short_hit: Records) -> None:
    force_only = next(r for r in short_hit if r.unit == "N")
    unnamed = Records(
        [r for r in short_hit if r.unit != "N"]
        + [Record("hammer", force_only.abscissa, force_only.values, unit="N")]
    )
    with pytest.raises(tr.InvalidParameterError, match="--hit-element"):
        tr.identify_records(unnamed, diameter=0.6)


def test_a_record_without_force_is_refused(short_hit: Records) -> None:
    with pytest.raises(tr.InvalidParameterError, match="no force channel"):
        tr.identify_records(
            short_hit.select(names=[r.name for r in short_hit if r.unit != "N"]), diameter=0.6
        )


def test_a_record_too_short_for_the_lowest_mode_is_refused(short_hit: Records) -> None:
    n = int(0.06 * short_hit.fs_hz)
    cut = Records([Record(r.name, r.abscissa[:n], r.values[:n], unit=r.unit, node=r.node) for r in short_hit])
    with pytest.raises(
        (tr.InvalidParameterError, tr.IdentificationError), match=r"too short|fewer than two modes"
    ):
        tr.identify_records(cut, diameter=0.6)


def test_channels_of_different_rates_are_refused(short_hit: Records) -> None:
    recs = list(short_hit)
    slow = recs[1]
    recs[1] = Record(slow.name, slow.abscissa[::2], slow.values[::2], unit=slow.unit, node=slow.node)
    with pytest.raises(tr.InvalidParameterError, match="different rates"):
        tr.identify_records(Records(recs), diameter=0.6)


def test_spectra_real_frfs_and_several_forces_are_refused(short_hit: Records) -> None:
    psd = Records([Record("P", np.arange(10.0), np.ones(10), kind="psd", abscissa_unit="Hz")])
    with pytest.raises(tr.InvalidParameterError, match=r"time records of a hammer hit .* or an FRF export"):
        tr.identify_records(psd, diameter=0.6)
    frf = Records([Record("H", np.arange(10.0), np.ones(10), kind="frf", unit="(m/s^2)/N", node=3)])
    with pytest.raises(tr.InvalidParameterError, match="is real: the fit needs complex FRFs"):
        tr.identify_records(frf, diameter=0.6)
    force = next(r for r in short_hit if r.unit == "N")
    two = Records([*short_hit, Record("force 2", force.abscissa, force.values, unit="N", node=3)])
    with pytest.raises(tr.InvalidParameterError, match="several force channels"):
        tr.identify_records(two, diameter=0.6)
    with pytest.raises(tr.InvalidParameterError, match="diameter"):
        tr.identify_records(short_hit, diameter=-1.0)


def test_clipped_and_double_hits_are_flagged() -> None:
    # a long pulse sampled finely: the clipped top spans several samples, as a converter's rail does
    case = Case(0.6, 2.5e5, 4e6, 0.0, 0.02, (0, 9, 18, 36), 0.003, 5e-4, 0.25, 16384.0, 2)
    short_hit, _ = case.measure()
    force = next(r for r in short_hit if r.unit == "N")
    values = np.array(force.values)
    fs = short_hit.fs_hz
    k = int(np.argmax(values))
    clipped = np.minimum(values, 0.6 * values[k])
    double = values + 0.5 * np.roll(values, int(0.02 * fs))
    for bad, word in ((clipped, "clipped"), (double, "double")):
        recs = Records(
            [r for r in short_hit if r.unit != "N"]
            + [Record(force.name, force.abscissa, bad, unit="N", node=0)]
        )
        fit = tr.identify_records(recs, diameter=case.diameter)
        assert word in fit.message.lower(), fit.message
        flags = fit.to_json()["files"][0]  # type: ignore[index]
        assert flags["clipped" if word == "clipped" else "double_hit"] is True


def test_the_in_plane_fit_skips_a_wider_band_its_first_rules_out(monkeypatch: pytest.MonkeyPatch) -> None:
    """A radial tyre: the in-plane ring's first fit (band to order 12) converges and leaves far more than a
    fit that holds may, so the band to order 16, which holds all of those bins, is not fitted; the records
    are refused as before. Where that first fit did not converge (forced here), the wider band is tried."""
    from tyre_ring.identify import inplane_records
    from tyre_ring.identify.prepare import PositionArguments
    from tyre_ring.identify.records import _hits_of

    case = family(0)
    records, _ = case.measure()
    real = inplane_records.fit_inplane
    calls: list[tuple[int, bool, inplane_records.InPlaneFit]] = []
    force_unconverged = [False]

    def spy(*args: Any, **kwargs: Any) -> inplane_records.InPlaneFit:
        fit = real(*args, **kwargs)
        calls.append((kwargs["top_order"], kwargs["weights"] is not None, fit))
        return replace(fit, success=False) if force_unconverged[0] and len(calls) == 1 else fit

    monkeypatch.setattr(inplane_records, "fit_inplane", spy)
    with pytest.raises(tr.IdentificationError, match="the in-plane ring does not fit"):
        tr.identify_records(records, diameter=case.diameter, model="in-plane")
    assert [c[:2] for c in calls] == [(12, False), (12, True), (8, False)]
    first = calls[0][2]
    assert first.success and first.rms_relative_residual > inplane_records.MAX_NOISY_RESIDUAL
    # the rule alone: a first fit that holds, or that did not converge, leaves the wider band to try
    hits = _hits_of(records, N, PositionArguments(None, None, None, None))
    assert not inplane_records._wider_band_can_hold(first, hits)
    assert inplane_records._wider_band_can_hold(replace(first, rms_relative_residual=0.1), hits)
    assert inplane_records._wider_band_can_hold(replace(first, success=False), hits)
    calls.clear()
    force_unconverged[0] = True
    with pytest.raises(tr.IdentificationError, match="the in-plane ring does not fit"):
        tr.identify_records(records, diameter=case.diameter, model="in-plane")
    assert [c[0] for c in calls] == [12, 12, 8, 16]
