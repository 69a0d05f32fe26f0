"""Single-metric threshold classifier (goins-2016 §3.3, §3.5, Table 3).

"If the metric value was greater or less than a desired threshold value, the grasp was
considered a good grasp." A metric is turned into an *oriented score* (larger = more likely
good) by one of three directions, learned from the training rows only:

- ``"larger"``: score = x (Table 1 footnote a: larger is better);
- ``"smaller"``: score = -x (footnote b);
- ``"mid"``: score = -|x - c|, ``c`` the median of the good rows' values (footnote c:
  mid-range is better);
- ``"auto"``: whichever of the three has the largest training AUC (ties: larger, smaller,
  mid, in that order).

The operating threshold maximises Youden's J = TPR - FPR on the training rows. The ROC of the
score is what the evaluation layer measures; the threshold only matters for ``predict``.

``fit_threshold_rule`` is the array-level core; ``ThresholdClassifier`` wraps it in the
scikit-learn contract. ``grasplab.evaluate.screen`` calls the core directly to evaluate twelve
metrics over a hundred splits without per-split estimator overhead.
"""

from dataclasses import dataclass

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.multiclass import type_of_target
from sklearn.utils.validation import check_is_fitted, validate_data

from grasplab.errors import LearnError
from grasplab.learn.screening import LearnInputError
from grasplab.util import check_count

DIRECTIONS: tuple[str, ...] = ("larger", "smaller", "mid")
"""The learned directions, in the order that breaks ties of training AUC."""


@dataclass(frozen=True)
class ThresholdRule:
    """A fitted single-metric rule: orientation and Youden threshold.

    Attributes:
        direction: "larger", "smaller" or "mid".
        center: the mid-range centre ``c`` (median of the good training values), in the
            metric's units; NaN unless ``direction == "mid"``.
        threshold: oriented-score threshold; a row is predicted good when
            ``score(x) > threshold``.
        train_auc: AUC of the oriented score on the training rows, in [0, 1].
    """

    direction: str
    center: float
    threshold: float
    train_auc: float

    def __post_init__(self) -> None:
        if self.direction not in DIRECTIONS:
            raise LearnError(f"ThresholdRule: direction must be one of {DIRECTIONS}, got {self.direction!r}")
        if (self.direction == "mid") == bool(np.isnan(self.center)):
            raise LearnError("ThresholdRule: center must be finite for direction 'mid' and NaN otherwise")

    def score(self, x: np.ndarray) -> np.ndarray:
        """Oriented score of metric values.

        Args:
            x: (n,) float, metric values.

        Returns:
            (n,) float, larger = more likely good (metric units; <= 0 for "mid").
        """
        return _orient(np.asarray(x, dtype=float), self.direction, self.center)

    def decision(self, x: np.ndarray) -> np.ndarray:
        """Oriented score minus threshold (``ThresholdClassifier.decision_function``).

        Args:
            x: (n,) float, metric values.

        Returns:
            (n,) float, > 0 where the rule says good (metric units).
        """
        return self.score(x) - self.threshold


def _orient(x: np.ndarray, direction: str, center: float) -> np.ndarray:
    if direction == "larger":
        return x
    if direction == "smaller":
        return -x
    return -np.abs(x - center)


