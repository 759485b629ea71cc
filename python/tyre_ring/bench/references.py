"""Where ``tyre-ring bench`` finds its NumPy and C references: ``benches/references.py`` of a source
checkout or of the unpacked sdist, never the wheel (docs/performance.md). This module is the one place
the package names ``benches/``.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from .. import __version__
from ..errors import InvalidParameterError

__all__ = ["CHECKOUT_REFERENCES", "REFERENCES_HOW", "References", "find_references"]


def _checkout_references(name: str) -> Path:
    """The folder ``name`` of the source checkout the package runs from (beside ``python/tyre_ring``) or,
    for a wheel installed into a checkout's venv (as the test suite runs), of the checkout in the current
    directory; the first of them that holds the references."""
    beside = Path(__file__).resolve().parents[3] / name
    here = Path.cwd() / name
    for folder in (beside, here):
        if (folder / "references.py").is_file() and (folder.parent / "pyproject.toml").is_file():
            return folder
    return beside


#: Where a source checkout keeps the references: ``benches/`` beside ``python/tyre_ring``, or in the
#: checkout of the current directory when the package is an installed wheel.
CHECKOUT_REFERENCES = _checkout_references("benches")


#: How to get the references from an installed wheel (they ship in the sdist).
REFERENCES_HOW = (
    "the NumPy and C references ship in the sdist, not in the wheel: "
    f"`pip download --no-deps --no-binary tyre-ring tyre-ring=={__version__}`, unpack it and run "
    f"`tyre-ring bench --references tyre_ring-{__version__}/benches` (docs/performance.md)"
)


@dataclass(frozen=True)
class References:
    """The benchmark's references (``references.py`` of a ``benches/`` folder, loaded) and where they
    are; ``module`` is None and ``why`` says why when there are none.

    Example:
        >>> refs = find_references()   # in a source checkout: benches/ beside the package
        >>> refs.where == CHECKOUT_REFERENCES, callable(refs.module.numpy_symplectic)
        (True, True)
    """

    module: ModuleType | None
    where: Path | None
    why: str = ""


_LOADED: dict[Path, ModuleType] = {}


def find_references(directory: Path | None = None) -> References:
    """The references in ``directory`` (a ``benches/`` folder) or, when None, in the source checkout
    (:data:`CHECKOUT_REFERENCES`); none (with the reason and :data:`REFERENCES_HOW`) outside a checkout.

    A ``directory`` given without them is an error: the caller asked for them there.

    Example:
        >>> find_references().module is not None   # a source checkout has them
        True
        >>> import tempfile
        >>> find_references(Path(tempfile.gettempdir()))
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: no benchmark references in ...
    """
    folder = CHECKOUT_REFERENCES if directory is None else Path(directory)
    source = (folder / "references.py").resolve()
    if not source.is_file():
        if directory is not None:
            raise InvalidParameterError(
                f"no benchmark references in {directory} (no references.py): give the benches/ "
                "folder of a source checkout or of the unpacked sdist"
            )
        return References(
            None, None, f"no references beside the package (an installed wheel); {REFERENCES_HOW}"
        )
    if source not in _LOADED:
        spec = importlib.util.spec_from_file_location("tyre_ring_bench_references", source)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        _LOADED[source] = module
    return References(_LOADED[source], source.parent)
