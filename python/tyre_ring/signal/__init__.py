"""Measurement analysis: spectra, FRFs, peaks and damping, cross-correlation delays, first arrivals.

This is the analysis the paper did with the LMS package on its hammer-test records (Semsey 1992,
§4-8):
the *spectrum analysis* (eigenfrequencies as amplitude peaks; a sensor near a node of a mode shows
that peak "almost disappearing"), the *time records* (the first arrival of the hammer hit at each
sensor) and the *cross-correlation function* (its extreme is at the delay; a minimum when the wave
inverts).

Conventions: SI units; records are arrays (or nested lists) of real numbers, converted to float64;
time series of shape ``(n_times, n_channels)``; frequencies in Hz, times in s. Bad input (complex
or non-numeric records, NaN, wrong shapes) raises :class:`tyre_ring.errors.InvalidParameterError`.

Which spectrum for which record
-------------------------------
A hammer record is a decaying *transient*: its spectrum is that of the whole record (one FFT,
optionally zero padded, rectangular window by default, optionally an exponential window for records
that do not decay to the noise within the record). A long *stationary* (ambient, output-only) record
is analysed by
Welch averaging (Hann-windowed, 50 % overlapping segments). :func:`spectrum` with ``method="auto"``
(the default) chooses by the record itself (:func:`classify_record`): a record whose short-time RMS
falls by more than 20 dB from its loudest part to its end is a transient, anything else is
stationary. Pass ``method="transient"`` or ``method="welch"`` to choose yourself.
"""

from __future__ import annotations

from .._typing import ComplexArray as ComplexArray
from .._typing import FloatArray as FloatArray
from ._nodes import NodeMap, near_nodes
from ._onset import FrontArrivals, FrontModel, front_arrivals
from ._peaks import ModePeaks, Peaks, mode_peaks, peaks
from ._quality import HitQuality, frf_noise_floor, hit_quality, record_noise_rms, spectrum_noise_floor
from ._spectral import (
    FRF,
    TRANSIENT_DECAY_FACTOR,
    Spectrum,
    classify_record,
    frf,
    spectrum,
)
from ._spectral import SpectrumMethod as SpectrumMethod
from ._timing import (
    PRETRIGGER_QUIET,
    Arrivals,
    CrossCorrelation,
    Delay,
    arrival_times,
    cross_correlation,
    cross_correlation_delay,
)
from ._windows import WindowSpec as WindowSpec
from ._windows import exponential_window, force_window

__all__ = [
    "FRF",
    "PRETRIGGER_QUIET",
    "TRANSIENT_DECAY_FACTOR",
    "Arrivals",
    "CrossCorrelation",
    "Delay",
    "FrontArrivals",
    "FrontModel",
    "HitQuality",
    "ModePeaks",
    "NodeMap",
    "Peaks",
    "Spectrum",
    "arrival_times",
    "classify_record",
    "cross_correlation",
    "cross_correlation_delay",
    "exponential_window",
    "force_window",
    "frf",
    "frf_noise_floor",
    "front_arrivals",
    "hit_quality",
    "mode_peaks",
    "near_nodes",
    "peaks",
    "record_noise_rms",
    "spectrum",
    "spectrum_noise_floor",
]
