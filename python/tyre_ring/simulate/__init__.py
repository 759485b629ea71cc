"""Time-stepped runs: excitations, :func:`simulate`, :func:`simulate_batch` and their results.

The stepping happens in the Rust kernel with the GIL released; this package only checks arguments,
builds the kernel's inputs and wraps its arrays. Its rooms: :mod:`.excitations` (what hits the ring),
:mod:`.tyres` (:class:`TyreBatch`, many tyres for one run), :mod:`.results` (:class:`BatchRun` and
:class:`Run`, the kernel's arrays); the entry points :func:`simulate` and :func:`simulate_batch` are
here.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, TypeAlias

from .. import _core
from .._checks import real_number, whole_number
from ..errors import InvalidParameterError
from ..model import Tyre
from .excitations import CONTACT_MODES as CONTACT_MODES
from .excitations import (
    DEFAULT_DEPTH,
    ContactMode,
    Excitation,
    FrontDetection,
    Hammer,
    InitialState,
    IntegratorName,
    ModeShape,
    MovingLoad,
    Quantity,
)
from .excitations import INTEGRATORS as INTEGRATORS
from .excitations import RECORDABLE as RECORDABLE
from .results import BatchRun, Run
from .tyres import TyreBatch

__all__ = [
    "DEFAULT_DEPTH",
    "BatchRun",
    "ContactMode",
    "Excitation",
    "Hammer",
    "InitialState",
    "IntegratorName",
    "ModeShape",
    "MovingLoad",
    "Quantity",
    "Run",
    "TyreBatch",
    "simulate",
    "simulate_batch",
]

Progress: TypeAlias = Callable[[int, int], object]


def _record(record: object) -> list[Quantity] | None:
    """The quantities to record as a list (None: all three); the kernel refuses unknown names."""
    if record is None:
        return None
    names = [record] if isinstance(record, str) else record
    try:
        return list(names)  # type: ignore[call-overload,no-any-return]
    except TypeError:
        raise InvalidParameterError(f"record must be a sequence of quantity names, got {record!r}") from None


def _excitation(excitation: object, tyre: Tyre) -> _core.Excitation:
    if not isinstance(excitation, Hammer | ModeShape | InitialState | MovingLoad):
        raise InvalidParameterError(
            "excitation must be a Hammer, ModeShape, InitialState or MovingLoad, "
            f"got {type(excitation).__name__}"
        )
    return excitation._to_core(tyre)


def _options(
    integrator: object,
    sensors: object,
    record_every: object,
    snapshot_every: object,
    dt: object,
    duration: object,
    front_fraction: object,
) -> dict[str, Any]:
    if sensors is not None:
        try:
            items = list(sensors)  # type: ignore[call-overload]
        except TypeError:
            raise InvalidParameterError(
                f"sensors must be a list of element indices, got {sensors!r}"
            ) from None
        sensors = [whole_number(s, "sensor element") for s in items]
    return {
        "integrator": integrator,
        "sensors": sensors,
        "record_every": whole_number(record_every, "record_every"),
        "snapshot_every": None if snapshot_every is None else whole_number(snapshot_every, "snapshot_every"),
        "dt": None if dt is None else real_number(dt, "dt"),
        "duration": real_number(duration, "duration"),
        "front_fraction": real_number(front_fraction, "front_fraction"),
    }


def simulate_batch(
    tyres: Sequence[Tyre] | TyreBatch,
    excitation: Excitation | Sequence[Excitation],
    *,
    duration: float = 0.05,
    dt: float | None = None,
    integrator: IntegratorName = "symplectic_euler",
    sensors: Sequence[int] | None = None,
    record_every: int = 1,
    snapshot_every: int | None = None,
    front_fraction: float = 0.05,
    allow_unstable: bool = False,
    threads: int | None = None,
    progress: Progress | None = None,
    record: Sequence[Quantity] | None = None,
    front_detection: FrontDetection = "steps",
) -> BatchRun:
    """Run many tyres with one excitation, in parallel in the Rust kernel.

    Takes the keywords of :func:`simulate` and ``threads`` (None: every core, or ``RAYON_NUM_THREADS``).
    All tyres need the same number of elements; one ``dt`` serves them all (dt=None: the smallest safe
    default among them). ``excitation`` is one for all, or a sequence of one per tyre (e.g. moving
    loads at different speeds). Results are bit-identical for any number of threads.
    ``record`` (as in :func:`simulate`) keeps the memory of a large batch to what it needs.
    ``front_detection = "continuous"`` (``exact`` on uniform tyres) locates the wave front inside
    each step from the closed form, so a hammer analysis may step as coarsely as 1/ω_max.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> base = tr.Tyre.preset("pirelli-175-70-r13")
        >>> batch = tr.TyreBatch.from_tyre(base, s_n=base.s_n * np.array([0.8, 1.0, 1.25]))
        >>> runs = tr.simulate_batch(batch, tr.Hammer(), duration=0.03)
        >>> bool(np.all(np.diff(runs.half_delay) < 0))   # a stiffer belt carries the front faster
        True
    """
    batch = tyres if isinstance(tyres, TyreBatch) else TyreBatch.from_tyres(tyres)
    if threads is not None:
        threads = whole_number(threads, "threads")
        if threads == 0:
            raise InvalidParameterError("threads must be at least 1 (or None for every core)")
    opts = _options(integrator, sensors, record_every, snapshot_every, dt, duration, front_fraction)
    if progress is not None and not callable(progress):
        raise InvalidParameterError("progress must be a callable progress(done_steps, total_steps)")
    if isinstance(excitation, Sequence) and not isinstance(excitation, str):
        excitations = tuple(excitation)
        if len(excitations) != len(batch):
            raise InvalidParameterError(
                f"give one excitation or one per tyre: {len(excitations)} excitations for {len(batch)} tyres"
            )
        core_excitations = [_excitation(e, batch[k]) for k, e in enumerate(excitations)]
        kept: Excitation | tuple[Excitation, ...] = excitations
    else:
        core_excitations = [_excitation(excitation, batch.base)]
        kept = excitation
    out = _core.simulate_batch(
        batch.rings(),
        core_excitations,
        allow_unstable=bool(allow_unstable),
        threads=threads,
        progress=progress,
        record=_record(record),
        front_detection=front_detection,
        **opts,
    )
    return BatchRun(tyres=batch, excitation=kept, output=out)


def simulate(
    tyre: Tyre,
    excitation: Excitation,
    *,
    duration: float = 0.05,
    dt: float | None = None,
    integrator: IntegratorName = "symplectic_euler",
    sensors: Sequence[int] | None = None,
    record_every: int = 1,
    snapshot_every: int | None = None,
    front_fraction: float = 0.05,
    allow_unstable: bool = False,
    progress: Progress | None = None,
    record: Sequence[Quantity] | None = None,
    front_detection: FrontDetection = "steps",
) -> Run:
    """Step one tyre through time in the Rust kernel.

    Args:
        tyre: the ring.
        excitation: a :class:`Hammer`, :class:`ModeShape`, :class:`InitialState` or
            :class:`MovingLoad`.
        duration: simulated time, s; the run makes round(duration/dt) steps.
        dt: time step, s. None picks a safe one: ω_max·dt ≤ 0.1, a quarter of the integrator's
            stability limit at most, and a twentieth of a hammer pulse, rounded down to 1-2-5.
        integrator: ``"euler"`` (explicit, the paper's), ``"symplectic_euler"`` (semi-implicit) or
            ``"exact"`` (exact for the linear ring, unconditionally stable).
        sensors: elements recorded; None is [0, N/4, N/2, 3N/4], the paper's four accelerometers.
        record_every: record the sensors every this many steps.
        snapshot_every: record the whole ring every this many steps (None: no snapshots).
        front_fraction: wave-front threshold as a fraction of the hit element's peak so far.
        allow_unstable: run even at a step the integrator cannot take stably (to watch it blow up).
        progress: optional ``progress(done_steps, total_steps)``, called about every 50 ms.
        record: the sensor quantities to record, e.g. ``("displacement",)``; None records all three
            (displacement, velocity, acceleration). A quantity left out is not computed and comes
            back as an empty array of shape (0, n_sensors).
        front_detection: how the wave-front detector reads the state (docs/physics.md §5):
            ``"steps"`` at every step, the crossing interpolated linearly between steps;
            ``"continuous"`` (``exact`` on a uniform tyre only) the crossing and the hit element's
            peak located inside each step from the closed form of the modes, so that a coarse step
            gives the fronts of a fine one.

    Raises:
        InvalidParameterError: bad input. UnstableStepError: dt at or above the stability limit
            (its ``dt``, ``limit`` and ``integrator`` say which). DivergenceError: the run blew up
            (with allow_unstable=True; its ``step`` and ``time`` say when). TooLargeError (an
            InvalidParameterError and a MemoryError): the records would not fit in memory.

    Example:
        >>> import tyre_ring as tr
        >>> run = tr.simulate(tr.Tyre.preset("pirelli-175-70-r13"), tr.Hammer(), duration=0.03)
        >>> round(run.half_delay * 1e3)    # ms from the hit to the opposite point
        17
    """
    if not isinstance(tyre, Tyre):
        raise InvalidParameterError(f"tyre must be a Tyre, got {type(tyre).__name__}")
    batch = simulate_batch(
        [tyre],
        excitation,
        duration=duration,
        dt=dt,
        integrator=integrator,
        sensors=sensors,
        record_every=record_every,
        snapshot_every=snapshot_every,
        front_fraction=front_fraction,
        allow_unstable=allow_unstable,
        threads=1,
        progress=progress,
        record=record,
        front_detection=front_detection,
    )
    return batch[0]
