"""Operating thresholds at a target false positive rate (goins-2016 §4.3: "at the 5 % FPR level").

A deployed model needs a decision threshold, not a curve. ``cv_operating_threshold`` picks it
on pooled out-of-fold predictions, so the FPR it promises is one measured on rows the models
did not see; ``grasplab fit`` stores it in the saved model.

Rule throughout: a grasp is predicted good when its score (probability) is >= the threshold.
Only ROC vertices are candidates (no interpolation, no randomised ties), so the FPR on the
given rows is at most the target, never above it.
"""

import numpy as np

from grasplab.errors import EvaluateError
from grasplab.evaluate.holdout import repeated_holdout
from grasplab.evaluate.results import HoldoutResult
from grasplab.evaluate.roc import roc_points
from grasplab.util import Progress, check_real

_FPR_TOLERANCE = 1e-12  # k / n_bad computed in floating point vs a decimal target

#: The stage name ``cv_operating_threshold`` gives its ``progress`` callback.
STAGE = "threshold"


def threshold_at_fpr(y, score, target_fpr: float) -> float:
    """The score threshold with FPR <= target and the largest TPR on these rows.

    Among thresholds reaching that TPR, the highest (lowest FPR) is returned.

    Args:
        y: (n,) int, 1 good, 0 bad; both present.
        score: (n,) float, finite; larger = more likely good.
        target_fpr: largest acceptable false positive rate, in [0, 1].

    Returns:
        t such that ``score >= t`` is the chosen classification: one of the scores, or
        ``inf`` when every non-empty cut exceeds the target (the best-scored row is bad and
        the target allows no false positive).

    Raises:
        EvaluateError: see ``roc.roc_points``; a target outside [0, 1].
    """
    target_fpr = check_real(target_fpr, "target_fpr", low=0.0, high=1.0, error=EvaluateError)
    fpr, tpr, thresholds = roc_points(y, score)
    valid = np.flatnonzero(fpr <= target_fpr + _FPR_TOLERANCE)  # a prefix: fpr is non-decreasing
    best = valid[np.argmax(tpr[valid])]  # first maximum: the highest threshold
    return float(thresholds[best])


def operating_threshold_from_holdout(result: HoldoutResult, target_fpr: float = 0.05) -> float:
    """``threshold_at_fpr`` on a repeated hold-out's pooled out-of-fold predictions.

    Args:
        result: a ``HoldoutResult`` with ``predictions``.
        target_fpr: largest acceptable FPR, in [0, 1].

    Returns:
        The threshold, on the scale of ``result.predictions.score`` (a probability when
        ``is_probability``).

    Raises:
        EvaluateError: the result kept no predictions; see ``threshold_at_fpr``.
    """
    if result.predictions is None:
        raise EvaluateError(f"{result.name}: this HoldoutResult kept no predictions; rerun repeated_holdout")
    return threshold_at_fpr(result.predictions.y, result.predictions.score, target_fpr)


def cv_operating_threshold(
    estimator, X, y, target_fpr: float = 0.05, *, repeats: int = 20, progress: Progress | None = None, **holdout
) -> float:
    """Decision threshold giving ``target_fpr`` on pooled out-of-fold predictions.

    Runs ``repeated_holdout`` (default 20 repeats rather than the evaluation's 100: about
    20 x 20 % = 4 predictions per row already pin the 5 % FPR quantile, at a fifth of the
    fits) and applies ``threshold_at_fpr`` to the pooled test predictions.

    Args:
        estimator: unfitted scikit-learn binary classifier or pipeline (labels 0/1); with
            ``predict_proba`` the threshold is a probability, else a decision value.
        X: (n, d) float table.
        y: (n,) int, 1 good, 0 bad.
        target_fpr: largest acceptable FPR, in [0, 1] (paper: 0.05).
        repeats: number of splits to draw.
        progress: optional ``progress("threshold", done, total)`` after each split
            (``grasplab.util.Progress``).
        **holdout: the other keyword arguments of ``repeated_holdout`` (``splits``,
            ``test_size``, ``seed``, ``n_jobs``), with its defaults.

    Returns:
        t: predict good when P(good) (or the decision value) >= t; ``inf`` if no cut meets
        the target.

    Raises:
        EvaluateError: see ``repeated_holdout`` and ``threshold_at_fpr``.
    """
    target_fpr = check_real(target_fpr, "target_fpr", low=0.0, high=1.0, error=EvaluateError)
    tick = None if progress is None else (lambda _stage, done, total: progress(STAGE, done, total))
    result = repeated_holdout(estimator, X, y, name=type(estimator).__name__, repeats=repeats, progress=tick, **holdout)
    return operating_threshold_from_holdout(result, target_fpr)
