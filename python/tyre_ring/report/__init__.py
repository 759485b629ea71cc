"""The demo report: the paper's whole story on the embedded default tyre, as one HTML page.

:func:`build_report` runs what ``tyre-ring demo`` shows: Table 1 and the modes, a hammer hit and its
wave speed, the paper's measurement analysis (spectra, cross-correlation, time records), the
identification from the paper's measured peaks with and without the hammer delay, the rolling tyre
below and above the critical speed, a speed sweep, three inflation pressures and the rotating ring rolled
for real beside the paper's stationary picture. It writes
``report.html`` with its PNG figures and GIF animations beside it, the paper's numbers next to the
model's, and a short text for each figure.

Example (tests/test_report.py runs it, in quick mode):
    >>> from tyre_ring.report import build_report
    >>> out = build_report("tyre-ring-demo")          # doctest: +SKIP
    [1/10] the model, Table 1 and the modes ...
    ...
    >>> out.html                                      # doctest: +SKIP
    PosixPath('tyre-ring-demo/report.html')
"""

from __future__ import annotations

import datetime
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .._core import __version__
from ..errors import InvalidParameterError
from ..model import Tyre, presets
from .identification import _identification_section, _records_section
from .page import _CSS, _FULL, _QUICK, DEFAULT_TYRE, _Builder, _e, _key_table, _limits, _size
from .rolling import _pressure_section, _rolling_section, _sweep_section
from .rotating import _rotating_section
from .standing import _hammer_section, _measurement_section, _model_section

__all__ = ["DEFAULT_TYRE", "DemoReport", "build_report"]


@dataclass
class DemoReport:
    """What :func:`build_report` wrote.

    Attributes:
        html: the report. files: every file written (the report last), each beside it.
        seconds: wall time of the whole build, s. steps: (step, seconds) of each part.
        numbers: the headline numbers of the model (JSON-ready), keyed by name.

    Example:
        >>> report = build_report("tyre-ring-demo", quick=True)   # doctest: +SKIP
        >>> report.numbers["rolling_230kmh"]["dominant_order"]      # doctest: +SKIP
        4
        >>> report = DemoReport(html=Path("demo/report.html"), files=[Path("demo/fig1.png")], seconds=12.5)
        >>> report.html.name, report.steps, report.numbers   # steps and numbers filled by the build
        ('report.html', [], {})
    """

    html: Path
    files: list[Path]
    seconds: float
    steps: list[tuple[str, float]] = field(default_factory=list)
    numbers: dict[str, object] = field(default_factory=dict)


def build_report(
    out_dir: str | Path,
    *,
    quick: bool = False,
    tyre: Tyre | None = None,
    log: Callable[[str], object] = print,
) -> DemoReport:
    """Run the demo and write ``out_dir/report.html`` with its figures and animations beside it.

    Args:
        out_dir: the folder (created if needed; files of the same names are overwritten).
        quick: small, few-frame animations, coarse figures and sweep (for tests: a few seconds).
        tyre: the tyre (default: the embedded preset, the paper's Pirelli 175/70 R13). It is taken
            to be at 0.2 MPa, the paper's pressure.
        log: called with one progress line at a time (default: print).

    Returns:
        :class:`DemoReport` (the report, the files, the time it took, the headline numbers).

    Raises:
        InvalidParameterError: ``out_dir`` is a file, or ``tyre`` is not a Tyre.

    Example (the whole build takes several seconds even in quick mode: tests/test_report.py runs it):
        >>> out = build_report("tyre-ring-demo", quick=True)   # doctest: +SKIP
        >>> out.html                                            # doctest: +SKIP
        PosixPath('tyre-ring-demo/report.html')
        >>> import tempfile
        >>> with tempfile.NamedTemporaryFile(suffix=".html") as file:
        ...     build_report(file.name)   # a folder is wanted  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        tyre_ring.errors.InvalidParameterError: ... exists and is not a folder
    """
    started = time.perf_counter()
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"{out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    tyre = Tyre.preset(DEFAULT_TYRE) if tyre is None else tyre
    if not isinstance(tyre, Tyre):
        raise InvalidParameterError(f"tyre must be a Tyre, got {type(tyre).__name__}")
    b = _Builder(out, _QUICK if quick else _FULL, log, n_steps=10)
    _model_section(b, tyre)
    _hammer_section(b, tyre)
    _measurement_section(b, tyre)
    _identification_section(b)
    _records_section(b)
    _rolling_section(b, tyre)
    _sweep_section(b, tyre)
    _pressure_section(b, tyre)
    _rotating_section(b, tyre)
    b.step("writing report.html")
    seconds = time.perf_counter() - started
    name = tyre.name or "the tyre"
    description = presets().get(name, "")
    files = "".join(f"<li><code>{_e(p.name)}</code> ({_size(p)})</li>" for p in b.files)
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>tyre-ring demo: {_e(name)}</title><style>{_CSS}</style></head>
<body><main>
<h1>Standing waves on a rolling tyre: the ring model of Semsey (1992)</h1>
<p class="sub">{_e(name)}{" – " + _e(description) if description else ""} · tyre-ring {_e(__version__)} ·
{_e(stamp)}{" · quick mode (small animations)" if quick else ""}</p>
<nav><a href="#model">model</a><a href="#hammer">hammer hit</a><a href="#measurement">measurement</a>
<a href="#identification">identification</a><a href="#records">from the records</a>
<a href="#rolling">rolling</a><a href="#sweep">speed sweep</a>
<a href="#pressure">pressure</a><a href="#rotating">rotating ring</a><a href="#limits">limits</a></nav>
<p>Á. Semsey, <i>Experimental and numerical investigation into non-rolling tyre</i> (TU Budapest, 1992),
hammer-tested a standing Pirelli 175/70 R13 and modelled it as a ring of masses and springs. The question
for a vehicle: at what speed does the tyre start to carry a standing wave behind its contact patch, the
strong, heat-building deformation that limits its safe speed? The paper's answer: at the speed of the
waves round the tyre, about 200 km/h, and that speed can be measured on a tyre that does not roll, by
timing a hammer hit's wave to the opposite side. This report reruns the whole argument on the model and
puts the paper's numbers beside the model's.</p>
{_key_table(b)}
{"".join(b.sections)}
{_limits()}
<footer><p>Made by <code>tyre-ring demo</code> in {seconds:.1f} s. Files beside this page:</p>
<ul>{files}</ul></footer>
</main></body></html>
"""
    html_path = out / "report.html"
    html_path.write_text(page, encoding="utf-8")
    b.files.append(html_path)
    b.done()
    total = time.perf_counter() - started
    return DemoReport(html=html_path, files=b.files, seconds=total, steps=b.steps, numbers=b.numbers)
