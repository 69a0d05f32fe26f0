"""``ExperienceTable``: grasp experience as arrays, checked once, then trusted downstream.

The table is the contract between the two halves of grasplab (see DESIGN.md): one row per
grasp, its features (usually the twelve metrics of goins-2016 Table 1), its outcome (a success
rate, with the trial counts when known) and its good/bad label. ``grasplab.data.schema`` builds
one from a file or a DataFrame; everything after that may rely on the checks made here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from grasplab.errors import DataError
from grasplab.util import check_real, readonly

#: Canonical column names written by ``ExperienceTable.to_frame`` and recognised on reading.
ID_COLUMN = "grasp_id"
GROUP_COLUMN = "group"
RATE_COLUMN = "success_rate"
SUCCESSES_COLUMN = "successes"
TRIALS_COLUMN = "trials"
#: A label column grasplab may write; never taken as a feature by ``features="auto"`` (leak).
LABEL_COLUMN = "good"
#: Per-trial 0/1 columns recognised when no outcome option is given: trial_1, trial_2, ...
TRIAL_COLUMN_PATTERN = re.compile(r"^trial_(\d+)$")

#: Default good/bad threshold on the success rate (goins-2016 §3.2: good if >= 80 %).
DEFAULT_THRESHOLD = 0.8


def _frozen_array(a: object, dtype: object, name: str, ndim: int) -> np.ndarray:
    """A read-only copy of ``a`` as ``dtype``, so a table cannot change after its checks."""
    try:
        arr = readonly(a, dtype)
    except (TypeError, ValueError) as e:
        raise DataError(f"ExperienceTable.{name}: cannot be read as {np.dtype(dtype)}: {e}") from e
    if arr.ndim != ndim:
        raise DataError(f"ExperienceTable.{name}: expected a {ndim}-D array, got shape {arr.shape}")
    return arr


def _as_str_array(a: object, name: str) -> np.ndarray:
    arr = np.asarray(a)
    if arr.dtype.kind not in ("U", "O"):
        raise DataError(f"ExperienceTable.{name}: expected strings, got dtype {arr.dtype}")
    if arr.dtype.kind == "O" and not all(isinstance(v, str) for v in arr.ravel()):
        raise DataError(f"ExperienceTable.{name}: expected strings only (no missing values)")
    return _frozen_array(arr.astype(str), str, name, 1)


def _as_int_counts(a: object, name: str) -> np.ndarray:
    arr = np.asarray(a)
    if arr.dtype.kind == "f":
        if not (np.all(np.isfinite(arr)) and np.all(arr == np.round(arr))):
            raise DataError(f"ExperienceTable.{name}: expected whole numbers")
    elif arr.dtype.kind not in ("i", "u", "b"):
        raise DataError(f"ExperienceTable.{name}: expected integers, got dtype {arr.dtype}")
    return _frozen_array(arr, np.int64, name, 1)


@dataclass(frozen=True)
class ExperienceTable:
    """Grasp experience: one row per grasp, features, outcome and label.

    Arrays are stored as read-only copies. Rows keep the order of the source.

    Attributes:
        ids: (n,) str, unique grasp ids.
        X: (n, d) float64, finite feature values (units as in the source columns).
        feature_names: (d,) names of the columns of ``X``, unique.
        rate: (n,) float64 in [0, 1], success rate of each grasp (successes / trials).
        successes: (n,) int64 successful trials, or None when only a rate was given.
        trials: (n,) int64 trials run (>= 1, >= successes), or None when only a rate was given.
        y: (n,) int64 label, 1 = good (``rate >= threshold``), 0 = bad.
        threshold: good/bad threshold on the rate, in (0, 1].
        groups: (n,) str group of each grasp (e.g. object name), or None.
        source: file path the table was read from, or ``"<frame>"``.
        notices: what was done to the input that its owner must know (one-hot encoding,
            dropped rows, detected outcome), one sentence each.
    """

    ids: np.ndarray
    X: np.ndarray
    feature_names: tuple[str, ...]
    rate: np.ndarray
    successes: np.ndarray | None
    trials: np.ndarray | None
    y: np.ndarray
    threshold: float
    groups: np.ndarray | None = None
    source: str = "<frame>"
    notices: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen)
        ids = _as_str_array(self.ids, "ids")
        n = ids.shape[0]
        put("ids", ids)
        put("feature_names", tuple(self.feature_names))
        put("notices", tuple(self.notices))
        self._check_ids(ids)
        self._check_features(n)
        self._check_outcome(n)
        if self.groups is not None:
            put("groups", _as_str_array(self.groups, "groups"))
            self._check_length("groups", self.groups, n)

    # -- checks -----------------------------------------------------------------------------

    def _check_length(self, name: str, arr: np.ndarray, n: int) -> None:
        if arr.shape[0] != n:
            raise DataError(f"ExperienceTable.{name}: expected length {n} (one per id), got {arr.shape[0]}")

    @staticmethod
    def _check_ids(ids: np.ndarray) -> None:
        uniq, counts = np.unique(ids, return_counts=True)
        if np.any(counts > 1):
            dup = ", ".join(repr(str(v)) for v in uniq[counts > 1][:10])
            raise DataError(f"ExperienceTable.ids: ids must be unique; repeated: {dup}")

    def _check_features(self, n: int) -> None:
        X = _frozen_array(self.X, np.float64, "X", 2)
        object.__setattr__(self, "X", X)
        if X.shape[0] != n:
            raise DataError(f"ExperienceTable.X: expected {n} rows (one per id), got {X.shape[0]}")
        names = self.feature_names
        if len(names) != X.shape[1] or not all(isinstance(s, str) for s in names):
            raise DataError(f"ExperienceTable.feature_names: expected {X.shape[1]} strings (one per "
                            f"column of X), got {len(names)}")
        if len(set(names)) != len(names):
            raise DataError("ExperienceTable.feature_names: names must be unique")
        if not np.all(np.isfinite(X)):
            raise DataError("ExperienceTable.X: features must be finite (no NaN or inf)")

    def _check_outcome(self, n: int) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen)
        thr = check_real(self.threshold, "ExperienceTable.threshold", low=0.0, high=1.0, closed="right",
                         error=DataError)
        put("threshold", thr)
        rate = _frozen_array(self.rate, np.float64, "rate", 1)
        self._check_length("rate", rate, n)
        if not np.all((rate >= 0.0) & (rate <= 1.0)):
            raise DataError("ExperienceTable.rate: success rates must be in [0, 1] (no NaN)")
        put("rate", rate)
        if (self.successes is None) != (self.trials is None):
            raise DataError("ExperienceTable: give both successes and trials, or neither")
        if self.successes is not None:
            s = _as_int_counts(self.successes, "successes")
            t = _as_int_counts(self.trials, "trials")
            self._check_length("successes", s, n)
            self._check_length("trials", t, n)
            if np.any(t < 1) or np.any(s < 0) or np.any(s > t):
                raise DataError("ExperienceTable: counts must satisfy 0 <= successes <= trials, trials >= 1")
            if not np.allclose(rate, s / t, rtol=0.0, atol=1e-12):
                raise DataError("ExperienceTable.rate: must equal successes / trials")
            put("successes", s)
            put("trials", t)
        y = _as_int_counts(self.y, "y")
        self._check_length("y", y, n)
        if not np.array_equal(y, (rate >= thr).astype(np.int64)):
            raise DataError(f"ExperienceTable.y: labels must be 1 where rate >= threshold ({thr}), else 0")
        put("y", y)

    # -- views ------------------------------------------------------------------------------

    @property
    def n_rows(self) -> int:
        """Number of grasps."""
        return int(self.ids.shape[0])

    @property
    def n_features(self) -> int:
        """Number of feature columns."""
        return int(self.X.shape[1])

    @property
    def n_good(self) -> int:
        """Number of grasps labelled good (``rate >= threshold``)."""
        return int(self.y.sum())

    @property
    def n_bad(self) -> int:
        """Number of grasps labelled bad."""
        return self.n_rows - self.n_good

    def subset(self, rows: np.ndarray | list[int] | list[bool]) -> ExperienceTable:
        """The table restricted to some rows, in the order given.

        Args:
            rows: (k,) int positions in [0, n) without repeats, or (n,) bool mask.

        Returns:
            A new table with the same features, threshold, source and notices.

        Raises:
            DataError: positions out of range or repeated (ids must stay unique; to resample
                with replacement, index ``X`` and ``y`` directly), or a mask of the wrong length.
        """
        idx = self._positions(rows)
        pick = lambda a: None if a is None else a[idx]  # noqa: E731
        return replace(self, ids=self.ids[idx], X=self.X[idx], rate=self.rate[idx],
                       successes=pick(self.successes), trials=pick(self.trials), y=self.y[idx],
                       groups=pick(self.groups))

    def _positions(self, rows: object) -> np.ndarray:
        r = np.asarray(rows)
        n = self.n_rows
        if r.dtype == bool:
            if r.shape != (n,):
                raise DataError(f"subset: a boolean mask must have shape ({n},), got {r.shape}")
            return np.flatnonzero(r)
        if r.size == 0:
            return np.zeros(0, dtype=np.int64)
        if r.ndim != 1 or r.dtype.kind not in ("i", "u"):
            raise DataError(f"subset: rows must be a 1-D integer array or a boolean mask, got {r.dtype} {r.shape}")
        if np.any((r < 0) | (r >= n)):
            raise DataError(f"subset: row positions must be in [0, {n}), got {r.min()}..{r.max()}")
        if np.unique(r).shape[0] != r.shape[0]:
            raise DataError("subset: row positions repeat; ids must stay unique "
                            "(to resample with replacement, index X and y directly)")
        return r.astype(np.int64)

    def to_frame(self) -> pd.DataFrame:
        """The table in grasplab's canonical column layout.

        Columns, in order: ``grasp_id``; ``group`` (if groups); the features, in order;
        ``successes`` and ``trials`` (if counts); ``success_rate``. Reading this frame with
        ``experience_from_frame(df, group="group", threshold=t)`` gives the same table back.

        Returns:
            DataFrame with ``n_rows`` rows, in the table's row order.
        """
        cols: dict[str, object] = {ID_COLUMN: self.ids.astype(object)}
        if self.groups is not None:
            cols[GROUP_COLUMN] = self.groups.astype(object)
        for j, name in enumerate(self.feature_names):
            cols[name] = self.X[:, j]
        if self.successes is not None:
            cols[SUCCESSES_COLUMN] = self.successes
            cols[TRIALS_COLUMN] = self.trials
        cols[RATE_COLUMN] = self.rate
        return pd.DataFrame(cols)


def require_rows(table: ExperienceTable, n_min: int, what: str) -> None:
    """Refuse a table with fewer than ``n_min`` rows for a named purpose.

    Raises:
        DataError: "too few rows for <what>: need >= n_min, have n (g good, b bad; source)".
    """
    if table.n_rows < n_min:
        raise DataError(f"too few rows for {what}: need >= {n_min}, have {table.n_rows} "
                        f"({table.n_good} good, {table.n_bad} bad; {table.source})")


def require_class_counts(table: ExperienceTable, min_per_class: int, what: str) -> None:
    """Refuse a table with fewer than ``min_per_class`` good or bad rows for a named purpose.

    Raises:
        DataError: "too few rows of each class for <what>: need >= k good and >= k bad,
            have g good and b bad (threshold t; source)".
    """
    if table.n_good < min_per_class or table.n_bad < min_per_class:
        raise DataError(f"too few rows of each class for {what}: need >= {min_per_class} good and "
                        f">= {min_per_class} bad, have {table.n_good} good and {table.n_bad} bad "
                        f"(threshold {table.threshold:g}; {table.source})")
