"""The Tyre model: construction, copies, the continuum mapping, presets, files."""

from __future__ import annotations

import json
import math
from typing import Literal

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import tyre_ring as tr

PAPER_TABLE_1 = [
    (1, 82.2, 558.0),
    (2, 95.4, 323.7),
    (3, 114.6, 259.4),
    (4, 135.8, 230.4),
    (5, 160.2, 217.5),
    (6, 183.8, 207.9),
    (7, 208.3, 201.9),
    (8, 235.8, 200.0),
    (9, 260.4, 196.3),
]


def test_preset_reproduces_table_1_within_1_5_percent(preset: tr.Tyre) -> None:
    for row, (n, f, v) in zip(tr.wave_speed_table(preset, range(1, 10)), PAPER_TABLE_1, strict=True):
        assert row.order == n
        assert row.frequency_hz == pytest.approx(f, rel=0.015)
        assert row.wave_speed_kmh == pytest.approx(v, rel=0.015)


def test_preset_is_the_least_squares_fit_of_table_1_in_hz(preset: tr.Tyre) -> None:
    """Re-derive the preset's stiffness ratios from Table 1 with scipy's curve_fit (absolute Hz)."""
    from scipy.optimize import curve_fit

    n = np.array([r[0] for r in PAPER_TABLE_1], dtype=float)
    f = np.array([r[1] for r in PAPER_TABLE_1])

    def model(order: np.ndarray, a: float, b: float) -> np.ndarray:
        return np.sqrt(a * 1e5 + 4 * b * 1e6 * np.sin(np.pi * order / 72) ** 2) / (2 * np.pi)

    (a, b), _ = curve_fit(model, n, f, p0=[2.0, 4.0], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    m = preset.uniform_value("mass")
    assert preset.uniform_value("s_f") / m == pytest.approx(a * 1e5, rel=1e-6)
    assert preset.uniform_value("s_n") / m == pytest.approx(b * 1e6, rel=1e-6)
    assert preset.diameter == 0.6 and preset.n_elements == 72


def test_preset_damping_gives_two_percent_at_orders_1_and_9(preset: tr.Tyre) -> None:
    m = tr.modes(preset)
    for order in (1, 9):
        assert m.damping_ratio[m.index_of(order)] == pytest.approx(0.02, rel=1e-6)
    # a half-second hammer record decays visibly: the slowest-decaying mode loses over 90 %
    sigma = m.damping_ratio * 2 * np.pi * m.frequency_hz
    assert math.exp(-0.5 * sigma.min()) < 0.1


def test_scalars_and_arrays() -> None:
    t = tr.Tyre(n_elements=8, mass=0.05, s_f=1e4, s_n=np.full(8, 2e5))
    assert t.is_uniform
    assert isinstance(t.mass, float)
    assert isinstance(t.s_n, np.ndarray) and not t.s_n.flags.writeable
    u = t.replace(mass=np.linspace(0.04, 0.06, 8))
    assert not u.is_uniform and t.is_uniform
    assert u != t and u == t.replace(mass=np.linspace(0.04, 0.06, 8))
    assert hash(u) == hash(t.replace(mass=np.linspace(0.04, 0.06, 8)))
    with pytest.raises(AttributeError):
        t.mass = 1.0  # type: ignore[misc]


def test_continuum_mapping_round_trips(preset: tr.Tyre) -> None:
    c = preset.continuum()
    back = tr.Tyre.from_continuum(
        diameter=preset.diameter,
        n_elements=72,
        **{k: v for k, v in c.items() if k != "wave_speed"},
    )
    for name in ("mass", "s_f", "d_f", "s_n", "d_n"):
        assert back.uniform_value(name) == pytest.approx(preset.uniform_value(name), rel=1e-12)
    assert c["wave_speed"] == pytest.approx(preset.spacing * math.sqrt(preset.s_n / preset.mass), rel=1e-12)


def test_with_elements_keeps_the_continuum(preset: tr.Tyre) -> None:
    fine = preset.with_elements(288)
    assert fine.n_elements == 288
    a, b = preset.continuum(), fine.continuum()
    for key in a:
        assert b[key] == pytest.approx(a[key], rel=1e-12)
    # the low orders converge to the continuum string: the fine ring's order 1 is close to the coarse one
    f72 = tr.modes(preset).frequency_hz[1]
    f288 = tr.modes(fine).frequency_hz[1]
    assert f288 == pytest.approx(f72, rel=1e-3)


def test_with_elements_refuses_a_non_uniform_tyre(preset: tr.Tyre) -> None:
    bumpy = preset.replace(mass=np.linspace(0.04, 0.06, 72))
    with pytest.raises(tr.InvalidParameterError, match="varies"):
        bumpy.with_elements(144)


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_save_and_load(tmp_path, preset: tr.Tyre, suffix: str) -> None:
    bumpy = preset.replace(s_f=np.linspace(1e4, 1.3e4, 72), s_b=12.5)
    for tyre in (preset, bumpy):
        path = tyre.save(tmp_path / f"tyre{suffix}")
        assert tr.Tyre.load(path) == tyre


def test_load_refuses_bad_files(tmp_path) -> None:
    cases = {
        "a.toml": "not = [toml",
        "b.json": "{",
        "c.json": json.dumps({"tyre": {"mass": 1, "s_f": 1}}),
        "d.json": json.dumps({"tyre": {"mass": 1, "s_f": 1, "s_n": 1, "colour": "red"}}),
        "e.json": json.dumps({"wheel": {}}),
        "f.json": json.dumps({"tyre": {"mass": -1, "s_f": 1, "s_n": 1}}),
        "g.txt": "",
    }
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        with pytest.raises(tr.InvalidParameterError, match=name):
            tr.Tyre.load(tmp_path / name)
    with pytest.raises(tr.InvalidParameterError, match="cannot read"):
        tr.Tyre.load(tmp_path / "missing.toml")


def test_presets_listing() -> None:
    assert "pirelli-175-70-r13" in tr.presets()
    with pytest.raises(tr.InvalidParameterError, match="known presets"):
        tr.Tyre.preset("michelin")


@given(
    n=st.integers(3, 40),
    mass=st.floats(1e-3, 1.0),
    s_f=st.floats(0.0, 1e6),
    s_n=st.floats(1.0, 1e6),
)
def test_any_valid_uniform_ring_is_accepted_and_round_trips_through_dict(
    n: int, mass: float, s_f: float, s_n: float
) -> None:
    t = tr.Tyre(n_elements=n, mass=mass, s_f=s_f, s_n=s_n)
    assert tr.Tyre.from_dict(t.to_dict()) == t
    assert t.stability_limit("symplectic_euler") > 0


def test_tyres_pickle_with_their_kernel_ring(preset: tr.Tyre) -> None:
    import pickle

    bumpy = preset.replace(s_f=np.linspace(1e4, 1.3e4, 72))
    for tyre in (preset, bumpy):
        back = pickle.loads(pickle.dumps(tyre))
        assert back == tyre and back.name == tyre.name
        assert back.stability_limit() == tyre.stability_limit()


@pytest.mark.parametrize("integrator", ["euler", "symplectic_euler", "exact"])
def test_default_dt_is_the_step_simulate_takes_without_dt(
    preset: tr.Tyre, integrator: Literal["euler", "symplectic_euler", "exact"]
) -> None:
    # the CLI sizes its snapshots from it: it must be the step of the run, without running one
    bumpy = preset.replace(s_n=np.linspace(0.9, 1.1, 72) * preset.s_n)
    excitations = [tr.Hammer(), tr.Hammer(duration=1e-4), tr.MovingLoad(200 / 3.6), tr.ModeShape(order=3)]
    for tyre in (preset, bumpy):
        for excitation in excitations:
            run = tr.simulate(tyre, excitation, duration=1e-3, integrator=integrator)
            assert tyre.default_dt(integrator, excitation) == run.dt, (integrator, excitation)
    assert preset.default_dt(integrator) > 0
