"""Calibration of predicted success probabilities: Brier score and reliability curve.

Bins are equal-width on [0, 1] and closed on the right, ``[0, e1], (e1, e2], ..., (e_{b-1}, 1]``,
which is how ``sklearn.calibration.calibration_curve(strategy="uniform")`` assigns them, so
the non-empty bins agree with it exactly.
"""

import numpy as np

from grasplab.errors import EvaluateError
from grasplab.evaluate._validate import check_labels, check_scores
from grasplab.evaluate.results import Calibration, HoldoutResult
from grasplab.util import check_count


def calibration(y, prob, bins: int = 10) -> Calibration:
    """Reliability curve and Brier score of probabilities of success.

    Args:
        y: (n,) int, 1 good, 0 bad (n >= 1).
        prob: (n,) float, predicted P(good) in [0, 1].
        bins: number of equal-width bins, >= 1.

    Returns:
        ``Calibration``: (bins + 1,) edges, per-bin mean prediction and observed good fraction
        (NaN where empty), counts, and the Brier score mean((prob - y)^2) in [0, 1].

    Raises:
        EvaluateError: labels not 0/1, probabilities outside [0, 1] or not finite, no rows,
            or bins < 1.
    """
    y = check_labels(y)
    if y.shape[0] == 0:
        raise EvaluateError("calibration: needs at least one prediction, got none")
    prob = check_scores(prob, y.shape[0], name="prob")
    if prob.min() < 0.0 or prob.max() > 1.0:
        raise EvaluateError(f"prob: probabilities must lie in [0, 1], got values in [{prob.min()}, {prob.max()}]")
    bins = check_count(bins, "bins", 1, error=EvaluateError)
    edges = np.linspace(0.0, 1.0, bins + 1)
    ids = np.searchsorted(edges[1:-1], prob, side="left")
    counts = np.bincount(ids, minlength=bins)
    sums = np.bincount(ids, weights=prob, minlength=bins)
    goods = np.bincount(ids, weights=y, minlength=bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        predicted = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
        observed = np.where(counts > 0, goods / np.maximum(counts, 1), np.nan)
    return Calibration(
        bin_edges=edges,
        predicted=predicted,
        observed=observed,
        counts=counts.astype(int),
        brier=float(np.mean((prob - y) ** 2)),
    )


def calibration_from_holdout(result: HoldoutResult, bins: int = 10) -> Calibration:
    """Calibration of a repeated hold-out's pooled out-of-fold probabilities (no refit).

    Args:
        result: a ``HoldoutResult`` of a model with ``predict_proba``.
        bins: number of equal-width bins.

    Returns:
        ``calibration(result.predictions.y, result.predictions.score, bins)``.

    Raises:
        EvaluateError: the result kept no predictions, or its scores are not probabilities.
    """
    pred = result.predictions
    if pred is None:
        raise EvaluateError(f"{result.name}: this HoldoutResult kept no predictions; rerun repeated_holdout")
    if not pred.is_probability:
        raise EvaluateError(
            f"{result.name}: its scores are decision values, not probabilities; calibration needs predict_proba"
        )
    return calibration(pred.y, pred.score, bins)
