"""Identification: a ring tyre from measurements, by two paths.

- **Peaks** (:mod:`~tyre_ring.identify.peaks`, :func:`identify`): measured eigenfrequencies and,
  optionally, the hammer-hit delay; every order assignment is tried and ranked.
- **Records** (:mod:`~tyre_ring.identify.records`, :func:`identify_records`): hammer-test records,
  the ring's closed-form FRF fitted to the measured ones, in stages: preparation
  (:mod:`~tyre_ring.identify.prepare`: records to hits, positions, pulses, the measured half delay,
  the peaks), the model (:mod:`~tyre_ring.identify.model`: the truncated record's FRF, its Jacobian,
  the named parameters), solve (:mod:`~tyre_ring.identify.solve`: the least-squares problem, the
  covariance), orders (:mod:`~tyre_ring.identify.orders`: order matching, MAC, aliases, suggested
  sensors).

Both compare the measured delay with the kernel's, :mod:`~tyre_ring.identify.delay`. The records
path needs scipy at import; it is loaded on first use of its names, so that ``import tyre_ring``
stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .peaks import DEFAULT_TOTAL_MASS, Candidate, Identification, identify

if TYPE_CHECKING:
    from .records import AMBIGUITY_CHI2, HitFit, ModeEvidence, RecordsIdentification, identify_records

__all__ = [
    "AMBIGUITY_CHI2",
    "DEFAULT_TOTAL_MASS",
    "Candidate",
    "HitFit",
    "Identification",
    "ModeEvidence",
    "RecordsIdentification",
    "identify",
    "identify_records",
]

#: The records path's names, loaded on first use (scipy).
_FROM_RECORDS = ("AMBIGUITY_CHI2", "HitFit", "ModeEvidence", "RecordsIdentification", "identify_records")


def __getattr__(name: str) -> object:
    if name in _FROM_RECORDS:
        from . import records

        return getattr(records, name)
    raise AttributeError(f"module 'tyre_ring.identify' has no attribute {name!r}")
