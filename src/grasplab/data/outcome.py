"""The outcome columns of an experience table: which form (a success rate, success/trial counts,
per-trial 0/1 columns or per-trial rows), detected or chosen, and read into arrays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from grasplab.data import columns as col
from grasplab.data.spec import ExperienceSpec
from grasplab.data.table import RATE_COLUMN, SUCCESSES_COLUMN, TRIAL_COLUMN_PATTERN, TRIALS_COLUMN
from grasplab.errors import DataError

#: Tolerance when a success-rate column is checked against successes / trials.
RATE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Outcome:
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


def resolve_outcome(df: pd.DataFrame, spec: ExperienceSpec, source: str, notices: list[str]) -> Outcome:
    if spec.per_trial_rows is not None:
        out = Outcome("per_trial_rows", per_trial=spec.per_trial_rows)
    elif spec.trials is not None:
        out = Outcome("trial_columns", trials=spec.trials)
    elif spec.outcome is not None:
        out = Outcome("rate", rate=spec.outcome, successes=spec.successes, n_trials=spec.n_trials)
    elif spec.successes is not None:
        out = Outcome("counts", successes=spec.successes, n_trials=spec.n_trials)
    else:
        out = _detect_outcome(df, source)
        notices.append(f"outcome detected: {out.describe()} (pass outcome=, successes=/n_trials=, "
                       "trials= or per_trial_rows= to choose)")
    col.require_columns(df, source, {"outcome": out.columns})
    return out


def _detect_outcome(df: pd.DataFrame, source: str) -> Outcome:
    """grasplab's standard names: success_rate (with successes/trials if present), else
    successes + trials, else trial_<k> columns (in order of k)."""
    has = set(df.columns)
    counts = {SUCCESSES_COLUMN, TRIALS_COLUMN} <= has
    if RATE_COLUMN in has:
        return Outcome("rate", rate=RATE_COLUMN, successes=SUCCESSES_COLUMN if counts else None,
                        n_trials=TRIALS_COLUMN if counts else None)
    if counts:
        return Outcome("counts", successes=SUCCESSES_COLUMN, n_trials=TRIALS_COLUMN)
    numbered = [(int(m.group(1)), c) for c in df.columns if (m := TRIAL_COLUMN_PATTERN.match(c))]
    if numbered:
        return Outcome("trial_columns", trials=tuple(c for _, c in sorted(numbered)))
    raise DataError(f"{source}: no outcome columns found: expected {RATE_COLUMN!r}, or {SUCCESSES_COLUMN!r} "
                    f"and {TRIALS_COLUMN!r}, or per-trial columns 'trial_1', 'trial_2', ...; or pass "
                    "outcome=<rate column>, successes=<column> with n_trials=<column>, trials=[<0/1 columns>] "
                    f"or per_trial_rows=<0/1 column> (available columns: {col.fmt_names(df.columns)})")


def read_outcome(df: pd.DataFrame, out: Outcome, source: str, rows: np.ndarray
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


def _read_counts(df: pd.DataFrame, out: Outcome, source: str, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


def _check_rate_matches_counts(rate: np.ndarray, succ: np.ndarray, tri: np.ndarray, out: Outcome,
                               source: str, rows: np.ndarray) -> None:
    with np.errstate(invalid="ignore", divide="ignore"):
        off = np.isfinite(rate) & np.isfinite(succ) & (tri > 0) & (np.abs(rate - succ / tri) > RATE_TOLERANCE)
    if off.any():
        cells = [f"{r:g} vs {s:g}/{t:g}" for r, s, t in zip(rate[off], succ[off], tri[off])]
        raise DataError(f"{source}: column {out.rate!r} disagrees with {out.successes!r} / {out.n_trials!r} in "
                        f"{col.fmt_cells(rows[off], cells, show=str)}; fix the file, or choose one "
                        f"outcome form (outcome={out.rate!r} alone, or successes=/n_trials= alone)")
