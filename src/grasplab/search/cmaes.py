"""CMA-ES, the (μ/μ_w, λ) covariance-matrix-adaptation evolution strategy, from the ``cmaes`` package.

The maintained ``cmaes`` implementation (``cmaes.CMA``, Hansen's 2016 tutorial with its default
strategy parameters, active covariance update included) does the adaptation; this module adapts
it to the driver's ask/tell :class:`~grasplab.search.driver.Strategy`: batches of λ candidates,
maximisation, and the driver's random generator as the only source of randomness.

The search starts at the seed (z = 0) with step size ``sigma0`` = 1 offset unit and the identity
covariance, so its first generation is distributed like Algorithm 1's first round.

* Seeding: the ``cmaes.CMA`` is made at the first ``ask`` with a seed drawn from the driver's
  generator, so the same search seed gives the same path.
* Maximising: ``cmaes`` minimises, so it is told the negated objective. Discarded candidates
  (objective -inf) are told +inf and so rank last.
* A generation with no valid candidate is not told (nothing ranks its candidates); the next
  ``ask`` draws a fresh generation from the same distribution.
* A generation cut short by the budget (fewer than λ candidates) is the search's last, and is
  not told either: ``cmaes`` updates from whole generations only.
"""

from __future__ import annotations

import numpy as np
from cmaes import CMA

from grasplab.errors import SearchError
from grasplab.util import check_count, check_real

__all__ = ["CMAES"]


class CMAES:
    """CMA-ES proposal rule (a :class:`~grasplab.search.driver.Strategy`), maximising.

    Args:
        dim: d, the offset-space dimension.
        popsize: λ, candidates per generation (default 20, larger than the tutorial's
            4 + 3 ln d = 9 for d = 7: the objective jumps where contacts appear or vanish,
            and a larger population is steadier on such a surface; 20 also batches well).
        sigma0: initial step size [offset units].

    Attributes:
        generation: generations told so far.
    """

    name = "cmaes"

    def __init__(self, dim: int, popsize: int = 20, sigma0: float = 1.0):
        self.dim = check_count(dim, "CMAES.dim", 1, error=SearchError)
        self.lam = check_count(popsize, "CMAES.popsize", 2, error=SearchError)
        self.sigma0 = check_real(sigma0, "CMAES.sigma0", low=0.0, closed="neither", error=SearchError)
        self._cma: CMA | None = None

    @property
    def generation(self) -> int:
        return 0 if self._cma is None else self._cma.generation

    @property
    def mean(self) -> np.ndarray:
        """(d,) the current mean of the search distribution [offset units]."""
        return np.zeros(self.dim) if self._cma is None else self._cma.mean.copy()

    def ask(self, rng: np.random.Generator) -> np.ndarray:
        """(λ, d) candidates drawn from N(m, σ² C)."""
        if self._cma is None:
            self._cma = CMA(mean=np.zeros(self.dim), sigma=self.sigma0, population_size=self.lam,
                            seed=int(rng.integers(2**32)))
        return np.array([self._cma.ask() for _ in range(self.lam)])

    def tell(self, z: np.ndarray, values: np.ndarray) -> None:
        """Update mean, paths, step size and covariance from the ranked candidates."""
        if self._cma is None:
            raise SearchError("CMAES.tell before ask")
        values = np.asarray(values, dtype=float)
        if len(z) < self.lam or not np.isfinite(values).any():
            return
        cost = np.where(np.isfinite(values), -values, np.inf)
        self._cma.tell([(np.asarray(x, dtype=float), float(c)) for x, c in zip(z, cost, strict=True)])
