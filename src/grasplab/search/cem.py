"""The cross-entropy method: a diagonal Gaussian refitted to the elite candidates each round.

Starts at the seed (mean 0, std 1 offset unit per axis). Each round draws ``popsize``
candidates, takes the best ``elite_frac`` of the valid ones and moves the mean and the
per-axis std toward theirs by ``smoothing`` (new = (1 - α) old + α elite). The std never
falls below ``min_std`` (so the search keeps looking instead of collapsing onto a jump in the
objective), and a round with no valid candidate halves it.
"""

from __future__ import annotations

import numpy as np

from grasplab.errors import SearchError
from grasplab.util import check_count, check_real

__all__ = ["CrossEntropy"]


class CrossEntropy:
    """Cross-entropy proposal rule (a :class:`~grasplab.search.driver.Strategy`), maximising.

    Args:
        dim: d, the offset-space dimension.
        popsize: candidates per round (default 20, as CMA-ES).
        elite_frac: fraction of the round's candidates refitted to (default 0.25: 5 of 20).
        smoothing: α in (0, 1], weight of the elite statistics (default 0.7).
        min_std: lower bound of the per-axis std [offset units] (default 0.1).
    """

    name = "cem"

    def __init__(self, dim: int, popsize: int = 20, elite_frac: float = 0.25, smoothing: float = 0.7,
                 min_std: float = 0.1):
        self.dim = check_count(dim, "CrossEntropy.dim", 1, error=SearchError)
        self.popsize = check_count(popsize, "CrossEntropy.popsize", 2, error=SearchError)
        elite_frac = check_real(elite_frac, "CrossEntropy.elite_frac", low=0.0, high=1.0, closed="right",
                                error=SearchError)
        self.n_elite = max(1, int(round(elite_frac * self.popsize)))
        self.alpha = check_real(smoothing, "CrossEntropy.smoothing", low=0.0, high=1.0, closed="right",
                                error=SearchError)
        self.min_std = check_real(min_std, "CrossEntropy.min_std", low=0.0, closed="neither", error=SearchError)
        self.mean = np.zeros(self.dim)
        self.std = np.ones(self.dim)

    def ask(self, rng: np.random.Generator) -> np.ndarray:
        """(popsize, d) candidates mean + std * N(0, I)."""
        return self.mean + self.std * rng.standard_normal((self.popsize, self.dim))

    def tell(self, z: np.ndarray, values: np.ndarray) -> None:
        """Refit to the best ``n_elite`` valid candidates."""
        ok = np.flatnonzero(np.isfinite(values))
        if len(ok) == 0:
            self.std = np.maximum(0.5 * self.std, self.min_std)
            return
        elite = z[ok[np.argsort(-values[ok], kind="stable")][: self.n_elite]]
        a = self.alpha
        self.mean = (1 - a) * self.mean + a * elite.mean(axis=0)
        spread = elite.std(axis=0) if len(elite) > 1 else self.std
        self.std = np.maximum((1 - a) * self.std + a * spread, self.min_std)
