"""The shared input checks (tyre_ring._checks): one argument order, one wording, and the modules use them
instead of writing their own bool guards."""

from __future__ import annotations

import ast
import inspect
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring import _checks, animate, measure, sweep
from tyre_ring.signal import front_arrivals

PACKAGE = Path(tr.__file__).parent
CONTINUUM: dict[str, Any] = {
    "diameter": 0.6,
    "mass_per_length": 1.91,
    "tension": 7.9e3,
    "foundation_stiffness": 4.48e5,
}

# Modules that still write a bool guard by hand; each leaves this list when it moves to _checks.
# _display.py formats a bool as yes/no, which is not a refusal.
NOT_YET = {"_display.py"}


def test_every_check_takes_the_value_then_its_name() -> None:
    for name in _checks.__all__:
        params = list(inspect.signature(getattr(_checks, name)).parameters)
        assert params[:2] == ["value", "name"], f"_checks.{name}{params}"


@pytest.mark.parametrize(
    ("check", "value", "match"),
    [
        (lambda v: _checks.integer(v, "n"), True, "n must be an integer, not bool"),
        (lambda v: _checks.integer(v, "n"), np.True_, "n must be an integer, not bool"),
        (lambda v: _checks.integer(v, "n"), 2.0, "n must be an integer, got 2.0"),
        (lambda v: _checks.integer(v, "n"), "3", "n must be an integer, got '3'"),
        (lambda v: _checks.integer(v, "n", minimum=3), 2, "n must be an integer >= 3, got 2"),
        (lambda v: _checks.integer(v, "n", maximum=5), 6, "n must be an integer <= 5, got 6"),
        (lambda v: _checks.integer(v, "n", minimum=1), False, "n must be a positive integer, not bool"),
        (lambda v: _checks.whole_number(v, "sensor"), -1, "sensor = -1 must not be negative"),
        (lambda v: _checks.whole_number(v, "sensor"), True, "sensor must be an integer, not bool"),
        (lambda v: _checks.real_number(v, "dt"), True, "dt must be a number, not bool"),
        (lambda v: _checks.real_number(v, "dt"), None, "dt must be a number, got None"),
        (lambda v: _checks.flag(v, "radial_only"), 0, "radial_only must be True or False, got 0"),
        (lambda v: _checks.positive(v, "fs"), -1.0, "fs must be positive and finite"),
        (lambda v: _checks.positive(v, "fs"), True, "fs must be a positive number, not bool"),
    ],
)
def test_each_refusal_names_the_argument(
    check: Callable[[object], object], value: object, match: str
) -> None:
    with pytest.raises(tr.InvalidParameterError, match=match):
        check(value)


def test_numpy_scalars_pass_as_python_ones() -> None:
    assert _checks.integer(np.int32(7), "n", minimum=7, maximum=7) == 7
    assert type(_checks.integer(np.int64(7), "n")) is int
    assert _checks.whole_number(np.uint8(0), "n") == 0
    assert _checks.real_number(np.float32(0.5), "x") == 0.5
    assert _checks.flag(True, "f") is True


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (
            lambda: tr.Tyre.from_continuum(n_elements=True, **CONTINUUM),
            "n_elements must be an integer >= 3, not bool",
        ),
        (
            lambda: tr.Tyre.from_continuum(n_elements=2, **CONTINUUM),
            "n_elements must be an integer >= 3, got 2",
        ),
        (
            lambda: tr.wave_speed_table(tr.Tyre.preset("pirelli-175-70-r13"), [1, True]),
            r"orders\[1\].*not bool",
        ),
        (lambda: tr.wave_speed_table(tr.Tyre.preset("pirelli-175-70-r13"), [0]), r"orders\[0\].*positive"),
        (lambda: measure.measure_frequency(tr.Tyre.preset("pirelli-175-70-r13"), 4, periods=True), "periods"),
        (lambda: animate.frame_plan([0.0, 1.0], fps=2.0, every=True), "every must be a positive integer"),
        (lambda: front_arrivals(np.zeros((64, 2)), 1e3, reference=True), "reference must be an integer"),
        (lambda: front_arrivals(np.zeros((64, 2)), 1e3, reference=2), "reference 2 out of range: 2 channels"),
    ],
)
def test_the_modules_refuse_a_bool_through_the_checks(call: Callable[[], object], match: str) -> None:
    with pytest.raises(tr.InvalidParameterError, match=match):
        call()


@pytest.mark.parametrize(
    ("section", "match"),
    [
        (
            {"sweep": {"analysis": "hammer", "chunk_size": True}, "grid": {"s_n": [1e5]}},
            "chunk_size.*not bool",
        ),
        (
            {"sweep": {"analysis": "hammer"}, "grid": {"s_n": {"start": 1e5, "stop": 2e5, "num": True}}},
            r"grid\.s_n\.num must be a positive integer, not bool",
        ),
        (
            {"sweep": {"analysis": "hammer"}, "grid": {"s_n": [1e5]}, "options": {"duration_s": True}},
            "option duration_s must be a number, not bool",
        ),
    ],
)
def test_a_sweep_config_refuses_a_bool_for_a_number(section: dict[str, object], match: str) -> None:
    with pytest.raises(tr.InvalidParameterError, match=match):
        sweep.parse_config(section)


def test_no_module_writes_its_own_bool_guard() -> None:
    # isinstance(x, bool) anywhere but in _checks is a guard written by hand
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel == "_checks.py" or rel in NOT_YET:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id == "isinstance"
                and len(node.args) == 2
                and "bool" in {n.id for n in ast.walk(node.args[1]) if isinstance(n, ast.Name)}
            ):
                found.append(f"{rel}:{node.lineno}")
    assert found == [], "use tyre_ring._checks: " + ", ".join(found)
