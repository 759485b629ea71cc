"""The exception hierarchy of tyre-ring.

Every failure a user can cause is one of these, with a message a person understands. The Rust
extension raises them too (it imports this module), so ``except tr.InvalidParameterError`` catches bad
input whether Python or the kernel found it.
"""

from __future__ import annotations

__all__ = [
    "DivergenceError",
    "InvalidParameterError",
    "TyreRingError",
    "UnstableStepError",
]


class TyreRingError(Exception):
    """Base class of every error tyre-ring raises on purpose."""


class InvalidParameterError(TyreRingError, ValueError):
    """Bad input: a negative or non-finite mass or stiffness, a wrong array length, a sensor index out of
    range, an unknown integrator, a file that cannot be read."""


class UnstableStepError(TyreRingError, ValueError):
    """The time step exceeds the integrator's stability limit for this tyre; the message gives the limit."""


class DivergenceError(TyreRingError, ArithmeticError):
    """A run blew up although it was started (non-finite values or growth beyond the physical bound);
    the message names the step and the time."""
