"""Stratified splits and repeated hold-out: protocol, agreement with sklearn, determinism."""

import numpy as np
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import brier_score_loss, roc_auc_score

from grasplab.errors import EvaluateError
from grasplab.evaluate.holdout import repeated_holdout, stratified_splits
from grasplab.evaluate.results import HoldoutPredictions
from grasplab.evaluate.roc import tpr_at_fpr
from grasplab.learn.threshold import ThresholdClassifier


def test_splits_are_stratified_disjoint_and_complete() -> None:
    y = np.r_[np.ones(376, int), np.zeros(146, int)]  # the paper's 522 grasps, 72 % good
    splits = stratified_splits(y, repeats=5, test_size=0.2, seed=1)
    assert len(splits) == 5
    for train, test in splits:
        assert np.intersect1d(train, test).size == 0
        np.testing.assert_array_equal(np.sort(np.r_[train, test]), np.arange(522))
        assert (y[test] == 1).sum() == 75 and (y[test] == 0).sum() == 29  # round(0.2 n_class)
        assert np.all(np.diff(test) > 0) and np.all(np.diff(train) > 0)
    assert not np.array_equal(splits[0][1], splits[1][1])


def test_splits_are_deterministic_and_prefix_stable() -> None:
    y = np.tile([1, 1, 0], 30)
    a = stratified_splits(y, repeats=4, seed=3)
    b = stratified_splits(y, repeats=4, seed=3)
    c = stratified_splits(y, repeats=2, seed=3)  # split i depends on (seed, i) only
    d = stratified_splits(y, repeats=2, seed=4)
    for (tr_a, te_a), (tr_b, te_b) in zip(a, b):
        np.testing.assert_array_equal(tr_a, tr_b)
        np.testing.assert_array_equal(te_a, te_b)
    for (_, te_a), (_, te_c) in zip(a, c):
        np.testing.assert_array_equal(te_a, te_c)
    assert not np.array_equal(a[0][1], d[0][1])


def test_split_errors_name_counts() -> None:
    y = np.r_[np.ones(7, int), np.zeros(50, int)]  # 0.2 * 7 -> 1 good in test
    with pytest.raises(EvaluateError, match="7 good of 57 rows puts 1 in test.*at least 8 good rows"):
        stratified_splits(y)
    with pytest.raises(EvaluateError, match="test_size"):
        stratified_splits(np.tile([0, 1], 20), test_size=1.0)
    with pytest.raises(EvaluateError, match="repeats"):
        stratified_splits(np.tile([0, 1], 20), repeats=0)
    with pytest.raises(EvaluateError, match="labels"):
        stratified_splits(np.tile([0, 2], 20))


def test_logistic_regression_agrees_with_manual_refits(table) -> None:
    X, y = table
    est = LogisticRegression(C=0.5)
    res = repeated_holdout(est, X, y, name="lr", repeats=4, seed=2)
    splits = stratified_splits(y, repeats=4, seed=2)
    for i, (train, test) in enumerate(splits):
        prob = LogisticRegression(C=0.5).fit(X[train], y[train]).predict_proba(X[test])[:, 1]
        assert res.auc[i] == pytest.approx(roc_auc_score(y[test], prob), abs=1e-12)
        assert res.brier[i] == pytest.approx(brier_score_loss(y[test], prob), abs=1e-12)
        np.testing.assert_allclose(res.tpr_at[i], tpr_at_fpr(y[test], prob, [0.05, 0.1, 0.15]))
        np.testing.assert_allclose(res.predictions.score[res.predictions.repeat == i], prob)
    assert res.name == "lr" and res.seed == 2 and res.test_size == 0.2
    assert res.roc.n_repeats == 4 and res.tpr_at.shape == (4, 3)
    assert res.roc.auc_mean == pytest.approx(res.auc.mean())
    pred = res.predictions
    assert isinstance(pred, HoldoutPredictions) and pred.is_probability
    np.testing.assert_array_equal(pred.y, y[pred.index])
    assert pred.score.shape == (4 * sum(te.size for _, te in splits[:1]),)


def test_decision_function_models_have_no_brier(table) -> None:
    X, y = table
    res = repeated_holdout(ThresholdClassifier(feature=0), X, y, name="col 0", repeats=3)
    assert np.isnan(res.brier).all() and not res.predictions.is_probability
    assert res.roc.auc_mean > 0.6


def test_given_splits_and_progress(table) -> None:
    X, y = table
    splits = stratified_splits(y, repeats=3, test_size=0.25, seed=9)
    calls = []
    res = repeated_holdout(
        ThresholdClassifier(), X, y, name="t", splits=splits,
        progress=lambda stage, done, total: calls.append((stage, done, total)),
    )
    assert calls == [("holdout", 1, 3), ("holdout", 2, 3), ("holdout", 3, 3)]
    assert res.seed is None  # caller-supplied splits: the seed is not known
    assert res.test_size == pytest.approx(np.mean([te.size / y.size for _, te in splits]))
    again = repeated_holdout(ThresholdClassifier(), X, y, name="t", repeats=3, test_size=0.25, seed=9)
    np.testing.assert_array_equal(res.auc, again.auc)


def test_parallel_is_bit_identical(table) -> None:
    X, y = table
    est = LogisticRegression(C=0.3)
    serial = repeated_holdout(est, X, y, name="lr", repeats=4, seed=5, n_jobs=1)
    parallel = repeated_holdout(est, X, y, name="lr", repeats=4, seed=5, n_jobs=2)
    for field in ("auc", "tpr_at", "brier"):
        np.testing.assert_array_equal(getattr(serial, field), getattr(parallel, field))
    np.testing.assert_array_equal(serial.roc.tpr_mean, parallel.roc.tpr_mean)
    np.testing.assert_array_equal(serial.predictions.score, parallel.predictions.score)


class _PredictOnly(ClassifierMixin, BaseEstimator):
    def fit(self, X, y):
        self.classes_ = np.unique(y)
        return self

    def predict(self, X):
        return np.ones(len(X), int)


def test_errors(table) -> None:
    X, y = table
    with pytest.raises(EvaluateError, match="neither predict_proba nor decision_function"):
        repeated_holdout(_PredictOnly(), X, y, name="p", repeats=1)
    bad = X.copy()
    bad[3, 1] = np.nan
    with pytest.raises(EvaluateError, match="row 3"):
        repeated_holdout(ThresholdClassifier(), bad, y, name="t", repeats=1)
    with pytest.raises(EvaluateError, match="shape"):
        repeated_holdout(ThresholdClassifier(), X, y[:-1], name="t", repeats=1)
    with pytest.raises(EvaluateError, match="n_jobs"):
        repeated_holdout(ThresholdClassifier(), X, y, name="t", repeats=1, n_jobs=0)
    train, test = stratified_splits(y, repeats=1)[0]
    with pytest.raises(EvaluateError, match="split 0: train and test indices overlap"):
        repeated_holdout(ThresholdClassifier(), X, y, name="t", splits=[(train, np.r_[test, train[:1]])])
    only_good = test[y[test] == 1]
    with pytest.raises(EvaluateError, match="split 0: the test set needs good and bad rows"):
        repeated_holdout(ThresholdClassifier(), X, y, name="t", splits=[(train, only_good)])
