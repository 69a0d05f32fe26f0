"""compute_grasp_metrics: autograsp + the twelve metrics on a grasp table."""

import numpy as np
import pandas as pd
import pytest

from grasplab.geometry import builtin_object
from grasplab.geometry.transforms import quat_from_axis_angle
from grasplab.hands import Grasp, barrett_hand, write_grasps
from grasplab.metrics import METRIC_NAMES, PerturbationModel, metric_info, robust_column_names
from grasplab.grasps import compute_grasp_metrics, metrics_summary, run_metrics

SIDE = quat_from_axis_angle([0, 1, 0], np.pi / 2)


def _grasps():
    gs = [Grasp("power", "soda_can", [-0.053, 0.0, 0.06], SIDE),
          Grasp("far", "soda_can", [-0.3, 0.0, 0.06], SIDE),
          Grasp("inside", "soda_can", [0.0, 0.0, 0.06], SIDE)]
    gs += [Grasp(f"g{i}", "soda_can", [-0.055 - 0.001 * i, 0.001 * i, 0.045 + 0.006 * i], SIDE, spread=0.04 * i)
           for i in range(6)]
    return gs


@pytest.fixture(scope="module")
def table():
    return compute_grasp_metrics(_grasps(), barrett_hand(), builtin_object("soda_can"))


def test_columns_and_ranges_of_table_1(table):
    assert list(table.columns[-14:]) == [*METRIC_NAMES, "metrics_reason", "metrics_warning"]
    ok = table[table.metrics_reason == ""]
    assert len(ok) >= 4 and "power" in set(ok.grasp_id)
    for name in METRIC_NAMES:
        info = metric_info(name)
        v = ok[name].to_numpy()
        assert np.isfinite(v).all(), name
        assert (v >= info.low - 1e-9).all() and (v <= info.high + 1e-9).all(), (name, v)


def test_no_contact_and_infeasible_rows_are_nan_with_a_reason(table):
    far = table[table.grasp_id == "far"].iloc[0]
    inside = table[table.grasp_id == "inside"].iloc[0]
    assert far.metrics_reason == "no contacts"
    assert inside.metrics_reason.startswith("infeasible")
    for row in (far, inside):
        assert np.isnan(row[list(METRIC_NAMES)].to_numpy(dtype=float)).all()
    s = metrics_summary(table)
    assert s.n_no_contact == 1 and s.n_infeasible == 1 and s.n_error == 0 and s.n_complete == 7 and s.n_grasps == len(table)


def test_one_bad_grasp_does_not_stop_the_table():
    gs = _grasps()[:2] + [Grasp("bad_spread", "soda_can", [-0.053, 0.0, 0.06], SIDE, spread=5.0)]
    t = compute_grasp_metrics(gs, barrett_hand(), builtin_object("soda_can"))
    assert t.metrics_reason.iloc[2].startswith("error") and "spread" in t.metrics_reason.iloc[2]
    assert t.metrics_reason.iloc[0] == "" and metrics_summary(t).n_error == 1


def test_robust_columns_are_deterministic_and_independent_of_row_order():
    hand, can = barrett_hand(), builtin_object("soda_can")
    gs = _grasps()[:4]
    model = PerturbationModel(n_samples=4)
    a = compute_grasp_metrics(gs, hand, can, robust=model, rng=np.random.default_rng(7))
    b = compute_grasp_metrics(gs[::-1], hand, can, robust=model, rng=np.random.default_rng(7))
    cols = list(robust_column_names())
    assert set(cols) <= set(a.columns)
    pd.testing.assert_frame_equal(a.set_index("grasp_id").loc[[g.id for g in gs], cols],
                                  b.set_index("grasp_id").loc[[g.id for g in gs], cols])
    power = a[a.grasp_id == "power"].iloc[0]
    assert np.isfinite(power["epsilon_mean"]) and power["skewness_std"] >= 0


def test_run_metrics_reads_and_writes_tables(tmp_path):
    src = write_grasps(_grasps()[:3], tmp_path / "grasps.csv")
    s = run_metrics(src, "barrett", "soda_can", tmp_path / "out.csv")
    out = pd.read_csv(tmp_path / "out.csv", keep_default_na=False, na_values=[""])
    assert len(out) == 3 and s.n_no_contact == 1 and s.n_infeasible == 1 and s.n_complete == 1
    assert set(METRIC_NAMES) <= set(out.columns)
