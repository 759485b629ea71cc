"""The simulated half delay: the kernel's own front detector on a hammer run of each candidate tyre.

Both paths of the identification compare a measured hit-to-opposite delay with the model's: the peaks
path (:mod:`tyre_ring.identify.peaks`) with an ideal hit of each order assignment's tyre, the records
path (:mod:`tyre_ring.identify.solve`) with the measured hit's pulse on the fitted tyres. One batched
kernel run serves all the candidates.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._typing import FloatArray
from ..model import Tyre
from ..simulate import Hammer, IntegratorName, TyreBatch, simulate_batch


def simulated_half_delays(
    tyres: Sequence[Tyre],
    hammer: Hammer,
    duration: float,
    *,
    integrator: IntegratorName = "symplectic_euler",
    threads: int | None = None,
) -> FloatArray:
    """The simulated delay from the hit to the opposite point of each tyre, s (NaN where the front does
    not arrive within ``duration``): one batched kernel run with one sensor, opposite ``hammer``'s
    element, and no time series kept.

    Example:
        >>> import tyre_ring as tr
        >>> from tyre_ring import paper
        >>> from tyre_ring.identify.delay import simulated_half_delays
        >>> soft = tr.Tyre.preset(paper.DEFAULT_PRESET)
        >>> stiff = soft.replace(s_n=2.0 * soft.uniform_value("s_n"))
        >>> t = simulated_half_delays([soft, stiff], tr.Hammer(), 0.05)
        >>> bool(t[1] < t[0])   # the tenser belt carries the front faster
        True
    """
    n_elements = tyres[0].n_elements
    run = simulate_batch(
        TyreBatch.from_tyres(list(tyres)),
        hammer,
        duration=duration,
        integrator=integrator,
        sensors=[(hammer.element + n_elements // 2) % n_elements],
        record_every=10**9,
        threads=threads,
    )
    return np.asarray(run.half_delay, dtype=np.float64)
