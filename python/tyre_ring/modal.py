"""Modal analysis: eigenfrequencies, damping, shapes, the wave speed of every order (the paper's
Table 1) and the critical (standing-wave) speed.

For a uniform ring every order n = 0..N/2 is one damped oscillator (docs/physics.md §2) and the closed
forms are used; any other ring is solved in the Rust kernel (generalised symmetric eigenproblem for
frequencies and shapes, the damped state equation for damping), each mode tagged with the order of its
dominant circumferential harmonic.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ._checks import integer
from ._display import Cell, html_table, text_table
from .errors import InvalidParameterError
from .model import Tyre

__all__ = [
    "MIN_ELEMENTS_PER_WAVELENGTH",
    "Modes",
    "WaveSpeedRow",
    "critical_speed",
    "modes",
    "resolved_orders",
    "wave_speed_table",
]

#: Orders with fewer elements than this per wavelength are lattice-dominated (docs/physics.md §6): their
#: discrete dispersion falls below the continuum's, so they are left out of critical speeds.
MIN_ELEMENTS_PER_WAVELENGTH = 8


@dataclass(frozen=True, eq=False, repr=False)
class Modes:
    """The modes of a tyre, lowest first within the kernel's ordering.

    Attributes:
        order: dominant circumferential order n of each mode (waves round the tyre).
        frequency_hz: undamped eigenfrequency, Hz.
        damped_frequency_hz: damped eigenfrequency, Hz (0 for an overdamped mode).
        damping_ratio: ζ.
        wave_speed: phase speed of the order's travelling wave, πD f/n, m/s (NaN for n = 0).
        multiplicity: 2 for a uniform ring's cosine/sine pair (listed once), else 1.
        shapes: (N, n_modes), each column scaled to a largest |entry| of 1 (the cosine shape for a
            uniform ring).

    Printed, the modes are a table like the paper's Table 1 (long tables elided in the middle);
    in Jupyter, the same table in HTML; :meth:`to_dataframe` hands them to pandas.

    Example:
        >>> import tyre_ring as tr
        >>> m = tr.modes(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> len(m), int(m.multiplicity.sum())   # 37 orders 0..N/2: 72 degrees of freedom
        (37, 72)
        >>> lines = str(m).splitlines()
        >>> for line in lines[:3] + lines[6:7]:   # the title, the header, orders 0 and 4
        ...     print(line)
        37 modes (× = multiplicity: 2 for a cosine/sine pair)
        order  ×    f Hz  damped f Hz       ζ  wave speed km/h
            0  1   76.84        76.82  0.0207                –
            4  2  136.33       136.31  0.0171            231.3
    """

    order: npt.NDArray[np.int64]
    frequency_hz: npt.NDArray[np.float64]
    damped_frequency_hz: npt.NDArray[np.float64]
    damping_ratio: npt.NDArray[np.float64]
    wave_speed: npt.NDArray[np.float64]
    multiplicity: npt.NDArray[np.int64]
    shapes: npt.NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.order)

    #: Columns of the table view and of :meth:`to_dataframe`, with their units in the names.
    COLUMNS = (
        "order",
        "multiplicity",
        "frequency_hz",
        "damped_frequency_hz",
        "damping_ratio",
        "wave_speed_kmh",
    )

    def _rows(self) -> list[list[Cell]]:
        return [
            [int(n), int(k), float(f), float(fd), float(z), float(3.6 * v)]
            for n, k, f, fd, z, v in zip(
                self.order,
                self.multiplicity,
                self.frequency_hz,
                self.damped_frequency_hz,
                self.damping_ratio,
                self.wave_speed,
                strict=True,
            )
        ]

    def _table(self, table: Callable[..., str]) -> str:
        return table(
            ["order", "×", "f Hz", "damped f Hz", "ζ", "wave speed km/h"],
            self._rows(),
            formats=["d", "d", ".2f", ".2f", ".4f", ".1f"],
            title=f"{len(self)} modes (× = multiplicity: 2 for a cosine/sine pair)",
        )

    def __repr__(self) -> str:
        return self._table(text_table)

    def _repr_html_(self) -> str:
        return self._table(html_table)

    def to_dataframe(self) -> Any:
        """The modes as a :class:`pandas.DataFrame`, one row per mode, columns :attr:`COLUMNS`
        (units in the names; wave speed in km/h as in Table 1). Needs pandas.

        Example:
            >>> import tyre_ring as tr
            >>> df = tr.modes(tr.Tyre.preset("pirelli-175-70-r13")).to_dataframe()
            >>> df.set_index("order").loc[4, "wave_speed_kmh"].round()
            np.float64(231.0)
        """
        try:
            import pandas as pd
        except ImportError:
            raise ModuleNotFoundError(
                "Modes.to_dataframe needs pandas: pip install pandas (or tyre-ring[sweep])"
            ) from None
        return pd.DataFrame(self._rows(), columns=list(self.COLUMNS))

    def index_of(self, order: int) -> int:
        """Index of the lowest mode whose dominant order is ``order``."""
        hits = np.flatnonzero(self.order == order)
        if hits.size == 0:
            raise InvalidParameterError(f"no mode of order {order} (orders run 0..{self.order.max()})")
        return int(hits[np.argmin(self.frequency_hz[hits])])


def modes(tyre: Tyre) -> Modes:
    """Eigenfrequencies, damping and shapes of a tyre.

    Example:
        >>> import tyre_ring as tr
        >>> m = tr.modes(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> round(float(m.frequency_hz[m.index_of(1)]), 1)
        81.9
    """
    raw = tyre.ring.modes()
    order = np.asarray(raw["order"], dtype=np.int64)
    f = raw["omega"] / (2 * math.pi)
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = np.where(order > 0, math.pi * tyre.diameter * f / np.maximum(order, 1), np.nan)
    return Modes(
        order=order,
        frequency_hz=f,
        damped_frequency_hz=raw["damped_omega"] / (2 * math.pi),
        damping_ratio=raw["damping_ratio"],
        wave_speed=speed,
        multiplicity=np.asarray(raw["multiplicity"], dtype=np.int64),
        shapes=raw["shapes"],
    )


class WaveSpeedRow(NamedTuple):
    """One row of the paper's Table 1, from :func:`wave_speed_table`: the order n, its
    eigenfrequency f_n [Hz] and its wave speed V_n = πD f_n/n [km/h].

    Example:
        >>> import math
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> row = tr.wave_speed_table(tyre, [8])[0]
        >>> math.isclose(row.wave_speed_kmh, 3.6 * math.pi * tyre.diameter * row.frequency_hz / row.order)
        True
        >>> round(row.wave_speed_kmh, 1)   # the paper's Table 1: 200.0
        199.1
    """

    order: int
    frequency_hz: float
    wave_speed_kmh: float


def wave_speed_table(tyre: Tyre, orders: Iterable[int] = range(1, 10)) -> list[WaveSpeedRow]:
    """The paper's Table 1: eigenfrequency and wave speed V_n = πD f_n/n of each order.

    Example:
        >>> import tyre_ring as tr
        >>> row = tr.wave_speed_table(tr.Tyre.preset("pirelli-175-70-r13"), [4])[0]
        >>> row.order, round(row.frequency_hz), round(row.wave_speed_kmh)
        (4, 136, 231)
    """
    m = modes(tyre)
    rows = []
    for i, order in enumerate(orders):
        n = integer(order, f"orders[{i}]", minimum=1)
        k = m.index_of(n)
        rows.append(WaveSpeedRow(n, float(m.frequency_hz[k]), float(m.wave_speed[k]) * 3.6))
    return rows


def resolved_orders(tyre: Tyre, min_elements_per_wavelength: int = MIN_ELEMENTS_PER_WAVELENGTH) -> range:
    """Orders 1..⌊N/min_elements_per_wavelength⌋: those the lattice resolves (docs/physics.md §6).

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> resolved_orders(tyre)   # 72 elements, at least 8 a wavelength
        range(1, 10)
        >>> resolved_orders(tyre.with_elements(144), 12)
        range(1, 13)
    """
    if min_elements_per_wavelength < 2:
        raise InvalidParameterError("min_elements_per_wavelength must be at least 2")
    top = tyre.n_elements // min_elements_per_wavelength
    if top < 1:
        raise InvalidParameterError(
            f"a ring of {tyre.n_elements} elements resolves no order with "
            f"{min_elements_per_wavelength} elements per wavelength"
        )
    return range(1, top + 1)


def critical_speed(tyre: Tyre, min_elements_per_wavelength: int = MIN_ELEMENTS_PER_WAVELENGTH) -> float:
    """The critical (standing-wave) speed, m/s: the lowest wave speed V_n = πD f_n/n over the orders
    the lattice resolves (at least ``min_elements_per_wavelength`` elements a wavelength, so N/8
    orders for the default). Higher orders of the lattice fall below the continuum's speeds: a
    72-mass artefact, not physics, so they are left out.

    Example:
        >>> import tyre_ring as tr
        >>> round(tr.critical_speed(tr.Tyre.preset("pirelli-175-70-r13")) * 3.6)
        196
    """
    m = modes(tyre)
    speeds = [m.wave_speed[m.index_of(n)] for n in resolved_orders(tyre, min_elements_per_wavelength)]
    return float(min(speeds))
