"""The demo report end to end (quick mode): report.html, every figure and animation it names, none
blank, the paper's numbers beside the model's; and the page rendered in a real browser."""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from conftest import _chromium
from tyre_ring.cli import main


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """`tyre-ring demo --quick` once for the module: (output folder, what it printed: stdout, then the
    progress on stderr)."""
    out = tmp_path_factory.mktemp("demo") / "report"
    buf, progress = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(progress):
        code = main(["demo", "--out", str(out), "--quick"])
    assert code == 0
    return out, buf.getvalue() + "\n--- stderr ---\n" + progress.getvalue()


def non_blank(path: Path) -> tuple[float, float]:
    with Image.open(path) as im:
        pixels = np.asarray(im.convert("L"), dtype=np.float64)
    return float(np.mean(pixels < 245)), float(pixels.std())


def test_demo_writes_the_report_and_says_where(demo: tuple[Path, str]) -> None:
    out, printed = demo
    html = out / "report.html"
    assert html.is_file()
    stdout, progress = printed.split("\n--- stderr ---\n")
    assert f"report: {html.resolve()}" in stdout.splitlines()  # the result on stdout
    assert re.search(r"\[1/10\] .*\n(.*\n)*\[10/10\] writing report.html", progress)  # progress on stderr
    assert "[1/10]" not in stdout
    page = html.read_text(encoding="utf-8")
    # the paper's numbers beside the model's, and the story's sections
    for text in ("14–17 ms", "about 200 km/h", "196.3 km/h", "like the 4th mode", "order 4"):
        assert text in page
    for anchor in (
        "model",
        "hammer",
        "measurement",
        "identification",
        "records",
        "rolling",
        "sweep",
        "pressure",
        "rotating",
    ):
        assert f'id="{anchor}"' in page
    assert "Without the delay" in page and "With the measured delay" in page
    assert "rotating_rolling.png" in page and "Rolling for real" in page


def test_every_image_the_report_names_exists_and_is_not_blank(demo: tuple[Path, str]) -> None:
    out, _ = demo
    page = (out / "report.html").read_text(encoding="utf-8")
    names = re.findall(r'<img src="([^"]+)"', page)
    pngs = [n for n in names if n.endswith(".png")]
    gifs = [n for n in names if n.endswith(".gif")]
    assert len(pngs) >= 12 and {"hammer_hit.gif", "rolling_150kmh.gif", "rolling_230kmh.gif"} <= set(gifs)
    for name in names:
        path = out / name
        assert path.is_file(), name
        frac, std = non_blank(path)
        assert frac > 0.01 and std > 5, name
    for name in gifs:
        with Image.open(out / name) as im:
            assert im.n_frames > 1, name
            im.seek(im.n_frames - 1)
            last = np.asarray(im.convert("L"), dtype=np.float64)
        assert np.mean(last < 200) > 0.01, name  # the last frame shows the ring too


def test_the_report_renders_in_a_browser(demo: tuple[Path, str], tmp_path: Path) -> None:
    browser = _chromium()
    if browser is None:
        pytest.skip("no Chromium on the PATH (scripts/test installs it when run as root with apt-get)")
    out, _ = demo
    shot = tmp_path / "report.png"
    done = subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
         "--window-size=1100,2400", f"--screenshot={shot}", (out / "report.html").resolve().as_uri()],
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert done.returncode == 0 and shot.is_file(), done.stderr[-2000:]
    with Image.open(shot) as im:
        assert im.size == (1100, 2400)
        rgb = np.asarray(im.convert("RGB"), dtype=np.float64)
    grey = rgb.mean(axis=2)
    # text and tables: not a blank or an error page
    assert np.mean(grey < 200) > 0.02 and grey.std() > 20
    # the figures were loaded and drawn: saturated colour (the model's blue, the paper's orange) in the
    # lower half, where there is no coloured text
    saturation = rgb.max(axis=2) - rgb.min(axis=2)
    assert np.mean(saturation[1400:] > 80) > 0.001  # 0.0001 when the images are missing
