"""The experience-table schema: from a file or DataFrame to a checked ``ExperienceTable``.

docs/data-format.md is the user-facing description of everything here. In short: one row per
grasp (or one row per trial with ``per_trial_rows``), an optional id and group column, feature
columns, and the outcome in one of three forms (a success rate, success/trial counts, or
per-trial 0/1 columns). A grasp is good when its success rate is >= ``threshold``
(goins-2016 §3.2: 80 % of 10 shake trials).

Nothing is silently altered or reordered: rows keep their order, and every change a user must
know about (one-hot encoding, dropped rows, a detected outcome form) is recorded in
``ExperienceTable.notices``. Bad input raises ``DataError`` naming the file, column and
1-based data row.
"""

from __future__ import annotations

import numbers
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import pandas as pd

from grasplab.data import columns as col
from grasplab.util.tables import read_frame
from grasplab.data.table import (DEFAULT_THRESHOLD, GROUP_COLUMN, ID_COLUMN, RATE_COLUMN,
                                 SUCCESSES_COLUMN, TRIALS_COLUMN, ExperienceTable)
from grasplab.errors import DataError
from grasplab.metrics.names import METRIC_NAMES

#: Per-trial 0/1 columns recognised when no outcome option is given: trial_1, trial_2, ...
TRIAL_COLUMN_PATTERN = re.compile(r"^trial_(\d+)$")

#: A label column grasplab may write; never taken as a feature by ``features="auto"`` (leak).
LABEL_COLUMN = "good"

#: Tolerance when a success-rate column is checked against successes / trials.
RATE_TOLERANCE = 1e-6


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
        thr = self.threshold
        if isinstance(thr, bool) or not isinstance(thr, numbers.Real) or not 0.0 < float(thr) <= 1.0:
            raise DataError(f"option threshold: must be a number in (0, 1] (good = success rate >= "
                            f"threshold), got {thr!r}")
        object.__setattr__(self, "threshold", float(thr))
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


# -- public entry points ----------------------------------------------------------------------


def load_experience(path: str | Path, **spec: object) -> ExperienceTable:
    """Read an experience table from a CSV or Parquet file.

    Args:
        path: ``.csv``, ``.parquet`` or ``.pq`` file.
        **spec: the options of ``ExperienceSpec`` (features, outcome, trials, successes,
            n_trials, group, id_column, threshold, drop_missing, per_trial_rows).

    Returns:
        The checked table; ``source`` is ``str(path)``.

    Raises:
        DataError: unreadable file or invalid content, naming file, column and data row.
    """
    s = make_spec(spec)
    text_columns = [s.id_column or ID_COLUMN] + ([s.group] if s.group else [])
    df = read_frame(path, string_columns=text_columns)
    return build_table(df, s, source=str(path))


def experience_from_frame(df: pd.DataFrame, *, source: str = "<frame>", **spec: object) -> ExperienceTable:
    """Build an experience table from a DataFrame (rows in order, one per grasp or per trial).

    Args:
        df: the table; column names must be unique strings. Rows are numbered 1.. in messages.
        source: where the frame came from, for messages and ``ExperienceTable.source``.
        **spec: the options of ``ExperienceSpec``.

    Raises:
        DataError: invalid content, naming source, column and data row.
    """
    return build_table(df, make_spec(spec), source=source)


