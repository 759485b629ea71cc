"""Input checks shared by the signal functions: numbers, real time records, 1-D arrays."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tyre_ring._typing import FloatArray
from tyre_ring.errors import InvalidParameterError


def _as_series(x: ArrayLike, name: str, *, min_len: int = 2) -> FloatArray:
    """A real, finite 1-D or 2-D (n_times, n_channels) float64 array."""
    try:
        arr = np.asarray(x)
    except Exception as exc:  # ragged nested lists and the like
        raise InvalidParameterError(f"{name} is not an array of numbers: {exc}") from exc
    if np.iscomplexobj(arr):
        raise InvalidParameterError(f"{name} must be real (a time record), got complex values")
    try:
        arr = arr.astype(np.float64, copy=False)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{name} is not an array of numbers: {exc}") from exc
    if arr.ndim not in (1, 2):
        raise InvalidParameterError(
            f"{name} must be 1-D (n_times,) or 2-D (n_times, n_channels), got shape {arr.shape}"
        )
    if arr.shape[0] < min_len:
        raise InvalidParameterError(
            f"{name} needs at least {min_len} samples along axis 0, got shape {arr.shape}"
        )
    if arr.ndim == 2 and arr.shape[1] == 0:
        raise InvalidParameterError(f"{name} has no channels (shape {arr.shape})")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError(f"{name} contains NaN or infinite values")
    return arr


def _as_1d(x: ArrayLike, name: str, *, complex_ok: bool = False, min_len: int = 2) -> NDArray[Any]:
    try:
        arr = np.asarray(x)
        if np.iscomplexobj(arr):
            if not complex_ok:
                raise InvalidParameterError(f"{name} must be real, got complex values")
            arr = arr.astype(np.complex128, copy=False)
        else:
            arr = arr.astype(np.float64, copy=False)
    except InvalidParameterError:
        raise
    except Exception as exc:
        raise InvalidParameterError(f"{name} is not an array of numbers: {exc}") from exc
    if arr.ndim != 1:
        raise InvalidParameterError(f"{name} must be 1-D, got shape {arr.shape}")
    if arr.size < min_len:
        raise InvalidParameterError(f"{name} needs at least {min_len} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError(f"{name} contains NaN or infinite values")
    return arr
