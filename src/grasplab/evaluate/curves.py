"""Learning curves (goins-2016 Fig. 7) and AUC against the number of PCs kept (§4.2).

Both reuse the hold-out machinery: same split streams, same fit/score step, same parallel
runner, so their numbers are comparable with ``repeated_holdout`` on the same seed.

Progress stage names: "learning curve" and "pca curve".
"""

from collections.abc import Callable, Sequence

import numpy as np
from sklearn.decomposition import PCA

from grasplab.errors import EvaluateError
from grasplab.evaluate._validate import check_xy
from grasplab.evaluate.holdout import SUBSET_STREAM, Split, _rng, fit_score, resolve_splits, stratified_splits
from grasplab.evaluate.results import LearningCurve, PcaCurve
from grasplab.evaluate.roc import _curve_auc, _mean_se, _vertices
from grasplab.learn.preprocess import ZScore
from grasplab.util import Progress, check_count, check_fraction, check_n_jobs, ordered_map

#: Fewest rows of each class in a learning-curve training subset.
MIN_SUBSET_PER_CLASS = 2


def _test_auc(estimator, X: np.ndarray, y: np.ndarray, train: np.ndarray, test: np.ndarray) -> float:
    score, _ = fit_score(estimator, X, y, train, test)
    return _curve_auc(*_vertices(y[test].astype(bool), score)[:2])


def _subset_counts(size: int, n_good: int, n_bad: int) -> int:
    """Good rows in a stratified subset of ``size`` from a pool of n_good + n_bad rows."""
    k = int(np.floor(size * n_good / (n_good + n_bad) + 0.5))
    lo = max(MIN_SUBSET_PER_CLASS, size - n_bad)
    hi = min(size - MIN_SUBSET_PER_CLASS, n_good)
    return int(np.clip(k, lo, hi))


def learning_curve(
    estimator,
    X,
    y,
    *,
    sizes: Sequence[int],
    repeats: int = 20,
    test_size: float = 0.2,
    seed: int = 0,
    n_jobs: int = 1,
    progress: Progress | None = None,
    name: str | None = None,
) -> LearningCurve:
    """Test AUC against training-set size (goins-2016 Fig. 7).

    Repeat i draws the stratified test set of ``stratified_splits(y, repeats, test_size,
    seed)[i]``; from the remaining rows it draws, with ``SeedSequence(seed, spawn_key=(1,
    i))``, one random order of each class, and the training subset of size s is the first
    rows of each class in that order, in the remaining rows' class ratio (rounded, at least
    2 of each class). Subsets are therefore nested (a larger size adds rows), which makes
    the curve's steps differences of data, not of draws. Every size of a repeat is scored on
    that repeat's test set.

    Args:
        estimator: unfitted scikit-learn binary classifier or pipeline (labels 0/1).
        X: (n, d) float table.
        y: (n,) int, 1 good, 0 bad.
        sizes: (m,) training-set sizes in rows, each in [4, number of non-test rows].
        repeats: repeats per size.
        test_size: fraction of each class in the test set.
        seed: seed of the splits and subsets.
        n_jobs: 1 serial; > 1 or -1 parallel processes with identical results.
        progress: optional ``progress("learning curve", done, total)`` after each (repeat,
            size) fit (``grasplab.util.Progress``).
        name: label for reports (default: the estimator's class name).

    Returns:
        ``LearningCurve`` with sizes sorted increasing, mean and SE of the test AUC, and the
        (repeats, m) AUCs.

    Raises:
        EvaluateError: bad table, sizes out of range, or classes too small.
    """
    X, y = check_xy(X, y)
    n_jobs = check_n_jobs(n_jobs, error=EvaluateError)
    repeats = check_count(repeats, "repeats", 1, error=EvaluateError)
    test_size = check_fraction(test_size, "test_size", error=EvaluateError)
    sizes_arr = np.asarray(sizes)
    if sizes_arr.ndim != 1 or sizes_arr.shape[0] == 0 or not np.issubdtype(sizes_arr.dtype, np.integer):
        raise EvaluateError(f"sizes: expected a non-empty 1-D sequence of integers, got {sizes!r}")
    sizes_arr = np.unique(sizes_arr)
    splits = stratified_splits(y, repeats, test_size, seed)
    pool_good = int(y[splits[0][0]].sum())
    pool = splits[0][0].shape[0]
    low = 2 * MIN_SUBSET_PER_CLASS
    if sizes_arr[0] < low or sizes_arr[-1] > pool:
        raise EvaluateError(
            f"sizes must lie in [{low}, {pool}] (rows left after the {test_size:g} test split of {y.shape[0]}), "
            f"got {sizes_arr[0]} to {sizes_arr[-1]}"
        )
    jobs = []
    for i, (rest, test) in enumerate(splits):
        rng = _rng(int(seed), SUBSET_STREAM, i)
        good_order = rng.permutation(rest[y[rest] == 1])
        bad_order = rng.permutation(rest[y[rest] == 0])
        for s in sizes_arr:
            k = _subset_counts(int(s), pool_good, pool - pool_good)
            train = np.sort(np.r_[good_order[:k], bad_order[: int(s) - k]])
            jobs.append((estimator, X, y, train, test))
    aucs = np.array(ordered_map(_test_auc, jobs, n_jobs, progress=progress, stage="learning curve"))
    aucs = aucs.reshape(repeats, sizes_arr.shape[0])
    mean, se = _mean_se(aucs)
    return LearningCurve(
        name=name if name is not None else type(estimator).__name__,
        sizes=sizes_arr.astype(int),
        auc_mean=mean,
        auc_se=se,
        n_repeats=repeats,
        auc=aucs,
    )


