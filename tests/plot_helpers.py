"""Fixtures the figure and the animation tests share (imported by test_plot and test_animate, each
module getting its own): the paper's tyre and a short hammer run with snapshots and records."""

from __future__ import annotations

import pytest

import tyre_ring as tr


@pytest.fixture(scope="module")
def tyre() -> tr.Tyre:
    return tr.Tyre.preset("pirelli-175-70-r13")


@pytest.fixture(scope="module")
def hit_run(tyre: tr.Tyre) -> tr.Run:
    """A short hammer run with snapshots (the fronts meet at ~17 ms)."""
    return tr.simulate(tyre, tr.Hammer(), duration=0.024, snapshot_every=20, record_every=2)
