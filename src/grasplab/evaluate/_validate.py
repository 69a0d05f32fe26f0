"""Array input checks shared by the evaluation protocols (private; scalar checks are ``grasplab.util``'s)."""

import numpy as np

from grasplab.errors import EvaluateError


def check_labels(y, *, n: int | None = None, name: str = "y") -> np.ndarray:
    """0/1 labels as an int array.

    Args:
        y: (n,) labels, 1 good and 0 bad (bool accepted).
        n: required length, if known.
        name: what to call the array in messages.

    Returns:
        (n,) int array of 0 and 1.
    """
    y = np.asarray(y)
    if y.ndim != 1 or (n is not None and y.shape[0] != n):
        want = f"({n},)" if n is not None else "1-D (n,)"
        raise EvaluateError(f"{name}: expected shape {want}, got {y.shape}")
    if y.dtype == bool:
        return y.astype(int)
    if not np.issubdtype(y.dtype, np.number):
        raise EvaluateError(f"{name}: labels must be 0 (bad) or 1 (good), got dtype {y.dtype}")
    labels = np.unique(y)
    if not np.all(np.isin(labels, (0, 1))):
        shown = labels[:5].tolist()
        raise EvaluateError(f"{name}: labels must be 0 (bad) or 1 (good), got values {shown}")
    return y.astype(int)


def check_scores(score, n: int, *, name: str = "score") -> np.ndarray:
    """Finite float scores of length n."""
    score = np.asarray(score, dtype=float)
    if score.ndim != 1 or score.shape[0] != n:
        raise EvaluateError(f"{name}: expected shape ({n},) to match y, got {score.shape}")
    if not np.all(np.isfinite(score)):
        bad = int(np.sum(~np.isfinite(score)))
        raise EvaluateError(f"{name}: {bad} of {n} values are NaN or inf; scores must be finite")
    return score


def check_both_classes(y: np.ndarray, what: str) -> None:
    n_good = int(y.sum())
    if n_good == 0 or n_good == y.shape[0]:
        raise EvaluateError(
            f"{what} needs good and bad rows; got {n_good} good and {y.shape[0] - n_good} bad"
        )


def check_xy(X, y) -> tuple[np.ndarray, np.ndarray]:
    """A (n, d) float table and its (n,) 0/1 labels."""
    X = np.asarray(X, dtype=float)
    if X.ndim != 2:
        raise EvaluateError(f"X: expected a 2-D (n, d) array, got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        rows = np.flatnonzero(~np.all(np.isfinite(X), axis=1))
        raise EvaluateError(f"X: {rows.shape[0]} rows contain NaN or inf (first: row {rows[0]}); values must be finite")
    return X, check_labels(y, n=X.shape[0])


def check_levels(levels, name: str = "fpr_levels") -> np.ndarray:
    levels = np.atleast_1d(np.asarray(levels, dtype=float))
    ok = levels.ndim == 1 and levels.shape[0] > 0 and np.all(np.isfinite(levels))
    if not ok or np.any(levels < 0) or np.any(levels > 1):
        raise EvaluateError(f"{name}: expected a non-empty 1-D sequence of FPR values in [0, 1], got {levels.tolist()}")
    return levels
