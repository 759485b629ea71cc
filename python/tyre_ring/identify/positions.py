"""Where the hammer hit and the accelerometers sat: angles round the ring, from the arguments or the file.

The ring's FRF is continuous in angle (a sum of cos n(θ − θ_hit) over the orders), so positions are
angles, not element indices. They come, first found first used, from:

1. the arguments: ``sensor_angles_deg``/``hit_angle_deg``, or ``sensor_elements``/``hit_element``
   (element i of N sits at 360°·i/N);
2. the file's node geometry (UFF dataset 15 or 2411, :func:`tyre_ring.io.read_geometry`), where every
   response node and the hit's node have coordinates: the angles of the nodes round the circle through
   them;
3. the channels' names ``"element <i>"`` (as :func:`tyre_ring.measure.virtual_measurement` writes them);
4. the UFF response nodes read as ring elements (the hit: the force channel's node, or an FRF's
   reference node).

The hit and the sensors may each come from a different rule (e.g. the sensors' angles from the
arguments, the hit from a name).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import real_number
from .._typing import FloatArray
from ..errors import InvalidParameterError
from ..io import Geometry, Record

_ELEMENT_NAME = re.compile(r"^\s*element\s+(\d+)\s*$", re.IGNORECASE)


@dataclass(frozen=True)
class Positions:
    """The hit's and the sensors' angles round the ring, degrees, and where they came from.

    Attributes:
        hit_angle_deg: the hammer's angle.
        sensor_angles_deg: each response channel's angle, in the records' order.
        source: how they were found ("arguments", "geometry", "names", "nodes", or two of them
            joined by "/" for the sensors and the hit).
    """

    hit_angle_deg: float
    sensor_angles_deg: tuple[float, ...]
    source: str
    #: (hit, sensors) as elements of ``grid`` when every position was given as an element
    elements: tuple[int, tuple[int, ...]] | None = None
    grid: int | None = None

    def angles_from_hit(self) -> FloatArray:
        """θ_s − θ_hit of each sensor, rad (from the elements where all positions are elements)."""
        if self.elements is not None and self.grid is not None:
            hit, sensors = self.elements
            return np.asarray(2.0 * np.pi * (np.asarray(sensors) - hit) / self.grid, dtype=np.float64)
        return np.asarray(
            np.radians(np.asarray(self.sensor_angles_deg) - self.hit_angle_deg), dtype=np.float64
        )

    def nearest_elements(self, n_elements: int) -> tuple[int, tuple[int, ...]]:
        """The elements of an N-element ring nearest the hit and each sensor."""
        if self.elements is not None and self.grid == n_elements:
            return self.elements

        def element(deg: float) -> int:
            return round(deg / 360.0 * n_elements) % n_elements

        return element(self.hit_angle_deg), tuple(element(a) for a in self.sensor_angles_deg)

    def opposite_channel(self, n_elements: int) -> int | None:
        """The channel within half an element (180°/N) of the point opposite the hit, if any."""
        off = self.offsets_deg(180.0)
        k = int(np.argmin(off)) if off.size else -1
        return k if k >= 0 and off[k] <= 180.0 / n_elements + 1e-9 else None

    def hit_channel(self, n_elements: int) -> int | None:
        """The channel within half an element of the hit, if any."""
        off = self.offsets_deg(0.0)
        k = int(np.argmin(off)) if off.size else -1
        return k if k >= 0 and off[k] <= 180.0 / n_elements + 1e-9 else None

    def offsets_deg(self, from_hit_deg: float) -> FloatArray:
        """Each sensor's angular distance from the point ``from_hit_deg`` away from the hit, degrees."""
        rel = np.mod(np.asarray(self.sensor_angles_deg) - self.hit_angle_deg - from_hit_deg, 360.0)
        return np.asarray(np.minimum(rel, 360.0 - rel), dtype=np.float64)


def _element_named(name: str) -> int | None:
    m = _ELEMENT_NAME.match(name)
    return int(m.group(1)) if m else None


def _angles(values: Sequence[float] | None, what: str) -> tuple[float, ...] | None:
    if values is None:
        return None
    out = []
    for v in values:
        deg = real_number(v, what)
        if not math.isfinite(deg):
            raise InvalidParameterError(f"{what} must be finite, got {v!r}")
        out.append(deg % 360.0)
    return tuple(out)


def _on_ring(elements: Sequence[int], n_elements: int, where: str) -> None:
    for e in elements:
        if not 0 <= e < n_elements:
            raise InvalidParameterError(
                f"{where}: element {e} is not on a ring of {n_elements} elements (0..{n_elements - 1})"
            )


