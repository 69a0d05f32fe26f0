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
        if isinstance(dim, bool) or not isinstance(dim, (int, np.integer)) or dim < 1:
            raise SearchError(f"CrossEntropy.dim must be an integer >= 1, got {dim!r}")
        if isinstance(popsize, bool) or not isinstance(popsize, (int, np.integer)) or popsize < 2:
            raise SearchError(f"CrossEntropy.popsize must be an integer >= 2, got {popsize!r}")
        if not 0.0 < elite_frac <= 1.0:
            raise SearchError(f"CrossEntropy.elite_frac must lie in (0, 1], got {elite_frac!r}")
        if not 0.0 < smoothing <= 1.0:
            raise SearchError(f"CrossEntropy.smoothing must lie in (0, 1], got {smoothing!r}")
        if not (np.isfinite(min_std) and min_std > 0):
            raise SearchError(f"CrossEntropy.min_std must be > 0, got {min_std!r}")
        self.dim, self.popsize = int(dim), int(popsize)
        self.n_elite = max(1, int(round(elite_frac * self.popsize)))
        self.alpha, self.min_std = float(smoothing), float(min_std)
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
