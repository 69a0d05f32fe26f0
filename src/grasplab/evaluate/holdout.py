"""Repeated randomised stratified hold-out: goins-2016 §3.5's "100 x 80/20" protocol.

Each repeat draws a stratified 80/20 split, fits a fresh clone of the estimator on the 80 %,
and scores the 20 %. The per-repeat ROC curves are summarised by ``roc.roc_summary``; the
pooled out-of-fold predictions are kept so that calibration and operating thresholds need no
refit.

Splits are a pure function of ``(y, test_size, seed, repeat index)``: split i is the same
whether 10 or 100 repeats are drawn, in one process or many.
"""

from collections.abc import Sequence

import numpy as np
from sklearn.base import clone

from grasplab.errors import EvaluateError
from grasplab.evaluate._validate import check_labels, check_levels, check_xy
from grasplab.evaluate.results import DEFAULT_FPR_LEVELS, HoldoutPredictions, HoldoutResult
from grasplab.evaluate.roc import DEFAULT_FPR_GRID, _summary, _vertices
from grasplab.util import Progress, check_count, check_fraction, check_n_jobs, ordered_map

#: Fewest rows of each class allowed on each side of a split.
MIN_PER_CLASS = 2

Split = tuple[np.ndarray, np.ndarray]

#: The stage name ``repeated_holdout`` gives its ``progress`` callback.
STAGE = "holdout"

#: SeedSequence spawn-key streams, so that different protocols never share random draws.
SPLIT_STREAM = 0
SUBSET_STREAM = 1


def _rng(seed: int, stream: int, i: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(stream, i)))


def _n_test(n: int, test_size: float) -> int:
    return int(np.floor(test_size * n + 0.5))  # round half up, not to even


def _min_class_rows(test_size: float) -> int:
    """Fewest rows of a class that leave MIN_PER_CLASS on both sides of the split."""
    m = 2 * MIN_PER_CLASS
    while min(_n_test(m, test_size), m - _n_test(m, test_size)) < MIN_PER_CLASS:
        m += 1
    return m


def stratified_splits(y, repeats: int = 100, test_size: float = 0.2, seed: int = 0) -> list[Split]:
    """Randomised stratified train/test splits (goins-2016 §3.5).

    Each class is split on its own: ``round(test_size * n_class)`` of its rows, drawn at
    random, go to the test set, so every test set has the table's class ratio. Split i is
    drawn from ``SeedSequence(seed, spawn_key=(0, i))``.

    Args:
        y: (n,) int, 1 good, 0 bad.
        repeats: number of splits, >= 1.
        test_size: fraction of each class held out, in (0, 1).
        seed: integer seed.

    Returns:
        ``repeats`` pairs ``(train_idx, test_idx)`` of sorted (n_train,), (n_test,) int row
        indices, disjoint and covering all rows.

    Raises:
        EvaluateError: labels not 0/1, invalid arguments, or a class too small to put at least
            2 of its rows in each of the training and test sets.
    """
    y = check_labels(y)
    repeats = check_count(repeats, "repeats", 1, error=EvaluateError)
    test_size = check_fraction(test_size, "test_size", error=EvaluateError)
    seed = check_count(seed, "seed", 0, error=EvaluateError)
    members = []
    for label, what in ((1, "good"), (0, "bad")):
        rows = np.flatnonzero(y == label)
        k = _n_test(rows.shape[0], test_size)
        if k < MIN_PER_CLASS or rows.shape[0] - k < MIN_PER_CLASS:
            need = _min_class_rows(test_size)
            raise EvaluateError(
                f"too few {what} rows for a stratified split: {rows.shape[0]} {what} of {y.shape[0]} rows puts "
                f"{k} in test and {rows.shape[0] - k} in training at test_size={test_size}; at least "
                f"{MIN_PER_CLASS} are needed on each side, i.e. at least {need} {what} rows"
            )
        members.append((rows, k))
    splits = []
    for i in range(repeats):
        rng = _rng(seed, SPLIT_STREAM, i)
        test = np.concatenate([rng.permutation(rows)[:k] for rows, k in members])
        mask = np.zeros(y.shape[0], dtype=bool)
        mask[test] = True
        splits.append((np.flatnonzero(~mask), np.flatnonzero(mask)))
    return splits


