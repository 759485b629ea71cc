"""Shared fixtures: the preset tyre, random rings, the shared measurement data."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import tyre_ring as tr

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.fixture
def preset() -> tr.Tyre:
    return tr.Tyre.preset("pirelli-175-70-r13")


@pytest.fixture
def shared_data() -> Path:
    if not DATA.is_dir():
        pytest.skip(f"the shared measurement data is not at {DATA}")
    return DATA


def random_ring(seed: int, n: int = 16, s_b: float = 40.0) -> tr.Tyre:
    """A non-uniform damped ring with bending, parameters scattered ±30 % round the preset's."""
    rng = np.random.default_rng(seed)
    base = tr.Tyre.preset("pirelli-175-70-r13")

    def scatter(value: float) -> np.ndarray:
        return value * rng.uniform(0.7, 1.3, n)

    return tr.Tyre(
        n_elements=n,
        diameter=0.6,
        mass=scatter(0.05),
        s_f=scatter(float(base.s_f)),
        d_f=scatter(float(base.d_f)),
        s_n=scatter(float(base.s_n)),
        d_n=scatter(float(base.d_n)),
        s_b=s_b,
    )
