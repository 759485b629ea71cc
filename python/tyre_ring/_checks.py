"""Checks of scalar user input shared by the package: one wording of each refusal, an
InvalidParameterError naming the argument. Every check takes the value first and its name second.

A bool is an int to Python, so each check that wants a number refuses it by name (``not_bool``): a
``True`` given for a count or a stiffness is a mistake, never a 1.
"""

from __future__ import annotations

import math
import operator

import numpy as np

from .errors import InvalidParameterError

__all__ = ["flag", "integer", "not_bool", "positive", "real_number", "whole_number"]


def not_bool(value: object, name: str, expected: str) -> None:
    """Refuse a bool (Python's or NumPy's) where ``expected`` is meant, with an InvalidParameterError.

    Example:
        >>> not_bool(3, "periods", "a positive integer")
        >>> not_bool(True, "mass", "a number or an array of 72 numbers")
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: mass must be a number or an array of 72 numbers, not bool
    """
    if isinstance(value, bool | np.bool_):
        raise InvalidParameterError(f"{name} must be {expected}, not bool")


def flag(value: object, name: str) -> bool:
    """``value`` if it is True or False (a Python bool), or an InvalidParameterError naming ``name``.

    Example:
        >>> flag(False, "radial_only")
        False
        >>> flag(1, "radial_only")
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: radial_only must be True or False, got 1
    """
    if not isinstance(value, bool):
        raise InvalidParameterError(f"{name} must be True or False, got {value!r}")
    return value


def positive(value: object, name: str) -> float:
    """``value`` as a positive, finite float, or an InvalidParameterError naming ``name``.

    Example:
        >>> positive("2048", "fs_hz")
        2048.0
        >>> positive(0, "fs_hz")
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: fs_hz must be positive and finite, got 0
    """
    not_bool(value, name, "a positive number")  # float(True) would be 1.0
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{name} must be a number, got {value!r}") from exc
    if not math.isfinite(v) or v <= 0.0:
        raise InvalidParameterError(f"{name} must be positive and finite, got {value!r}")
    return v


def _bounds(minimum: int | None, maximum: int | None) -> str:
    """The words for an integer's allowed range: "a positive integer", "an integer in 64..2000"."""
    if minimum is None:
        return "an integer" if maximum is None else f"an integer <= {maximum}"
    if maximum is not None:
        return f"an integer in {minimum}..{maximum}"
    return "a positive integer" if minimum == 1 else f"an integer >= {minimum}"


def integer(value: object, name: str, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` (a Python or NumPy int, not a bool nor a float) as an int in ``minimum..maximum``
    (each bound included, None for none), or an InvalidParameterError naming ``name``.

    Example:
        >>> integer(np.int64(72), "n_elements", minimum=3)
        72
        >>> integer(0, "periods", minimum=1)
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: periods must be a positive integer, got 0
        >>> integer(8.0, "size_px", minimum=64, maximum=2000)
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: size_px must be an integer in 64..2000, got 8.0
    """
    expected = _bounds(minimum, maximum)
    not_bool(value, name, expected)
    try:
        i = operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise InvalidParameterError(f"{name} must be {expected}, got {value!r}") from None
    if (minimum is not None and i < minimum) or (maximum is not None and i > maximum):
        raise InvalidParameterError(f"{name} must be {expected}, got {value!r}")
    return i


def whole_number(value: object, name: str) -> int:
    """``value`` as an int ≥ 0 (an index, a count), or an InvalidParameterError naming ``name``.

    Example:
        >>> whole_number(18, "sensor")
        18
        >>> whole_number(-1, "sensor")
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: sensor = -1 must not be negative
    """
    i = integer(value, name)
    if i < 0:
        raise InvalidParameterError(f"{name} = {i} must not be negative")
    return i


def real_number(value: object, name: str) -> float:
    """``value`` (a Python or NumPy int or float, not a bool) as a float, or an InvalidParameterError.

    Example:
        >>> real_number(2e-5, "dt")
        2e-05
        >>> real_number("fast", "dt")
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: dt must be a number, got 'fast'
    """
    not_bool(value, name, "a number")
    if not isinstance(value, int | float | np.integer | np.floating):
        raise InvalidParameterError(f"{name} must be a number, got {value!r}")
    return float(value)
