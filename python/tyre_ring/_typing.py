"""The array aliases of the package's annotations, defined once: every module imports them from here.

Example:
    >>> import numpy as np
    >>> from tyre_ring._typing import FloatArray
    >>> x: FloatArray = np.zeros(3)
    >>> x.dtype
    dtype('float64')
"""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
import numpy.typing as npt

__all__ = ["ComplexArray", "FloatArray"]

#: An array of float64, any shape.
FloatArray: TypeAlias = npt.NDArray[np.float64]
#: An array of complex128, any shape.
ComplexArray: TypeAlias = npt.NDArray[np.complex128]
