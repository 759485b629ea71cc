"""Modes as UFF dataset 55 (data at nodes, normal modes), through pyuff: writing and reading.

One dataset per mode: analysis type 2 (normal mode), its frequency and modal viscous damping ratio
in record 8, and the complex shape at each node as a 3-DOF vector (data characteristic 2, complex
data): the radial value in the first component (X of each node's displacement coordinate system; a
cylindrical system round the tyre's axis makes it the radial direction), Y and Z zero. UFF 55 keeps
six significant digits (E13.5). pyuff writes dataset 55 only as ASCII.
"""

from __future__ import annotations

import math
import re
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import integer, real_number
from .._typing import ComplexArray
from ..errors import InvalidParameterError
from ._files import _fail, _open_uff
from ._records import PathLike

_MARK = "tyre-ring mode"
_ORDER = re.compile(r"order=(\d+)")
#: analysis types of dataset 55 that are modes: normal (2), complex eigenvalue 1st and 2nd order (3, 7)
_MODE_ANALYSES = (2, 3, 7)


@dataclass(frozen=True, eq=False)
class Mode:
    """One mode of a structure as a modal-analysis program exchanges it (UFF dataset 55).

    Attributes:
        frequency_hz: the undamped natural frequency, Hz.
        damping_ratio: the modal viscous damping ratio ζ.
        nodes: the measurement points (UFF node numbers), one per value of ``shape``; distinct.
        shape: (len(nodes),) complex mode shape (radial) at the nodes.
        order: the ring order n of the mode, where known.
        name: a label (UFF's ID line 1, at most 80 ASCII characters).

    Example:
        >>> m = Mode(136.3, 0.017, (1, 2, 3, 4), [1.0, -1.0, 1.0, 1.0], order=4, name="order 4")
        >>> m.shape.dtype, m.nodes
        (dtype('complex128'), (1, 2, 3, 4))
    """

    frequency_hz: float
    damping_ratio: float
    nodes: tuple[int, ...]
    shape: ComplexArray
    order: int | None = None
    name: str = ""

    def __post_init__(self) -> None:
        f = real_number(self.frequency_hz, "frequency_hz")
        zeta = real_number(self.damping_ratio, "damping_ratio")
        if not (math.isfinite(f) and f >= 0.0):
            raise InvalidParameterError(f"frequency_hz must be finite and not negative, got {f!r}")
        if not math.isfinite(zeta):
            raise InvalidParameterError(f"damping_ratio must be finite, got {zeta!r}")
        nodes = tuple(integer(n, "a node number", minimum=0, maximum=2**31 - 1) for n in self.nodes)
        if not nodes:
            raise InvalidParameterError("a mode needs at least one node")
        if len(set(nodes)) != len(nodes):
            raise InvalidParameterError(f"the node numbers {list(nodes)} repeat: one value per node")
        shape = np.asarray(self.shape, dtype=np.complex128).ravel()
        if shape.size != len(nodes):
            raise InvalidParameterError(f"{shape.size} shape values for {len(nodes)} nodes")
        if not np.all(np.isfinite(shape)):
            raise InvalidParameterError("the mode shape holds a value that is not finite")
        order = None if self.order is None else integer(self.order, "order", minimum=0)
        shape.setflags(write=False)
        object.__setattr__(self, "frequency_hz", f)
        object.__setattr__(self, "damping_ratio", zeta)
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "order", order)
        object.__setattr__(self, "name", str(self.name))


def _line(text: str, what: str, p: Path) -> str:
    if not text:
        return "NONE"
    if not text.isascii() or len(text) > 80:
        raise InvalidParameterError(f"{p}: {what} {text!r} must be at most 80 ASCII characters for UFF")
    return text