def build_table(df: pd.DataFrame, spec: ExperienceSpec, *, source: str = "<frame>") -> ExperienceTable:
    """The work of ``load_experience``/``experience_from_frame`` on a ready ``ExperienceSpec``."""
    _check_frame(df, source)
    notices: list[str] = []
    outcome = _resolve_outcome(df, spec, source, notices)
    id_col = _resolve_id_column(df, spec, source, outcome)
    used = [c for c in (id_col, spec.group, *outcome.columns) if c is not None]
    _require_columns(df, source, {"group": [spec.group] if spec.group else []})
    feature_cols = _resolve_features(df, spec, source, used, notices)

    rows = np.arange(1, df.shape[0] + 1)
    ids = _read_ids(df, id_col, source, rows, notices)
    feats = [_read_feature(df[c], source, c, rows) for c in feature_cols]
    groups = col.read_text(df[spec.group]) if spec.group else None
    succ, tri, rate = _read_outcome(df, outcome, source, rows)

    if outcome.kind == "per_trial_rows":
        n_raw = len(ids)
        ids, rows, feats, groups, succ, tri = _aggregate_trial_rows(
            ids, rows, feats, groups, spec.group, succ, source, auto=spec.features == "auto", notices=notices)
        notices.append(f"aggregated {n_raw} trial rows into {len(ids)} grasps by column {id_col!r} "
                       f"(outcome column {outcome.per_trial!r}; row numbers below are each grasp's first row)")
    else:
        _check_unique_ids(ids, rows, id_col, source)

    missing = _missing_masks(len(ids), feats, groups, spec.group, succ, tri, rate, outcome)
    if any(m.any() for _, m in missing):
        keep = _drop_or_raise(missing, ids, rows, source, spec.drop_missing, notices)
        ids, rows, groups = ids[keep], rows[keep], None if groups is None else groups[keep]
        feats = [_Feature(f.name, f.values[keep], f.text) for f in feats]
        succ, tri, rate = (None if a is None else a[keep] for a in (succ, tri, rate))

    names, X = _encode_features(feats, source, notices)
    return _labelled_table(ids, X, names, succ, tri, rate, groups, spec.threshold, source, notices)


# -- frame, id and group ----------------------------------------------------------------------


def _check_frame(df: pd.DataFrame, source: str) -> None:
    if not isinstance(df, pd.DataFrame):
        raise DataError(f"{source}: expected a pandas DataFrame, got {type(df).__name__}")
    bad = [c for c in df.columns if not isinstance(c, str)]
    if bad:
        raise DataError(f"{source}: column names must be text; got {', '.join(map(repr, bad[:10]))}")
    repeated = sorted({c for c in df.columns if list(df.columns).count(c) > 1})
    if repeated:
        raise DataError(f"{source}: column names repeated: {col.fmt_names(repeated)}; each column "
                        "must have a unique name")
    if df.shape[0] == 0:
        raise DataError(f"{source}: empty table: 0 data rows (columns: {col.fmt_names(df.columns)})")


def _require_columns(df: pd.DataFrame, source: str, wanted: Mapping[str, Sequence[str]]) -> None:
    """Refuse named columns that are absent, listing each with its option and the columns there are."""
    absent = [f"{c!r} ({option})" for option, cs in wanted.items() for c in cs if c not in df.columns]
    if absent:
        raise DataError(f"{source}: column{'s' if len(absent) > 1 else ''} not found: {', '.join(absent)}; "
                        f"available columns: {col.fmt_names(df.columns)}")


def _resolve_id_column(df: pd.DataFrame, spec: ExperienceSpec, source: str, outcome: _Outcome) -> str | None:
    if spec.id_column is not None:
        _require_columns(df, source, {"id_column": [spec.id_column]})
        return spec.id_column
    if ID_COLUMN in df.columns:
        return ID_COLUMN
    if outcome.kind == "per_trial_rows":
        raise DataError(f"{source}: per_trial_rows needs an id column to group the trial rows by grasp; "
                        f"there is no column {ID_COLUMN!r}: pass id_column=<column> "
                        f"(available columns: {col.fmt_names(df.columns)})")
    return None


def _read_ids(df: pd.DataFrame, id_col: str | None, source: str, rows: np.ndarray,
              notices: list[str]) -> np.ndarray:
    """(n,) object array of str ids: the id column as text, or ``row<k>`` for data row k."""
    if id_col is None:
        notices.append(f"no id column (no {ID_COLUMN!r}, id_column not given): "
                       f"grasp ids are data row numbers 'row1'..'row{len(rows)}'")
        return np.array([f"row{r}" for r in rows], dtype=object)
    ids = col.read_text(df[id_col])
    empty = np.array([v is None or v.strip() == "" for v in ids])
    if empty.any():
        raise DataError(f"{source}: column {id_col!r} (grasp id) is empty in {col.fmt_rows(rows[empty])}; "
                        "every row needs an id")
    return ids


def _check_unique_ids(ids: np.ndarray, rows: np.ndarray, id_col: str | None, source: str) -> None:
    dup = pd.Series(ids).duplicated(keep=False).to_numpy()
    if not dup.any():
        return
    where: dict[str, list[int]] = {}
    for i in np.flatnonzero(dup):
        where.setdefault(ids[i], []).append(int(rows[i]))
    listed = [f"{k!r} ({col.fmt_rows(v)})" for k, v in list(where.items())[:col.MAX_LISTED]]
    more = f", ... ({len(where)} ids in all)" if len(where) > col.MAX_LISTED else ""
    raise DataError(f"{source}: column {id_col!r}: duplicate grasp ids: {', '.join(listed)}{more}; "
                    "each grasp must have one row with a unique id (for a file with one row per "
                    "trial, pass per_trial_rows=<0/1 outcome column>)")


