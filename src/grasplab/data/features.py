"""Feature columns of an experience table: which ones (``features="auto"`` or named), read, encoded.

``features="auto"`` takes every numeric column that has no other role, and leaves out, with a
notice in ``ExperienceTable.notices``, what must not be a feature: text columns (name them to
one-hot encode them), empty columns, reserved names, and identifiers. An identifier is a column
named like one (``id``, ``ID``, ``index``, ``row``, ``idx``, ``uuid``, ``*_id``, ``*_idx``,
``graspId``, pandas' ``Unnamed: 0``) or a counter: whole numbers, none missing, all distinct,
running through consecutive values (0..n-1 or 1..n, in any order, as a row number or an index
written by ``DataFrame.to_csv`` does). An identifier tracks the outcome whenever rows are
ordered by it (by object, by time), so a model would find it significant and learn nothing that
transfers to a new grasp. A known metric name (``grasplab.metrics.names``) is never taken for an
identifier; a named ``features=[...]`` list is used as given.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from grasplab.data import columns as col
from grasplab.data.table import (GROUP_COLUMN, ID_COLUMN, LABEL_COLUMN, RATE_COLUMN, SUCCESSES_COLUMN,
                                 TRIAL_COLUMN_PATTERN, TRIALS_COLUMN)
from grasplab.errors import DataError
from grasplab.metrics.names import METRIC_NAMES

#: Whole column names of identifiers, any case (``id``, ``ID``, ``Index``, ``row_number``, ...).
IDENTIFIER_NAME = re.compile(r"^(id|idx|index|row|rowid|rownum|row_?(number|index|no)|uid|uuid|serial)$", re.I)
#: Name endings of identifiers: ``grasp_id``, ``object-idx``, ``trial id`` (any case).
IDENTIFIER_SUFFIX = re.compile(r"[_\-. ](id|idx)$", re.I)
#: Camel-case identifier names, ``graspId`` or ``objectID`` (case-sensitive: ``valid`` is no id).
IDENTIFIER_CAMEL = re.compile(r"[a-z0-9](Id|ID)$")
#: The column pandas writes for an unnamed index (``to_csv`` without ``index=False``).
UNNAMED_INDEX = re.compile(r"^Unnamed: \d+$")
#: Fewest rows for distinct consecutive integers to count as a counter.
MIN_COUNTER_ROWS = 3


@dataclass(frozen=True)
class Feature:
    """One feature column while reading: numbers (float, NaN = missing) or text (None = missing)."""

    name: str
    values: np.ndarray
    text: bool


def _is_reserved(name: str) -> bool:
    reserved = (ID_COLUMN, GROUP_COLUMN, LABEL_COLUMN, RATE_COLUMN, SUCCESSES_COLUMN, TRIALS_COLUMN)
    return name in reserved or TRIAL_COLUMN_PATTERN.match(name) is not None


def resolve_features(df: pd.DataFrame, features: str | Sequence[str], source: str, used: Sequence[str],
                     notices: list[str]) -> list[str]:
    """The feature column names, in order.

    Args:
        df: the table.
        features: ``"auto"`` or the names given (``ExperienceSpec.features``).
        source: where the table came from, for messages.
        used: the id, group and outcome columns (never features).
        notices: what ``"auto"`` left out and why is appended here.

    Raises:
        DataError: no feature column, a named column absent or with another role.
    """
    if features == "auto":
        names = _auto_features(df, source, used, notices)
        if not names:
            raise DataError(f"{source}: no feature columns: features='auto' found no numeric column besides "
                            f"the id, group, outcome, identifier and reserved columns "
                            f"(columns: {col.fmt_names(df.columns)}); pass features=[<column>, ...]")
        return names
    names = list(features)
    if not names:
        raise DataError(f"{source}: no feature columns: features=[] is empty; name at least one column")
    col.require_columns(df, source, {"features": names})
    clash = [c for c in names if c in used]
    if clash:
        raise DataError(f"{source}: feature columns {col.fmt_names(clash)} are also the id, group or outcome "
                        "columns; a column can have one role only")
    return names


def identifier_reason(name: str, values: np.ndarray | None) -> str | None:
    """Why a column looks like an identifier (its name, or a counter's values), or None.

    Args:
        name: the column name.
        values: (n,) float, its numbers (NaN = empty), or None for a text column.

    Returns:
        A few words for the notice ("named like an identifier", "distinct consecutive integers
        0..159"), or None for a column that may be a feature.
    """
    if name in METRIC_NAMES:
        return None
    if IDENTIFIER_NAME.match(name) or IDENTIFIER_SUFFIX.search(name) or IDENTIFIER_CAMEL.search(name):
        return "named like an identifier"
    if UNNAMED_INDEX.match(name):
        return "an unnamed index column"
    if values is None or values.shape[0] < MIN_COUNTER_ROWS or not np.isfinite(values).all():
        return None
    lo, hi = values.min(), values.max()
    n = values.shape[0]
    if np.all(values == np.round(values)) and hi - lo == n - 1 and np.unique(values).shape[0] == n:
        return f"distinct consecutive integers {lo:.0f}..{hi:.0f}"
    return None


def _auto_features(df: pd.DataFrame, source: str, used: Sequence[str], notices: list[str]) -> list[str]:
    """Numeric columns that have no other role, in frame order; say what was left out and why."""
    names, text, empty, identifiers = [], [], [], []
    for c in df.columns:
        if c in used or _is_reserved(c):
            continue
        s = df[c]
        if s.isna().all():
            empty.append(c)
            continue
        values, bad = col.parse_numbers(s)
        why = identifier_reason(c, None if bad.any() else values)
        if why is not None:
            identifiers.append(f"{c!r} ({why})")
        elif not bad.any():
            names.append(c)
        elif c in METRIC_NAMES or not np.isnan(values).all():
            # A metric column, or a column of numbers with a few stray words: a typo, not a
            # category. Reading it as a number column reports the offending cells.
            col.read_numbers(s, source, c, np.arange(1, len(s) + 1), "feature")
        else:
            text.append(c)
    if identifiers:
        notices.append(f"features='auto' left out columns that look like identifiers: {', '.join(identifiers)} "
                       "(name them in features=[...] to use them as features)")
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


def read_feature(series: pd.Series, source: str, name: str, rows: np.ndarray) -> Feature:
    """Numbers if the column holds numbers; text (to be one-hot encoded) if no cell is a number."""
    values, bad = col.parse_numbers(series)
    if not bad.any():
        return Feature(name, values, text=False)
    if name in METRIC_NAMES or not np.isnan(values).all():
        col.read_numbers(series, source, name, rows, "feature")  # raises, listing the bad cells
    return Feature(name, col.read_text(series), text=True)


def encode_features(feats: Sequence[Feature], source: str, notices: list[str]) -> tuple[list[str], np.ndarray]:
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
