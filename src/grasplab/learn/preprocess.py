"""Preprocessing transformers of goins-2016 §3.3–3.4: z-scoring and t-test metric selection.

Both are scikit-learn transformers fitted on training rows only, so that inside a
``Pipeline`` evaluated by repeated hold-out the test rows never influence the scaling or the
selected metrics.
"""

import numpy as np
from sklearn.base import BaseEstimator, OneToOneFeatureMixin, TransformerMixin
from sklearn.feature_selection import SelectorMixin
from sklearn.utils import ClassifierTags
from sklearn.utils.multiclass import type_of_target
from sklearn.utils.validation import check_is_fitted, validate_data

from grasplab.errors import LearnError
from grasplab.learn.screening import LearnInputError, t_tests
from grasplab.util import check_count, check_real


class ZScore(OneToOneFeatureMixin, TransformerMixin, BaseEstimator):
    """Standardise each column to mean 0 and unit *sample* standard deviation (goins eq. 1).

    ``x' = (x - mean) / s`` with ``s`` the sample standard deviation (``ddof=1``), as the paper
    defines it; scikit-learn's ``StandardScaler`` divides by the population deviation
    (``ddof=0``) instead, so the two differ by a factor ``sqrt(n / (n - 1))``.

    A column that is constant on the training rows (including the single-row case, where the
    sample deviation is undefined) gets ``scale_ = 1``: it is only centred, never divided by
    zero, and transforms to 0 on the training rows.

    Attributes:
        mean_: (d,) float, training column means, in the columns' units.
        scale_: (d,) float, training sample standard deviations (1 for constant columns).
        n_features_in_: d.
        feature_names_in_: (d,) column names, when fitted on a DataFrame.
    """

    def fit(self, X, y=None):
        """Learn column means and sample standard deviations.

        Args:
            X: (n, d) float, training rows.
            y: ignored.

        Returns:
            self.
        """
        X = validate_data(self, X, dtype=np.float64)
        self.mean_ = X.mean(axis=0)
        if X.shape[0] > 1:
            scale = X.std(axis=0, ddof=1)
        else:
            scale = np.ones(X.shape[1])
        # Exactly constant columns: their floating-point std may be a tiny non-zero number,
        # so test the range, not the deviation.
        constant = np.ptp(X, axis=0) == 0
        self.scale_ = np.where(constant, 1.0, scale)
        return self

    def transform(self, X):
        """Standardise rows with the training statistics.

        Args:
            X: (m, d) float.

        Returns:
            (m, d) float, dimensionless z-scores.
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return (X - self.mean_) / self.scale_

    def inverse_transform(self, X):
        """Map z-scores back to the original units.

        Args:
            X: (m, d) float z-scores.

        Returns:
            (m, d) float in the training columns' units.
        """
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return X * self.scale_ + self.mean_


class TTestSelector(SelectorMixin, BaseEstimator):
    """Keep the columns whose good-vs-bad two-tailed t-test is significant (goins §3.4).

    The test is computed on the rows given to ``fit`` only (the training split), between the
    rows of the larger label ("good", ``1`` for 0/1 labels) and the smaller ("bad").
    A column is kept when its p-value is <= ``alpha``. If fewer than ``min_features`` columns
    pass, the ``min_features`` columns with the smallest p-values are kept instead (ties go to
    the lower column index), so the downstream model always gets an input. A column constant
    within both classes has an undefined p-value (NaN): it never passes and is ranked last.

    Args:
        alpha: significance level in [0, 1]; the paper uses 0.05.
        welch: use Welch's unequal-variance test instead of Student's pooled test.
        min_features: least number of columns to keep, >= 1 (capped at the number of columns).

    Attributes:
        t_statistic_: (d,) float, t of mean(good) - mean(bad) per column.
        p_values_: (d,) float, two-tailed p-values (NaN for constant columns).
        support_: (d,) bool, the kept columns.
        n_features_in_: d.
        feature_names_in_: (d,) column names, when fitted on a DataFrame.
    """

    def __init__(self, alpha: float = 0.05, welch: bool = False, min_features: int = 1):
        self.alpha = alpha
        self.welch = welch
        self.min_features = min_features

    def _check_params(self) -> None:
        check_real(self.alpha, "TTestSelector.alpha", low=0.0, high=1.0, error=LearnError)
        if not isinstance(self.welch, (bool, np.bool_)):
            raise LearnError(f"TTestSelector.welch must be True or False, got {self.welch!r}")
        check_count(self.min_features, "TTestSelector.min_features", 1, error=LearnError)

    def fit(self, X, y):
        """Run the t-tests on the training rows and choose the columns.

        Args:
            X: (n, d) float, training rows.
            y: (n,) two class labels (0 bad / 1 good); at least 2 rows of each.

        Returns:
            self.

        Raises:
            LearnError: an invalid hyperparameter.
            LearnInputError: y without exactly two classes, or fewer than 2 rows of one.
        """
        self._check_params()
        X, y = validate_data(self, X, y, dtype=np.float64)
        y_type = type_of_target(y, input_name="y")
        if y_type not in ("binary", "multiclass"):
            raise LearnInputError(f"Unknown label type: {y_type}. TTestSelector needs two class labels")
        classes = np.unique(y)
        if classes.shape[0] != 2:
            what = "one class" if classes.shape[0] == 1 else f"{classes.shape[0]} classes ({y_type} target)"
            raise LearnInputError(
                f"TTestSelector needs y with exactly two classes (bad, good); got {what}"
            )
        good = (y == classes[1]).astype(int)
        t, p = t_tests(X, good, welch=bool(self.welch))
        support = p <= self.alpha  # NaN compares False
        k = min(int(self.min_features), X.shape[1])
        if support.sum() < k:
            ranked = np.where(np.isnan(p), np.inf, p)
            keep = np.argsort(ranked, kind="stable")[:k]
            support = np.zeros(X.shape[1], dtype=bool)
            support[keep] = True
        self.t_statistic_ = t
        self.p_values_ = p
        self.support_ = support
        return self

    def _get_support_mask(self) -> np.ndarray:
        check_is_fitted(self)
        return self.support_

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        # scikit-learn has no "binary target only" tag for transformers; a ClassifierTags with
        # multi_class=False is how its estimator checks learn it (they then give two-class y).
        tags.classifier_tags = ClassifierTags(multi_class=False)
        return tags
