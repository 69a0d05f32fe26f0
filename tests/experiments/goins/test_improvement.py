"""The Table 5 study: seed choice, searches from every seed, shake tests before and after."""

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from grasplab.errors import SearchError
from grasplab.experiments.goins.improvement import improvement_study, select_seeds
from grasplab.experiments.goins.records import ImprovementEntry
from grasplab.hands import read_grasps


def test_select_seeds_takes_turns_between_objects():
    df = pd.DataFrame({"grasp_id": [f"g{i}" for i in range(7)], "object": list("aaaaabb"),
                       "score": [0.1, 0.2, 0.9, np.nan, 0.3, 0.5, 0.7]})
    got = select_seeds(df, 4, 0.8, np.random.default_rng(0))
    assert sorted(got.object) == ["a", "a", "b", "b"] and (got.score < 0.8).all()
    assert len(select_seeds(df, 10, 0.8, np.random.default_rng(0))) == 5  # all that qualify


@pytest.mark.slow
def test_tiny_table5_study(soda_can_scorer, tmp_path):
    objects = {"soda_can": soda_can_scorer["obj"]}
    out = improvement_study(soda_can_scorer["model"], soda_can_scorer["grasps"], objects, soda_can_scorer["hand"], tmp_path,
                            methods=("alg1", "cem+lcb"), n_seeds=2, budget=41, trials=2, workers=1, render=False)
    assert set(out) == {"alg1", "cem+lcb"}
    for e in out.values():
        assert isinstance(e, ImprovementEntry) and e.n == 2 and 0 <= e.improved <= 2
        assert e.score_before < 0.8 and e.score_after >= e.score_before
        for rate in (e.success_before, e.success_after):
            assert 0.0 <= rate <= 1.0
        assert len(e.success_before_ci95) == 2 and set(e.per_object) == {"soda_can"}
        # every trial is counted by outcome; the rates are over the executed ones
        for counts in (e.trials_before, e.trials_after):
            assert set(counts) == {"success", "failure", "infeasible", "sim_error"} and sum(counts.values()) == 2 * 2
    assert out["alg1"].score_before == out["cem+lcb"].score_before  # the same seeds
    assert out["alg1"].success_before == out["cem+lcb"].success_before
    assert set(pd.read_csv(tmp_path / "paths.csv").method) == {"alg1", "cem+lcb"}
    doc = json.loads((tmp_path / "improvement.json").read_text())
    assert doc["improvement"] == json.loads(json.dumps({m: e.to_dict() for m, e in out.items()}))
    assert len(doc["per_seed"]) == 4
    assert {m: ImprovementEntry.from_dict(e) for m, e in doc["improvement"].items()} == out  # JSON round trip
    assert (tmp_path / "report.html").exists() and (tmp_path / "fig4-alg1.png").exists()
    assert len(read_grasps(tmp_path / "seeds.csv")) == 2
    # a rerun in the same folder resumes: the same grasps, the same trials, nothing new run
    again = improvement_study(soda_can_scorer["model"], soda_can_scorer["grasps"], objects, soda_can_scorer["hand"], tmp_path,
                              methods=("alg1", "cem+lcb"), n_seeds=2, budget=41, trials=2, workers=1, render=False)
    strip = lambda d: {m: replace(e, search_seconds=None) for m, e in d.items()}  # noqa: E731
    assert strip(again) == strip(out)
    with pytest.raises(SearchError, match="valid: alg1, cmaes, cem"):
        improvement_study(soda_can_scorer["model"], soda_can_scorer["grasps"], objects, soda_can_scorer["hand"], tmp_path / "x", methods=("pso",))
    with pytest.raises(SearchError, match="no model of them"):
        improvement_study(soda_can_scorer["model"], soda_can_scorer["grasps"], {}, soda_can_scorer["hand"], tmp_path / "y")
