"""Trial outcomes and the one rule that turns them into a success rate.

A trial ends as ``success`` (the object was held through the protocol), ``failure`` (it fell),
``infeasible`` (the grasp could not be executed: the hand penetrates the object or table at
the grasp pose) or ``sim_error`` (the physics became unstable). Only executed trials — success
and failure — say anything about whether a grasp holds, so the success rate is
``success / (success + failure)``; infeasible and sim_error trials are excluded from it and
counted beside it, so that a reader sees how many trials a rate rests on and how many were
lost. A grasp with no executed trial has no rate (NaN), never 0. docs/protocols.md states it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

OUTCOMES = ("success", "failure", "infeasible", "sim_error")
"""Every outcome a trial can end with."""

EXECUTED = ("success", "failure")
"""The outcomes a success rate is computed over."""


@dataclass(frozen=True)
class OutcomeCounts:
    """How a set of trials ended.

    Attributes:
        success, failure, infeasible, sim_error: trials per outcome (>= 0).
    """

    success: int = 0
    failure: int = 0
    infeasible: int = 0
    sim_error: int = 0

    def __post_init__(self):
        for name, v in asdict(self).items():
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0:
                raise ValueError(f"OutcomeCounts.{name} must be a count >= 0, got {v!r}")

    @property
    def executed(self) -> int:
        """Trials that ran to an outcome: success + failure."""
        return self.success + self.failure

    @property
    def excluded(self) -> int:
        """Trials left out of the rate: infeasible + sim_error."""
        return self.infeasible + self.sim_error

    @property
    def total(self) -> int:
        return self.executed + self.excluded

    @property
    def rate(self) -> float:
        """success / executed; NaN when no trial was executed."""
        return self.success / self.executed if self.executed else float("nan")

    def to_dict(self) -> dict:
        return asdict(self)


def outcome_counts(outcomes: Iterable[str]) -> OutcomeCounts:
    """Count trial outcomes.

    Raises:
        ValueError: an outcome outside :data:`OUTCOMES` (the message lists the valid ones).
    """
    tally = dict.fromkeys(OUTCOMES, 0)
    for o in outcomes:
        if o not in tally:
            raise ValueError(f"unknown trial outcome {o!r}; valid: {', '.join(OUTCOMES)}")
        tally[o] += 1
    return OutcomeCounts(**tally)


def grasp_outcomes(trials: pd.DataFrame, key: str = "grasp_id") -> pd.DataFrame:
    """Per-grasp outcome counts and success rate of a trial table.

    Args:
        trials: one row per trial with columns ``key`` and ``outcome``.
        key: the grasp identifier column.

    Returns:
        One row per grasp, in order of first appearance, with ``key``, ``successes``,
        ``trials`` (executed: success + failure), ``infeasible``, ``sim_error`` and
        ``success_rate`` (NaN where no trial was executed).
    """
    unknown = sorted(set(trials["outcome"].unique()) - set(OUTCOMES))
    if unknown:
        raise ValueError(f"unknown trial outcome {unknown[0]!r}; valid: {', '.join(OUTCOMES)}")
    ids = pd.Index(pd.unique(trials[key]), name=key)
    table = pd.crosstab(trials[key], trials["outcome"]).reindex(index=ids, columns=list(OUTCOMES), fill_value=0)
    out = pd.DataFrame({
        key: ids,
        "successes": table["success"].to_numpy(int),
        "trials": (table["success"] + table["failure"]).to_numpy(int),
        "infeasible": table["infeasible"].to_numpy(int),
        "sim_error": table["sim_error"].to_numpy(int),
    })
    out["success_rate"] = out["successes"] / out["trials"].where(out["trials"] > 0)
    return out
