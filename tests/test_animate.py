"""Ring animations: exactly the frames asked for (read back with Pillow), distinct frames, MP4 or a
clear error without ffmpeg, bad input refused."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import plot_helpers
import tyre_ring as tr
from tyre_ring import animate
from tyre_ring.errors import InvalidParameterError

# the fixtures this module shares with test_plot (each module gets its own)
tyre = plot_helpers.tyre
hit_run = plot_helpers.hit_run

SIZE = 120  # small frames keep the tests fast


def gif_frames(path: Path) -> tuple[int, tuple[int, int], list[int]]:
    with Image.open(path) as im:
        durations = []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(int(im.info["duration"]))
        return im.n_frames, im.size, durations


def test_gif_has_exactly_the_frames_asked_for(hit_run: tr.Run, tmp_path: Path) -> None:
    out = animate.ring(hit_run, tmp_path / "hit.gif", fps=10, duration_s=1.7, size_px=SIZE)
    n, size, durations = gif_frames(out.path)
    assert out.n_frames == n == 17
    assert size == (SIZE, SIZE) == (out.width_px, out.height_px)
    assert durations == [100] * 17


def test_gif_one_frame_per_snapshot_and_every(hit_run: tr.Run, tmp_path: Path) -> None:
    n_snap = hit_run.snapshots.shape[0]
    out = animate.ring(hit_run, tmp_path / "all.gif", size_px=SIZE)
    assert gif_frames(out.path)[0] == n_snap
    out = animate.ring(hit_run, tmp_path / "half.gif", every=3, size_px=SIZE)
    assert gif_frames(out.path)[0] == len(range(0, n_snap, 3))


def test_frames_differ_and_show_the_ring(hit_run: tr.Run, tmp_path: Path) -> None:
    out = animate.ring(hit_run, tmp_path / "hit.gif", size_px=200)
    with Image.open(out.path) as im:
        im.seek(1)
        first = np.asarray(im.convert("L"), dtype=np.float64)
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("L"), dtype=np.float64)
    assert np.mean(first < 200) > 0.01  # the ring, the rim, the text: not a blank frame
    assert np.mean(np.abs(first - last) > 30) > 0.001  # the ring moved


def test_eigenmode_and_rolling_array(tyre: tr.Tyre, tmp_path: Path) -> None:
    run = tr.simulate(tyre, tr.ModeShape(order=4), duration=0.0074, snapshot_every=37, record_every=1000)
    out = animate.ring(run, tmp_path / "mode.gif", fps=12, duration_s=1.0, size_px=SIZE)
    assert gif_frames(out.path)[0] == 12
    theta = 2 * np.pi * np.arange(72) / 72
    snaps = np.array([1e-3 * np.cos(4 * theta + 0.2 * k) for k in range(9)])
    out = animate.ring(
        snaps,
        tmp_path / "roll.gif",
        tyre=tyre,
        snapshot_t=np.arange(9) * 1e-3,
        speed_kmh=230.0,
        contact_angle_deg=180.0,
        zero_angle_deg=-270.0,
        rotation="ccw",
        size_px=SIZE,
    )
    assert gif_frames(out.path)[0] == 9


def test_frame_plan_interpolates_between_the_thinned_snapshots() -> None:
    t, lo, hi, w = animate.frame_plan(np.arange(7) * 0.5, fps=4.0, duration_s=1.0, every=3)
    np.testing.assert_allclose(t, np.linspace(0.0, 3.0, 4))
    assert lo.tolist() == [0, 0, 3, 6] and hi.tolist() == [3, 3, 6, 6]
    np.testing.assert_allclose(w, [0.0, 2 / 3, 1 / 3, 0.0])


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not on the PATH")
def test_mp4_has_the_frames_asked_for(hit_run: tr.Run, tmp_path: Path) -> None:
    out = animate.ring(hit_run, tmp_path / "hit.mp4", fps=10, duration_s=1.2, size_px=SIZE)
    assert out.n_frames == 12 and out.path.stat().st_size > 0
    ffprobe = shutil.which("ffprobe")
    if ffprobe:
        counted = subprocess.run(
            [ffprobe, "-v", "error", "-count_frames", "-select_streams", "v:0",
             "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", str(out.path)],
            capture_output=True, text=True, check=True,
        ).stdout.strip()  # fmt: skip
        assert int(counted) == 12


def test_mp4_without_ffmpeg_is_a_clear_error(
    hit_run: tr.Run, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(animate.shutil, "which", lambda name: None)
    with pytest.raises(InvalidParameterError, match="MP4 needs ffmpeg on the PATH"):
        animate.ring(hit_run, tmp_path / "hit.mp4", size_px=SIZE)
    assert not (tmp_path / "hit.mp4").exists()


def test_bad_input(tyre: tr.Tyre, hit_run: tr.Run, tmp_path: Path) -> None:
    no_snapshots = tr.simulate(tyre, tr.Hammer(), duration=0.002)
    cases = [
        ((no_snapshots, tmp_path / "a.gif"), {}, "snapshot_every"),
        ((hit_run, tmp_path / "a.avi"), {}, "ending in .gif or .mp4"),
        ((hit_run, tmp_path / "a.gif"), {"every": 0}, "every"),
        ((hit_run, tmp_path / "a.gif"), {"fps": -1.0}, "fps"),
        ((hit_run, tmp_path / "a.gif"), {"duration_s": 0.0}, "duration_s"),
        ((hit_run, tmp_path / "a.gif"), {"size_px": 10}, "size_px"),
        ((np.zeros((3, 72)), tmp_path / "a.gif"), {}, "snapshot_t"),
        ((np.zeros((3, 72)), tmp_path / "a.gif"), {"snapshot_t": [0, 1, 1]}, "increase"),
        ((np.zeros((3, 71)), tmp_path / "a.gif"), {"snapshot_t": [0, 1, 2], "tyre": tyre}, "71 elements"),
        ((np.zeros(72), tmp_path / "a.gif"), {"snapshot_t": [0.0]}, "shape"),
        (("ring", tmp_path / "a.gif"), {}, "Run or an array"),
    ]
    for args, kwargs, match in cases:
        with pytest.raises(InvalidParameterError, match=match):
            animate.ring(*args, **kwargs)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def roll_run(tyre: tr.Tyre) -> tr.Run:
    """230 km/h, the force footprint, 8 snapshots over the last 70 ms of 0.2 s."""
    return tr.simulate(
        tyre, tr.MovingLoad(230 / 3.6, mode="force"), duration=0.2, snapshot_every=500, record_every=10_000
    )


def test_rolling_run_in_the_load_frame(tyre: tr.Tyre, roll_run: tr.Run, tmp_path: Path) -> None:
    wave = tr.steady_wave(tyre, 230 / 3.6)
    out = animate.ring(roll_run, tmp_path / "roll.gif", size_px=200, steady_profile=wave.profile)
    n, size, _ = gif_frames(out.path)
    assert n == out.n_frames == roll_run.snapshots.shape[0] and size == (200, 200)
    with Image.open(out.path) as im:
        im.seek(n - 2)
        a = np.asarray(im.convert("L"), dtype=np.float64)
        im.seek(n - 1)
        b = np.asarray(im.convert("L"), dtype=np.float64)
    assert np.mean(b < 200) > 0.01
    # the steady wave stands still in the load frame: the last two frames differ only in the tread
    # dots, the clock and the progress bar, far less than in the ground frame
    g = animate.ring(roll_run, tmp_path / "ground.gif", size_px=200, view="ground")
    with Image.open(g.path) as im:
        im.seek(n - 2)
        ga = np.asarray(im.convert("L"), dtype=np.float64)
        im.seek(n - 1)
        gb = np.asarray(im.convert("L"), dtype=np.float64)
    assert np.mean(np.abs(a - b) > 30) < 0.5 * np.mean(np.abs(ga - gb) > 30)


def test_rolling_options_are_checked(
    tyre: tr.Tyre, hit_run: tr.Run, roll_run: tr.Run, tmp_path: Path
) -> None:
    with pytest.raises(InvalidParameterError, match="view must be"):
        animate.ring(roll_run, tmp_path / "a.gif", view="side", size_px=SIZE)
    with pytest.raises(InvalidParameterError, match="rolling run"):
        animate.ring(hit_run, tmp_path / "a.gif", view="load", size_px=SIZE)
    with pytest.raises(InvalidParameterError, match="steady_profile must be 72"):
        animate.ring(roll_run, tmp_path / "a.gif", steady_profile=np.zeros(5), size_px=SIZE)
    with pytest.raises(InvalidParameterError, match="load view"):
        animate.ring(roll_run, tmp_path / "a.gif", view="ground", steady_profile=np.zeros(72), size_px=SIZE)
