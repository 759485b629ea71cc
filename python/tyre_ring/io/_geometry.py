"""Node geometry of a UFF file (datasets 15 and 2411): where the accelerometers and the hammer sat."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from tyre_ring._typing import FloatArray
from tyre_ring.errors import InvalidParameterError

from ._files import _fail, _open_uff
from ._records import PathLike

_GEOMETRY_SETS = (15, 2411)


@dataclass(frozen=True, eq=False)
class Geometry:
    """The measurement points of a test: node numbers and their coordinates.

    Attributes:
        nodes: (n,) node numbers, as the function records' ``node`` and ``reference_node`` name them.
        coordinates: (n, 3) x, y, z of each node in the file's length unit (only ratios are used).
        source: the file it was read from.

    Example:
        >>> t = np.radians([0.0, 45.0, 90.0, 180.0])
        >>> g = Geometry(np.array([1, 2, 3, 4]), np.c_[0.3 * np.cos(t), 0.3 * np.sin(t), np.zeros(4)])
        >>> [round(float(a), 6) for a in g.angles_deg([1, 2, 3, 4])]
        [0.0, 45.0, 90.0, 180.0]
    """

    nodes: NDArray[np.int64]
    coordinates: FloatArray
    source: str = ""

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=np.int64).ravel()
        xyz = np.asarray(self.coordinates, dtype=np.float64).reshape(-1, 3)
        if nodes.size != xyz.shape[0]:
            raise InvalidParameterError(f"{nodes.size} node numbers for {xyz.shape[0]} coordinate rows")
        if not np.all(np.isfinite(xyz)):
            raise InvalidParameterError(f"{self.source or 'geometry'}: a node's coordinates are not finite")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "coordinates", xyz)

    def coordinates_of(self, nodes: Sequence[int]) -> FloatArray:
        """(len(nodes), 3) coordinates of the given nodes, or an error naming the missing ones."""
        where = {int(n): i for i, n in enumerate(self.nodes)}
        missing = [int(n) for n in nodes if int(n) not in where]
        if missing:
            raise InvalidParameterError(
                f"{self.source or 'the geometry'}: no coordinates for node(s) {missing} "
                f"(it has {self.nodes.size} nodes: {_node_list(self.nodes)})"
            )
        return self.coordinates[[where[int(n)] for n in nodes]]

    def angles_deg(self, nodes: Sequence[int]) -> FloatArray:
        """The angle of each node round the ring [deg], measured from the first node given.

        The ring is the circle through the given nodes (a plane and a circle fitted to them; with fewer
        than three nodes, to every node of the geometry). Only differences of angles enter the
        identification; their sign (the sense of rotation) does not matter to the radial motion.
        """
        chosen = self.coordinates_of(nodes)
        fit_to = chosen if len(nodes) >= 3 else self.coordinates
        centre, u, v = _circle_frame(fit_to, self.source)
        rel = chosen - centre
        theta = np.degrees(np.arctan2(rel @ v, rel @ u))
        return np.asarray(np.mod(theta - theta[0], 360.0), dtype=np.float64)


def _node_list(nodes: NDArray[np.int64], limit: int = 12) -> str:
    head = ", ".join(str(int(n)) for n in nodes[:limit])
    return head + (", ..." if nodes.size > limit else "")


def _circle_frame(points: FloatArray, source: str) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Centre and in-plane unit vectors (u, v) of the circle best through ``points`` (n ≥ 3)."""
    where = source or "the geometry"
    if points.shape[0] < 3:
        raise InvalidParameterError(f"{where}: fewer than three nodes: the ring's circle cannot be fitted")
    mean = points.mean(axis=0)
    _, sing, vt = np.linalg.svd(points - mean)
    scale = float(sing[0]) if sing.size else 0.0
    if scale == 0.0 or sing[1] <= 1e-9 * scale:
        raise InvalidParameterError(f"{where}: the nodes lie on a line: they do not define the ring")
    u, v = vt[0], vt[1]
    p2 = np.c_[(points - mean) @ u, (points - mean) @ v]
    # the algebraic (Kåsa) circle: x² + y² = 2ax + 2by + c, linear in a, b, c
    design = np.c_[2.0 * p2, np.ones(p2.shape[0])]
    (a, b, _), *_ = np.linalg.lstsq(design, (p2**2).sum(axis=1), rcond=None)
    return mean + a * u + b * v, u, v


def read_geometry(path: PathLike) -> Geometry:
    """The node coordinates of a UFF file (dataset 15 or 2411), as LMS Test.Lab and others export them.

    Raises:
        InvalidParameterError: the file cannot be read or holds no node geometry (the message names
            the datasets it does hold).

    Example:
        >>> import pathlib, tempfile
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "geometry.uff"
        >>> row = "{:10d}         0         0         8 {:10.4E} {:10.4E} 0.0000E+00\\n".format
        >>> _ = p.write_text("    -1\\n    15\\n" + row(1, 0.3, 0.0) + row(2, 0.0, 0.3) + "    -1\\n")
        >>> read_geometry(p).nodes.tolist()
        [1, 2]
    """
    p = Path(path)
    if not p.is_file():
        raise InvalidParameterError(f"{p}: no such file")
    uff, types = _open_uff(p)
    idx = [i for i, t in enumerate(types) if t in _GEOMETRY_SETS]
    if not idx:
        found = ", ".join(str(t) for t in dict.fromkeys(types)) or "none"
        raise _fail(p, f"no node geometry (dataset 15 or 2411) in the file; its datasets: {found}")
    nodes: list[float] = []
    xyz: list[FloatArray] = []
    for i in idx:
        try:
            d = uff.read_sets(i)
            nodes.extend(float(n) for n in np.atleast_1d(d["node_nums"]))
            xyz.append(np.c_[np.atleast_1d(d["x"]), np.atleast_1d(d["y"]), np.atleast_1d(d["z"])])
        except Exception as exc:
            raise _fail(p, f"geometry dataset {types[i]} cannot be read: {exc}") from exc
    return Geometry(np.asarray(nodes, dtype=np.int64), np.concatenate(xyz, axis=0), str(p))
