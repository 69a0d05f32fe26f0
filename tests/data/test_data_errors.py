"""Every kind of bad experience table raises DataError naming file, column, row and what is valid.

Rows in messages are 1-based data rows (the header is not counted).
"""

import re

import numpy as np
import pandas as pd
import pytest

from grasplab.data import experience_from_frame, load_experience
from grasplab.errors import DataError

HEADER = "grasp_id,finger_spread,grasp_energy,success_rate\n"


def _raises(path_or_frame, *fragments, **spec) -> str:
    """Load, expect DataError, check each fragment is in the message (literally); return it."""
    load = load_experience if not isinstance(path_or_frame, pd.DataFrame) else experience_from_frame
    with pytest.raises(DataError) as info:
        load(path_or_frame, **spec)
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    return message


def test_missing_feature_column_lists_available(write_csv, small_frame):
    path = write_csv(HEADER + "a,0.1,1,0.9\nb,0.2,2,0.1\n", "exp.csv")
    _raises(path, str(path), "column not found: 'finger spread' (features)",
            "available columns: 'grasp_id', 'finger_spread', 'grasp_energy', 'success_rate'",
            features=["finger spread"])
    _raises(small_frame, "columns not found: 'nope' (features), 'zip' (features)", features=["nope", "zip"])


def test_missing_outcome_group_and_id_columns(small_frame):
    _raises(small_frame, "column not found: 'rate' (outcome)", "available columns:", outcome="rate")
    _raises(small_frame, "column not found: 'obj' (group)", group="obj")
    _raises(small_frame, "column not found: 'id' (id_column)", id_column="id")


def test_non_numeric_feature_cells_show_rows_and_values(write_csv):
    path = write_csv(HEADER + "a,0.1,1,0.9\nb,0.2,2,0.1\nc,abc,3,0.9\nd,0.4,4,0.2\ne,n/a?,5,1\n", "exp.csv")
    for spec in ({}, {"features": ["finger_spread", "grasp_energy"]}):
        _raises(path, f"{path}: column 'finger_spread' (feature) must hold numbers; 2 cells are not numbers: "
                "row 3: 'abc', row 5: 'n/a?'", **spec)


def test_metric_column_of_words_is_an_error_not_a_category():
    df = pd.DataFrame({"finger_spread": ["wide", "narrow"], "x": [1.0, 2.0], "success_rate": [1.0, 0.0]})
    _raises(df, "column 'finger_spread' (feature) must hold numbers", "row 1: 'wide', row 2: 'narrow'",
            features=["finger_spread", "x"])


def test_nan_and_inf_features_list_count_columns_and_rows(write_csv):
    path = write_csv(HEADER + "a,,1,0.9\nb,0.2,inf,0.1\nc,0.3,3,0.9\nd,NaN,-inf,0.2\n", "exp.csv")
    _raises(path, f"{path}: 3 rows have missing or non-finite values (empty cell, NaN or inf): "
            "column 'finger_spread': rows 1, 4; column 'grasp_energy': rows 2, 4",
            "pass drop_missing=True")


def test_missing_outcome_and_group(small_frame):
    df = small_frame.copy()
    df.loc[2, "success_rate"] = np.nan
    df.loc[3, "object"] = None
    _raises(df, "2 rows have missing", "column 'object' (group): row 4",
            "outcome (success-rate column 'success_rate': empty or non-finite): row 3",
            outcome="success_rate", group="object")


def test_trial_columns_only_hold_0_1_or_empty(write_csv):
    path = write_csv("grasp_id,x,trial_1,trial_2\na,0.1,1,0\nb,0.2,2,1\nc,0.3,yes,1\n", "exp.csv")
    _raises(path, f"{path}: column 'trial_1' (trial outcome) must hold 0 (failure), 1 (success) or be empty "
            "(trial not run); 2 cells hold other values: row 2: '2', row 3: 'yes'")


def test_grasp_with_no_trial_run_is_missing(write_csv):
    path = write_csv("grasp_id,x,trial_1,trial_2\na,0.1,1,0\nb,0.2,,\nc,0.3,1,1\n", "exp.csv")
    _raises(path, "outcome (per-trial columns 'trial_1', 'trial_2': no trial run): row 2")
    assert load_experience(path, drop_missing=True).ids.tolist() == ["a", "c"]


def test_rate_outside_0_1(write_csv):
    path = write_csv(HEADER + "a,0.1,1,90\nb,0.2,2,10\nc,0.3,3,1.0\n", "exp.csv")
    _raises(path, f"{path}: column 'success_rate' (success rate) must be in [0, 1]; 2 values outside: "
            "row 1: 90, row 2: 10 (percentages? divide by 100)")
    _raises(pd.DataFrame({"x": [1.0, 2.0], "success_rate": [-0.1, 0.5]}), "row 1: -0.1")


def test_non_numeric_rate(write_csv):
    path = write_csv(HEADER + "a,0.1,1,high\nb,0.2,2,0.1\n", "exp.csv")
    _raises(path, "column 'success_rate' (success rate) must hold numbers", "row 1: 'high'")


def test_successes_exceed_trials(small_frame):
    df = small_frame.drop(columns="success_rate")
    df.loc[4, "successes"] = 12
    _raises(df, "columns 'successes' and 'trials': successes exceed trials in row 5: 12 > 10",
            "need 0 <= successes <= trials")


def test_counts_must_be_whole_non_negative(small_frame):
    df = small_frame.drop(columns="success_rate")
    df["successes"] = df["successes"].astype(float)
    df.loc[1, "successes"] = 2.5
    df.loc[2, "successes"] = -1
    _raises(df, "column 'successes' (success count) must hold whole numbers >= 0; 2 cells do not: "
            "row 2: 2.5, row 3: -1")


