"""ExperienceTable: construction checks, views, subset, canonical frame, require_* helpers."""

import numpy as np
import pytest

from grasplab.data import ExperienceTable, experience_from_frame, require_class_counts, require_rows
from grasplab.errors import DataError


def _table(**over) -> ExperienceTable:
    kw = dict(ids=["a", "b", "c"], X=np.arange(6.0).reshape(3, 2), feature_names=("f1", "f2"),
              rate=np.array([0.9, 0.5, 0.8]), successes=np.array([9, 5, 8]), trials=np.array([10, 10, 10]),
              y=np.array([1, 0, 1]), threshold=0.8, groups=["o1", "o1", "o2"], source="t.csv",
              notices=("n1",))
    kw.update(over)
    return ExperienceTable(**kw)


def test_properties_and_read_only_arrays():
    t = _table()
    assert (t.n_rows, t.n_features, t.n_good, t.n_bad) == (3, 2, 2, 1)
    assert t.ids.dtype.kind == "U" and t.X.dtype == np.float64 and t.y.dtype == np.int64
    with pytest.raises(ValueError):
        t.X[0, 0] = 5.0  # read-only: a checked table cannot drift


@pytest.mark.parametrize("over, message", [
    (dict(X=np.zeros((2, 2))), "X: expected 3 rows"),
    (dict(feature_names=("f1",)), "feature_names: expected 2 strings"),
    (dict(feature_names=("f", "f")), "names must be unique"),
    (dict(X=np.array([[0, 1], [np.nan, 1], [2, 3]])), "finite"),
    (dict(rate=np.array([0.9, 1.5, 0.8])), r"rate: success rates must be in \[0, 1\]"),
    (dict(y=np.array([1, 1, 1])), "labels must be 1 where rate >= threshold"),
    (dict(y=np.array([1, 0, 2])), "labels must be 1 where rate >= threshold"),
    (dict(successes=np.array([9, 11, 8]), rate=np.array([0.9, 1.1, 0.8])), "rate"),
    (dict(successes=np.array([9, 4, 8])), "must equal successes / trials"),
    (dict(trials=None), "both successes and trials, or neither"),
    (dict(ids=["a", "a", "c"]), "ids must be unique; repeated: 'a'"),
    (dict(ids=[1, 2, 3]), "ids: expected strings"),
    (dict(groups=["o1", "o2"]), "groups: expected length 3"),
    (dict(threshold=0.0), r"ExperienceTable.threshold must be > 0.0, got 0.0"),
])
def test_construction_checks(over, message):
    with pytest.raises(DataError, match=message):
        _table(**over)


def test_rate_only_table():
    t = _table(successes=None, trials=None, rate=np.array([0.85, 0.2, 0.8]))
    assert t.successes is None and t.n_good == 2


def test_subset_keeps_order_and_metadata():
    t = _table()
    s = t.subset([2, 0])
    assert s.ids.tolist() == ["c", "a"] and s.X.tolist() == [[4, 5], [0, 1]]
    assert s.successes.tolist() == [8, 9] and s.groups.tolist() == ["o2", "o1"]
    assert (s.source, s.notices, s.threshold) == ("t.csv", ("n1",), 0.8)
    assert t.subset(np.array([False, True, False])).ids.tolist() == ["b"]
    assert t.subset([]).n_rows == 0


@pytest.mark.parametrize("rows, message", [
    ([0, 0], "repeat"), ([3], r"in \[0, 3\)"), (np.array([True, False]), "mask must have shape"),
    ([0.5], "integer"),
])
def test_subset_refuses_bad_rows(rows, message):
    with pytest.raises(DataError, match=message):
        _table().subset(rows)


def test_to_frame_is_canonical_and_reads_back():
    t = _table()
    df = t.to_frame()
    assert list(df.columns) == ["grasp_id", "group", "f1", "f2", "successes", "trials", "success_rate"]
    back = experience_from_frame(df, group="group", source="t.csv")
    for name in ("ids", "X", "rate", "successes", "trials", "y", "groups"):
        np.testing.assert_array_equal(getattr(back, name), getattr(t, name))
    assert back.feature_names == t.feature_names
    assert list(_table(successes=None, trials=None, groups=None).to_frame().columns) == [
        "grasp_id", "f1", "f2", "success_rate"]


def test_require_rows():
    t = _table()
    require_rows(t, 3, "cross-validation")
    with pytest.raises(DataError, match=r"too few rows for cross-validation: need >= 10, have 3 "
                                        r"\(2 good, 1 bad; t\.csv\)"):
        require_rows(t, 10, "cross-validation")


def test_require_class_counts():
    t = _table()
    require_class_counts(t, 1, "ROC")
    with pytest.raises(DataError, match=r"too few rows of each class for ROC: need >= 2 good and >= 2 bad, "
                                        r"have 2 good and 1 bad \(threshold 0\.8; t\.csv\)"):
        require_class_counts(t, 2, "ROC")
