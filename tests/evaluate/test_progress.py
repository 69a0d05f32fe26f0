"""Every protocol reports progress through ``grasplab.util.Progress``: ``progress(stage, done, total)``."""

import numpy as np
import pytest
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline

from grasplab.evaluate import (
    cv_operating_threshold,
    learning_curve,
    leave_one_group_out,
    pca_curve,
    repeated_holdout,
    screen_metrics,
)
from grasplab.learn.preprocess import ZScore
from grasplab.learn.threshold import ThresholdClassifier

PROTOCOLS = {
    "holdout": lambda X, y, p: repeated_holdout(ThresholdClassifier(), X, y, name="t", repeats=3, progress=p),
    "learning curve": lambda X, y, p: learning_curve(ThresholdClassifier(), X, y, sizes=[20, 40], repeats=2,
                                                     progress=p),
    "pca curve": lambda X, y, p: pca_curve(lambda k: make_pipeline(ZScore(), LogisticRegression()), X, y,
                                           n_components_list=[1, 2], repeats=2, progress=p),
    "groups": lambda X, y, p: leave_one_group_out(LogisticRegression(), X, y, np.arange(y.size) % 3, name="lr",
                                                  progress=p),
    "screen": lambda X, y, p: screen_metrics(X, y, ["a", "b", "c", "d"], repeats=2, progress=p),
    "threshold": lambda X, y, p: cv_operating_threshold(LogisticRegression(), X, y, 0.1, repeats=3, progress=p),
}
UNITS = {"holdout": 3, "learning curve": 4, "pca curve": 4, "groups": 3, "screen": 4, "threshold": 3}


@pytest.mark.parametrize("stage", sorted(PROTOCOLS))
def test_each_protocol_names_its_stage_and_counts_every_unit(table, stage) -> None:
    X, y = table
    calls = []
    PROTOCOLS[stage](X, y, lambda *args: calls.append(args))
    total = UNITS[stage]
    assert calls == [(stage, done, total) for done in range(1, total + 1)]
