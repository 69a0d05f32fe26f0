"""From feature rows to an :class:`Evaluation`: one prediction call of a fitted model per batch."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from grasplab.errors import SearchError
from grasplab.learn.model_io import FittedModel
from grasplab.search.types import Evaluation

__all__ = ["model_evaluation"]


def model_evaluation(model: FittedModel, X: np.ndarray, reasons: Sequence[str] | None = None) -> Evaluation:
    """Score n feature rows with ``model`` in one call; rows with a reason or a NaN are discarded.

    Args:
        model: the fitted pipeline (z-score → selection → PCA → GP).
        X: (n, len(model.feature_names)) inputs in ``model.feature_names`` order; NaN allowed.
        reasons: n strings, "" where the row is usable (default: all usable).

    Returns:
        The :class:`Evaluation`: P(good), latent mean and variance, and the rows in the model's
        inner space (the GP's input: principal components after PCA) as ``embedding``.

    Raises:
        SearchError: ``X`` has the wrong shape.
    """
    X = np.asarray(X, dtype=float)
    d = len(model.feature_names)
    if X.ndim != 2 or X.shape[1] != d:
        raise SearchError(f"feature rows must be (n, {d}) in the model's order {list(model.feature_names)}, "
                          f"got shape {X.shape}")
    n = len(X)
    why = [str(r) for r in reasons] if reasons is not None else [""] * n
    if len(why) != n:
        raise SearchError(f"{len(why)} reasons for {n} rows")
    for i in range(n):
        if not why[i] and not np.isfinite(X[i]).all():
            bad = [model.feature_names[j] for j in np.flatnonzero(~np.isfinite(X[i]))]
            why[i] = "missing " + ", ".join(bad)
    valid = np.array([not r for r in why], dtype=bool)
    prob, mean, var = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    emb = None
    if valid.any():
        p, m, v, _ = model.predict(X[valid])
        prob[valid], mean[valid], var[valid] = p, m, np.maximum(v, 0.0)
        inner = model.pipeline[:-1].transform(X[valid]) if len(model.pipeline) > 1 else X[valid]
        emb = np.full((n, inner.shape[1]), np.nan)
        emb[valid] = inner
    return Evaluation(prob=prob, mean=mean, var=var, valid=valid, reason=tuple(why), embedding=emb)
