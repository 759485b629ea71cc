"""Sensors near a node of a mode: the peak that "almost disappears" in one channel's spectrum."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tyre_ring.errors import InvalidParameterError

from .._typing import FloatArray
from ._peaks import peaks, seen_in_channels
from ._validate import _as_1d


@dataclass(frozen=True, eq=False)
class NodeMap:
    """Which channel sits near a node of which mode (see :func:`near_nodes`).

    Attributes:
        frequency_hz: (n_modes,) mode (peak) frequencies [Hz].
        level_db: (n_modes, n_channels) each channel's level at each mode relative to its own
            strongest mode [dB] (≤ 0).
        drop_db: (n_modes, n_channels) how far the channel's level lies below the median of the
            other channels at that mode [dB].
        near_node: (n_modes, n_channels) bool, ``drop_db >= threshold``.

    Example:
        >>> f = np.linspace(0, 200, 401)
        >>> r = lambda f0: np.abs(1 / (f0**2 - f**2 + 2j * 0.02 * f0 * f))
        >>> # channel 1 sits near a node of the 120 Hz mode: that mode reaches it 100 times weaker
        >>> amp = np.stack([r(80) + r(120), r(80) + 0.01 * r(120), r(80) + r(120)], axis=1)
        >>> m = near_nodes(f, amp)
        >>> m.frequency_hz.round().tolist(), m.near_node.tolist()
        ([80.0, 120.0], [[False, False, False], [False, True, False]])
        >>> float(m.drop_db[1, 1]) >= 15.0   # dB below the other channels: past the threshold
        True
    """

    frequency_hz: FloatArray
    level_db: FloatArray
    drop_db: FloatArray
    near_node: NDArray[np.bool_]

    def pairs(self) -> list[tuple[float, int]]:
        """``(frequency_hz, channel)`` of every channel near a node of a mode."""
        m, c = np.nonzero(self.near_node)
        return [(float(self.frequency_hz[i]), int(j)) for i, j in zip(m, c, strict=True)]


def near_nodes(
    frequency_hz: ArrayLike,
    amplitude: ArrayLike,
    *,
    mode_frequencies_hz: Sequence[float] | ArrayLike | None = None,
    drop_db: float = 15.0,
    prominence_db: float = 10.0,
    min_channels: int = 2,
) -> NodeMap:
    """Find the sensors that sit near a node of a mode: the peak that "almost disappears" in one
    channel's spectrum relative to the others (the paper, §5, Fig. 3).

    Each channel's amplitude at each mode frequency (the largest value within ±1 bin) is expressed
    in dB relative to that channel's strongest mode (removing sensor gain and distance from the
    hit); a channel is near a node of a mode when that level lies ``drop_db`` or more below the
    median of the other channels at the same mode. The mode frequencies default to the peaks of the
    pooled spectrum (each channel normalised by its median, then the maximum over channels), so a
    mode that vanishes in one channel is still found in the others, and the peaks that at least
    ``min_channels`` channels show where the pooled spectrum has none within 1.5 bins
    (:func:`seen_in_channels`): a weak mode beside a strong one is a shoulder of the pooled curve
    but a peak of the channels near the strong one's node (the steel frame's 1.436 Hz mode, 0.2 Hz
    above its 1.229 Hz one).

    Args:
        frequency_hz: (n_freq,) [Hz].
        amplitude: (n_freq, n_channels) amplitude spectra (≥ 2 channels), e.g.
            :attr:`Spectrum.amplitude`.
        mode_frequencies_hz: the mode frequencies to test [Hz] (default: found).
        drop_db: threshold [dB] (15 dB: below ~18 % of the others' amplitude).
        prominence_db: peak prominence for finding the modes [dB], pooled and per channel.
        min_channels: how many channels' peaks make a mode that the pooled spectrum misses.

    Returns:
        :class:`NodeMap`.

    Example:
        >>> f = np.linspace(0, 200, 401)
        >>> r = lambda f0: np.abs(1 / (f0**2 - f**2 + 2j * 0.02 * f0 * f))
        >>> amp = np.stack([r(80) + r(120), r(80) + 0.01 * r(120), r(80) + r(120)], axis=1)
        >>> [(round(fr), ch) for fr, ch in near_nodes(f, amp).pairs()]
        [(120, 1)]
    """
    f = _as_1d(frequency_hz, "frequency_hz", min_len=3)
    try:
        a = np.abs(np.asarray(amplitude)).astype(np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"amplitude is not an array of numbers: {exc}") from exc
    if a.ndim != 2 or a.shape[0] != f.size or a.shape[1] < 2:
        raise InvalidParameterError(
            f"amplitude must be (n_freq={f.size}, n_channels>=2), got shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise InvalidParameterError("amplitude contains NaN or infinite values")
    tiny = max(float(a.max()), 1e-300) * 1e-15
    a = np.maximum(a, tiny)
    if mode_frequencies_hz is None:
        pooled = np.max(a / np.median(a, axis=0), axis=1)
        modes = peaks(f, pooled, prominence_db=prominence_db).frequency_hz
        found = [peaks(f, a[:, c], prominence_db=prominence_db) for c in range(a.shape[1])]
        bin_hz = float(np.mean(np.diff(f)))
        missed = seen_in_channels(found, modes, 1.5 * bin_hz, max(int(min_channels), 1))
        modes = np.sort(np.concatenate([modes, [found[c].frequency_hz[i] for c, i in missed]]))
    else:
        modes = np.atleast_1d(np.asarray(mode_frequencies_hz, dtype=np.float64))
    n_ch = a.shape[1]
    lev = np.zeros((modes.size, n_ch))
    for i, fm in enumerate(modes):
        k = int(np.argmin(np.abs(f - fm)))
        lo, hi = max(0, k - 1), min(f.size, k + 2)
        lev[i] = 20.0 * np.log10(a[lo:hi].max(axis=0))
    if modes.size:
        lev = lev - lev.max(axis=0)
    drop = np.zeros_like(lev)
    for c in range(n_ch):
        others = np.delete(lev, c, axis=1)
        drop[:, c] = np.median(others, axis=1) - lev[:, c]
    return NodeMap(
        frequency_hz=modes.astype(np.float64),
        level_db=lev,
        drop_db=drop,
        near_node=drop >= float(drop_db),
    )
