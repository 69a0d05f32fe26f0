"""fit_model and score_frame/score_file: the work of ``grasplab fit`` and ``grasplab predict``."""

import numpy as np
import pandas as pd
import pytest

from grasplab.analysis.fit import FIT_STAGE, SCORE_COLUMNS, fit_model, score_file, score_frame
from grasplab.data import experience_from_frame, make_synthetic_experience, write_frame
from grasplab.errors import DataError, EvaluateError
from grasplab.evaluate import repeated_holdout, threshold_at_fpr
from grasplab.learn.model_io import load_model, save_model
from grasplab.learn.pipeline import PipelineSpec, make_pipeline

SPEC = PipelineSpec(select="top", top_k=2)


@pytest.fixture(scope="module")
def frame():
    counts = {"soda_can": 14, "cube": 14, "box": 14}
    return make_synthetic_experience(counts, seed=3, trials=10)


@pytest.fixture(scope="module")
def table(frame):
    return experience_from_frame(frame, source="synthetic.csv", group="object")


@pytest.fixture(scope="module")
def fitted(table):
    return fit_model(table, SPEC, fpr=0.1, repeats=3, seed=5)


def test_the_threshold_is_the_pooled_holdouts_at_the_target_fpr(table, fitted):
    held = repeated_holdout(make_pipeline(SPEC), table.X, table.y, name="model", repeats=3, seed=5)
    pred = held.predictions
    np.testing.assert_array_equal(fitted.holdout.predictions.score, pred.score)
    cut = fitted.model.decision_threshold
    assert cut == threshold_at_fpr(pred.y, pred.score, 0.1)
    assert (pred.score[pred.y == 0] >= cut).mean() <= 0.1


def test_the_model_is_the_pipeline_fitted_on_every_row(table, fitted):
    model = fitted.model
    reference = make_pipeline(SPEC).fit(table.X, table.y)
    np.testing.assert_allclose(model.predict(table.X)[0], reference.predict_proba(table.X)[:, 1], rtol=0, atol=1e-12)
    assert model.feature_names == table.feature_names
    assert model.target_fpr == 0.1 and model.label_threshold == table.threshold
    assert model.training_source == "synthetic.csv" and model.n_train == table.n_rows


def test_same_seed_same_model_and_progress_per_split(table, fitted):
    calls = []
    again = fit_model(table, SPEC, fpr=0.1, repeats=3, seed=5, progress=lambda *a: calls.append(a))
    assert again.model.decision_threshold == fitted.model.decision_threshold
    assert {stage for stage, _, _ in calls} == {FIT_STAGE}
    assert calls[-1][1:] == (3, 3)


@pytest.mark.parametrize("fpr", [0.0, 1.0, -0.1, float("nan")])
def test_fpr_outside_the_open_unit_interval_is_refused(table, fpr):
    with pytest.raises(EvaluateError, match="fpr"):
        fit_model(table, SPEC, fpr=fpr, repeats=2)


def test_score_frame_appends_the_scores_and_keeps_the_input(frame, fitted):
    before = frame.copy()
    scored = score_frame(fitted.model, frame)
    pd.testing.assert_frame_equal(frame, before)
    assert list(scored.columns) == list(frame.columns) + list(SCORE_COLUMNS)
    assert scored["p_good"].between(0, 1).all() and (scored["latent_var"] >= 0).all()
    np.testing.assert_array_equal(scored["good"], scored["p_good"] >= fitted.model.decision_threshold)


def test_score_frame_names_a_missing_feature(frame, fitted):
    missing = fitted.model.feature_names[0]
    with pytest.raises(DataError, match=missing):
        score_frame(fitted.model, frame.drop(columns=[missing]), "other.csv")


def test_score_file_is_score_frame_through_the_files(frame, fitted, tmp_path):
    model_path = tmp_path / "model.json"
    save_model(fitted.model, model_path)
    data = write_frame(frame, tmp_path / "table.csv")
    result = score_file(model_path, data, tmp_path / "scored.parquet")
    assert result.path == tmp_path / "scored.parquet"
    expected = score_frame(load_model(model_path), pd.read_csv(data), str(data))
    pd.testing.assert_frame_equal(pd.read_parquet(result.path), expected, check_dtype=False)
    assert result.n_good == int(expected["good"].sum())
