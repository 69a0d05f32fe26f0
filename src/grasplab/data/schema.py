"""The experience-table schema: from a file or DataFrame to a checked ``ExperienceTable``.

docs/data-format.md is the user-facing description of everything here. In short: one row per
grasp (or one row per trial with ``per_trial_rows``), an optional id and group column, feature
columns (``grasplab.data.features``), and the outcome in one of three forms
(``grasplab.data.outcome``: a success rate, success/trial counts, or per-trial 0/1 columns). A
grasp is good when its success rate is >= ``threshold`` (goins-2016 §3.2: 80 % of 10 shake
trials).

Nothing is silently altered or reordered: rows keep their order, and every change a user must
know about (one-hot encoding, dropped rows, a detected outcome form, columns ``features="auto"``
left out) is recorded in ``ExperienceTable.notices``. Bad input raises ``DataError`` naming the
file, column and 1-based data row.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from grasplab.data import columns as col
from grasplab.data.features import Feature, encode_features, read_feature, resolve_features
from grasplab.data.outcome import RATE_TOLERANCE, Outcome, read_outcome, resolve_outcome
from grasplab.data.spec import ExperienceSpec, make_spec
from grasplab.data.table import ID_COLUMN, LABEL_COLUMN, TRIAL_COLUMN_PATTERN, ExperienceTable
from grasplab.errors import DataError
from grasplab.util.tables import read_frame

__all__ = ["LABEL_COLUMN", "RATE_TOLERANCE", "TRIAL_COLUMN_PATTERN", "ExperienceSpec", "build_table",
           "experience_from_frame", "load_experience", "make_spec"]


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
    outcome = resolve_outcome(df, spec, source, notices)
    id_col = _resolve_id_column(df, spec, source, outcome)
    used = [c for c in (id_col, spec.group, *outcome.columns) if c is not None]
    col.require_columns(df, source, {"group": [spec.group] if spec.group else []})
    feature_cols = resolve_features(df, spec.features, source, used, notices)

    rows = np.arange(1, df.shape[0] + 1)
    ids = _read_ids(df, id_col, source, rows, notices)
    feats = [read_feature(df[c], source, c, rows) for c in feature_cols]
    groups = col.read_text(df[spec.group]) if spec.group else None
    succ, tri, rate = read_outcome(df, outcome, source, rows)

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
        feats = [Feature(f.name, f.values[keep], f.text) for f in feats]
        succ, tri, rate = (None if a is None else a[keep] for a in (succ, tri, rate))

    names, X = encode_features(feats, source, notices)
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


def _resolve_id_column(df: pd.DataFrame, spec: ExperienceSpec, source: str, outcome: Outcome) -> str | None:
    if spec.id_column is not None:
        col.require_columns(df, source, {"id_column": [spec.id_column]})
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


# -- per-trial rows --------------------------------------------------------------------------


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
    feats = [Feature(f.name, f.values[first], f.text) for f in feats]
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


def _missing_masks(n, feats, groups, group_col, succ, tri, rate, out: Outcome) -> list[tuple[str, np.ndarray]]:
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