# -- features ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Feature:
    """One feature column while reading: numbers (float, NaN = missing) or text (None = missing)."""

    name: str
    values: np.ndarray
    text: bool


def _is_reserved(name: str) -> bool:
    reserved = (ID_COLUMN, GROUP_COLUMN, LABEL_COLUMN, RATE_COLUMN, SUCCESSES_COLUMN, TRIALS_COLUMN)
    return name in reserved or TRIAL_COLUMN_PATTERN.match(name) is not None


def _resolve_features(df: pd.DataFrame, spec: ExperienceSpec, source: str, used: Sequence[str],
                      notices: list[str]) -> list[str]:
    if spec.features == "auto":
        names = _auto_features(df, source, used, notices)
        if not names:
            raise DataError(f"{source}: no feature columns: features='auto' found no numeric column besides "
                            f"the id, group, outcome and reserved columns (columns: {col.fmt_names(df.columns)}); "
                            "pass features=[<column>, ...]")
        return names
    names = list(spec.features)
    if not names:
        raise DataError(f"{source}: no feature columns: features=[] is empty; name at least one column")
    _require_columns(df, source, {"features": names})
    clash = [c for c in names if c in used]
    if clash:
        raise DataError(f"{source}: feature columns {col.fmt_names(clash)} are also the id, group or outcome "
                        "columns; a column can have one role only")
    return names


def _auto_features(df: pd.DataFrame, source: str, used: Sequence[str], notices: list[str]) -> list[str]:
    """Numeric columns that have no other role, in frame order; say what was left out and why."""
    names, text, empty = [], [], []
    for c in df.columns:
        if c in used or _is_reserved(c):
            continue
        s = df[c]
        if s.isna().all():
            empty.append(c)
            continue
        values, bad = col.parse_numbers(s)
        if not bad.any():
            names.append(c)
        elif c in METRIC_NAMES or not np.isnan(values).all():
            # A metric column, or a column of numbers with a few stray words: a typo, not a
            # category. Reading it as a number column reports the offending cells.
            col.read_numbers(s, source, c, np.arange(1, len(s) + 1), "feature")
        else:
            text.append(c)
    if text:
        notices.append(f"features='auto' left out text columns {col.fmt_names(text)} "
                       "(name them in features=[...] to one-hot encode them)")
    if empty:
        notices.append(f"features='auto' left out empty columns {col.fmt_names(empty)}")
    if GROUP_COLUMN in df.columns and GROUP_COLUMN not in used:
        notices.append(f"features='auto' left out column {GROUP_COLUMN!r}: the name is reserved "
                       f"(pass group={GROUP_COLUMN!r} to use it as the group column)")
    if LABEL_COLUMN in df.columns and LABEL_COLUMN not in used:
        notices.append(f"features='auto' left out column {LABEL_COLUMN!r}: the name is reserved for labels")
    return names


def _read_feature(series: pd.Series, source: str, name: str, rows: np.ndarray) -> _Feature:
    """Numbers if the column holds numbers; text (to be one-hot encoded) if no cell is a number."""
    values, bad = col.parse_numbers(series)
    if not bad.any():
        return _Feature(name, values, text=False)
    if name in METRIC_NAMES or not np.isnan(values).all():
        col.read_numbers(series, source, name, rows, "feature")  # raises, listing the bad cells
    return _Feature(name, col.read_text(series), text=True)