def test_rate_disagreeing_with_counts(small_frame):
    df = small_frame.copy()
    df.loc[0, "success_rate"] = 0.7
    _raises(df, "column 'success_rate' disagrees with 'successes' / 'trials' in row 1: 0.7 vs 9/10",
            "outcome='success_rate' alone")


def test_single_class_says_counts_and_threshold(small_frame):
    df = small_frame.assign(success_rate=1.0).drop(columns=["successes", "trials"])
    _raises(df, "<frame>: only one class after labelling: 6 good and 0 bad at threshold 0.8 "
            "(good = success rate >= threshold)", "pass another threshold=")


def test_duplicate_ids_are_listed_with_rows(write_csv):
    path = write_csv(HEADER + "a,0.1,1,0.9\nb,0.2,2,0.1\na,0.3,3,0.9\nc,0.3,3,0.9\nb,0.3,3,0.9\n", "exp.csv")
    _raises(path, f"{path}: column 'grasp_id': duplicate grasp ids: 'a' (rows 1, 3), 'b' (rows 2, 5)",
            "pass per_trial_rows=")


def test_empty_ids(write_csv):
    path = write_csv(HEADER + "a,0.1,1,0.9\n,0.2,2,0.1\n", "exp.csv")
    _raises(path, "column 'grasp_id' (grasp id) is empty in row 2")


def test_empty_table_and_no_features(small_frame):
    _raises(small_frame.iloc[:0], "<frame>: empty table: 0 data rows")
    only = small_frame[["grasp_id", "object", "success_rate"]]
    _raises(only, "no feature columns: features='auto' found no numeric column", "pass features=[")
    _raises(small_frame, "no feature columns: features=[] is empty", features=[])


def test_no_outcome_found_names_the_options(small_frame):
    df = small_frame.drop(columns=["success_rate", "successes"])
    message = _raises(df, "no outcome columns found: expected 'success_rate', or 'successes' and 'trials', "
                      "or per-trial columns 'trial_1'")
    for option in ("outcome=", "successes=", "n_trials=", "trials=[", "per_trial_rows="):
        assert option in message


def test_auto_mode_catches_a_typo_in_a_number_column(small_frame):
    df = small_frame.astype({"grasp_energy": object})
    df.loc[3, "grasp_energy"] = "0,5"
    _raises(df, "column 'grasp_energy' (feature) must hold numbers; 1 cells are not numbers: row 4: '0,5'")


def test_per_trial_rows_features_must_repeat(write_csv):
    path = write_csv("grasp_id,spread,held\ng1,0.1,1\ng1,0.2,0\ng2,0.5,1\n", "exp.csv")
    _raises(path, f"{path}: per_trial_rows: column 'spread' differs between the trial rows of grasp 'g1' "
            "(row 1: 0.1, row 2: 0.2)", per_trial_rows="held", features=["spread"])
    _raises(path, "no feature columns: every numeric column varies between the trial rows", per_trial_rows="held")


def test_per_trial_rows_group_must_repeat(write_csv):
    path = write_csv("grasp_id,obj,spread,held\ng1,mug,0.1,1\ng2,can,0.5,1\ng1,can,0.1,0\n", "exp.csv")
    _raises(path, "column 'obj' differs between the trial rows of grasp 'g1' (row 1: 'mug', row 3: 'can')",
            per_trial_rows="held", group="obj")


def test_per_trial_rows_needs_an_id_column(small_frame):
    df = small_frame.drop(columns="grasp_id").assign(held=1)
    _raises(df, "per_trial_rows needs an id column", "pass id_column=", per_trial_rows="held")


@pytest.mark.parametrize("spec, fragment", [
    (dict(outcome="success_rate", trials=["t1"]), "outcome options outcome, trials conflict"),
    (dict(successes="successes"), "successes and n_trials go together"),
    (dict(per_trial_rows="x", outcome="success_rate"), "conflict"),
    (dict(features="finger_spread"), "write ['finger_spread'] for one column"),
    (dict(trials="trial_1"), "list of column names"),
    (dict(trials=[]), "at least one per-trial column"),
    (dict(threshold=1.5), "option threshold must be <= 1.0, got 1.5"),
    (dict(threshold=0), "option threshold"),
    (dict(drop_missing="yes"), "drop_missing: must be True or False"),
    (dict(group=3), "option group: expected a column name"),
    (dict(feature=["x"]), "unknown experience-table option(s) 'feature'; valid: features, outcome"),
])
def test_bad_options(small_frame, spec, fragment):
    _raises(small_frame, fragment, **spec)


def test_feature_may_not_be_the_outcome(small_frame):
    _raises(small_frame, "feature columns 'success_rate' are also the id, group or outcome columns",
            features=["finger_spread", "success_rate"])


def test_drop_missing_cannot_drop_everything(small_frame):
    df = small_frame.assign(finger_spread=np.nan)
    _raises(df, "every row has missing or non-finite values", features=["finger_spread"], drop_missing=True)


def test_one_hot_name_collision(small_frame):
    df = small_frame.assign(**{"grasp_type=power": 1.0})
    _raises(df, "feature names collide after one-hot encoding: 'grasp_type=power'",
            features=["grasp_type", "grasp_type=power"])


def test_rows_are_data_rows_not_file_lines(write_csv):
    # Data row 2 is on file line 3: the message counts data rows, as documented.
    path = write_csv(HEADER + "a,0.1,1,0.9\nb,x,2,0.1\n", "exp.csv")
    message = _raises(path, "row 2: 'x'")
    assert not re.search(r"row 3\b", message)
