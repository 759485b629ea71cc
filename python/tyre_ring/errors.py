"""The exception hierarchy of tyre-ring.

Every failure a user can cause is one of these, with a message a person understands and, where the
kernel knows them, its facts as attributes (``UnstableStepError.limit``, ``DivergenceError.step``). The
Rust extension raises them too (it imports this module), so ``except tr.InvalidParameterError`` catches
bad input whether Python or the kernel found it.

Example:
    >>> e = UnstableStepError("dt too large", dt=2e-4, limit=1e-4, integrator="euler")
    >>> e.limit, isinstance(e, ValueError)
    (0.0001, True)
    >>> issubclass(TooLargeError, MemoryError) and issubclass(TooLargeError, InvalidParameterError)
    True
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "DivergenceError",
    "IdentificationError",
    "InvalidParameterError",
    "TooLargeError",
    "TyreRingError",
    "UnstableStepError",
]


class TyreRingError(Exception):
    """Base class of every error tyre-ring raises on purpose.

    Example:
        >>> import tyre_ring as tr
        >>> try:
        ...     tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(element=72))
        ... except tr.TyreRingError as e:   # any failure of ours, whatever its kind
        ...     print(type(e).__name__)
        InvalidParameterError
    """


class InvalidParameterError(TyreRingError, ValueError):
    """Bad input: a negative or non-finite mass or stiffness, a wrong array length, a sensor index out of
    range, an unknown integrator, a file that cannot be read.

    Example:
        >>> import tyre_ring as tr
        >>> tr.Tyre(mass=0.05, s_f=1e4, s_n=-2e5)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: ...s_n...
    """


class TooLargeError(InvalidParameterError, MemoryError):
    """The request needs more memory than the machine has: record less or split the batch.

    A bad request (an InvalidParameterError) and a MemoryError at once.

    Attributes:
        bytes_needed: about how many bytes the request needs.
        bytes_available: the bytes the machine reported available.

    Example:
        >>> import tyre_ring as tr
        >>> try:   # a million seconds of snapshots of every step: tens of terabytes
        ...     tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=1e6, snapshot_every=1)
        ... except TooLargeError as e:
        ...     e.bytes_needed > e.bytes_available
        True
    """

    def __init__(self, message: str, bytes_needed: int, bytes_available: int) -> None:
        super().__init__(message)
        self.bytes_needed = bytes_needed
        self.bytes_available = bytes_available

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (str(self), self.bytes_needed, self.bytes_available))


class UnstableStepError(TyreRingError, ValueError):
    """The time step exceeds the integrator's stability limit for this tyre.

    Attributes:
        dt: the step asked for, s.
        limit: the integrator's largest stable step for this tyre and excitation, s (0 when no step
            is stable).
        integrator: the integrator's name.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> try:
        ...     tr.simulate(tyre, tr.Hammer(), dt=1e-3)   # above the explicit integrators' limit
        ... except UnstableStepError as e:
        ...     e.integrator, e.dt, e.limit == tyre.stability_limit("symplectic_euler")
        ('symplectic_euler', 0.001, True)
    """

    def __init__(self, message: str, dt: float, limit: float, integrator: str) -> None:
        super().__init__(message)
        self.dt = dt
        self.limit = limit
        self.integrator = integrator

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (str(self), self.dt, self.limit, self.integrator))


class DivergenceError(TyreRingError, ArithmeticError):
    """A run blew up although it was started (non-finite values or growth beyond the physical bound).

    Attributes:
        step: the step at which the blow-up was found.
        time: its time, s.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> try:   # twice the stable step, allowed on purpose: it blows up
        ...     tr.simulate(tyre, tr.Hammer(), dt=1e-3, duration=1.0, allow_unstable=True)
        ... except DivergenceError as e:
        ...     0 < e.step < 1000 and e.time == e.step * 1e-3
        True
    """

    def __init__(self, message: str, step: int, time: float) -> None:
        super().__init__(message)
        self.step = step
        self.time = time

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (str(self), self.step, self.time))


class IdentificationError(TyreRingError):
    """Identification found no tyre that explains the measurement: rather no answer than a confident
    wrong one. The message says what did not fit and what to try.

    Attributes:
        reason: the failed check, in a few words (e.g. "the lowest modes are not explained").
        evidence: the numbers behind it, JSON-ready (``tyre-ring identify --json`` prints them).

    Example:
        >>> e = IdentificationError("no fit", reason="pure noise", evidence={"peaks_hz": []})
        >>> e.reason, e.evidence, isinstance(e, TyreRingError)
        ('pure noise', {'peaks_hz': []}, True)
    """

    def __init__(self, message: str, reason: str, evidence: dict[str, Any] | None = None) -> None:
        super().__init__(message)
        self.reason = reason
        self.evidence = dict(evidence or {})

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (str(self), self.reason, self.evidence))
