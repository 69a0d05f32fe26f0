"""Result records of the evaluation protocols: the contract between ``evaluate`` and ``report``.

All are frozen dataclasses of numpy arrays and plain numbers, checked on construction, so that
a report (or a JSON summary) can be written from them without re-running anything.
"""

from dataclasses import dataclass

import numpy as np

#: FPR levels at which the paper reports TPR (goins-2016 Tables 3 and 4).
DEFAULT_FPR_LEVELS: tuple[float, ...] = (0.05, 0.10, 0.15)


def _check_1d(name: str, a: np.ndarray, n: int | None = None) -> None:
    if a.ndim != 1 or (n is not None and a.shape[0] != n):
        want = f"({n},)" if n is not None else "1-D"
        raise ValueError(f"{name}: expected shape {want}, got {a.shape}")


def _check_lengths(record, names: tuple[str, ...], n: int | None = None) -> int:
    """Each named array field of ``record`` is (n,), n defaulting to the first one's length; returns n."""
    n = getattr(record, names[0]).shape[0] if n is None else n
    for name in names:
        _check_1d(name, getattr(record, name), n)
    return n


@dataclass(frozen=True)
class RocSummary:
    """A ROC curve vertically averaged over repeated splits (mean ± standard error).

    Attributes:
        fpr_grid: (g,) FPR values in [0, 1] at which TPR was averaged, increasing.
        tpr_mean: (g,) mean TPR at each grid FPR.
        tpr_se: (g,) standard error of the TPR over the repeats.
        fpr_levels: (k,) operating FPR levels (default 0.05, 0.10, 0.15).
        tpr_at_mean: (k,) mean TPR at each level.
        tpr_at_se: (k,) its standard error.
        success_at_mean: (k,) "% success" = TPR / (TPR + FPR) at each level, in [0, 1]
            (goins-2016 Table 3 footnote), computed from ``tpr_at_mean`` as the paper does
            (0.24 / (0.24 + 0.10) = 70.6 %), not averaged per repeat; NaN where TPR = FPR = 0.
        auc_mean: mean area under the ROC curve.
        auc_se: its standard error.
        n_repeats: number of splits averaged.
    """

    fpr_grid: np.ndarray
    tpr_mean: np.ndarray
    tpr_se: np.ndarray
    fpr_levels: np.ndarray
    tpr_at_mean: np.ndarray
    tpr_at_se: np.ndarray
    success_at_mean: np.ndarray
    auc_mean: float
    auc_se: float
    n_repeats: int

    def __post_init__(self) -> None:
        _check_lengths(self, ("fpr_grid", "tpr_mean", "tpr_se"))
        _check_lengths(self, ("fpr_levels", "tpr_at_mean", "tpr_at_se", "success_at_mean"))
        if self.n_repeats < 1:
            raise ValueError(f"n_repeats must be >= 1, got {self.n_repeats}")


@dataclass(frozen=True)
class HoldoutPredictions:
    """The pooled out-of-fold test predictions of a repeated hold-out, one entry per
    (repeat, test row): enough to compute calibration or an operating threshold without
    refitting. A row appears once for every repeat that held it out.

    Attributes:
        repeat: (N,) int, index of the split that made the prediction, in [0, r).
        index: (N,) int, row of the evaluated table that was predicted.
        y: (N,) int, its label: 1 good, 0 bad.
        score: (N,) float, the model's test score: P(good) in [0, 1] where
            ``is_probability``, else its ``decision_function`` (larger = more likely good).
        is_probability: whether ``score`` came from ``predict_proba``.
    """

    repeat: np.ndarray
    index: np.ndarray
    y: np.ndarray
    score: np.ndarray
    is_probability: bool

    def __post_init__(self) -> None:
        n = _check_lengths(self, ("repeat", "index", "y", "score"), self.score.shape[0])
        if self.is_probability and n and not (np.all(self.score >= 0.0) and np.all(self.score <= 1.0)):
            raise ValueError("score: probabilities must lie in [0, 1]")


@dataclass(frozen=True)
class HoldoutResult:
    """One model evaluated over repeated randomised stratified train/test splits.

    Attributes:
        name: what was evaluated ("GP (9 metrics)", "grasp_energy threshold", ...).
        auc: (r,) test AUC of each repeat.
        tpr_at: (r, k) test TPR at each FPR level of each repeat.
        roc: the vertically averaged ROC over the r repeats.
        brier: (r,) test Brier score of each repeat, NaN where the model gives no probability.
        test_size: fraction of rows held out per repeat (the mean fraction for
            caller-supplied splits).
        seed: the seed that drew the splits; None where the caller supplied the splits.
        predictions: the pooled out-of-fold test predictions (None if not kept).
    """

    name: str
    auc: np.ndarray
    tpr_at: np.ndarray
    roc: RocSummary
    brier: np.ndarray
    test_size: float
    seed: int | None
    predictions: HoldoutPredictions | None = None

    def __post_init__(self) -> None:
        r = _check_lengths(self, ("auc", "brier"))
        if self.tpr_at.shape != (r, self.roc.fpr_levels.shape[0]):
            raise ValueError(f"tpr_at: expected shape {(r, self.roc.fpr_levels.shape[0])}, got {self.tpr_at.shape}")


