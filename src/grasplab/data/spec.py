"""``ExperienceSpec``: how to read an experience table, which columns are what.

docs/data-format.md describes every option; ``grasplab.data.schema`` applies a spec to a file or
a DataFrame.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields

from grasplab.data.table import DEFAULT_THRESHOLD
from grasplab.errors import DataError
from grasplab.util import check_real


@dataclass(frozen=True)
class ExperienceSpec:
    """How to read an experience table: which columns are what. Defaults follow docs/data-format.md.

    Attributes:
        features: ``"auto"`` (every numeric column that is not an id, group, outcome, trial or
            reserved column) or the feature column names, in the order wanted. Text columns
            named here are one-hot encoded.
        outcome: success-rate column, values in [0, 1].
        trials: per-trial columns, 1 = success, 0 = failure, empty = trial not run.
        successes: column of success counts (with ``n_trials``).
        n_trials: column of trial counts (with ``successes``).
        group: column of groups (e.g. object), kept as text.
        id_column: grasp-id column; None = ``grasp_id`` if present, else ids ``row<k>``.
        threshold: good if success rate >= threshold, in (0, 1].
        drop_missing: drop rows with missing/non-finite features or outcomes (recorded in the
            notices) instead of raising.
        per_trial_rows: the 0/1 outcome column of a file with one row per trial; rows are
            aggregated by id (duplicate ids expected) in order of first appearance.
    """

    features: str | tuple[str, ...] = "auto"
    outcome: str | None = None
    trials: tuple[str, ...] | None = None
    successes: str | None = None
    n_trials: str | None = None
    group: str | None = None
    id_column: str | None = None
    threshold: float = DEFAULT_THRESHOLD
    drop_missing: bool = False
    per_trial_rows: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "features", _names_option("features", self.features, allow_auto=True))
        if self.trials is not None:
            object.__setattr__(self, "trials", _names_option("trials", self.trials, allow_auto=False))
            if not self.trials:
                raise DataError("option trials: give at least one per-trial column, or leave it out")
        for name in ("outcome", "successes", "n_trials", "group", "id_column", "per_trial_rows"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, str):
                raise DataError(f"option {name}: expected a column name (text) or None, got {value!r}")
        # good = success rate >= threshold, so a threshold of 0 would call every grasp good
        threshold = check_real(self.threshold, "option threshold", low=0.0, high=1.0, closed="right", error=DataError)
        object.__setattr__(self, "threshold", threshold)
        if not isinstance(self.drop_missing, bool):
            raise DataError(f"option drop_missing: must be True or False, got {self.drop_missing!r}")
        self._check_outcome_options()

    def _check_outcome_options(self) -> None:
        if (self.successes is None) != (self.n_trials is None):
            raise DataError("options successes and n_trials go together: give both count columns, or neither")
        given = [k for k in ("outcome", "trials", "successes", "per_trial_rows") if getattr(self, k) is not None]
        # A rate column may come with the counts it was computed from (they are checked to agree);
        # any other pair of outcome forms would leave it unclear which one labels the grasps.
        if len(given) > 1 and set(given) != {"outcome", "successes"}:
            raise DataError(f"outcome options {', '.join(given)} conflict: give one outcome form "
                            "(outcome=, or successes= with n_trials=, or trials=, or per_trial_rows=)")


def _names_option(name: str, value: object, *, allow_auto: bool) -> str | tuple[str, ...]:
    if allow_auto and value == "auto":
        return "auto"
    if isinstance(value, str):
        valid = "'auto' or a list of column names" if allow_auto else "a list of column names"
        raise DataError(f"option {name}: expected {valid}, got the single string {value!r} "
                        f"(write [{value!r}] for one column)")
    try:
        names = tuple(value)  # type: ignore[arg-type]
    except TypeError as e:
        raise DataError(f"option {name}: expected a list of column names, got {value!r}") from e
    bad = [v for v in names if not isinstance(v, str)]
    if bad:
        raise DataError(f"option {name}: column names must be text, got {', '.join(map(repr, bad))}")
    if len(set(names)) != len(names):
        raise DataError(f"option {name}: a column is named twice in {list(names)}")
    return names


def make_spec(options: Mapping[str, object]) -> ExperienceSpec:
    """An ``ExperienceSpec`` from keyword options, refusing unknown names.

    Raises:
        DataError: an unknown option (lists the valid ones) or an invalid value.
    """
    valid = [f.name for f in fields(ExperienceSpec)]
    unknown = [k for k in options if k not in valid]
    if unknown:
        raise DataError(f"unknown experience-table option(s) {', '.join(map(repr, unknown))}; "
                        f"valid: {', '.join(valid)}")
    return ExperienceSpec(**options)  # type: ignore[arg-type]
