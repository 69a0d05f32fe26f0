"""The YCB mug scan (tests/data/ycb/025_mug, metres, +z up) loads, samples grasps and simulates.

A textured scan is the case CAD meshes do not cover: texture seams, zero-thickness fins, a
handle that a convex hull would fill. See the folder's README for the source and licence.
"""

import warnings
from pathlib import Path

import numpy as np
import pytest

MUG = Path(__file__).resolve().parents[1] / "data" / "ycb" / "025_mug" / "025_mug.obj"
MUG_MASS = 0.118  # kg, as the YCB set lists it


def _load(**kwargs):
    from grasplab.geometry import GeometryWarning, load_object

    with warnings.catch_warnings():
        warnings.simplefilter("error", GeometryWarning)  # a clean load: no "not watertight" or units notice
        return load_object(MUG, mass=MUG_MASS, **kwargs)


def test_ycb_mug_loads_as_one_closed_body_in_metres_z_up():
    mug = _load(decomposition="hull")
    assert mug.name == "025_mug" and mug.notes == ()
    assert mug.n_bodies == 1 and mug.mesh.is_watertight
    assert mug.mesh.volume == pytest.approx(138.1e-6, rel=1e-3)  # ceramic, not the hull's 525 cm^3
    assert mug.extents == pytest.approx([0.117, 0.093, 0.081], abs=1e-3)
    # +z up as scanned: the rest pose only drops the lowest point (0.5 mm below z = 0) on the table
    assert mug.rest_quat == pytest.approx([1.0, 0.0, 0.0, 0.0])
    assert mug.rest_pos[2] == pytest.approx(0.000532, abs=1e-6)
    assert mug.mass == MUG_MASS and 0.0 < mug.com[2] < 0.04  # the heavy bottom keeps the com low


@pytest.mark.slow
def test_ycb_mug_samples_and_simulates_with_the_default_decomposition(tmp_path, monkeypatch):
    pytest.importorskip("coacd")
    from grasplab.geometry import DEFAULT_DECOMPOSITION
    from grasplab.grasps import sample_grasps
    from grasplab.hands import barrett_hand
    from grasplab.sim import OUTCOMES, read_results, simulate

    monkeypatch.setenv("GRASPLAB_CACHE", str(tmp_path / "cache"))  # CoACD runs, no earlier result
    mug = _load()
    assert DEFAULT_DECOMPOSITION == "coacd" and len(mug.parts) > 1  # the handle is not filled
    hand = barrett_hand()
    grasps = sample_grasps(mug, hand, 4, seed=0)
    assert [g.id for g in grasps] == [f"025_mug-{k}" for k in range(4)]
    summary = simulate(grasps, hand, mug, tmp_path / "trials", trials=2, workers=1, seed=0)
    rows = read_results(tmp_path / "trials")
    assert len(rows) == summary.trials == 8
    assert set(rows["outcome"]) <= set(OUTCOMES)
    assert summary.success + summary.failure + summary.infeasible + summary.sim_error == 8
    assert (rows["n_contacts"] > 0).any()  # the hand reaches the scanned surface
    assert np.isfinite(summary.success_rate) or summary.success + summary.failure == 0
