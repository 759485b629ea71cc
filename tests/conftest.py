"""Shared fixtures: the preset tyre, random rings, the shared measurement data; what CI must have.

Under ``CI=true`` the real data, Chromium and ffmpeg are required: a test that needs one that is
missing FAILS (``need``), and the session stops at once with the list of what is missing, so that a
green CI run always means the real-data and browser tests ran. Locally they skip, with the reason.
Hypothesis runs the ``ci`` profile there (derandomised, no deadline, the failing example printed).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import tyre_ring as tr

#: the real measurement data (not part of the repository); TYRE_RING_DATA overrides the place
DATA = Path(
    os.environ.get("TYRE_RING_DATA") or Path(__file__).resolve().parents[1].parent / "shared" / "data"
)

#: the MIT-licensed UFF and FRF samples, kept in the repository (tests/data/uff-samples/README.md)
UFF_SAMPLES = Path(__file__).resolve().parent / "data" / "uff-samples"

#: true on CI: what CI must have is required there, not skipped
IN_CI = os.environ.get("CI", "").strip().lower() in ("1", "true", "yes")

settings.register_profile(
    "ci", derandomize=True, deadline=None, print_blob=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if IN_CI else os.environ.get("HYPOTHESIS_PROFILE", "dev"))


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def missing(what: str) -> str | None:
    """Why ``what`` ("data", "chromium" or "ffmpeg") is not available here, or None if it is."""
    if what == "data":
        return None if DATA.is_dir() else f"the shared measurement data is not at {DATA} (set TYRE_RING_DATA)"
    if what == "chromium":
        return (
            None if _chromium() else "no Chromium on the PATH (scripts/test installs it as root with apt-get)"
        )
    if what == "ffmpeg":
        return None if shutil.which("ffmpeg") else "ffmpeg is not on the PATH"
    raise ValueError(f"unknown requirement {what!r}")


def need(*what: str) -> None:
    """Skip the calling test (locally) or fail it (under CI=true) unless each of ``what`` is here."""
    reasons = [r for r in (missing(w) for w in what) if r is not None]
    if not reasons:
        return
    if IN_CI:
        pytest.fail("CI requires it: " + "; ".join(reasons), pytrace=False)
    pytest.skip("; ".join(reasons))


def pytest_sessionstart(session: pytest.Session) -> None:
    # on CI a missing requirement fails the run even where a test file skips on its own
    if IN_CI:
        reasons = [r for r in (missing(w) for w in ("data", "chromium", "ffmpeg")) if r is not None]
        if reasons:
            pytest.exit("CI=true requires: " + "; ".join(reasons), returncode=1)


@pytest.fixture
def preset() -> tr.Tyre:
    return tr.Tyre.preset("pirelli-175-70-r13")


@pytest.fixture
def shared_data() -> Path:
    need("data")
    return DATA


def scattered_ring(
    seed: int,
    n: int,
    spread: float,
    *,
    mass: float,
    s_f: float,
    d_f: float,
    s_n: float,
    d_n: float,
    s_b: float,
) -> tr.Tyre:
    """A non-uniform ring (D = 0.6 m): each element's mass, s_f, d_f and each link's s_n, d_n the value
    given times a factor drawn uniformly in 1 ± spread (in that order, from ``seed``)."""
    rng = np.random.default_rng(seed)

    def scatter(value: float) -> np.ndarray:
        return value * rng.uniform(1.0 - spread, 1.0 + spread, n)

    return tr.Tyre(
        n_elements=n,
        diameter=0.6,
        mass=scatter(mass),
        s_f=scatter(s_f),
        d_f=scatter(d_f),
        s_n=scatter(s_n),
        d_n=scatter(d_n),
        s_b=s_b,
    )


def random_ring(seed: int, n: int = 16, s_b: float = 40.0) -> tr.Tyre:
    """A non-uniform damped ring with bending, parameters scattered ±30 % round the preset's."""
    base = tr.Tyre.preset("pirelli-175-70-r13")
    return scattered_ring(
        seed,
        n,
        0.3,
        mass=0.05,
        s_f=float(base.s_f),
        d_f=float(base.d_f),
        s_n=float(base.s_n),
        d_n=float(base.d_n),
        s_b=s_b,
    )
