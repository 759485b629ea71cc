"""Where the sensors sat: UFF reference nodes, node geometry (datasets 15/2411), and FRF exports."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tyre_ring as tr
from tyre_ring.errors import InvalidParameterError


def _frf(name: str, node: int, reference_node: int | None, reference: str = "hammer") -> tr.io.Record:
    f = np.linspace(0.0, 100.0, 11)
    return tr.io.Record(
        name,
        f,
        np.exp(1j * f / 10.0),
        kind="frf",
        unit="(m/s^2)/N",
        abscissa_unit="Hz",
        node=node,
        reference=reference,
        reference_node=reference_node,
    )


@pytest.mark.parametrize("binary", [False, True])
def test_uff_keeps_the_reference_node(tmp_path: Path, binary: bool) -> None:
    recs = tr.io.Records([_frf("element 9", 9, 0), _frf("element 18", 18, 36)])
    path = tmp_path / "frf.uff"
    tr.io.write_records(path, recs, binary=binary)
    back = tr.io.read_records(path)
    assert [r.reference_node for r in back] == [0, 36]
    assert [r.node for r in back] == [9, 18]
    np.testing.assert_allclose(back[1].values, recs[1].values, rtol=1e-12 if binary else 1e-6)


def test_an_unnamed_reference_at_node_zero_is_no_reference(tmp_path: Path) -> None:
    path = tmp_path / "frf.uff"
    tr.io.write_records(path, tr.io.Records([_frf("element 9", 9, None, reference="")]))
    assert tr.io.read_records(path)[0].reference_node is None


def test_real_testlab_geometry(shared_data: Path) -> None:
    g = tr.io.read_geometry(shared_data / "uff-samples" / "testlab-geometry-only.uff")
    assert g.nodes.size == 36
    assert g.nodes[0] == 1
    np.testing.assert_allclose(g.coordinates[0], [-2.4, -0.95, 0.0])
    angles = g.angles_deg([1, 2, 3, 4])
    assert angles[0] == 0.0 and np.all((angles >= 0) & (angles < 360))


def test_geometry_refusals(tmp_path: Path, shared_data: Path) -> None:
    g = tr.io.Geometry(np.array([1, 2, 3]), np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), "line.uff")
    with pytest.raises(InvalidParameterError, match="lie on a line"):
        g.angles_deg([1, 2, 3])
    with pytest.raises(InvalidParameterError, match=r"no coordinates for node\(s\) \[7\]"):
        g.angles_deg([1, 7])
    with pytest.raises(InvalidParameterError, match="no such file"):
        tr.io.read_geometry(tmp_path / "missing.uff")
    with pytest.raises(InvalidParameterError, match="no node geometry"):
        tr.io.read_geometry(shared_data / "uff-samples" / "sample_dataset58_psd.uff")


@settings(max_examples=40, deadline=None)
@given(
    whole_degrees=st.lists(st.integers(0, 359), min_size=3, max_size=8, unique=True),
    offset=st.floats(0.0, 0.5),
    tilt=st.floats(0.0, 1.5),
    centre=st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-5, 5)),
    radius=st.floats(0.2, 2.0),
)
def test_angles_round_a_tilted_offset_ring(
    whole_degrees: list[int], offset: float, tilt: float, centre: tuple[float, float, float], radius: float
) -> None:
    angles = [d + offset for d in whole_degrees]  # at least a degree apart: never collinear
    t = np.radians(angles)
    u = np.array([1.0, 0.0, 0.0])
    v = np.array([0.0, np.cos(tilt), np.sin(tilt)])
    xyz = np.asarray(centre) + radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
    g = tr.io.Geometry(np.arange(1, t.size + 1), xyz)
    got = g.angles_deg(list(range(1, t.size + 1)))
    want = np.mod(np.asarray(angles) - angles[0], 360.0)
    # the sense of rotation is the fit's choice: either way round
    flipped = np.mod(-got, 360.0)
    ok_same = np.allclose(np.mod(got - want + 180, 360) - 180, 0.0, atol=1e-6)
    ok_flip = np.allclose(np.mod(flipped - want + 180, 360) - 180, 0.0, atol=1e-6)
    assert ok_same or ok_flip, (got, want)


def test_frf_export_averages_hits_into_frfs_and_coherence() -> None:
    tyre = tr.Tyre.preset("pirelli-175-70-r13")
    run = tr.simulate(tyre, tr.Hammer(element=0, impulse=1e-2, duration=3e-4), duration=0.25)
    level = 0.01 * float(np.abs(run.acceleration).max())
    hits = [tr.measure.virtual_measurement(run, 2048.0, noise=level, seed=k) for k in range(4)]
    export = tr.measure.frf_export(hits)
    frfs = export.select(kind="frf")
    coh = export.select(kind="coherence")
    assert len(frfs) == len(coh) == 4
    assert {r.reference_node for r in export} == {0}
    assert [r.node for r in frfs] == [0, 18, 36, 54]
    assert float(frfs[0].abscissa[-1]) <= 2048.0 / 2.56
    # noise on every hit: the coherence falls below 1 somewhere, stays in [0, 1], and is high at the peaks
    c = np.asarray(coh[2].values)
    assert np.all((c >= 0.0) & (c <= 1.0 + 1e-12)) and c.min() < 0.99
    k = int(np.argmax(np.abs(frfs[2].values)))
    assert c[k] > 0.95
    # the average of noise-free hits is the one hit's FRF
    clean = [tr.measure.virtual_measurement(run, 2048.0) for _ in range(2)]
    one = tr.signal.frf(
        clean[0]["hammer force"].values,
        clean[0]["element 36"].values,
        2048.0,
        method="transient",
        n_fft=len(clean[0][0]),
    )
    two = tr.measure.frf_export(clean)["element 36"]
    np.testing.assert_allclose(two.values, np.asarray(one.h1)[: len(two)], rtol=1e-10, atol=1e-12)


def test_frf_export_refusals() -> None:
    with pytest.raises(InvalidParameterError, match="sequence of Records"):
        tr.measure.frf_export([])
    t = np.arange(8) / 100.0
    only = tr.io.Records([tr.io.Record("element 0", t, np.ones(8), unit="m/s^2")])
    with pytest.raises(InvalidParameterError, match="one force channel"):
        tr.measure.frf_export([only])
