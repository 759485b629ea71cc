"""asv benchmarks over the figures of ``tyre-ring bench`` (python/tyre_ring/bench/figures.py).

Run from ``benches/`` with the installed package (nothing is rebuilt per commit)::

    asv run --python=same --quick        # one pass, to try
    asv run --python=same                # record results for the checked-out commit
    asv compare main HEAD                # after running on both

Rates are ``track_`` benchmarks in G element-steps per second of CPU time, ratios are measured in
the same process as their reference (the machine may be shared: ratios are what to compare).
Sizes are a middle way between ``tyre-ring bench`` and its ``--quick`` mode.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, ClassVar

from tyre_ring import bench
from tyre_ring.bench import References, Size, figures
from tyre_ring.model import Tyre
from tyre_ring.paper import DEFAULT_PRESET

TYRE = Tyre.preset(DEFAULT_PRESET)
#: The NumPy and C references: benches/references.py, beside this folder.
REFERENCES = bench.find_references(Path(__file__).resolve().parents[1])

Figure = dict[str, Any]


def _track(read: Callable[[Figure], float], unit: str) -> Callable[[Any], float]:
    """A ``track_`` benchmark reading one number of the figure that ``setup`` measured."""

    def track(self: Any) -> float:
        return float(read(self.fig))

    track.unit = unit  # type: ignore[attr-defined]
    return track


def _rate(fig: Figure) -> float:
    return float(fig["cpu_rate"]) / 1e9


def _vs_numpy(fig: Figure) -> float:
    return float(fig["cpu_rate"] / fig["references"]["numpy"]["cpu_rate"])


RATE = "G element-steps/s"


class _Figure:
    """A figure of ``tyre-ring bench``, measured once in ``setup``: ``figure(TYRE, size, REFERENCES)``."""

    timeout = 300
    figure: ClassVar[Callable[[Tyre, Size, References], Figure]]
    size: ClassVar[Size]

    def setup(self) -> None:
        self.fig = type(self).figure(TYRE, self.size, REFERENCES)


class _BatchFigure(_Figure):
    """A batch figure: its rate and its ratio to the NumPy reference."""

    track_rate = _track(_rate, RATE)
    track_vs_numpy = _track(_vs_numpy, "ratio")


class Batch(_BatchFigure):
    """Batched symplectic Euler: 256 tyres, N = 72, one thread, sensor 0 (the lane kernel)."""

    figure = figures.figure_batch
    size = Size(tyres=256, steps=4000, numpy_steps=100, scalar_steps=400, repeats=2)
    track_two_threads_vs_one = _track(lambda fig: fig["two_threads"]["rate"] / fig["rate"], "ratio")


class Ring(_Figure):
    """One ring from Python end to end against the NumPy single-ring reference."""

    figure = figures.figure_ring
    size = Size(steps=10_000, numpy_steps=1_000, repeats=3)
    track_vs_numpy = _track(_vs_numpy, "ratio")
    track_python_share = _track(lambda fig: fig["python_share"], "share")


class Exact(_BatchFigure):
    """`exact` on a batch of 64 tyres at the explicit integrators' step."""

    figure = figures.figure_exact
    size = Size(tyres=64, steps=2000, numpy_steps=200, scalar_steps=200, repeats=2)
    track_vs_symplectic_euler = _track(
        lambda fig: fig["cpu_rate"] / fig["symplectic_euler_same_run"]["cpu_rate"], "ratio"
    )


class MovingLoad(_BatchFigure):
    """Prescribed moving loads and force footprints on 64 tyres (the lane kernel) against a hammer
    on the same batch."""

    figure = figures.figure_moving_load
    size = Size(tyres=64, steps=2000, numpy_steps=200, scalar_steps=200, repeats=2)
    track_vs_hammer_batch = _track(
        lambda fig: fig["cpu_rate"] / fig["hammer_same_batch"]["cpu_rate"], "ratio"
    )
    track_footprint_vs_hammer_batch = _track(
        lambda fig: fig["footprint"]["cpu_rate"] / fig["hammer_same_batch"]["cpu_rate"], "ratio"
    )


class HammerAnalysis(_Figure):
    """A hammer analysis by exact at 1/omega_max (continuous fronts) against fine steps."""

    size = Size(grid=(16, 16), repeats=2)

    def setup(self) -> None:
        self.fig = figures.figure_hammer(TYRE, self.size)  # no reference of its own

    track_less_work_than_fine_symplectic = _track(lambda fig: fig["less_work_than_fine_symplectic"], "ratio")
    track_largest_difference_from_fine_exact = _track(
        lambda fig: max(fig["max_rel_diff_vs_fine_exact"].values()), "relative"
    )


class Sweep:
    """A hammer sweep chunk end to end against its kernel call."""

    timeout = 300

    def setup(self) -> None:
        self.fig = figures.figure_sweep(Size(grid=(40, 50), repeats=2))

    track_end_to_end_vs_kernel = _track(lambda fig: fig["end_to_end_vs_kernel"], "ratio")


class RollingSweep:
    """A time-stepped rolling sweep (pressure x speed under the footprint, ``analysis = "rolling"``)
    end to end through ``run_sweep``, its store written, against its kernel call alone and a hammer on
    the same tyres, steps and records (issue 24, item 3: the target is 0.8 of the hammer)."""

    timeout = 300

    def setup(self) -> None:
        # the default 0.5 s at the sweep's step on 4 pressures x 8 speeds, in one chunk
        self.fig = figures.figure_rolling_sweep(Size(grid=(4, 8), steps=50_000, repeats=2))

    track_rate = _track(_rate, RATE)
    track_vs_hammer_batch = _track(lambda fig: fig["vs_hammer_batch"], "ratio")
    track_vs_kernel_call_alone = _track(lambda fig: fig["vs_kernel_call_alone"], "ratio")


def _peer_track(read: Callable[[Figure], float], unit: str) -> Callable[[Any, Figure, str], float]:
    """A ``track_`` benchmark of :class:`Peers`: one number of one instruction set's figure; a peer
    that was omitted is skipped (NotImplementedError)."""

    def track(self: Any, peers: Figure, isa: str) -> float:
        try:
            return float(read(peers[isa]))
        except KeyError:
            raise NotImplementedError(f"omitted on {isa}") from None

    track.unit = unit  # type: ignore[attr-defined]
    return track


def _vs(peer: str) -> Callable[[Figure], float]:
    return lambda fig: float(fig[f"kernel_vs_{peer}"])


class Peers:
    """The lane kernel against its compiled peers, one thread, on each instruction set the CPU has
    (each in a process of its own): C built for that set (straight and interleaved) and Numba njit
    (per ring and structure-of-arrays, when numba is installed)."""

    timeout = 600
    params: ClassVar[list[str]] = bench.available_isas()
    param_names: ClassVar[list[str]] = ["isa"]

    def setup_cache(self) -> Figure:
        return figures.figure_isas(TYRE, Size(tyres=256, steps=1000, repeats=2), REFERENCES, self.params)

    track_kernel_rate = _peer_track(lambda fig: fig["kernel"]["cpu_rate"] / 1e9, RATE)
    track_vs_c_straight = _peer_track(_vs("c_straight"), "ratio")
    track_vs_c_interleaved = _peer_track(_vs("c_interleaved"), "ratio")
    track_vs_numba_per_ring = _peer_track(_vs("numba_per_ring"), "ratio")
    track_vs_numba_soa = _peer_track(_vs("numba_soa"), "ratio")
