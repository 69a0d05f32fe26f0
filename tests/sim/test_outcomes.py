"""The success-rate rule: executed trials only, the excluded ones counted beside it."""

import math

import pandas as pd
import pytest

from grasplab.sim.outcomes import OUTCOMES, OutcomeCounts, grasp_outcomes, outcome_counts


def test_rate_excludes_infeasible_and_sim_error():
    c = outcome_counts(["success", "failure", "infeasible", "success", "sim_error"])
    assert (c.success, c.failure, c.infeasible, c.sim_error) == (2, 1, 1, 1)
    assert c.executed == 3 and c.excluded == 2 and c.total == 5
    assert c.rate == pytest.approx(2 / 3)


def test_no_executed_trial_has_no_rate():
    assert math.isnan(outcome_counts(["infeasible"] * 3).rate)
    assert math.isnan(OutcomeCounts().rate)


def test_unknown_outcome_lists_valid_ones():
    with pytest.raises(ValueError, match="valid: success, failure"):
        outcome_counts(["held"])
    with pytest.raises(ValueError, match="negative|>= 0"):
        OutcomeCounts(success=-1)


def test_grasp_outcomes_per_grasp_in_first_appearance_order():
    df = pd.DataFrame({"grasp_id": ["b", "a", "b", "a", "c", "b"],
                       "outcome": ["success", "infeasible", "failure", "success", "sim_error", "success"]})
    t = grasp_outcomes(df)
    assert t["grasp_id"].tolist() == ["b", "a", "c"]
    assert t["successes"].tolist() == [2, 1, 0]
    assert t["trials"].tolist() == [3, 1, 0]
    assert t["infeasible"].tolist() == [0, 1, 0]
    assert t["sim_error"].tolist() == [0, 0, 1]
    assert t["success_rate"].iloc[0] == pytest.approx(2 / 3) and t["success_rate"].iloc[1] == 1.0
    assert math.isnan(t["success_rate"].iloc[2])
    # the same rule as the scalar form, grasp by grasp
    for gid, row in t.set_index("grasp_id").iterrows():
        c = outcome_counts(df.loc[df.grasp_id == gid, "outcome"])
        assert (row.successes, row.trials) == (c.success, c.executed)
    assert set(OUTCOMES) >= set(df.outcome)