def _encode_features(feats: Sequence[_Feature], source: str, notices: list[str]) -> tuple[list[str], np.ndarray]:
    """Stack features into X (n, d); text columns become one 0/1 column per value, sorted."""
    names: list[str] = []
    blocks: list[np.ndarray] = []
    for f in feats:
        if not f.text:
            names.append(f.name)
            blocks.append(f.values[:, None])
            continue
        levels = sorted(set(f.values.tolist()))
        onehot = [f"{f.name}={v}" for v in levels]
        names.extend(onehot)
        blocks.append((f.values[:, None] == np.array(levels, dtype=object)[None, :]).astype(np.float64))
        notices.append(f"one-hot encoded text column {f.name!r} into {len(levels)} columns: "
                       f"{col.fmt_names(onehot)}")
    clash = sorted({n for n in names if names.count(n) > 1})
    if clash:
        raise DataError(f"{source}: feature names collide after one-hot encoding: {col.fmt_names(clash)}; "
                        "rename the column or drop one of them from features")
    n = len(feats[0].values) if feats else 0
    return names, np.hstack(blocks) if blocks else np.zeros((n, 0))


# -- outcome ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Outcome:
    """Which columns hold the outcome.

    ``kind`` is "rate" (rate column, maybe with counts), "counts", "trial_columns" or
    "per_trial_rows".
    """

    kind: str
    rate: str | None = None
    successes: str | None = None
    n_trials: str | None = None
    trials: tuple[str, ...] = ()
    per_trial: str | None = None

    @property
    def columns(self) -> tuple[str, ...]:
        named = (self.rate, self.successes, self.n_trials, *self.trials, self.per_trial)
        return tuple(c for c in named if c is not None)

    def describe(self) -> str:
        """The outcome form in words, e.g. "success-rate column 'success_rate'"."""
        if self.kind == "trial_columns":
            t = self.trials
            names = col.fmt_names(t) if len(t) <= 4 else f"{t[0]!r}..{t[-1]!r} ({len(t)} columns)"
            return f"per-trial columns {names}"
        if self.kind == "per_trial_rows":
            return f"per-trial rows, 0/1 column {self.per_trial!r}"
        counts = f"count columns {self.successes!r}/{self.n_trials!r}" if self.successes else ""
        if self.kind == "counts":
            return counts
        return f"success-rate column {self.rate!r}" + (f" with {counts}" if counts else "")


def _resolve_outcome(df: pd.DataFrame, spec: ExperienceSpec, source: str, notices: list[str]) -> _Outcome:
    if spec.per_trial_rows is not None:
        out = _Outcome("per_trial_rows", per_trial=spec.per_trial_rows)
    elif spec.trials is not None:
        out = _Outcome("trial_columns", trials=spec.trials)
    elif spec.outcome is not None:
        out = _Outcome("rate", rate=spec.outcome, successes=spec.successes, n_trials=spec.n_trials)
    elif spec.successes is not None:
        out = _Outcome("counts", successes=spec.successes, n_trials=spec.n_trials)
    else:
        out = _detect_outcome(df, source)
        notices.append(f"outcome detected: {out.describe()} (pass outcome=, successes=/n_trials=, "
                       "trials= or per_trial_rows= to choose)")
    _require_columns(df, source, {"outcome": out.columns})
    return out


def _detect_outcome(df: pd.DataFrame, source: str) -> _Outcome:
    """grasplab's standard names: success_rate (with successes/trials if present), else
    successes + trials, else trial_<k> columns (in order of k)."""
    has = set(df.columns)
    counts = {SUCCESSES_COLUMN, TRIALS_COLUMN} <= has
    if RATE_COLUMN in has:
        return _Outcome("rate", rate=RATE_COLUMN, successes=SUCCESSES_COLUMN if counts else None,
                        n_trials=TRIALS_COLUMN if counts else None)
    if counts:
        return _Outcome("counts", successes=SUCCESSES_COLUMN, n_trials=TRIALS_COLUMN)
    numbered = [(int(m.group(1)), c) for c in df.columns if (m := TRIAL_COLUMN_PATTERN.match(c))]
    if numbered:
        return _Outcome("trial_columns", trials=tuple(c for _, c in sorted(numbered)))
    raise DataError(f"{source}: no outcome columns found: expected {RATE_COLUMN!r}, or {SUCCESSES_COLUMN!r} "
                    f"and {TRIALS_COLUMN!r}, or per-trial columns 'trial_1', 'trial_2', ...; or pass "
                    "outcome=<rate column>, successes=<column> with n_trials=<column>, trials=[<0/1 columns>] "
                    f"or per_trial_rows=<0/1 column> (available columns: {col.fmt_names(df.columns)})")