def _sorted_counts(score: np.ndarray, good: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cumulative true/false positives at each distinct score, from the highest down.

    Returns:
        values: (m,) distinct scores, decreasing.
        tps: (m,) good rows with score >= values[i].
        fps: (m,) bad rows with score >= values[i].
    """
    order = np.argsort(-score, kind="stable")
    s = score[order]
    g = good[order]
    change = np.empty(s.shape[0], dtype=bool)  # last row of each run of equal scores
    np.not_equal(s[1:], s[:-1], out=change[:-1])
    change[-1] = True
    last = np.flatnonzero(change)
    tps = np.cumsum(g)[last]
    fps = (last + 1) - tps
    return s[last], tps, fps


def _auc_from_counts(tps: np.ndarray, fps: np.ndarray) -> float:
    P, N = tps[-1], fps[-1]
    # trapezoid over the ROC vertices from (0, 0) (ties are one diagonal step: count half)
    dfp = np.diff(fps, prepend=0)
    tp_sum = tps + np.concatenate(([0], tps[:-1]))
    return float(np.dot(dfp, tp_sum) / (2.0 * P * N))


def _youden_threshold(values: np.ndarray, tps: np.ndarray, fps: np.ndarray) -> float:
    P, N = tps[-1], fps[-1]
    # J * P * N in exact integer arithmetic: float J ties (2/3 vs 1 - 1/3) must stay ties
    j = tps * N - fps * P
    k = int(np.argmax(j)) + 1  # first maximum: the highest such threshold
    if j[k - 1] <= 0:
        k = 0  # vertex 0, nothing predicted good, has J = 0 and comes first
    if k == 0:
        return float(values[0])  # score > highest value: nothing good
    if k == values.shape[0]:
        return float(np.nextafter(values[-1], -np.inf))  # unreachable (J = 0 ties go to k = 0)
    hi, lo = values[k - 1], values[k]
    mid = 0.5 * hi + 0.5 * lo  # between the k-th and (k+1)-th distinct score
    return float(mid if lo <= mid < hi else lo)


def fit_threshold_rule(x: np.ndarray, good: np.ndarray, direction: str = "auto") -> ThresholdRule:
    """Fit a single-metric threshold rule on training rows.

    Args:
        x: (n,) float, finite metric values of the training rows.
        good: (n,) bool, True for good rows; both classes present.
        direction: "auto", "larger", "smaller" or "mid".

    Returns:
        The fitted ``ThresholdRule``; its threshold maximises Youden's J on these rows, and
        among equal J the highest threshold (fewest predicted good) wins.

    Raises:
        LearnError: unknown direction.
        LearnInputError: a single class.
    """
    if direction not in ("auto",) + DIRECTIONS:
        raise LearnError(f"direction must be one of auto, larger, smaller, mid; got {direction!r}")
    x = np.asarray(x, dtype=float)
    good = np.asarray(good, dtype=bool)
    n_good = int(good.sum())
    if n_good == 0 or n_good == good.shape[0]:
        raise LearnInputError(
            f"threshold rule needs good and bad training rows; got one class ({n_good} good of {good.shape[0]})"
        )
    center = float(np.median(x[good]))
    candidates = DIRECTIONS if direction == "auto" else (direction,)
    best = None
    for d in candidates:
        c = center if d == "mid" else float("nan")
        if d == "smaller" and best is not None and best[0] == "larger":
            # AUC(-x) = 1 - AUC(x) exactly (ties count half either way): skip a sort
            auc = 1.0 - best[1]
            counts = None
        else:
            counts = _sorted_counts(_orient(x, d, c), good)
            auc = _auc_from_counts(counts[1], counts[2])
        if best is None or auc > best[1]:
            best = (d, auc, c, counts)
    d, auc, c, counts = best
    if counts is None:
        counts = _sorted_counts(_orient(x, d, c), good)
    return ThresholdRule(direction=d, center=c, threshold=_youden_threshold(*counts), train_auc=auc)


class ThresholdClassifier(ClassifierMixin, BaseEstimator):
    """Classify grasps by thresholding one metric column (goins-2016 Table 3 baseline).

    The direction (see the module docstring) and the Youden-J threshold are learned in ``fit``
    from the training rows only. ``decision_function`` is the oriented score shifted by the
    threshold, so that, as scikit-learn expects of a binary classifier, it is positive exactly
    where ``predict`` says good. The shift is monotone, so its ROC is that of the oriented
    score, except that floating-point subtraction may merge scores closer than one rounding
    unit into ties (which, for the mid-range score ``-|x - c|``, are mostly rounding
    artefacts of values equidistant from ``c``). There is no ``predict_proba``: a threshold
    gives no calibrated probability.

    Args:
        direction: "auto" (learned), "larger", "smaller" or "mid".
        feature: index of the column of X to threshold.

    Attributes:
        classes_: (2,) the labels; ``classes_[1]`` is "good".
        direction_: the direction used: "larger", "smaller" or "mid".
        center_: mid-range centre (median of the good training values, metric units); NaN
            unless ``direction_ == "mid"``.
        threshold_: oriented-score threshold; predicted good where score > ``threshold_``.
        train_auc_: training AUC of the oriented score (the ``score``, before the shift).
        n_features_in_: number of columns of X.
        feature_names_in_: column names, when fitted on a DataFrame.
    """

    def __init__(self, direction: str = "auto", feature: int = 0):
        self.direction = direction
        self.feature = feature

    def fit(self, X, y):
        """Learn direction, centre and threshold from training rows.

        Args:
            X: (n, d) float, training rows; only column ``feature`` is used.
            y: (n,) two class labels (0 bad / 1 good).

        Returns:
            self.

        Raises:
            LearnError: an invalid ``direction`` or ``feature``.
            LearnInputError: ``feature`` beyond the columns of X, or y not binary (one class,
                several classes, continuous).
        """
        if self.direction not in ("auto",) + DIRECTIONS:
            raise LearnError(
                f"ThresholdClassifier: direction must be one of auto, larger, smaller, mid; got {self.direction!r}"
            )
        X, y = validate_data(self, X, y, dtype=np.float64)
        check_count(self.feature, "ThresholdClassifier.feature (a column index)", 0, error=LearnError)
        if self.feature >= X.shape[1]:
            raise LearnInputError(
                f"ThresholdClassifier: feature={self.feature} is not a column of X "
                f"(n_features = {X.shape[1]}); valid: 0 to {X.shape[1] - 1}"
            )
        y_type = type_of_target(y, input_name="y")
        if y_type not in ("binary", "multiclass"):
            raise LearnInputError(f"Unknown label type: {y_type}. ThresholdClassifier needs two class labels")
        classes = np.unique(y)
        if classes.shape[0] > 2:
            raise LearnInputError(
                f"Only binary classification is supported. The type of the target is {y_type} "
                f"({classes.shape[0]} classes)."
            )
        if classes.shape[0] < 2:
            raise LearnInputError("ThresholdClassifier needs two classes in y, got one class")
        rule = fit_threshold_rule(X[:, self.feature], y == classes[1], self.direction)
        self.classes_ = classes
        self.direction_ = rule.direction
        self.center_ = rule.center
        self.threshold_ = rule.threshold
        self.train_auc_ = rule.train_auc
        return self

    def decision_function(self, X):
        """Oriented score minus threshold: larger = more likely good, > 0 = predicted good.

        Args:
            X: (m, d) float.

        Returns:
            (m,) float, in the metric's units.
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        rule = ThresholdRule(self.direction_, self.center_, self.threshold_, self.train_auc_)
        return rule.decision(X[:, self.feature])

    def predict(self, X):
        """Predicted labels at the Youden threshold.

        Args:
            X: (m, d) float.

        Returns:
            (m,) labels from ``classes_``.
        """
        check_is_fitted(self)
        return self.classes_[(self.decision_function(X) > 0).astype(int)]

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False
        tags.classifier_tags.poor_score = True  # one column, one cut: blobs checks expect more
        return tags
