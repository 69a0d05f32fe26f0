"""The front door: ``improve_grasp(seed, evaluate, method=...)`` runs one named search method."""

from __future__ import annotations

import numpy as np

from grasplab.errors import SearchError
from grasplab.hands import Grasp
from grasplab.search.alg1 import Algorithm1
from grasplab.search.cem import CrossEntropy
from grasplab.search.cmaes import CMAES
from grasplab.search.driver import run_search
from grasplab.search.space import Perturbation
from grasplab.search.types import Evaluator, SearchResult, SearchSettings

__all__ = ["METHODS", "make_strategy", "improve_grasp"]

METHODS = ("alg1", "cmaes", "cem")
"""Search methods: Algorithm 1 of goins-2016, CMA-ES, the cross-entropy method."""


def make_strategy(method: str, dim: int):
    """A fresh proposal rule of ``method`` (one of :data:`METHODS`) for a d-dimensional space.

    Raises:
        SearchError: an unknown method (the message lists the valid ones).
    """
    if method == "alg1":
        return Algorithm1(dim)
    if method == "cmaes":
        return CMAES(dim)
    if method == "cem":
        return CrossEntropy(dim)
    raise SearchError(f"unknown search method {method!r}; valid: {', '.join(METHODS)}")


def improve_grasp(seed: Grasp, evaluate: Evaluator, method: str = "alg1", *,
                  settings: SearchSettings = SearchSettings(), perturbation: Perturbation = Perturbation(),
                  rng: np.random.Generator | int = 0) -> SearchResult:
    """Search near ``seed`` for a grasp the model scores higher.

    Args:
        seed: the grasp to improve (object frame, metres, radians).
        evaluate: ``evaluate(grasps) -> Evaluation``, called once per round.
        method: "alg1", "cmaes" or "cem".
        settings: target, budget [candidate evaluations], patience [rounds], objective.
        perturbation: step sizes σ of the offsets (position [m], orientation [rad], spread [rad]).
        rng: a Generator or an integer seed; the same seed gives the same path.

    Returns:
        The :class:`~grasplab.search.types.SearchResult` (best grasp, its P(good) and latent
        std, the path of every round, why it stopped).

    Raises:
        SearchError: unknown method, bad settings, or a malformed evaluation.
    """
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    strategy = make_strategy(method, perturbation.dim)
    return run_search(strategy, seed, evaluate, perturbation, settings, gen)