def write_modes(path: PathLike, modes: Sequence[Mode]) -> None:
    """Write modes to a UFF file (``.uff`` or ``.unv``, ASCII): one dataset 55 per mode.

    Raises:
        InvalidParameterError: no modes, an item that is not a :class:`Mode`, a name UFF cannot hold,
            or a file that cannot be written (the message names the file).

    Example:
        >>> import pathlib, tempfile
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "modes.uff"
        >>> write_modes(p, [Mode(136.3, 0.017, (0, 9, 18, 36), [1.0, -1.0, 1.0, 1.0 + 0.01j], order=4)])
        >>> [(m.order, m.frequency_hz, m.nodes) for m in read_modes(p)]
        [(4, 136.3, (0, 9, 18, 36))]
    """
    import pyuff

    p = Path(path)
    modes = list(modes)
    if not modes:
        raise InvalidParameterError(f"{p}: no modes to write")
    sets: list[dict[str, Any]] = []
    for k, m in enumerate(modes):
        if not isinstance(m, Mode):
            raise InvalidParameterError(f"{p}: item {k} is a {type(m).__name__}, not a tyre_ring.io.Mode")
        zero = np.zeros(len(m.nodes), dtype=np.complex128)
        # the dataset as pyuff.prepare_55 builds it; not through it: up to pyuff 2.5 its type check
        # of r1 fails on a complex array
        sets.append(
            {
                "type": 55,
                "id1": _line(m.name, "the mode's name", p),
                "id2": f"{_MARK}: radial shape in X of each node's displacement system",
                "id3": "NONE",
                "id4": "NONE" if m.order is None else f"{_MARK} order={m.order}",
                "id5": f"mode {k + 1}, frequency {m.frequency_hz:.5E} Hz",
                "model_type": 1,
                "analysis_type": 2,
                "data_ch": 2,
                "spec_data_type": 8,
                "data_type": 5,
                "n_data_per_node": 3,
                "r1": np.array(m.shape),
                "r2": zero,
                "r3": zero,
                "node_nums": np.asarray(m.nodes, dtype=int),
                "load_case": 1,
                "mode_n": k + 1,
                "freq": float(m.frequency_hz),
                "modal_m": 0.0,
                "modal_damp_vis": float(m.damping_ratio),
                "modal_damp_his": 0.0,
            }
        )
    try:
        with tempfile.TemporaryDirectory(prefix="tyre-ring-uff-") as tmp:
            tmp_path = Path(tmp) / "modes.uff"
            pyuff.UFF(str(tmp_path)).write_sets(sets, mode="overwrite")
            text = tmp_path.read_bytes()
        p.write_bytes(text)
    except OSError as exc:
        raise _fail(p, f"cannot write the modes: {exc.strerror or exc}") from exc
    except Exception as exc:
        raise _fail(p, f"cannot write the modes as UFF 55: {exc}") from exc


def read_modes(path: PathLike) -> list[Mode]:
    """The modes of a UFF file: every dataset 55 of a normal mode (or a complex eigenvalue: its
    frequency |λ|/2π and ζ = −Re λ/|λ|), each with one value per node.

    What :func:`write_modes` wrote comes back to UFF's six significant digits. Other programs' files
    are read where each node holds one direction (the one that is not zero); datasets of other analyses
    (static, frequency response) are skipped.

    Raises:
        InvalidParameterError: no such file, not UFF, no mode in it, a dataset that cannot be read, or
            a shape in more than one direction per node (the message names the file).

    Example:
        >>> import pathlib, tempfile
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "modes.uff"
        >>> write_modes(p, [Mode(95.39, 0.0188, (1, 2), [1.0, 0.5j], name="order 2")])
        >>> m = read_modes(p)[0]
        >>> m.name, m.damping_ratio, m.shape.tolist()
        ('order 2', 0.0188, [(1+0j), 0.5j])
    """
    p = Path(path)
    if not p.is_file():
        raise InvalidParameterError(f"{p}: no such file")
    uff, types = _open_uff(p)
    idx = [i for i, t in enumerate(types) if t == 55]
    if not idx:
        found = ", ".join(str(t) for t in dict.fromkeys(types)) or "none"
        raise _fail(p, f"no modes (no dataset 55) in the file; its datasets: {found}")
    modes: list[Mode] = []
    for i in idx:
        try:
            d = uff.read_sets(i)
        except Exception as exc:
            raise _fail(p, f"dataset {i} (55) cannot be read: {exc}") from exc
        if int(d.get("analysis_type", 0)) not in _MODE_ANALYSES:
            continue
        try:
            modes.append(_mode_of(d))
        except (InvalidParameterError, KeyError, TypeError, ValueError) as exc:
            raise _fail(p, f"dataset {i} (55, mode {d.get('mode_n', '?')}) is not a mode: {exc}") from exc
    if not modes:
        raise _fail(p, "no modes in the file: its datasets 55 are not of normal or complex modes")
    return modes


def _mode_of(d: dict[str, Any]) -> Mode:
    if int(d["analysis_type"]) == 2:
        f, zeta = float(d["freq"]), float(d.get("modal_damp_vis", 0.0))
    else:
        eig = complex(d["eig"])
        f, zeta = abs(eig) / (2.0 * math.pi), -eig.real / abs(eig) if eig else 0.0
    comps = [np.asarray(d[k]) for k in ("r1", "r2", "r3", "r4", "r5", "r6") if k in d]
    used = [c for c in comps if np.any(c != 0)]
    if len(used) > 1:
        raise InvalidParameterError(
            "its shape has values in more than one direction at a node: read_modes reads one (radial) "
            "value per node"
        )
    name = str(d.get("id1", "")).strip()
    order = _ORDER.search(str(d.get("id4", ""))) if str(d.get("id2", "")).startswith(_MARK) else None
    return Mode(
        frequency_hz=f,
        damping_ratio=zeta,
        nodes=tuple(int(n) for n in np.atleast_1d(d["node_nums"])),
        shape=(used or comps)[0],
        order=int(order.group(1)) if order else None,
        name="" if name.upper() == "NONE" else name,
    )
