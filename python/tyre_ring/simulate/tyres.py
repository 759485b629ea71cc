"""Many tyres of one element count for one batch run: :class:`TyreBatch`, from a list of tyres or from
one tyre and arrays of parameters."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .._typing import FloatArray
from ..errors import InvalidParameterError
from ..model import PER_ELEMENT, Tyre


@dataclass(frozen=True, eq=False)
class TyreBatch:
    """Many tyres of one element count.

    Build it from a list of tyres (:meth:`from_tyres`), or from one tyre and arrays of parameters
    with :meth:`from_tyre`: each varied field is an array of shape (B,) (one value per tyre) or
    (B, N) (per element, per tyre). A batch made by :meth:`from_tyre` holds no Python object per tyre:
    its arrays cross to the kernel as they are, and the kernel builds the rings (``batch[k]`` makes
    tyre k's :class:`Tyre` when asked).

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> base = tr.Tyre.preset("pirelli-175-70-r13")
        >>> batch = tr.TyreBatch.from_tyre(base, s_n=base.s_n * np.linspace(0.8, 1.2, 5))
        >>> len(batch)
        5
    """

    base: Tyre
    varied: Mapping[str, FloatArray] = field(default_factory=dict)
    tyres: tuple[Tyre, ...] | None = None

    @classmethod
    def from_tyres(cls, tyres: Sequence[Tyre]) -> TyreBatch:
        tyres = tuple(tyres)
        if not tyres:
            raise InvalidParameterError("the batch holds no tyre")
        for k, t in enumerate(tyres):
            if not isinstance(t, Tyre):
                raise InvalidParameterError(f"batch item {k} is a {type(t).__name__}, not a Tyre")
        return cls(base=tyres[0], tyres=tyres)

    @classmethod
    def from_tyre(cls, tyre: Tyre, **varied: npt.ArrayLike) -> TyreBatch:
        allowed = (*PER_ELEMENT, "diameter", "s_b")
        n = tyre.n_elements
        arrays: dict[str, FloatArray] = {}
        size: int | None = None
        for name, value in varied.items():
            if name not in allowed:
                raise InvalidParameterError(f"cannot vary {name!r}: choose among {', '.join(allowed)}")
            try:
                a = np.array(value, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise InvalidParameterError(f"{name} must be an array of numbers") from exc
            per_element = name in PER_ELEMENT
            if a.ndim == 1 or (per_element and a.ndim == 2 and a.shape[1] == n):
                pass
            else:
                want = "(B,) or (B, N)" if per_element else "(B,)"
                raise InvalidParameterError(f"{name} must have shape {want}, got {a.shape}")
            if size is None:
                size = a.shape[0]
            elif a.shape[0] != size:
                raise InvalidParameterError(
                    f"varied fields disagree on the batch size: {name} has {a.shape[0]}, not {size}"
                )
            a.setflags(write=False)
            arrays[name] = a
        if not size:
            raise InvalidParameterError("give at least one field to vary, with at least one value")
        return cls(base=tyre, varied=arrays)

    def __len__(self) -> int:
        if self.tyres is not None:
            return len(self.tyres)
        return int(next(iter(self.varied.values())).shape[0])

    def _row(self, name: str, k: int) -> Any:
        a = self.varied[name]
        return float(a[k]) if a.ndim == 1 else a[k]

    def __getitem__(self, k: int) -> Tyre:
        if self.tyres is not None:
            return self.tyres[k]
        if not -len(self) <= k < len(self):
            raise IndexError(f"tyre {k} is out of range for a batch of {len(self)}")
        return self.base.replace(**{name: self._row(name, k) for name in self.varied})

    def rings(self) -> _core.RingBatch | list[_core.Ring]:
        """The checked kernel rings (an error names the tyre that is wrong): each tyre's own ring for
        a batch of tyres, or one :class:`tyre_ring._core.RingBatch` built from the arrays."""
        if self.tyres is not None:
            return [t.ring for t in self.tyres]
        b, n = len(self), self.base.n_elements

        def column(name: str) -> FloatArray:
            """(B,) or (B, N): the varied values, or the base tyre's for every tyre."""
            if name in self.varied:
                return self.varied[name]
            value = getattr(self.base, name)
            if isinstance(value, float):
                return np.full(b, value)
            return np.broadcast_to(np.asarray(value, dtype=np.float64), (b, n))

        return _core.RingBatch(
            n,
            column("diameter"),
            column("mass"),
            column("s_f"),
            column("d_f"),
            column("s_n"),
            column("d_n"),
            column("s_b"),
        )
