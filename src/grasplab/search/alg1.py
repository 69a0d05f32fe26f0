"""Algorithm 1 of goins-2016 (§3.6.2) as written: 20 random children per parent, keep the best 4.

Round 1 perturbs the seed 20 times; every later round perturbs each of the (up to) 4 best
candidates of the round before 20 times, 80 candidates in all. The next parents are the best
``n_keep`` *valid candidates of this round* (the paper's "m = best 4 grasps" of S_n: parents do
not survive, as in a comma-selection evolution strategy), so the population can drift downhill
for a round; the driver keeps the best grasp ever seen, which is what is returned. A round with
no valid candidate keeps its parents. The perturbation is ``z_child = z_parent + N(0, I)`` in
the offset space of :class:`~grasplab.search.space.Perturbation`, i.e. Δpose and Δspread with
the documented σ per axis.
"""

from __future__ import annotations

import numpy as np

from grasplab.errors import SearchError
from grasplab.util import check_count

__all__ = ["Algorithm1"]


class Algorithm1:
    """Proposal rule of Algorithm 1 (a :class:`~grasplab.search.driver.Strategy`).

    Args:
        dim: d, the offset-space dimension.
        n_children: candidates per parent per round (paper: 20).
        n_keep: parents kept for the next round (paper: 4).
    """

    name = "alg1"

    def __init__(self, dim: int, n_children: int = 20, n_keep: int = 4):
        self.dim, self.n_children, self.n_keep = (
            check_count(v, f"Algorithm1.{k}", 1, error=SearchError)
            for k, v in (("dim", dim), ("n_children", n_children), ("n_keep", n_keep))
        )
        self.parents = np.zeros((1, self.dim))  # the seed

    def ask(self, rng: np.random.Generator) -> np.ndarray:
        """(n_parents * n_children, d) children, parent by parent."""
        steps = rng.standard_normal((len(self.parents), self.n_children, self.dim))
        return (self.parents[:, None, :] + steps).reshape(-1, self.dim)

    def tell(self, z: np.ndarray, values: np.ndarray) -> None:
        """The best ``n_keep`` valid children (finite values) become the parents."""
        ok = np.flatnonzero(np.isfinite(values))
        if len(ok) == 0:
            return
        order = ok[np.argsort(-values[ok], kind="stable")]
        self.parents = np.array(z[order[: self.n_keep]], dtype=float)
