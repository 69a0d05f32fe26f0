"""CMA-ES, the (μ/μ_w, λ) covariance-matrix-adaptation evolution strategy (Hansen 2016 tutorial).

Written out here (about 80 lines) instead of adding a dependency. It starts at the seed (z = 0)
with step size ``sigma0`` = 1 offset unit and the identity covariance, so its first generation
is distributed like Algorithm 1's first round; it then adapts the step size (cumulative
step-size adaptation) and the shape of the search distribution (rank-one and rank-μ updates)
from which candidates ranked best. Default strategy parameters are the tutorial's, computed
from the dimension d and λ.

Discarded candidates (objective -inf) rank last. When fewer than μ candidates of a generation
are valid, only the valid ones are recombined, with their weights renormalised (the learning
rates stay those of the nominal μ_eff); a generation with no valid candidate halves the step
size and changes nothing else.
"""

from __future__ import annotations

import numpy as np

from grasplab.errors import SearchError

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
        mean: (d,) current mean. sigma: step size. C: (d, d) covariance. generation: count.
    """

    name = "cmaes"

    def __init__(self, dim: int, popsize: int = 20, sigma0: float = 1.0):
        if isinstance(dim, bool) or not isinstance(dim, (int, np.integer)) or dim < 1:
            raise SearchError(f"CMAES.dim must be an integer >= 1, got {dim!r}")
        if isinstance(popsize, bool) or not isinstance(popsize, (int, np.integer)) or popsize < 2:
            raise SearchError(f"CMAES.popsize must be an integer >= 2, got {popsize!r}")
        if not (np.isfinite(sigma0) and sigma0 > 0):
            raise SearchError(f"CMAES.sigma0 must be > 0, got {sigma0!r}")
        n = self.dim = int(dim)
        self.lam = int(popsize)
        self.mu = self.lam // 2
        w = np.log((self.lam + 1) / 2.0) - np.log(np.arange(1, self.mu + 1))
        self.weights = w / w.sum()
        self.mueff = 1.0 / np.sum(self.weights**2)
        self.cs = (self.mueff + 2) / (n + self.mueff + 5)
        self.ds = 1 + 2 * max(0.0, np.sqrt((self.mueff - 1) / (n + 1)) - 1) + self.cs
        self.cc = (4 + self.mueff / n) / (n + 4 + 2 * self.mueff / n)
        self.c1 = 2 / ((n + 1.3) ** 2 + self.mueff)
        self.cmu = min(1 - self.c1, 2 * (self.mueff - 2 + 1 / self.mueff) / ((n + 2) ** 2 + self.mueff))
        self.chi = np.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))  # E||N(0, I)||
        self.mean = np.zeros(n)
        self.sigma = float(sigma0)
        self.C = np.eye(n)
        self.ps = np.zeros(n)
        self.pc = np.zeros(n)
        self.generation = 0
        self._decompose()

    def _decompose(self) -> None:
        self.C = 0.5 * (self.C + self.C.T)
        evals, self.B = np.linalg.eigh(self.C)
        self.D = np.sqrt(np.maximum(evals, 1e-20))

    def ask(self, rng: np.random.Generator) -> np.ndarray:
        """(λ, d) candidates m + σ B D N(0, I)."""
        u = rng.standard_normal((self.lam, self.dim))
        return self.mean + self.sigma * (u * self.D) @ self.B.T

    def tell(self, z: np.ndarray, values: np.ndarray) -> None:
        """Update mean, paths, step size and covariance from the ranked candidates."""
        self.generation += 1
        ok = np.flatnonzero(np.isfinite(values))
        if len(ok) == 0:
            self.sigma *= 0.5
            return
        order = ok[np.argsort(-values[ok], kind="stable")][: self.mu]
        w = self.weights[: len(order)] / self.weights[: len(order)].sum()
        y = (z[order] - self.mean) / self.sigma  # (k, d)
        yw = w @ y
        self.mean = self.mean + self.sigma * yw
        n = self.dim
        inv_sqrt = self.B @ np.diag(1 / self.D) @ self.B.T
        self.ps = (1 - self.cs) * self.ps + np.sqrt(self.cs * (2 - self.cs) * self.mueff) * inv_sqrt @ yw
        norm_ps = np.linalg.norm(self.ps)
        hs = norm_ps / np.sqrt(1 - (1 - self.cs) ** (2 * self.generation)) < (1.4 + 2 / (n + 1)) * self.chi
        self.pc = (1 - self.cc) * self.pc + hs * np.sqrt(self.cc * (2 - self.cc) * self.mueff) * yw
        rank_mu = (w[:, None] * y).T @ y
        keep = 1 - self.c1 - self.cmu + (1 - hs) * self.c1 * self.cc * (2 - self.cc)
        self.C = keep * self.C + self.c1 * np.outer(self.pc, self.pc) + self.cmu * rank_mu
        self.sigma *= float(np.exp((self.cs / self.ds) * (norm_ps / self.chi - 1)))
        self._decompose()
