"""tyre-ring: the ring model of tyre vibration (Semsey 1992), with a Rust kernel.

Example:
    >>> import tyre_ring as tr
    >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
    >>> run = tr.simulate(tyre, tr.Hammer(element=0, impulse=1e-2), duration=0.03)
    >>> 150 < run.front_speed * 3.6 < 250    # km/h, the paper's "about 200 km/h"
    True
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from . import io, modal, rolling, rotating, units
from ._core import __version__
from .errors import (
    DivergenceError,
    IdentificationError,
    InvalidParameterError,
    TooLargeError,
    TyreRingError,
    UnstableStepError,
)
from .identify import Identification, identify
from .modal import Modes, critical_speed, modes, wave_speed_table
from .model import Tyre, presets
from .rolling import SpeedSweep, SteadyWave, speed_sweep, steady_wave
from .rotating import RotatingTyre
from .simulate import (
    BatchRun,
    Hammer,
    InitialState,
    ModeShape,
    MovingLoad,
    Run,
    TyreBatch,
    simulate,
    simulate_batch,
)
from .stepper import Front, Road, Stepper

__all__ = [
    "BatchRun",
    "DivergenceError",
    "Front",
    "Hammer",
    "Identification",
    "IdentificationError",
    "InitialState",
    "InvalidParameterError",
    "ModeShape",
    "Modes",
    "MovingLoad",
    "RecordsIdentification",
    "Road",
    "RotatingTyre",
    "Run",
    "SpeedSweep",
    "SteadyWave",
    "Stepper",
    "TooLargeError",
    "Tyre",
    "TyreBatch",
    "TyreRingError",
    "UnstableStepError",
    "__version__",
    "critical_speed",
    "identify",
    "identify_records",
    "io",
    "measure",
    "modal",
    "modes",
    "presets",
    "rolling",
    "rotating",
    "signal",
    "simulate",
    "simulate_batch",
    "speed_sweep",
    "steady_wave",
    "units",
    "wave_speed_table",
]


if TYPE_CHECKING:
    from . import animate as animate
    from . import measure, signal
    from . import plot as plot
    from .identify.records import RecordsIdentification, identify_records

#: Loaded on first use, so that `import tyre_ring` stays light (no scipy, matplotlib or xarray):
#: name -> (module, attribute or None for the module itself).
_LAZY = {
    "signal": (".signal", None),
    "measure": (".measure", None),
    "plot": (".plot", None),
    "animate": (".animate", None),
    "identify_records": (".identify.records", "identify_records"),
    "RecordsIdentification": (".identify.records", "RecordsIdentification"),
}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        module_name, attribute = _LAZY[name]
        module = importlib.import_module(module_name, __name__)
        return module if attribute is None else getattr(module, attribute)
    raise AttributeError(f"module 'tyre_ring' has no attribute {name!r}")
