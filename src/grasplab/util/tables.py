"""Reading and writing tables as CSV or Parquet, chosen by file suffix.

Only the file format is handled here; what the columns mean is ``grasplab.data.schema``'s job.
Column names are kept exactly as written (spaces, parentheses, units in brackets), and a file
whose header repeats a name is refused rather than renamed, because pandas would otherwise
silently rename the second copy to ``name.1``.
"""

from __future__ import annotations

import csv
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from grasplab.errors import DataError

#: File suffixes (lower case) and the format each one selects.
SUFFIXES: dict[str, str] = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


def _format_of(path: Path) -> str:
    fmt = SUFFIXES.get(path.suffix.lower())
    if fmt is None:
        valid = ", ".join(SUFFIXES)
        raise DataError(f"{path}: unknown table file suffix {path.suffix!r}; valid: {valid}")
    return fmt


def _check_names(columns: Sequence[object], where: str) -> None:
    """Refuse repeated column names: a column must be named exactly once."""
    repeated = [name for name, k in Counter(columns).items() if k > 1]
    if repeated:
        raise DataError(f"{where}: column names repeated in the header: {', '.join(map(repr, repeated))}; "
                        "each column must have a unique name")


def _csv_header(path: Path) -> list[str]:
    # The raw header, read before pandas so that repeated names can be reported, not mangled.
    try:
        with path.open(newline="", encoding="utf-8-sig") as f:
            return next(csv.reader(f), [])
    except UnicodeDecodeError as e:
        raise DataError(f"{path}: cannot parse CSV: not UTF-8 text ({e})") from e
    except csv.Error as e:
        raise DataError(f"{path}: cannot parse CSV header: {e}") from e


def _read_csv(path: Path, string_columns: Sequence[str]) -> pd.DataFrame:
    header = _csv_header(path)
    if not header or all(not name.strip() for name in header):
        raise DataError(f"{path}: empty file: no header line; the first line must name the columns")
    _check_names(header, str(path))
    dtype = {c: str for c in string_columns if c in header}
    try:
        return pd.read_csv(path, dtype=dtype or None, encoding="utf-8-sig")
    except pd.errors.EmptyDataError as e:
        raise DataError(f"{path}: empty file: no header line; the first line must name the columns") from e
    except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as e:
        raise DataError(f"{path}: cannot parse CSV: {e}") from e


def _read_parquet(path: Path, string_columns: Sequence[str]) -> pd.DataFrame:
    try:
        table = pq.read_table(path)
    except (pa.ArrowException, OSError) as e:
        raise DataError(f"{path}: cannot parse Parquet: {e}") from e
    _check_names(table.column_names, str(path))
    df = table.to_pandas()
    for c in string_columns:
        # Parquet keeps types, so ids written as integers come back as integers; read them as
        # text here like the CSV path does, so an id means the same whichever format held it.
        if c in df.columns and not pd.api.types.is_string_dtype(df[c]):
            df[c] = df[c].astype("str").where(df[c].notna())
    return df


def read_frame(path: str | Path, *, string_columns: Sequence[str] = ()) -> pd.DataFrame:
    """Read a table from a ``.csv``, ``.parquet`` or ``.pq`` file.

    Args:
        path: the file; its suffix (case-insensitive) selects the format.
        string_columns: columns to read as text, not numbers, where present (ids such as
            ``007`` keep their leading zeros); missing names are ignored.

    Returns:
        The table, rows in file order, column names exactly as in the file. CSV cells that are
        empty become NaN.

    Raises:
        DataError: the file is missing, its suffix is unknown, it is empty (no header or no
            data rows), its header repeats a name, or it cannot be parsed.
    """
    path = Path(path)
    fmt = _format_of(path)
    if not path.exists():
        raise DataError(f"{path}: no such file")
    if not path.is_file():
        raise DataError(f"{path}: not a file")
    if path.stat().st_size == 0:
        raise DataError(f"{path}: empty file (0 bytes); expected a header line and data rows")
    df = _read_csv(path, string_columns) if fmt == "csv" else _read_parquet(path, string_columns)
    if df.shape[0] == 0:
        raise DataError(f"{path}: empty table: header only, 0 data rows "
                        f"(columns: {', '.join(map(str, df.columns))})")
    return df


def write_frame(df: pd.DataFrame, path: str | Path) -> Path:
    """Write a table to a ``.csv``, ``.parquet`` or ``.pq`` file, without the index.

    Floats are written so that ``read_frame`` gives back the same numbers, bit for bit.
    The parent folder is created if needed.

    Args:
        df: the table; column names must be unique strings.
        path: the file; its suffix selects the format.

    Returns:
        The path written.

    Raises:
        DataError: unknown suffix, or column names that are not unique strings.
    """
    path = Path(path)
    fmt = _format_of(path)
    bad = [c for c in df.columns if not isinstance(c, str)]
    if bad:
        raise DataError(f"{path}: column names must be strings; got {', '.join(map(repr, bad))}")
    _check_names(list(df.columns), str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "csv":
        df.to_csv(path, index=False)
    else:
        df.to_parquet(path, index=False)
    return path