def check_splits(splits: Sequence[Split], y: np.ndarray) -> list[Split]:
    """Validate caller-supplied splits: int indices in range, disjoint, both classes on each side.

    Args:
        splits: r pairs ``(train_idx, test_idx)``.
        y: (n,) int 0/1 labels.

    Returns:
        The splits as lists of int arrays.

    Raises:
        EvaluateError: naming the first bad split and what is wrong.
    """
    n = y.shape[0]
    if len(splits) == 0:
        raise EvaluateError("splits: expected at least one (train_idx, test_idx) pair, got none")
    out = []
    for i, pair in enumerate(splits):
        if len(pair) != 2:
            raise EvaluateError(f"split {i}: expected a (train_idx, test_idx) pair, got {len(pair)} items")
        tr, te = (np.asarray(a) for a in pair)
        for part, idx in (("train", tr), ("test", te)):
            if idx.ndim != 1 or idx.shape[0] == 0 or not np.issubdtype(idx.dtype, np.integer):
                raise EvaluateError(
                    f"split {i}: {part} indices must be a non-empty 1-D int array, got {idx.dtype} {idx.shape}"
                )
            if idx.min() < 0 or idx.max() >= n:
                raise EvaluateError(f"split {i}: {part} indices must lie in [0, {n - 1}]")
            n_good = int(y[idx].sum())
            if n_good == 0 or n_good == idx.shape[0]:
                raise EvaluateError(
                    f"split {i}: the {part} set needs good and bad rows, "
                    f"got {n_good} good and {idx.shape[0] - n_good} bad"
                )
        if np.intersect1d(tr, te).shape[0]:
            raise EvaluateError(f"split {i}: train and test indices overlap")
        out.append((tr.astype(np.intp), te.astype(np.intp)))
    return out


def fit_score(estimator, X: np.ndarray, y: np.ndarray, train: np.ndarray, test: np.ndarray) -> tuple[np.ndarray, bool]:
    """Fit a clone on the training rows and score the test rows.

    Args:
        estimator: unfitted scikit-learn classifier (or pipeline) for labels 0/1.
        X: (n, d) float table.
        y: (n,) int 0/1 labels.
        train: (n_train,) int rows to fit on.
        test: (n_test,) int rows to score.

    Returns:
        score: (n_test,) float, P(good) from ``predict_proba`` if the fitted model has it,
            else ``decision_function`` (larger = more likely good).
        is_probability: which of the two it is.

    Raises:
        EvaluateError: the model has neither method, does not know class 1, or returns
            non-finite scores or probabilities outside [0, 1].
    """
    model = clone(estimator).fit(X[train], y[train])
    if hasattr(model, "predict_proba"):
        classes = list(getattr(model, "classes_", [0, 1]))
        if 1 not in classes:
            raise EvaluateError(f"{type(model).__name__}: fitted classes {classes} do not include 1 (good)")
        score = np.asarray(model.predict_proba(X[test]), dtype=float)[:, classes.index(1)]
        is_prob = True
    elif hasattr(model, "decision_function"):
        score = np.asarray(model.decision_function(X[test]), dtype=float).ravel()
        is_prob = False
    else:
        raise EvaluateError(
            f"{type(model).__name__} has neither predict_proba nor decision_function; an evaluated model needs one"
        )
    if score.shape != (test.shape[0],) or not np.all(np.isfinite(score)):
        raise EvaluateError(f"{type(model).__name__}: test scores must be {test.shape[0]} finite numbers")
    if is_prob and (score.min() < 0.0 or score.max() > 1.0):
        raise EvaluateError(
            f"{type(model).__name__}.predict_proba gave values in [{score.min()}, {score.max()}], outside [0, 1]"
        )
    return score, is_prob


