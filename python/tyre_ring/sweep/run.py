"""A sweep run: :func:`run_sweep` schedules the chunks not yet done on the local kernel threads or on
Dask workers, writes each as it finishes and stops cleanly on Ctrl-C (:class:`SweepReport`)."""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._extras import require
from .compute import run_chunk
from .config import SweepSpec
from .store import _prepare_store, _write_chunk


@dataclass(frozen=True)
class SweepReport:
    """What a call of :func:`run_sweep` did."""

    out: Path
    n_chunks: int
    computed: int
    skipped: int
    seconds: float
    interrupted: bool
    #: the chunks found damaged (or missing) on disk and computed again
    healed: tuple[int, ...] = ()


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    client: Any = None,
    threads: int | None = None,
    progress: bool | None = None,
    on_chunk: Callable[[int], None] | None = None,
) -> SweepReport:
    """Run (or resume) a sweep into the Zarr store ``out``.

    Args:
        spec: from :func:`load_config` or :func:`parse_config`.
        out: the Zarr folder; an existing one of the same sweep is resumed.
        client: a ``dask.distributed.Client`` (or a scheduler address string) to run chunks on its
            workers; None runs them here with the kernel's threads.
        threads: kernel threads per chunk (local), or per worker task (Dask: default 1, so the
            workers' processes share the cores).
        progress: a progress bar with chunk counts and ETA (tqdm); None shows one on a terminal.
        on_chunk: called with the chunk index after each chunk is on disk.

    Ctrl-C stops cleanly: what is done is saved, and running again resumes. On resume each done
    chunk is read back and checked against its recorded checksum: one that is damaged or missing is
    computed again (``SweepReport.healed``); one whose inputs (the grid's coordinates in the store)
    no longer match is refused, naming it.

    Example:
        >>> import tempfile
        >>> from pathlib import Path
        >>> grid = {"pressure_mpa": [0.15, 0.25]}
        >>> from tyre_ring.sweep import parse_config
        >>> spec = parse_config({"sweep": {"analysis": "critical_speed"}, "grid": grid})
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     first = run_sweep(spec, Path(folder) / "map.zarr", progress=False)
        ...     again = run_sweep(spec, Path(folder) / "map.zarr", progress=False)   # resumes: all done
        >>> (first.computed, first.skipped), (again.computed, again.skipped)
        ((1, 0), (0, 1))
    """
    require("sweep", "run_sweep (tyre-ring sweep --config)")
    if client is not None:
        require("dask", "a sweep on Dask workers (run_sweep(client=...), --scheduler, --local-cluster)")
    out = Path(out)
    if spec.analysis == "rolling":
        from .rolling import check_rolling_step

        check_rolling_step(spec)  # the step's rules before a store is made
    done, damaged = _prepare_store(spec, out)
    todo = [c for c in range(spec.n_chunks) if not done[c]]
    show = sys.stderr.isatty() if progress is None else progress
    from tqdm import tqdm

    bar = tqdm(total=spec.n_chunks, initial=spec.n_chunks - len(todo), unit="chunk", disable=not show)
    t0 = time.perf_counter()
    computed = 0
    owned_client = None
    # Ctrl-C asks to stop after the chunk in hand (so no write is cut); a second Ctrl-C stops at once
    stop = _StopRequest()
    previous = stop.install()
    try:
        if client is None:
            for c in todo:
                if stop.requested:
                    break
                _write_chunk(spec, out, c, run_chunk(spec, c, threads))
                computed += 1
                bar.update()
                if on_chunk:
                    on_chunk(c)
        else:
            from dask.distributed import Client, as_completed

            if isinstance(client, str):
                owned_client = Client(client)
                client = owned_client
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            remote_spec = client.scatter(spec, broadcast=True)
            pending = iter(todo)
            flight = as_completed()
            for c in list(_take(pending, 2 * n_workers)):
                flight.add(client.submit(_remote_chunk, remote_spec, c, threads or 1, pure=False))
            for future in flight:
                c, result = future.result()
                _write_chunk(spec, out, c, result)
                computed += 1
                bar.update()
                if on_chunk:
                    on_chunk(c)
                if stop.requested:
                    for other in list(flight.futures):
                        other.cancel()
                    break
                for nxt in _take(pending, 1):
                    flight.add(client.submit(_remote_chunk, remote_spec, nxt, threads or 1, pure=False))
    except KeyboardInterrupt:
        stop.requested = True
    finally:
        stop.restore(previous)
        bar.close()
        if owned_client is not None:
            owned_client.close()
    interrupted = stop.requested and computed < len(todo)
    return SweepReport(
        out=out,
        n_chunks=spec.n_chunks,
        computed=computed,
        skipped=spec.n_chunks - len(todo),
        seconds=time.perf_counter() - t0,
        interrupted=interrupted,
        healed=damaged,
    )


class _StopRequest:
    """A SIGINT handler for the main thread that records a request to stop."""

    def __init__(self) -> None:
        self.requested = False

    def _handle(self, signum: int, frame: object) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def install(self) -> Any:
        if threading.current_thread() is not threading.main_thread():
            return None
        return signal.signal(signal.SIGINT, self._handle)

    def restore(self, previous: Any) -> None:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def _take(it: Iterator[int], n: int) -> list[int]:
    taken = []
    for _ in range(n):
        try:
            taken.append(next(it))
        except StopIteration:
            break
    return taken


def _remote_chunk(spec: SweepSpec, chunk: int, threads: int) -> tuple[int, dict[str, np.ndarray]]:
    return chunk, run_chunk(spec, chunk, threads)
