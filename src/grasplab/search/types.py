"""The records a search reads and returns: candidate evaluations, the objective, settings, results.

A search never closes a hand or runs a model itself: it calls an *evaluator*, a callable that
takes a list of candidate grasps and returns one :class:`Evaluation` for the whole batch (one
model call per round). ``grasplab.grasps.scorer.GraspScorer`` is the real one
(feasibility check, autograsp, the twelve metrics, the fitted pipeline).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from grasplab.errors import SearchError
from grasplab.hands import Grasp
from grasplab.util import check_count, check_real, readonly

__all__ = ["Evaluation", "Evaluator", "Objective", "SearchSettings", "SearchStep", "SearchResult", "STOP_REASONS"]

STOP_REASONS = ("target", "no improvement", "budget")
"""Why a search stopped: the best grasp's P(good) reached the target; the best objective did not
improve over the last ``patience`` candidate evaluations; the evaluation budget is spent."""


@dataclass(frozen=True)
class Evaluation:
    """Scores of a batch of n candidate grasps.

    Attributes:
        prob: (n,) predicted P(good) in [0, 1]; NaN where not valid.
        mean: (n,) latent mean of the GP; NaN where not valid.
        var: (n,) latent variance of the GP (>= 0); NaN where not valid.
        valid: (n,) False for a discarded candidate (infeasible preshape, no contact, ...).
        reason: n strings, "" for a valid candidate, else why it was discarded.
        embedding: (n, k) the candidates in the model's inner space (e.g. principal
            components, for the Fig. 4 map), or None.
    """

    prob: np.ndarray
    mean: np.ndarray
    var: np.ndarray
    valid: np.ndarray
    reason: tuple = ()
    embedding: np.ndarray | None = None

    def __post_init__(self):
        v = readonly(self.valid, bool)
        if v.ndim != 1:
            raise SearchError(f"Evaluation.valid must be (n,), got shape {v.shape}")
        n = v.shape[0]
        for k in ("prob", "mean", "var"):
            a = readonly(getattr(self, k))
            if a.shape != (n,):
                raise SearchError(f"Evaluation.{k} must have shape ({n},), got {a.shape}")
            if not np.isfinite(a[v]).all():
                raise SearchError(f"Evaluation.{k} must be finite where valid")
            object.__setattr__(self, k, a)
        if (self.prob[v] < 0).any() or (self.prob[v] > 1).any():
            raise SearchError("Evaluation.prob must lie in [0, 1]")
        if (self.var[v] < 0).any():
            raise SearchError("Evaluation.var must be >= 0")
        reason = tuple(str(r) for r in self.reason) if len(self.reason) else tuple("" if x else "invalid" for x in v)
        if len(reason) != n:
            raise SearchError(f"Evaluation.reason must hold {n} strings, got {len(reason)}")
        if self.embedding is not None:
            e = readonly(self.embedding)
            if e.ndim != 2 or e.shape[0] != n:
                raise SearchError(f"Evaluation.embedding must be (n, k) with n = {n}, got {e.shape}")
            object.__setattr__(self, "embedding", e)
        object.__setattr__(self, "valid", v)
        object.__setattr__(self, "reason", reason)

    def __len__(self) -> int:
        return int(self.valid.shape[0])

    @property
    def std(self) -> np.ndarray:
        """(n,) latent standard deviation (NaN where not valid)."""
        return np.sqrt(self.var)


Evaluator = Callable[[Sequence[Grasp]], Evaluation]
"""``evaluate(grasps) -> Evaluation``: scores n grasps in one call."""


@dataclass(frozen=True)
class Objective:
    """What a search maximises.

    Attributes:
        kind: "mean": the predicted P(good) (Algorithm 1); "lcb": the lower confidence bound
            ``latent mean - k * latent std``, which keeps the search away from regions the GP
            knows nothing about (there the latent std is large).
        k: the LCB's multiple of the latent std (>= 0; ignored for "mean").
    """

    kind: str = "mean"
    k: float = 1.0

    def __post_init__(self):
        if self.kind not in ("mean", "lcb"):
            raise SearchError(f"objective must be 'mean' or 'lcb', got {self.kind!r}")
        check_real(self.k, "objective k", low=0.0, error=SearchError)

    def value(self, ev: Evaluation) -> np.ndarray:
        """(n,) objective of each candidate; -inf where not valid."""
        v = ev.prob if self.kind == "mean" else ev.mean - self.k * np.sqrt(ev.var)
        return np.where(ev.valid, v, -np.inf)


@dataclass(frozen=True)
class SearchSettings:
    """Budget and stopping rules shared by every search method.

    Attributes:
        target: stop once the best grasp's P(good) is at least this (goins-2016: 0.8).
        budget: most candidate evaluations, the seed's included (infeasible candidates count:
            they cost a feasibility check).
        patience: stop once this many candidate evaluations in a row (whole rounds) have not
            raised the best objective by more than ``min_improvement`` (Algorithm 1's "cannot
            be improved any further"). Counted in evaluations, not rounds, so that Algorithm 1
            (rounds of 80) and CMA-ES / CEM (rounds of 20) wait equally long; the default 240
            is three rounds of Algorithm 1.
        min_improvement: the smallest rise of the best objective that counts.
        objective: what is maximised (P(good), or the LCB).
    """

    target: float = 0.8
    budget: int = 500
    patience: int = 240
    min_improvement: float = 1e-3
    objective: Objective = field(default_factory=Objective)

    def __post_init__(self):
        check_real(self.target, "target", low=0.0, high=1.0, closed="right", error=SearchError)
        check_count(self.budget, "budget", 1, error=SearchError)
        check_count(self.patience, "patience", 1, error=SearchError)
        check_real(self.min_improvement, "min_improvement", low=0.0, error=SearchError)
        if not isinstance(self.objective, Objective):
            raise SearchError(f"objective must be an Objective, got {type(self.objective).__name__}")


@dataclass(frozen=True)
class SearchStep:
    """One round of a search (round 0 is the seed alone).

    Attributes:
        round: 0 for the seed, then 1, 2, ...
        evaluations: candidate evaluations spent so far, this round's included.
        n_candidates: candidates evaluated in this round.
        n_valid: how many of them were valid (the rest were discarded).
        best: the best valid grasp found so far (None while there is none).
        score: its P(good) (NaN while none).
        std: its latent std (NaN while none).
        objective: its objective value (-inf while none).
        round_best: the best P(good) among this round's valid candidates (NaN if none).
        embedding: (k,) ``best`` in the model's inner space, or None.
    """

    round: int
    evaluations: int
    n_candidates: int
    n_valid: int
    best: Grasp | None
    score: float
    std: float
    objective: float
    round_best: float
    embedding: np.ndarray | None = None


@dataclass(frozen=True)
class SearchResult:
    """What a search found, and how.

    Attributes:
        method: the method's name ("alg1", "cmaes", "cem").
        seed: the grasp the search started from.
        seed_valid: whether the seed itself could be scored.
        seed_score: the seed's P(good) (NaN if not valid). seed_std: its latent std.
        best: the best valid grasp (the seed when nothing beat it; None when nothing valid
            was ever found). Never an infeasible or unscored candidate.
        score: ``best``'s P(good). std: its latent std. objective: its objective value.
        evaluations: candidate evaluations spent (<= the budget).
        stop_reason: one of :data:`STOP_REASONS`.
        path: one :class:`SearchStep` per round, round 0 first.
        n_invalid: candidates discarded over the whole search.
    """

    method: str
    seed: Grasp
    seed_valid: bool
    seed_score: float
    seed_std: float
    best: Grasp | None
    score: float
    std: float
    objective: float
    evaluations: int
    stop_reason: str
    path: tuple[SearchStep, ...]
    n_invalid: int = 0

    def __post_init__(self):
        if self.stop_reason not in STOP_REASONS:
            raise SearchError(f"stop_reason must be one of {STOP_REASONS}, got {self.stop_reason!r}")
        object.__setattr__(self, "path", tuple(self.path))

    @property
    def rounds(self) -> int:
        """Rounds after the seed's."""
        return len(self.path) - 1

    @property
    def improved(self) -> bool:
        """Whether the search found a valid grasp scored above the seed."""
        if self.best is None:
            return False
        return not self.seed_valid or self.score > self.seed_score
