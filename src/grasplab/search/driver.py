"""The loop every search method shares: ask → evaluate (one call per round) → tell → stop?

A method is a *strategy* with two calls: ``ask(rng)`` proposes a (m, d) batch of offsets in the
seed's offset space (:class:`~grasplab.search.space.Perturbation`), ``tell(z, values)`` hears
their objective values (-inf for discarded candidates). The driver owns everything the methods
have in common, so they cannot differ in it: the budget (a round that would overrun it is cut
to what is left), the best-so-far (valid candidates only: an infeasible or unscored candidate is
never returned), the path and the three stopping rules of :class:`SearchSettings` (patience is
counted in candidate evaluations, so methods with small and large rounds wait equally long).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from grasplab.errors import SearchError
from grasplab.hands import Grasp
from grasplab.search.space import Perturbation
from grasplab.search.types import Evaluation, Evaluator, SearchResult, SearchSettings, SearchStep

__all__ = ["Strategy", "run_search"]


class Strategy(Protocol):
    """A search method's proposal rule (see the module docstring)."""

    name: str

    def ask(self, rng: np.random.Generator) -> np.ndarray:
        """(m, d) offsets to evaluate next."""

    def tell(self, z: np.ndarray, values: np.ndarray) -> None:
        """(m, d) offsets asked (possibly cut to the budget) and their (m,) objective values."""


def _evaluate(evaluate: Evaluator, grasps: list[Grasp]) -> Evaluation:
    ev = evaluate(grasps)
    if not isinstance(ev, Evaluation):
        raise SearchError(f"the evaluator must return an Evaluation, got {type(ev).__name__}")
    if len(ev) != len(grasps):
        raise SearchError(f"the evaluator returned {len(ev)} scores for {len(grasps)} grasps")
    return ev


def run_search(strategy: Strategy, seed: Grasp, evaluate: Evaluator, perturbation: Perturbation,
               settings: SearchSettings, rng: np.random.Generator) -> SearchResult:
    """Run one search from ``seed`` until the target, ``patience`` rounds without gain, or the budget.

    Args:
        strategy: the method (its ``ask`` offsets must be (m, perturbation.dim)).
        seed: the grasp at offset 0; evaluated first (one evaluation).
        evaluate: scores a list of grasps in one call.
        perturbation: the offset space around ``seed``.
        settings: budget, target, patience, objective.
        rng: the only source of randomness.

    Returns:
        The :class:`SearchResult`; ``best`` is the seed when nothing valid beat it.

    Raises:
        SearchError: a malformed proposal or evaluation.
    """
    if not isinstance(seed, Grasp):
        raise SearchError(f"seed must be a Grasp, got {type(seed).__name__}")
    obj = settings.objective
    d = perturbation.dim
    ev = _evaluate(evaluate, [seed])
    spent = 1
    seed_valid = bool(ev.valid[0])
    val0 = float(obj.value(ev)[0])
    best = seed if seed_valid else None
    best_score = float(ev.prob[0]) if seed_valid else float("nan")
    best_std = float(ev.std[0]) if seed_valid else float("nan")
    best_val = val0
    best_emb = ev.embedding[0] if ev.embedding is not None and seed_valid else None
    path = [SearchStep(0, spent, 1, int(seed_valid), best, best_score, best_std, best_val, best_score, best_emb)]
    n_invalid = 0 if seed_valid else 1
    stale = 0
    rnd = 0
    if seed_valid and best_score >= settings.target:
        reason = "target"
    elif spent >= settings.budget:
        reason = "budget"
    else:
        reason = None
    while reason is None:
        rnd += 1
        z = np.asarray(strategy.ask(rng), dtype=float)
        if z.ndim != 2 or z.shape[1] != d or len(z) == 0:
            raise SearchError(f"{strategy.name}: proposals must be a non-empty (m, {d}) array, got {z.shape}")
        z = z[: settings.budget - spent]
        cands = perturbation.decode(seed, z, ids=[f"{seed.id}~{spent + i}" for i in range(len(z))])
        ev = _evaluate(evaluate, cands)
        spent += len(z)
        vals = obj.value(ev)
        strategy.tell(z, vals)
        n_invalid += int((~ev.valid).sum())
        round_best = float(np.nanmax(ev.prob)) if ev.valid.any() else float("nan")
        i = int(np.argmax(vals))
        if ev.valid[i] and vals[i] > best_val:
            gain = vals[i] - best_val
            best, best_val = cands[i], float(vals[i])
            best_score, best_std = float(ev.prob[i]), float(ev.std[i])
            best_emb = ev.embedding[i] if ev.embedding is not None else None
            stale = 0 if gain > settings.min_improvement else stale + len(z)
        else:
            stale += len(z)
        path.append(SearchStep(rnd, spent, len(z), int(ev.valid.sum()), best, best_score, best_std, best_val,
                               round_best, best_emb))
        if best is not None and best_score >= settings.target:
            reason = "target"
        elif spent >= settings.budget:
            reason = "budget"
        elif stale >= settings.patience:
            reason = "no improvement"
    return SearchResult(method=strategy.name, seed=seed, seed_valid=seed_valid,
                        seed_score=float(path[0].score), seed_std=float(path[0].std), best=best,
                        score=best_score, std=best_std, objective=best_val, evaluations=spent, stop_reason=reason,
                        path=tuple(path), n_invalid=n_invalid)
