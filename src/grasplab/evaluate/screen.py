"""Per-metric screening, goins-2016 Table 3 (§3.3, §4.1): t-test and threshold ROC per metric.

For every metric column: a two-tailed t-test between good and bad grasps on the whole table,
and a single-metric threshold classifier (``learn.threshold``) evaluated by repeated hold-out
on the given splits, its direction learned on each training split.

The threshold classifier is evaluated with ``fit_threshold_rule`` directly instead of cloning
a ``ThresholdClassifier`` per split: the same code computes the same numbers (the tests check
that the results equal ``repeated_holdout(ThresholdClassifier(feature=j), ...)``), without the
estimator overhead that would dominate 12 metrics x 100 splits.
"""

from collections.abc import Sequence

import numpy as np

from grasplab.errors import EvaluateError
from grasplab.evaluate._validate import check_levels, check_xy
from grasplab.evaluate.holdout import Split, resolve_splits, summarize_holdout
from grasplab.evaluate.results import DEFAULT_FPR_LEVELS, HoldoutResult, MetricScreen
from grasplab.learn.screening import t_tests
from grasplab.learn.threshold import DIRECTIONS, fit_threshold_rule
from grasplab.util import Progress, check_n_jobs, check_real, ordered_map


def _screen_one(
    x: np.ndarray,
    y: np.ndarray,
    splits: Sequence[Split],
    name: str,
    levels: np.ndarray,
    test_size: float,
    seed: int | None,
) -> tuple[HoldoutResult, np.ndarray]:
    """Threshold classifier of one metric over all splits; also the direction votes (3,)."""
    good = y.astype(bool)
    scores = []
    votes = np.zeros(len(DIRECTIONS), dtype=int)
    for tr, te in splits:
        rule = fit_threshold_rule(x[tr], good[tr], "auto")
        votes[DIRECTIONS.index(rule.direction)] += 1
        scores.append(rule.decision(x[te]))
    result = summarize_holdout(
        f"{name} threshold", y, splits, scores, False, fpr_levels=levels, test_size=test_size, seed=seed
    )
    return result, votes


def screen_metrics(
    X,
    y,
    names: Sequence[str],
    *,
    splits: Sequence[Split] | None = None,
    repeats: int = 100,
    test_size: float = 0.2,
    seed: int = 0,
    alpha: float = 0.05,
    welch: bool = False,
    fpr_levels=DEFAULT_FPR_LEVELS,
    n_jobs: int = 1,
    progress: Progress | None = None,
) -> MetricScreen:
    """Screen every metric column: t-test on the whole table and threshold ROC (Table 3).

    Args:
        X: (n, d) float, one column per metric.
        y: (n,) int, 1 good, 0 bad.
        names: (d,) metric names, in column order.
        splits: ``(train_idx, test_idx)`` pairs to use (e.g. the same as the GP's); by default
            ``stratified_splits(y, repeats, test_size, seed)``.
        repeats: number of splits to draw (paper: 100).
        test_size: fraction held out per class (paper: 0.2).
        seed: seed of the splits.
        alpha: significance level of the t-test (paper: 0.05), in [0, 1].
        welch: Welch's unequal-variance t-test instead of Student's pooled one.
        fpr_levels: (k,) FPR levels for TPR and "% success".
        n_jobs: 1 serial; > 1 or -1 spreads metrics over processes, identical results.
        progress: optional ``progress("screen", done, total)`` after each metric
            (``grasplab.util.Progress``).

    Returns:
        ``MetricScreen`` in column order (sort by ``p_value`` for the paper's table), with the
        direction chosen on the most splits (ties: larger, smaller, mid) and
        ``direction_votes`` (d, 3) counting the splits that chose each direction.

    Raises:
        EvaluateError: bad table, names or arguments; too few rows of a class.
    """
    X, y = check_xy(X, y)
    n_jobs = check_n_jobs(n_jobs, error=EvaluateError)
    levels = check_levels(fpr_levels)
    names = [str(nm) for nm in names] if not isinstance(names, str) else None
    if names is None or len(names) != X.shape[1]:
        raise EvaluateError(f"names: expected {X.shape[1]} metric names (one per column of X), got {names!r}")
    alpha = check_real(alpha, "alpha", low=0.0, high=1.0, error=EvaluateError)
    use, frac, used_seed = resolve_splits(y, splits, repeats, test_size, seed)
    t, p = t_tests(X, y, welch=bool(welch))
    jobs = [(X[:, j], y, use, names[j], levels, frac, used_seed) for j in range(X.shape[1])]
    out = ordered_map(_screen_one, jobs, n_jobs, progress=progress, stage="screen")
    votes = np.stack([v for _, v in out])
    return MetricScreen(
        names=np.array(names),
        t_statistic=t,
        p_value=p,
        significant=p <= alpha,
        direction=np.array([DIRECTIONS[int(np.argmax(v))] for v in votes]),
        results=tuple(r for r, _ in out),
        alpha=alpha,
        welch=bool(welch),
        direction_votes=votes,
    )
