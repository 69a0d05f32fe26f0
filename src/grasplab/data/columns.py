"""Reading single columns of an experience table into arrays, with errors that point at cells.

Every reader takes the column as a pandas Series plus where it came from (``source``) and
raises ``DataError`` naming the file, the column, the offending data rows and what is valid.
Rows are numbered from 1 at the first data row (the header is not counted), so a spreadsheet
that shows the header on line 1 shows data row k on line k + 1.

Missing cells are not errors here: readers return NaN (numbers) or None (text) for them, and
the caller decides (error, or drop the row when ``drop_missing=True``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from grasplab.errors import DataError

#: How many offending rows an error message lists before summarising the rest.
MAX_LISTED = 10


def fmt_value(v: object) -> str:
    """A cell value as an error message shows it: text quoted, numbers plain."""
    if isinstance(v, str):
        return repr(v)
    if isinstance(v, (float, np.floating)):
        return f"{float(v):g}"
    return repr(v)


def fmt_rows(rows: Sequence[int] | np.ndarray, limit: int = MAX_LISTED) -> str:
    """``"row 3"``, ``"rows 3, 7, 9"`` or ``"rows 3, 7, ... (25 in all)"`` (1-based data rows)."""
    rows = [int(r) for r in rows]
    if len(rows) == 1:
        return f"row {rows[0]}"
    shown = ", ".join(map(str, rows[:limit]))
    more = f", ... ({len(rows)} in all)" if len(rows) > limit else ""
    return f"rows {shown}{more}"


def fmt_cells(rows: Sequence[int] | np.ndarray, values: Sequence[object], limit: int = 5,
              show: Callable[[object], str] = fmt_value) -> str:
    """``"row 3: 'abc', row 7: 'n/a'"`` for the first ``limit`` offending cells, then a count."""
    pairs = [f"row {int(r)}: {show(v)}" for r, v in zip(rows[:limit], values[:limit])]
    more = f", ... ({len(rows)} in all)" if len(rows) > limit else ""
    return ", ".join(pairs) + more


def fmt_names(names: Sequence[object]) -> str:
    """Column names as a message lists them: quoted, comma separated."""
    return ", ".join(repr(str(c)) for c in names)


def require_columns(df: pd.DataFrame, source: str, wanted: Mapping[str, Sequence[str]]) -> None:
    """Refuse named columns that are absent, listing each with its option and the columns there are.

    Args:
        df: the table.
        source: file path or ``"<frame>"``, for messages.
        wanted: option name -> the column names given for it.
    """
    absent = [f"{c!r} ({option})" for option, cs in wanted.items() for c in cs if c not in df.columns]
    if absent:
        raise DataError(f"{source}: column{'s' if len(absent) > 1 else ''} not found: {', '.join(absent)}; "
                        f"available columns: {fmt_names(df.columns)}")


def is_numeric(series: pd.Series) -> bool:
    """True for number and bool dtypes (bools read as 0/1)."""
    return pd.api.types.is_numeric_dtype(series) and not pd.api.types.is_complex_dtype(series)


def parse_numbers(series: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    """Numbers of a column of any dtype.

    Returns:
        values: (n,) float64, NaN where a cell is empty or is not a number.
        bad: (n,) bool, True where a non-empty cell is not a number.
    """
    if is_numeric(series):
        return series.to_numpy(dtype=np.float64, na_value=np.nan), np.zeros(len(series), dtype=bool)
    values = pd.to_numeric(series, errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)
    bad = series.notna().to_numpy() & np.isnan(values)
    return values, bad


def read_numbers(series: pd.Series, source: str, column: str, rows: np.ndarray, what: str) -> np.ndarray:
    """A column that must hold numbers (empty cells allowed, returned as NaN).

    Args:
        series: the column, n cells.
        source: file path or ``"<frame>"``, for messages.
        column: the column name, for messages.
        rows: (n,) int 1-based data row numbers of the cells.
        what: what the column is, for messages (e.g. "feature", "success rate").

    Returns:
        (n,) float64, NaN for empty cells; inf kept (the caller treats it as missing).

    Raises:
        DataError: a non-empty cell is not a number; lists the first such rows and values.
    """
    values, bad = parse_numbers(series)
    if bad.any():
        raw = series.to_numpy(dtype=object)[bad]
        raise DataError(f"{source}: column {column!r} ({what}) must hold numbers; {int(bad.sum())} "
                        f"cells are not numbers: {fmt_cells(rows[bad], list(raw))}")
    return values


def read_text(series: pd.Series) -> np.ndarray:
    """A column read as text: (n,) object array of str, None for empty cells."""
    raw = series.to_numpy(dtype=object)
    missing = series.isna().to_numpy()
    return np.array([None if m else str(v) for v, m in zip(raw, missing)], dtype=object)


def read_binary(series: pd.Series, source: str, column: str, rows: np.ndarray) -> np.ndarray:
    """A per-trial outcome column: 1 = success, 0 = failure, empty = trial not run.

    Returns:
        (n,) float64 in {0, 1} or NaN (not run).

    Raises:
        DataError: a cell holds anything else (2, 0.5, inf, "yes"); lists rows and values.
    """
    values, bad = parse_numbers(series)
    bad |= ~np.isnan(values) & (values != 0.0) & (values != 1.0)
    if bad.any():
        raw = series.to_numpy(dtype=object)[bad]
        raise DataError(f"{source}: column {column!r} (trial outcome) must hold 0 (failure), 1 (success) "
                        f"or be empty (trial not run); {int(bad.sum())} cells hold other values: "
                        f"{fmt_cells(rows[bad], list(raw))}")
    return values


def check_rate_range(rate: np.ndarray, source: str, column: str, rows: np.ndarray) -> None:
    """Refuse finite success rates outside [0, 1] (NaN and inf are left to the missing check)."""
    bad = np.isfinite(rate) & ((rate < 0.0) | (rate > 1.0))
    if bad.any():
        fin = rate[np.isfinite(rate)]
        hint = " (percentages? divide by 100)" if np.all((fin >= 0.0) & (fin <= 100.0)) else ""
        raise DataError(f"{source}: column {column!r} (success rate) must be in [0, 1]; {int(bad.sum())} "
                        f"values outside: {fmt_cells(rows[bad], list(rate[bad]))}{hint}")


def check_counts(values: np.ndarray, source: str, column: str, rows: np.ndarray, what: str) -> None:
    """Refuse finite counts that are negative or not whole numbers."""
    fin = np.isfinite(values)
    bad = fin & ((values < 0) | (values != np.round(values)))
    if bad.any():
        raise DataError(f"{source}: column {column!r} ({what}) must hold whole numbers >= 0; "
                        f"{int(bad.sum())} cells do not: {fmt_cells(rows[bad], list(values[bad]))}")
