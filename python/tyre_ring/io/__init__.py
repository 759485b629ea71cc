"""Measured and simulated records: read and write CSV, NPZ, NPY, UFF dataset 58 (ASCII and binary
58b)
and the complex-FRF text files of hammer tests.

A :class:`Record` is one function record as a modal analyser stores it: its abscissa (time [s] or
frequency [Hz]), its values (real or complex), its kind (``"time"``, ``"frf"``, ``"psd"``,
``"spectrum"``, ... from the UFF function type), its unit and its name. :class:`Records` is a
sequence of them (``len()`` is the number of function records); time records of one length and step
stack to an array (n_times, n_channels) with :meth:`Records.stack`.

Formats (:func:`read_records` chooses by the file's content, not only its name):

* **CSV** (``.csv``; also whitespace-, tab- or semicolon-separated text). Optional comment lines
  starting with ``#``; ``# kind: frf`` sets the kind of frequency records (default ``spectrum``),
  ``# reference: NAME`` their reference channel. Then a header line with one name per column, each
  with its unit in brackets, ``time [s],element 0 [m/s^2],hammer force [N]``. The first column is
  the abscissa when it is named ``time``/``t`` (kind ``time``) or ``frequency``/``freq``/``f`` (a
  frequency record); otherwise every column is a channel and the abscissa is the sample index
  (give ``fs_hz``). Complex values take two columns, ``NAME [UNIT] (re)`` and ``NAME [UNIT] (im)``.
  Without a header line, every column is a time channel sampled at ``fs_hz``. Every row must have
  every column, every cell a finite number.
* **NPZ** (``.npz``) written by :func:`write_records`: arrays ``abscissa_<i>``, ``values_<i>`` and
  string arrays ``names, kinds, units, abscissa_units, references``, int array ``nodes`` (-1: none),
  ``format = "tyre-ring records 1"``; no pickles. Any other ``.npz`` is read as time records if it
  has an array ``t`` or ``time`` (each other array of that length, 1-D or (n_times, n_channels), is
  a channel, named after the key), else as channels sampled at ``fs_hz``.
* **NPY**: one (n_times,) or (n_times, n_channels) array of time channels sampled at ``fs_hz``.
* **UFF dataset 58 / 58b** (``.uff``, ``.unv``) through pyuff: every dataset 58 is one record; other
  datasets (geometry, units, ...) are ignored; a file without any dataset 58 is refused. An FRF's
  reference node (where the hammer hit) is :attr:`Record.reference_node`; the node coordinates
  (datasets 15 and 2411) are :func:`read_geometry`'s, which gives each node's angle round the ring.
* **FRF text** (as the pyuff sample ``meas_point_*.txt``): one complex number per line in Python
  syntax ``(a+bj)``: one FRF record at ``f0_hz + k * df_hz`` (default 0, 1, 2, ... Hz), see
  :func:`read_frf_text`. :func:`read_records` recognises it by content.

Modes (:class:`Mode`: frequency, damping ratio, the complex shape at the measurement nodes) go to
and come from **UFF dataset 55** (ASCII, one dataset per mode) with :func:`write_modes` and
:func:`read_modes`, as modal-analysis programs exchange them.

Every failure to read raises :class:`~tyre_ring.errors.InvalidParameterError` naming the file and
the problem (empty, ragged, non-numeric, no function records, not a known format, too big for the
available memory: the size is checked before reading).
"""

from __future__ import annotations

from .._typing import FloatArray as FloatArray
from ._formats import read_records, write_records
from ._frf_text import read_frf_text
from ._geometry import Geometry, read_geometry
from ._modes import Mode, read_modes, write_modes
from ._records import KINDS, Record, Records, records_from_run
from ._records import QUANTITY_UNITS as QUANTITY_UNITS
from ._records import UFF_FUNCTION_KINDS as UFF_FUNCTION_KINDS
from ._records import PathLike as PathLike

__all__ = [
    "KINDS",
    "Geometry",
    "Mode",
    "Record",
    "Records",
    "read_frf_text",
    "read_geometry",
    "read_modes",
    "read_records",
    "records_from_run",
    "write_modes",
    "write_records",
]
