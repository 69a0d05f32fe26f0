"""Trial records, shard rows, and a results folder read as a Parquet dataset."""

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest

from grasplab.errors import SimError
from grasplab.geometry import builtin_object
from grasplab.geometry.transforms import quat_from_axis_angle
from grasplab.hands import Grasp, barrett_hand
from grasplab.sim import GoinsProtocol, MoralesProtocol, TrialResult, read_results, simulate, summarize
from grasplab.sim.records import SHARD_COLUMNS, SHARD_SCHEMA, TRIAL_COLUMNS, empty_results, shard_table
from grasplab.sim.runner import MANIFEST

SIDE = quat_from_axis_angle([0, 1, 0], np.pi / 2)


def _record(**kw):
    base = dict(grasp_id="g", object="soda_can", hand="barrett", protocol="morales", trial=3, seed=11,
                outcome="failure", class_="C", lifted=True, displacement_m=0.01, rotation_rad=math.nan,
                n_contacts=4, n_contacts_end=0, drop_time_s=1.5, sim_time_s=1.6, steps=800, closed_q="0.1;0.2",
                noise_dx=0.001, noise_dy=-0.002, noise_dyaw=0.01, noise_friction=1.1, noise_mass=0.9,
                orientation=0.0, warnings="")
    base.update(kw)
    return TrialResult(**base)


def test_columns_schema_and_fields_agree():
    assert tuple(_record().to_dict()) == TRIAL_COLUMNS
    assert tuple(SHARD_SCHEMA.names) == SHARD_COLUMNS == (*TRIAL_COLUMNS, "version")
    assert tuple(empty_results().columns) == SHARD_COLUMNS


def test_dict_and_json_round_trips_keep_nan():
    r = _record()
    row = r.to_dict()
    assert row["class"] == "C" and "class_" not in row
    assert TrialResult.from_dict(row).same_as(r)
    text = r.to_json()
    assert json.loads(text)["rotation_rad"] is None  # NaN is null in JSON
    back = TrialResult.from_json(text)
    assert back.same_as(r) and math.isnan(back.rotation_rad)
    assert not r.same_as(dataclasses.replace(r, steps=801))


def test_values_are_checked_and_normalised():
    with pytest.raises(SimError, match="unknown outcome 'dropped'"):
        _record(outcome="dropped")
    with pytest.raises(SimError, match="class 'F'"):
        _record(class_="F")
    with pytest.raises(SimError, match="steps must be an integer"):
        _record(steps=1.5)
    with pytest.raises(SimError, match="trial must be >= 0"):
        _record(trial=-1)
    with pytest.raises(SimError, match="lacks columns"):
        TrialResult.from_dict({"grasp_id": "g"})
    # values read back from Parquet (numpy scalars, NaN for a missing class) become plain types
    r = _record(trial=np.int64(2), lifted=np.bool_(False), displacement_m=np.float64(0.5), class_=float("nan"))
    assert type(r.trial) is int and r.lifted is False and type(r.displacement_m) is float and r.class_ is None


def test_shard_rows_come_from_records_in_one_place():
    recs = [_record(), _record(grasp_id="h", outcome="infeasible", class_=None)]
    t = shard_table(recs, "grasplab 0")
    assert t.schema == SHARD_SCHEMA and t.num_rows == 2
    df = t.to_pandas()
    assert df["version"].tolist() == ["grasplab 0"] * 2
    assert TrialResult.from_dict(df.iloc[0].to_dict()).same_as(recs[0])
    assert TrialResult.from_dict(df.iloc[1].to_dict()).class_ is None


def _grasps():
    return [Grasp(f"g{i}", "soda_can", [-0.053 - 0.01 * i, 0.0, 0.06], SIDE) for i in range(2)] + [
        Grasp("inside", "soda_can", [0.0, 0.0, 0.06], SIDE)]


@pytest.mark.parametrize("protocol", [GoinsProtocol(trials=2), MoralesProtocol(trials=2, orientations=(0.0,))])
def test_results_folder_is_a_parquet_dataset(tmp_path, protocol):
    # one batch per trial pair, so that one shard holds infeasible trials only (class all None)
    s = simulate(_grasps(), barrett_hand(), builtin_object("soda_can"), tmp_path, protocol=protocol, workers=1,
                 batch_size=2, seed=3)
    assert (tmp_path / MANIFEST).exists() and not (tmp_path / "run.json").exists()
    assert s.infeasible == 2 and s.counts.excluded == 2 and s.counts.executed == 4 and s.counts.total == s.trials == 6
    mine = read_results(tmp_path)
    theirs = pd.read_parquet(tmp_path).sort_values(["grasp_id", "trial"], kind="stable").reset_index(drop=True)
    pd.testing.assert_frame_equal(mine, theirs[list(mine.columns)], check_dtype=False)
    assert len(mine) == 6 and not mine.duplicated(["grasp_id", "trial"]).any()


def test_resume_reads_and_renames_an_old_run_json(tmp_path):
    hand, obj = barrett_hand(), builtin_object("soda_can")
    gs = _grasps()[:2]
    full = simulate(gs, hand, obj, tmp_path / "full", trials=2, workers=1, batch_size=2, seed=4)
    part = tmp_path / "part"
    simulate(gs[:1], hand, obj, part, trials=2, workers=1, batch_size=2, seed=4)
    (part / MANIFEST).rename(part / "run.json")  # a folder written before the metadata was renamed
    with pytest.raises(SimError, match="different run"):
        simulate(gs, hand, obj, part, trials=2, workers=1, seed=5, resume=True)
    res = simulate(gs, hand, obj, part, trials=2, workers=1, batch_size=2, seed=4, resume=True)
    assert res.new_trials == 2 and res.trials == 4
    assert (part / MANIFEST).exists() and not (part / "run.json").exists()
    pd.testing.assert_frame_equal(read_results(tmp_path / "full"), read_results(part))
    assert summarize(part, GoinsProtocol()).success_rate == full.success_rate
