"""Large parameter sweeps: a grid over tyre parameters (and pressure, N, rolling speed) and one
analysis, run in chunks, each chunk one batched kernel call, written to Zarr as it finishes.

A sweep is described by a plain mapping (usually a TOML file, see ``examples/pressure-speed-map.toml``)::

    [sweep]
    analysis = "steady_wave"    # "modes", "critical_speed", "hammer", "steady_wave" or "rolling"
    chunk_size = 2000           # runs per chunk (rounded to whole rows of the first variable)
    [tyre]                      # without it: the paper's tyre, tyre_ring.paper.DEFAULT_PRESET
    preset = "<a name from tr.presets()>"   # or: file = "my-tyre.toml"
    [grid]                      # one dimension per variable, in this order
    pressure_mpa = [0.15, 0.2, 0.25]
    speed_kmh = { start = 100, stop = 300, step = 10 }
    [options]                   # analysis options (see ANALYSES)

Variables: the Tyre fields ``mass``, ``s_f``, ``d_f``, ``s_n``, ``d_n``, ``s_b``, ``diameter``; the
ratios ``s_f_per_mass`` and ``s_n_per_mass`` (1/s², at the base tyre's mass); ``pressure_mpa`` (through
:meth:`Tyre.at_pressure`); ``n_elements``; and ``speed_kmh`` (the analyses ``steady_wave`` and
``rolling``, the time-stepped one: :mod:`tyre_ring.sweep.rolling`). A value
list is given as a list, ``{start, stop, step}`` (stop included), or ``{start, stop, num}`` with an
optional ``scale = "log"``.

Results are an :class:`xarray.Dataset` with one dimension per variable (units in attributes), stored in
Zarr. Each chunk is on disk before more are scheduled; running the same sweep with the same output
again resumes and recomputes nothing done; a changed configuration against an existing output is
refused. Each chunk's checksum is recorded with it and checked on resume (and by
:func:`verify_results`): a damaged or missing chunk is recomputed, never kept. Executors: the local
kernel threads (default), or Dask distributed (a Client or a scheduler address): workers run chunks,
the caller writes them.
"""

from __future__ import annotations

from .compute import hammer_integrator as hammer_integrator
from .compute import run_chunk as run_chunk
from .config import ANALYSES, SweepSpec, load_config
from .config import TYRE_FIELDS as TYRE_FIELDS
from .config import UNITS as UNITS
from .config import parse_config as parse_config
from .run import SweepReport as SweepReport
from .run import run_sweep
from .store import CHECKSUM as CHECKSUM
from .store import StoreCheck, open_results, verify_results

__all__ = [
    "ANALYSES",
    "StoreCheck",
    "SweepSpec",
    "load_config",
    "open_results",
    "run_sweep",
    "verify_results",
]