@dataclass(frozen=True)
class LearningCurve:
    """Test AUC as a function of training-set size (goins-2016 Fig. 7).

    Attributes:
        name: the model.
        sizes: (m,) number of training rows.
        auc_mean: (m,) mean test AUC at each size.
        auc_se: (m,) its standard error over the repeats.
        n_repeats: repeats per size.
        auc: (n_repeats, m) test AUC of each repeat at each size (None if not kept).
    """

    name: str
    sizes: np.ndarray
    auc_mean: np.ndarray
    auc_se: np.ndarray
    n_repeats: int
    auc: np.ndarray | None = None

    def __post_init__(self) -> None:
        m = _check_lengths(self, ("sizes", "auc_mean", "auc_se"))
        if self.auc is not None and self.auc.shape != (self.n_repeats, m):
            raise ValueError(f"auc: expected shape {(self.n_repeats, m)}, got {self.auc.shape}")


@dataclass(frozen=True)
class Calibration:
    """Reliability of predicted probabilities, pooled over the test sets of all repeats.

    Attributes:
        bin_edges: (b + 1,) probability bin edges in [0, 1].
        predicted: (b,) mean predicted probability in each bin (NaN for an empty bin).
        observed: (b,) observed fraction of good grasps in each bin (NaN for an empty bin).
        counts: (b,) number of pooled test predictions in each bin.
        brier: Brier score of the pooled predictions.
    """

    bin_edges: np.ndarray
    predicted: np.ndarray
    observed: np.ndarray
    counts: np.ndarray
    brier: float

    def __post_init__(self) -> None:
        b = self.counts.shape[0]
        _check_1d("bin_edges", self.bin_edges, b + 1)
        _check_lengths(self, ("predicted", "observed", "counts"), b)


@dataclass(frozen=True)
class GroupResult:
    """Leave-one-group-out evaluation (e.g. leave-one-object-out).

    Attributes:
        name: the model.
        groups: (g,) group labels, as strings.
        auc: (g,) AUC on each held-out group, NaN where the group has a single class.
        n: (g,) rows per group.
        n_good: (g,) good rows per group.
    """

    name: str
    groups: np.ndarray
    auc: np.ndarray
    n: np.ndarray
    n_good: np.ndarray

    def __post_init__(self) -> None:
        _check_lengths(self, ("groups", "auc", "n", "n_good"))


@dataclass(frozen=True)
class MetricScreen:
    """Per-metric screening (goins-2016 Table 3): t-test and threshold classifier per metric.

    Attributes:
        names: (m,) metric names.
        t_statistic: (m,) t statistic, good minus bad.
        p_value: (m,) two-tailed p-value on the whole table.
        significant: (m,) bool, p_value <= alpha.
        direction: (m,) direction the threshold classifier chose on the most repeats:
            "larger", "smaller" or "mid".
        results: one ``HoldoutResult`` of the threshold classifier per metric, in ``names`` order.
        alpha: significance level.
        welch: whether Welch's unequal-variance t-test was used (else Student's pooled).
        direction_votes: (m, 3) int, number of repeats on which each metric's threshold
            classifier chose "larger", "smaller", "mid" (columns in that order); None if not
            kept.
    """

    names: np.ndarray
    t_statistic: np.ndarray
    p_value: np.ndarray
    significant: np.ndarray
    direction: np.ndarray
    results: tuple[HoldoutResult, ...]
    alpha: float
    welch: bool
    direction_votes: np.ndarray | None = None

    def __post_init__(self) -> None:
        m = _check_lengths(self, ("names", "t_statistic", "p_value", "significant", "direction"))
        if len(self.results) != m:
            raise ValueError(f"results: expected {m} entries, got {len(self.results)}")
        if self.direction_votes is not None and self.direction_votes.shape != (m, 3):
            raise ValueError(f"direction_votes: expected shape {(m, 3)}, got {self.direction_votes.shape}")


@dataclass(frozen=True)
class PcaCurve:
    """PCA of the selected metrics and GP AUC against the number of components (§4.2).

    Attributes:
        explained_variance_ratio: (c,) variance explained by each component.
        n_components: (p,) component counts evaluated.
        auc_mean: (p,) mean test AUC of the GP using the first n components.
        auc_se: (p,) its standard error.
        auc: (r, p) test AUC of each repeat for each component count (None if not kept).
    """

    explained_variance_ratio: np.ndarray
    n_components: np.ndarray
    auc_mean: np.ndarray
    auc_se: np.ndarray
    auc: np.ndarray | None = None

    def __post_init__(self) -> None:
        p = _check_lengths(self, ("n_components", "auc_mean", "auc_se"))
        if self.auc is not None and (self.auc.ndim != 2 or self.auc.shape[1] != p):
            raise ValueError(f"auc: expected shape (r, {p}), got {self.auc.shape}")
