"""make_synthetic_experience: layout, ranges, determinism, class balance, structure, loadability."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import roc_auc_score
from sklearn.model_selection import StratifiedKFold, cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from grasplab.data import PAPER_COUNTS, load_experience, make_synthetic_experience, write_frame
from grasplab.errors import DataError
from grasplab.metrics.names import METRIC_NAMES, METRICS


@pytest.fixture(scope="module")
def demo() -> pd.DataFrame:
    return make_synthetic_experience(seed=0)


def test_layout_and_counts(demo):
    trial_cols = [f"trial_{k}" for k in range(1, 11)]
    assert list(demo.columns) == ["grasp_id", "object", "grasp_type", *METRIC_NAMES, *trial_cols,
                                  "successes", "trials", "success_rate"]
    assert len(demo) == 522 == sum(PAPER_COUNTS.values())
    assert demo["object"].value_counts().to_dict() == PAPER_COUNTS
    assert list(dict.fromkeys(demo["object"])) == list(PAPER_COUNTS)  # paper's order
    assert demo["grasp_id"].is_unique and demo["grasp_id"].iloc[0] == "pitcher_001"
    assert set(demo["grasp_type"]) == {"power", "precision"}
    trials = demo[trial_cols].to_numpy()
    assert set(np.unique(trials)) <= {0, 1}
    np.testing.assert_array_equal(demo["successes"], trials.sum(axis=1))
    assert (demo["trials"] == 10).all()
    np.testing.assert_array_equal(demo["success_rate"], demo["successes"] / 10)


def test_metrics_inside_table1_ranges(demo):
    for m in METRICS:
        v = demo[m.name].to_numpy()
        assert np.all(np.isfinite(v)) and v.min() >= m.low and v.max() <= m.high, m.name
    assert (demo["epsilon"] == 0).mean() > 0.1  # no force closure: epsilon exactly 0


def test_same_seed_same_table_other_seed_other_table():
    a = make_synthetic_experience(seed=7)
    pd.testing.assert_frame_equal(a, make_synthetic_experience(seed=7))
    pd.testing.assert_frame_equal(a, make_synthetic_experience(seed=np.random.default_rng(7)))
    b = make_synthetic_experience(seed=8)
    assert not np.array_equal(a["grasp_energy"], b["grasp_energy"])
    assert not np.array_equal(a["successes"], b["successes"])


def test_global_random_state_untouched():
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    make_synthetic_experience(seed=1)
    np.testing.assert_array_equal(np.random.get_state()[1], before)


@pytest.mark.parametrize("seed", range(5))
def test_fraction_good_is_about_the_papers(seed):
    good = (make_synthetic_experience(seed=seed)["success_rate"] >= 0.8).mean()
    assert 0.6 <= good <= 0.8


def test_loads_through_load_experience(tmp_path, demo):
    path = write_frame(demo, tmp_path / "demo.csv")
    t = load_experience(path, group="object")
    assert t.n_rows == 522 and t.feature_names == METRIC_NAMES
    assert t.successes.sum() == demo["successes"].sum() and set(t.groups) == set(PAPER_COUNTS)
    np.testing.assert_array_equal(t.X, demo[list(METRIC_NAMES)].to_numpy())


def test_informative_and_uninformative_metrics_as_in_table3():
    df = pd.concat([make_synthetic_experience(seed=s) for s in range(3)])
    y = (df["success_rate"] >= 0.8).to_numpy()
    t = {m: abs(stats.ttest_ind(df[m][y], df[m][~y]).statistic) for m in METRIC_NAMES}
    weak = ("epsilon", "wrench_volume", "grasp_volume")
    assert max(t[m] for m in weak) < min(t[m] for m in METRIC_NAMES if m not in weak)
    auc = {m: roc_auc_score(y, df[m]) for m in METRIC_NAMES}
    assert max(auc, key=lambda m: abs(auc[m] - 0.5)) == "grasp_energy"  # best single metric
    assert auc["grasp_energy"] < 0.5  # smaller energy is better (Table 1, footnote b)


def test_success_is_non_linear_in_the_metrics(demo):
    """A model with squared terms beats a linear one: the optima inside the metric ranges."""
    X = demo[list(METRIC_NAMES)].to_numpy()
    y = (demo["success_rate"] >= 0.8).to_numpy().astype(int)
    cv = StratifiedKFold(3, shuffle=True, random_state=0)
    model = make_pipeline(StandardScaler(), LogisticRegression(max_iter=1000))
    linear = cross_val_score(model, X, y, cv=cv, scoring="roc_auc").mean()
    squares = cross_val_score(model, np.hstack([X, (X - X.mean(axis=0)) ** 2]), y, cv=cv, scoring="roc_auc").mean()
    energy = roc_auc_score(y, -demo["grasp_energy"])
    assert squares > linear + 0.02 and squares > energy + 0.03


def test_custom_objects_and_trials():
    df = make_synthetic_experience({"soda_can": 3, "my_mug": 2, "cd_case": 0}, seed=1, trials=4)
    assert df["grasp_id"].tolist() == ["soda_can_001", "soda_can_002", "soda_can_003", "my_mug_001", "my_mug_002"]
    assert [c for c in df.columns if c.startswith("trial_")] == ["trial_1", "trial_2", "trial_3", "trial_4"]
    assert (df["trials"] == 4).all()


@pytest.mark.parametrize("counts, trials, message", [
    ({"pitcher": -1}, 10, "count >= 0"), ({"pitcher": 1.5}, 10, "count >= 0"),
    ({"pitcher": 0}, 10, "at least one grasp"), ({"pitcher": 2}, 0, r"trials \(shake trials per grasp\) must be >= 1, got 0"),
])
def test_bad_arguments(counts, trials, message):
    with pytest.raises(DataError, match=message):
        make_synthetic_experience(counts, trials=trials)
