"""Scoring real grasps: the scorer, searches on it, ``grasplab improve`` (API and CLI)."""

import numpy as np
import pandas as pd
import pytest

from grasplab.cli import main
from grasplab.errors import SearchError
from grasplab.geometry.transforms import quat_from_axis_angle
from grasplab.grasps import (
    SAMPLER_SETTINGS,
    GraspScorer,
    compute_grasp_metrics,
    experience_model,
    pc_map,
    run_improve,
)
from grasplab.hands import Grasp, read_grasps, write_grasps
from grasplab.learn.model_io import FittedModel, save_model
from grasplab.learn.pipeline import PipelineSpec, make_pipeline
from grasplab.metrics import METRIC_NAMES
from grasplab.search import Objective, SearchSettings, improve_grasp

SIDE = quat_from_axis_angle([0, 1, 0], np.pi / 2)


def _low(soda_can_scorer, k=0):
    order = np.argsort(soda_can_scorer["prob"])
    return soda_can_scorer["grasps"][int(order[k])]


def test_scorer_discards_infeasible_and_contactless_grasps(soda_can_scorer):
    s = soda_can_scorer["scorer"]
    calls = s.calls
    inside = Grasp("inside", "soda_can", [0.0, 0.0, 0.06], SIDE)
    far = Grasp("far", "soda_can", [-0.3, 0.0, 0.06], SIDE)
    ev = s([inside, far, *soda_can_scorer["grasps"][:3]])
    assert s.calls == calls + 1
    assert list(ev.valid) == [False, False, True, True, True]
    assert ev.reason[0].startswith("infeasible: preshape clearance") and ev.reason[1] == "no contacts"
    assert np.isnan(ev.prob[:2]).all() and np.isfinite(ev.prob[2:]).all()
    assert ev.embedding.shape[0] == 5 and np.isfinite(ev.embedding[2:]).all()
    np.testing.assert_allclose(ev.prob[2:], soda_can_scorer["prob"][:3])  # batch-independent scores


def test_search_on_real_grasps_moves_toward_the_known_good_region(soda_can_scorer):
    """A real pipeline on one metric, fitted with 'good' = enclosed volume above the median: its
    good region is known (large ``volume_enclosed``), and the search must climb toward it. The
    LCB objective is used because this 40-row GP reverts to P = 0.47 at zero enclosed volume,
    where it has no data; maximising the mean, one of these three searches was lured there."""
    ok = soda_can_scorer["table"][soda_can_scorer["table"].metrics_reason == ""]
    y = (ok.volume_enclosed > ok.volume_enclosed.median()).astype(int).to_numpy()
    pipe = make_pipeline(PipelineSpec(select="all")).fit(ok[["volume_enclosed"]].to_numpy(), y)
    model = FittedModel(pipe, ("volume_enclosed",), 0.5, 0.05, 0.8)
    scorer = GraspScorer(model, soda_can_scorer["hand"], soda_can_scorer["obj"], grasper=soda_can_scorer["scorer"].grasper)
    prob = scorer(soda_can_scorer["grasps"]).prob
    seeds = [soda_can_scorer["grasps"][int(i)] for i in np.argsort(prob)[:3]]
    lcb = SearchSettings(budget=400, objective=Objective("lcb", 1.0))
    res = [improve_grasp(s, scorer, "alg1", settings=lcb, rng=0) for s in seeds]
    assert all(r.evaluations <= 400 and r.improved and r.score > r.seed_score + 0.2 for r in res), \
        [(r.seed_score, r.score) for r in res]
    assert sum(r.stop_reason == "target" for r in res) >= 2
    t = compute_grasp_metrics(seeds + [r.best for r in res], soda_can_scorer["hand"], soda_can_scorer["obj"])
    assert (t.metrics_reason == "").all()
    v = t.volume_enclosed.to_numpy()
    assert (v[3:] > v[:3]).all(), v
    # what is returned is feasible by the sampler's rule
    assert (scorer.grasper.clearance([r.best for r in res]) >= SAMPLER_SETTINGS["min_clearance_m"]).all()
    m = pc_map(model, res[0], n=12)
    assert m is None  # a one-dimensional model has no PC1-PC2 map
    res2 = improve_grasp(seeds[0], soda_can_scorer["scorer"], "alg1", settings=SearchSettings(budget=200), rng=0)
    m = pc_map(soda_can_scorer["model"], res2, n=12)
    assert m["prob"].shape == (12, 12) and m["path_xy"].shape[1] == 2 and (m["std"] >= 0).all()


def test_same_seed_same_path_on_real_grasps(soda_can_scorer):
    seed = _low(soda_can_scorer, 1)
    a, b = (improve_grasp(seed, soda_can_scorer["scorer"], "cmaes", settings=SearchSettings(budget=81), rng=4) for _ in range(2))
    assert [s.best for s in a.path] == [s.best for s in b.path] and a.score == b.score


def test_run_improve_and_the_cli_write_their_files(soda_can_scorer, tmp_path):
    gl = [_low(soda_can_scorer, 0), _low(soda_can_scorer, 1)]
    res = run_improve(soda_can_scorer["model"], gl, soda_can_scorer["hand"], soda_can_scorer["obj"], tmp_path / "api", method="cem", budget=60,
                      max_figures=1)
    back = read_grasps(tmp_path / "api" / "improved.csv")
    assert [g.id for g in back] == [g.id for g in gl]
    np.testing.assert_allclose(back[0].position, res[0].best.position)
    paths = pd.read_csv(tmp_path / "api" / "paths.csv")
    assert len(paths) == sum(len(r.path) for r in res) and {"score", "latent_std", "x", "qw"} <= set(paths.columns)
    assert (tmp_path / "api" / "report.html").stat().st_size > 1000

    save_model(soda_can_scorer["model"], tmp_path / "model.json")
    write_grasps(gl[:1], tmp_path / "g.csv")
    rc = main(["improve", str(tmp_path / "model.json"), str(tmp_path / "g.csv"), "--object", "soda_can",
               "--method", "alg1", "--budget", "41", "--out", str(tmp_path / "cli")])
    assert rc == 0
    assert len(read_grasps(tmp_path / "cli" / "improved.csv")) == 1
    assert pd.read_csv(tmp_path / "cli" / "paths.csv").evaluations.max() <= 41
    assert main(["improve", str(tmp_path / "model.json"), str(tmp_path / "g.csv"), "--object", "soda_can",
                 "--budget", "0", "--out", str(tmp_path / "bad")]) == 1


def test_experience_model_from_a_reproduction_table(soda_can_scorer):
    t = soda_can_scorer["table"].copy()
    t["trials"] = 10
    t["successes"] = np.where(t.volume_enclosed > t.volume_enclosed.median(), 9, 2)
    m = experience_model(t, source="test")
    assert m.feature_names == tuple(METRIC_NAMES) and m.n_train == len(t)
    ev = GraspScorer(m, soda_can_scorer["hand"], soda_can_scorer["obj"], grasper=soda_can_scorer["scorer"].grasper)(soda_can_scorer["grasps"][:5])
    assert ev.valid.all()
    with pytest.raises(SearchError, match="missing columns"):
        experience_model(t.drop(columns=["successes"]))
    with pytest.raises(SearchError, match="needs good and bad"):
        experience_model(t.assign(successes=0))
