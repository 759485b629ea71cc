"""The optional extras (pyproject's ``[project.optional-dependencies]``): what needs one says so in
a sentence, with the pip line, instead of failing on an import deep inside.

Example:
    >>> require("sweep", "a sweep to Zarr")   # installed here: nothing happens
    >>> import sys
    >>> hidden, sys.modules["tqdm"] = sys.modules["tqdm"], None   # as if tqdm were not installed
    >>> try:
    ...     require("sweep", "a sweep to Zarr")
    ... except MissingExtraError as exc:
    ...     print(exc.extra, exc.name, "pip install 'tyre-ring[sweep]'" in str(exc))
    ... finally:
    ...     sys.modules["tqdm"] = hidden
    sweep tqdm True
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from .errors import TyreRingError

__all__ = ["EXTRAS", "MissingExtraError", "needs", "require"]

#: extra -> the modules it brings (the import names; pillow is PIL, dask[distributed] distributed).
EXTRAS: dict[str, tuple[str, ...]] = {
    "plot": ("matplotlib", "PIL"),
    "sweep": ("xarray", "zarr", "tqdm"),
    "dask": ("dask", "distributed"),
}


class MissingExtraError(TyreRingError, ModuleNotFoundError):
    """An optional extra is not installed (or one of its modules does not import).

    A :class:`ModuleNotFoundError` too (``name`` is the module), so code that catches the import
    error still does; the command maps it, as every :class:`TyreRingError`, to exit status 1.
    """

    def __init__(self, extra: str, what: str, module: str, reason: str = "") -> None:
        because = f"{module} cannot be imported ({reason})" if reason else f"{module} is missing"
        super().__init__(
            f"{what} needs the optional extra '{extra}' ({', '.join(EXTRAS[extra])}), and {because}: "
            f"pip install 'tyre-ring[{extra}]'"
        )
        self.extra, self.what, self.reason = extra, what, reason
        self.name = module

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.extra, self.what, self.name, self.reason))


def require(extra: str, what: str) -> None:
    """Raise :class:`MissingExtraError` naming ``what`` (the command or function that needs it)
    unless every module of ``extra`` imports."""
    for module in EXTRAS[extra]:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            # a module of the extra that another one of it imports (matplotlib imports PIL): that one
            root = (exc.name or "").split(".")[0] if isinstance(exc, ModuleNotFoundError) else ""
            if root in EXTRAS[extra]:
                raise MissingExtraError(extra, what, root) from exc
            raise MissingExtraError(extra, what, module, str(exc)) from exc


@contextmanager
def needs(extra: str, what: str) -> Iterator[None]:
    """The imports in this block are of ``extra``: if one fails, :func:`require` says which module
    of the extra is missing (an import error of anything else goes on as it was)."""
    try:
        yield
    except ImportError:
        require(extra, what)
        raise