def summarize_holdout(
    name: str,
    y: np.ndarray,
    splits: Sequence[Split],
    scores: Sequence[np.ndarray],
    is_probability: bool,
    *,
    fpr_levels: np.ndarray,
    test_size: float,
    seed: int | None,
) -> HoldoutResult:
    """Build a ``HoldoutResult`` from the test scores of each split.

    Args:
        name: what was evaluated.
        y: (n,) int 0/1 labels.
        splits: r ``(train_idx, test_idx)`` pairs.
        scores: r arrays, scores[i] of shape (len(test_idx_i),).
        is_probability: whether the scores are P(good) (then Brier is computed).
        fpr_levels: (k,) FPR levels.
        test_size: fraction held out.
        seed: seed of the splits, or None.

    Returns:
        The ``HoldoutResult`` with pooled ``predictions``.
    """
    curves = []
    brier = np.full(len(splits), np.nan)
    for i, ((_, te), score) in enumerate(zip(splits, scores, strict=True)):
        good = y[te].astype(bool)
        fpr, tpr, _ = _vertices(good, score)
        curves.append((fpr, tpr))
        if is_probability:
            brier[i] = float(np.mean((score - good) ** 2))
    roc, aucs, at = _summary(curves, fpr_levels, DEFAULT_FPR_GRID)
    tests = [te for _, te in splits]
    predictions = HoldoutPredictions(
        repeat=np.concatenate([np.full(te.shape[0], i) for i, te in enumerate(tests)]),
        index=np.concatenate(tests),
        y=np.concatenate([y[te] for te in tests]),
        score=np.concatenate(scores),
        is_probability=is_probability,
    )
    return HoldoutResult(
        name=name, auc=aucs, tpr_at=at, roc=roc, brier=brier, test_size=test_size, seed=seed, predictions=predictions
    )


def resolve_splits(
    y: np.ndarray, splits: Sequence[Split] | None, repeats: int, test_size: float, seed: int
) -> tuple[list[Split], float, int | None]:
    """The splits to use, with the test fraction and seed to record."""
    if splits is None:
        return stratified_splits(y, repeats, test_size, seed), float(test_size), int(seed)
    checked = check_splits(splits, y)
    return checked, float(np.mean([te.shape[0] / y.shape[0] for _, te in checked])), None


def repeated_holdout(
    estimator,
    X,
    y,
    *,
    name: str,
    splits: Sequence[Split] | None = None,
    repeats: int = 100,
    test_size: float = 0.2,
    seed: int = 0,
    fpr_levels=DEFAULT_FPR_LEVELS,
    n_jobs: int = 1,
    progress: Progress | None = None,
) -> HoldoutResult:
    """Evaluate a model over repeated stratified train/test splits (goins-2016 §3.5).

    For each split a clone of ``estimator`` is fitted on the training rows; its test score is
    ``predict_proba[:, 1]`` when it has one, else ``decision_function``.

    Args:
        estimator: unfitted scikit-learn binary classifier or pipeline (labels 0/1).
        X: (n, d) float table of metric values.
        y: (n,) int, 1 good, 0 bad.
        name: label for reports ("GP (9 metrics)").
        splits: ``(train_idx, test_idx)`` pairs to use instead of drawing them (e.g. the
            same splits for several models); ``repeats``, ``test_size`` and ``seed`` are then
            ignored.
        repeats: number of splits to draw (paper: 100).
        test_size: fraction held out per class (paper: 0.2).
        seed: seed of the splits.
        fpr_levels: (k,) FPR levels for TPR (default 0.05, 0.10, 0.15).
        n_jobs: 1 serial; > 1 or -1 runs splits in parallel processes with identical results.
        progress: optional ``progress("holdout", done, total)`` after each finished split
            (``grasplab.util.Progress``).

    Returns:
        ``HoldoutResult`` with per-repeat AUC, TPR at levels and Brier (NaN without
        probabilities), the vertically averaged ROC, and the pooled out-of-fold
        ``predictions``.

    Raises:
        EvaluateError: bad table or labels, a class too small for the split, bad splits or
            arguments, or a model without usable scores.
    """
    X, y = check_xy(X, y)
    n_jobs = check_n_jobs(n_jobs, error=EvaluateError)
    levels = check_levels(fpr_levels)
    use, frac, used_seed = resolve_splits(y, splits, repeats, test_size, seed)
    jobs = [(estimator, X, y, tr, te) for tr, te in use]
    out = ordered_map(fit_score, jobs, n_jobs, progress=progress, stage=STAGE)
    kinds = {is_prob for _, is_prob in out}
    if len(kinds) != 1:
        raise EvaluateError(f"{name}: some splits gave probabilities and others decision values; cannot pool them")
    return summarize_holdout(
        name, y, use, [s for s, _ in out], kinds.pop(), fpr_levels=levels, test_size=frac, seed=used_seed
    )
