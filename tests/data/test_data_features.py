"""features='auto' never takes an identifier: columns named like one, or counters, are left out with a notice."""

import numpy as np
import pandas as pd
import pytest

from grasplab.data import experience_from_frame, load_experience
from grasplab.data.features import identifier_reason

N = 8


def _frame(**columns) -> pd.DataFrame:
    """N grasps, two genuine metrics, the outcome as counts (ids 'row1'..: no id column)."""
    rng = np.random.default_rng(0)
    base = {"grasp_energy": rng.normal(size=N), "finger_spread": rng.uniform(size=N),
            "successes": [9, 2, 8, 10, 3, 9, 1, 10], "trials": [10] * N}
    return pd.DataFrame({**base, **columns})


def _identifier_notice(table) -> str:
    found = [n for n in table.notices if "look like identifiers" in n]
    assert len(found) == 1, table.notices
    return found[0]


@pytest.mark.parametrize("name", ["id", "ID", "Id", "index", "row", "idx", "uuid", "object_id", "Grasp_ID",
                                  "trial-idx", "graspId", "objectID", "Unnamed: 0"])
def test_columns_named_like_identifiers_are_left_out(name):
    values = np.random.default_rng(1).permutation(np.arange(100, 100 + 3 * N, 3))  # not a counter by value
    table = experience_from_frame(_frame(**{name: values}))
    assert table.feature_names == ("grasp_energy", "finger_spread")
    notice = _identifier_notice(table)
    assert f"{name!r} (" in notice and "features=[...]" in notice


@pytest.mark.parametrize("values, shown", [
    (np.arange(N), "0..7"),                                   # a 0-based row number
    (np.arange(1, N + 1), "1..8"),                            # 1-based, in order
    (np.random.default_rng(2).permutation(N) + 1001, "1001..1008"),  # shuffled, any start
    (np.arange(N, dtype=float), "0..7"),                      # whole numbers written as floats
])
def test_integer_counters_are_left_out_whatever_their_name(values, shown):
    table = experience_from_frame(_frame(n=values))
    assert "n" not in table.feature_names
    assert f"'n' (distinct consecutive integers {shown})" in _identifier_notice(table)


@pytest.mark.parametrize("values", [
    [3, 2, 3, 4, 2, 3, 5, 4],        # a count with repeats (contacts of each grasp)
    [3, 8, 1, 12, 5, 20, 7, 9],      # distinct integers, but not consecutive
    [0, 1, 2, 3, 4, 5, 6, np.nan],   # a counter would have no gap: this one has an empty cell
    [0.5, 1, 2, 3, 4, 5, 6, 7],      # not whole numbers
])
def test_genuine_integer_metrics_are_kept(values):
    df = _frame(contacts=values)
    table = experience_from_frame(df, drop_missing=True)
    assert "contacts" in table.feature_names
    assert not any("identifiers" in n for n in table.notices)


def test_a_known_metric_is_never_an_identifier():
    assert identifier_reason("finger_limit", np.arange(10.0)) is None
    table = experience_from_frame(_frame(finger_limit=np.arange(N)))
    assert "finger_limit" in table.feature_names


def test_names_that_only_contain_id_are_not_identifiers():
    for name in ("valid", "width", "acidity", "rigid_contacts", "grasp_index_quality"):
        assert identifier_reason(name, np.array([1.0, 1.0, 2.0])) is None, name


def test_a_named_identifier_is_used_when_asked_for():
    table = experience_from_frame(_frame(id=np.arange(N)), features=["id", "grasp_energy"])
    assert table.feature_names == ("id", "grasp_energy")


def test_an_index_written_by_to_csv_is_left_out(tmp_path):
    """The table of the issue: an id column and pandas' unnamed index; neither becomes a metric."""
    path = tmp_path / "table.csv"
    _frame(id=np.arange(1, N + 1)).to_csv(path)  # index=True writes a leading 'Unnamed: 0' column
    table = load_experience(path)
    assert table.feature_names == ("grasp_energy", "finger_spread")
    notice = _identifier_notice(table)
    assert "'Unnamed: 0' (an unnamed index column)" in notice and "'id' (named like an identifier)" in notice