def positions(
    where: str,
    responses: Sequence[Record],
    hit_node: int | None,
    hit_name: str,
    n_elements: int,
    *,
    hit_element: int | None = None,
    sensor_elements: Sequence[int] | None = None,
    hit_angle_deg: float | None = None,
    sensor_angles_deg: Sequence[float] | None = None,
    geometry: Geometry | None = None,
) -> Positions:
    """The positions of one hit's channels (the rules of the module docstring).

    ``hit_node`` is the force channel's node (time records) or the FRFs' reference node; ``hit_name``
    the force channel's name (``"element <i>"`` names the hit too).

    Example:
        >>> import numpy as np
        >>> from tyre_ring.io import Record
        >>> recs = [Record(f"element {e}", [0.0, 1.0], [0.0, 0.0]) for e in (0, 9, 18, 36)]
        >>> p = positions("test", recs, 0, "hammer force", 72)
        >>> p.sensor_angles_deg, p.opposite_channel(72), p.source
        ((0.0, 45.0, 90.0, 180.0), 3, 'names/nodes')
        >>> positions("test", recs, None, "", 72, sensor_angles_deg=[0, 37.5, 101, 180],
        ...           hit_angle_deg=0).nearest_elements(72)
        (0, (0, 8, 20, 36))
    """
    n_ch = len(responses)
    listing = ", ".join(repr(r.name) for r in responses)
    given = _angles(sensor_angles_deg, "sensor angles")
    if given is not None and len(given) != n_ch:
        raise InvalidParameterError(
            f"{where}: --sensor-angles-deg gives {len(given)} angles for {n_ch} response channels ({listing})"
        )
    if sensor_elements is not None:
        if given is not None:
            raise InvalidParameterError(f"{where}: give the sensors' angles or their elements, not both")
        elements = [int(e) for e in sensor_elements]
        if len(elements) != n_ch:
            raise InvalidParameterError(
                f"{where}: --sensor-elements gives {len(elements)} positions for {n_ch} response channels "
                f"({listing})"
            )
        _on_ring(elements, n_elements, where)
        given = tuple(360.0 * e / n_elements for e in elements)
    if hit_angle_deg is not None and hit_element is not None:
        raise InvalidParameterError(f"{where}: give the hit's angle or its element, not both")
    hit_given = _angles([hit_angle_deg], "the hit angle") if hit_angle_deg is not None else None
    if hit_element is not None:
        _on_ring([int(hit_element)], n_elements, where)
        hit_given = (360.0 * int(hit_element) / n_elements,)

    sensors, hit = given, hit_given[0] if hit_given else None
    sensor_els: list[int] | None = [int(e) for e in sensor_elements] if sensor_elements is not None else None
    hit_el: int | None = int(hit_element) if hit_element is not None else None
    how_sensors = how_hit = "arguments"
    nodes = [r.node for r in responses]
    if (sensors is None or hit is None) and geometry is not None:
        wanted = [hit_node, *nodes]
        if all(nd is not None for nd in wanted) and set(wanted) <= set(int(n) for n in geometry.nodes):
            rel = geometry.angles_deg([int(nd) for nd in wanted if nd is not None])
            if sensors is None:
                base = 0.0 if hit is None else hit
                sensors, how_sensors = tuple(float(base + a) % 360.0 for a in rel[1:]), "geometry"
            if hit is None:
                hit, how_hit = 0.0, "geometry"
    if sensors is None:
        named = [_element_named(r.name) for r in responses]
        if all(e is not None for e in named):
            elements = [int(e) for e in named if e is not None]
            how_sensors = "names"
        elif all(nd is not None for nd in nodes) and len(set(nodes)) == n_ch:
            elements = [int(nd) for nd in nodes if nd is not None]
            how_sensors = "nodes"
        else:
            raise InvalidParameterError(
                f"{where}: the sensor positions are unknown (channels {listing} are not named 'element <i>', "
                "have no distinct UFF response nodes and the file has no node geometry): give "
                "--sensor-angles-deg (sensor_angles_deg=) or --sensor-elements, one per response channel"
            )
        _on_ring(elements, n_elements, where)
        sensors = tuple(360.0 * e / n_elements for e in elements)
        sensor_els = elements
    if hit is None:
        named_hit = _element_named(hit_name)
        if named_hit is not None:
            e, how_hit = named_hit, "names"
        elif hit_node is not None:
            e, how_hit = int(hit_node), "nodes"
        else:
            raise InvalidParameterError(
                f"{where}: the hit position is unknown (no UFF node or reference node names it): give "
                "--hit-angle-deg (hit_angle_deg=) or --hit-element"
            )
        _on_ring([e], n_elements, where)
        hit, hit_el = 360.0 * e / n_elements, e
    rounded = [round(a, 6) % 360.0 for a in sensors]
    if len(set(rounded)) != len(rounded):
        raise InvalidParameterError(f"{where}: two response channels at one angle: {list(sensors)} degrees")
    source = how_sensors if how_sensors == how_hit else f"{how_sensors}/{how_hit}"
    exact = (hit_el, tuple(sensor_els)) if hit_el is not None and sensor_els is not None else None
    grid = n_elements if exact else None
    return Positions(float(hit), tuple(float(a) for a in sensors), source, exact, grid)
