"""asv benchmarks of identification (issue 24, item 4): ``tyre_ring.identify_records`` on 0.5 s
four-sensor hammer files at 8192 Hz (``benches/identify_speed.py``'s files, issue 13's family of drawn
radial rings), CPU time in this process, with the radial model (the function's default) and with
``auto`` (the command's: the in-plane ring fitted too, the better kept by BIC).

The targets: under 1 s a file in-process; ``tyre-ring identify --each`` at 2 files a second a core,
which needs about 0.5 s of CPU a file with ``auto``. ``benches/identify_speed.py`` times the command
and ``--each`` too, and compares the values found with another version of the package.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path
from typing import ClassVar

import tyre_ring as tr

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import identify_speed  # beside this folder, as the references are

#: Files per measurement: two drawn tyres, so that one file's luck does not make the figure.
FILES = 2


class Identify:
    """One identification of each of :data:`FILES` files, per model; CPU time."""

    timeout = 600
    timer = time.process_time
    params: ClassVar[list[str]] = ["radial", "auto"]
    param_names: ClassVar[list[str]] = ["model"]

    def setup_cache(self) -> list[tuple[str, float]]:
        folder = Path(tempfile.mkdtemp(prefix="tyre-ring-asv-identify-"))
        return [(str(p), d) for p, d in identify_speed.write_files(folder, FILES, seed=0)]

    def time_identify_records(self, files: list[tuple[str, float]], model: str) -> None:
        for path, diameter in files:
            tr.identify_records(path, diameter=diameter, model=model)  # type: ignore[arg-type]