def _read_outcome(df: pd.DataFrame, out: _Outcome, source: str, rows: np.ndarray
                  ) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    """(successes, trials, rate) as float arrays, NaN where missing; None where not given.

    For per-trial rows, ``successes`` holds each row's 0/1/NaN outcome until aggregation.
    """
    if out.kind == "per_trial_rows":
        return col.read_binary(df[out.per_trial], source, out.per_trial, rows), None, None
    if out.kind == "trial_columns":
        trials = np.column_stack([col.read_binary(df[c], source, c, rows) for c in out.trials])
        run = ~np.isnan(trials)
        return np.where(run, trials, 0.0).sum(axis=1), run.sum(axis=1).astype(np.float64), None
    succ = tri = rate = None
    if out.rate is not None:
        rate = col.read_numbers(df[out.rate], source, out.rate, rows, "success rate")
        col.check_rate_range(rate, source, out.rate, rows)
    if out.successes is not None:
        succ, tri = _read_counts(df, out, source, rows)
    if rate is not None and succ is not None:
        _check_rate_matches_counts(rate, succ, tri, out, source, rows)
    return succ, tri, rate


def _read_counts(df: pd.DataFrame, out: _Outcome, source: str, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    succ = col.read_numbers(df[out.successes], source, out.successes, rows, "success count")
    tri = col.read_numbers(df[out.n_trials], source, out.n_trials, rows, "trial count")
    col.check_counts(succ, source, out.successes, rows, "success count")
    col.check_counts(tri, source, out.n_trials, rows, "trial count")
    over = np.isfinite(succ) & np.isfinite(tri) & (succ > tri)
    if over.any():
        cells = [f"{s:g} > {t:g}" for s, t in zip(succ[over], tri[over])]
        raise DataError(f"{source}: columns {out.successes!r} and {out.n_trials!r}: successes exceed trials in "
                        f"{col.fmt_cells(rows[over], cells, show=str)}; need 0 <= successes <= trials")
    return succ, tri


def _check_rate_matches_counts(rate: np.ndarray, succ: np.ndarray, tri: np.ndarray, out: _Outcome,
                               source: str, rows: np.ndarray) -> None:
    with np.errstate(invalid="ignore", divide="ignore"):
        off = np.isfinite(rate) & np.isfinite(succ) & (tri > 0) & (np.abs(rate - succ / tri) > RATE_TOLERANCE)
    if off.any():
        cells = [f"{r:g} vs {s:g}/{t:g}" for r, s, t in zip(rate[off], succ[off], tri[off])]
        raise DataError(f"{source}: column {out.rate!r} disagrees with {out.successes!r} / {out.n_trials!r} in "
                        f"{col.fmt_cells(rows[off], cells, show=str)}; fix the file, or choose one "
                        f"outcome form (outcome={out.rate!r} alone, or successes=/n_trials= alone)")


def _aggregate_trial_rows(ids, rows, feats, groups, group_col, outcome, source, *, auto: bool, notices):
    """One row per grasp from one row per trial: features must repeat; counts are summed.

    Args:
        ids: (m,) str id of each trial row; rows: (m,) its 1-based data row; feats: features
            per trial row; groups: (m,) or None, from column ``group_col``; outcome: (m,) float
            0/1/NaN (NaN = not run).
        auto: features were chosen by ``features="auto"``: a column that varies between the
            trial rows of a grasp (a trial number, a time stamp) is then left out, with a
            notice, instead of being an error.

    Returns:
        ids, rows (first row of each grasp), feats, groups, successes, trials, for the k grasps
        in order of first appearance.
    """
    codes, uniques = pd.factorize(pd.Series(ids), sort=False)
    first = np.unique(codes, return_index=True)[1]
    if auto:
        varying = [f.name for f in feats if not _same_per_grasp(f.values, codes, first).all()]
        if varying:
            notices.append(f"features='auto' left out columns that vary between the trial rows of a grasp: "
                           f"{col.fmt_names(varying)}")
            feats = [f for f in feats if f.name not in varying]
            if not feats:
                raise DataError(f"{source}: no feature columns: every numeric column varies between the trial "
                                "rows of a grasp; pass features=[<column>, ...]")
    checked = [(f.name, f.values) for f in feats] + ([(group_col, groups)] if groups is not None else [])
    for name, values in checked:
        _check_constant_per_grasp(values, codes, first, ids, rows, name, source)
    run = ~np.isnan(outcome)
    k = len(uniques)
    succ = np.bincount(codes, weights=np.where(run, outcome, 0.0), minlength=k)
    tri = np.bincount(codes, weights=run.astype(np.float64), minlength=k)
    feats = [_Feature(f.name, f.values[first], f.text) for f in feats]
    return ids[first], rows[first], feats, None if groups is None else groups[first], succ, tri


def _same_per_grasp(values: np.ndarray, codes: np.ndarray, first: np.ndarray) -> np.ndarray:
    """(m,) bool: the row's value equals its grasp's first row's value (NaN equals NaN)."""
    ref = values[first][codes]
    if values.dtype == object:
        return np.array([a == b for a, b in zip(values, ref)], dtype=bool)
    return (values == ref) | (np.isnan(values) & np.isnan(ref))


def _check_constant_per_grasp(values, codes, first, ids, rows, name, source) -> None:
    same = _same_per_grasp(values, codes, first)
    if same.all():
        return
    bad_codes = np.unique(codes[~same])
    members = np.flatnonzero(codes == bad_codes[0])
    raise DataError(f"{source}: per_trial_rows: column {name!r} differs between the trial rows of grasp "
                    f"{ids[members[0]]!r} ({col.fmt_cells(rows[members], list(values[members]))}); every row "
                    f"of a grasp must repeat the same feature and group values ({len(bad_codes)} grasps differ)")


# -- missing values, labels -------------------------------------------------------------------


def _missing_masks(n, feats, groups, group_col, succ, tri, rate, out: _Outcome) -> list[tuple[str, np.ndarray]]:
    """(what, mask) for every column with missing or non-finite cells, in column order."""
    masks: list[tuple[str, np.ndarray]] = []
    for f in feats:
        bad = np.array([v is None for v in f.values]) if f.text else ~np.isfinite(f.values)
        masks.append((f"column {f.name!r}", bad))
    if groups is not None:
        masks.append((f"column {group_col!r} (group)", np.array([g is None for g in groups])))
    bad = np.zeros(n, dtype=bool)
    if rate is not None:
        bad |= ~np.isfinite(rate)
    if succ is not None:
        bad |= ~np.isfinite(succ) | ~np.isfinite(tri) | (tri == 0)
    what = "no trial run" if out.kind in ("trial_columns", "per_trial_rows") else "empty or non-finite"
    masks.append((f"outcome ({out.describe()}: {what})", bad))
    return masks


def _drop_or_raise(missing, ids, rows, source, drop: bool, notices: list[str]) -> np.ndarray:
    """Rows to keep, after recording exactly which ids were dropped; or raise listing the cells."""
    any_bad = np.logical_or.reduce([m for _, m in missing])
    if not drop:
        parts = [f"{what}: {col.fmt_rows(rows[m])}" for what, m in missing if m.any()]
        raise DataError(f"{source}: {int(any_bad.sum())} rows have missing or non-finite values (empty cell, "
                        f"NaN or inf): {'; '.join(parts)}; fill them in, or pass drop_missing=True to drop "
                        "those rows")
    if any_bad.all():
        raise DataError(f"{source}: every row has missing or non-finite values; nothing left after drop_missing")
    notices.append(f"dropped {int(any_bad.sum())} of {len(ids)} rows with missing or non-finite values "
                   f"(drop_missing=True): ids {', '.join(map(str, ids[any_bad]))} "
                   f"(data rows {', '.join(map(str, rows[any_bad]))})")
    return ~any_bad


def _labelled_table(ids, X, names, succ, tri, rate, groups, threshold, source, notices) -> ExperienceTable:
    if succ is not None:
        rate = succ / tri  # the counts are the primary record; a rate column was checked to agree
    y = (rate >= threshold).astype(np.int64)
    n_good = int(y.sum())
    if n_good in (0, len(y)):
        raise DataError(f"{source}: only one class after labelling: {n_good} good and {len(y) - n_good} bad "
                        f"at threshold {threshold:g} (good = success rate >= threshold); a classifier needs "
                        "both: check the outcome column, or pass another threshold=")
    as_int = lambda a: None if a is None else a.astype(np.int64)  # noqa: E731
    return ExperienceTable(ids=ids.astype(str), X=X, feature_names=tuple(names), rate=rate,
                           successes=as_int(succ), trials=as_int(tri), y=y, threshold=threshold,
                           groups=None if groups is None else groups.astype(str), source=source,
                           notices=tuple(notices))