def pca_curve(
    make_estimator: Callable[[int], object],
    X,
    y,
    *,
    n_components_list: Sequence[int],
    explained_variance_ratio=None,
    splits: Sequence[Split] | None = None,
    repeats: int = 100,
    test_size: float = 0.2,
    seed: int = 0,
    n_jobs: int = 1,
    progress: Progress | None = None,
) -> PcaCurve:
    """Test AUC against the number of principal components kept (goins-2016 §4.2).

    ``make_estimator(k)`` must return an unfitted pipeline that fits its own scaling and PCA
    on each training split and keeps k components (e.g. ``make_pipeline(ZScore(), PCA(k),
    GPClassifier())``); every k is evaluated on the same splits.

    Args:
        make_estimator: k -> unfitted estimator keeping the first k components.
        X: (n, d) float table (the selected metrics).
        y: (n,) int, 1 good, 0 bad.
        n_components_list: (p,) component counts, each in [1, d].
        explained_variance_ratio: (c,) variance fraction of each component to report; by
            default that of a PCA of the whole z-scored table (goins eq. 1), which describes
            the data and plays no part in the AUCs.
        splits: ``(train_idx, test_idx)`` pairs to use instead of drawing them.
        repeats: number of splits to draw.
        test_size: fraction held out per class.
        seed: seed of the splits.
        n_jobs: 1 serial; > 1 or -1 parallel processes with identical results.
        progress: optional ``progress("pca curve", done, total)`` after each (k, split) fit
            (``grasplab.util.Progress``).

    Returns:
        ``PcaCurve`` with the component counts in the order given and the (r, p) AUCs.

    Raises:
        EvaluateError: bad table, component counts out of range, bad splits.
    """
    X, y = check_xy(X, y)
    n_jobs = check_n_jobs(n_jobs, error=EvaluateError)
    ks = np.asarray(n_components_list)
    d = X.shape[1]
    ok = ks.ndim == 1 and ks.shape[0] > 0 and np.issubdtype(ks.dtype, np.integer)
    if not ok or ks.min() < 1 or ks.max() > d:
        raise EvaluateError(
            f"n_components_list: expected integers in [1, {d}] (the columns of X), got {n_components_list!r}"
        )
    if explained_variance_ratio is None:
        evr = PCA().fit(ZScore().fit_transform(X)).explained_variance_ratio_
    else:
        evr = np.asarray(explained_variance_ratio, dtype=float)
        if evr.ndim != 1:
            raise EvaluateError(f"explained_variance_ratio: expected a 1-D array, got shape {evr.shape}")
    use, _, _ = resolve_splits(y, splits, repeats, test_size, seed)
    jobs = [(make_estimator(int(k)), X, y, tr, te) for k in ks for tr, te in use]
    aucs = np.array(ordered_map(_test_auc, jobs, n_jobs, progress=progress, stage="pca curve"))
    aucs = aucs.reshape(ks.shape[0], len(use)).T
    mean, se = _mean_se(aucs)
    return PcaCurve(
        explained_variance_ratio=evr, n_components=ks.astype(int), auc_mean=mean, auc_se=se, auc=aucs
    )
