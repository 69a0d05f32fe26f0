"""The search space around one seed grasp: offsets in units of documented step sizes.

Every search in :mod:`grasplab.search` moves in a d-dimensional offset space ``z`` around the
seed grasp (d = 7 for a hand with spread, 6 without)::

    z = (dx, dy, dz, rx, ry, rz[, ds])   -> grasp
        position   = seed.position + sigma_position * (dx, dy, dz)             [m]
        quaternion = exp(sigma_orientation * (rx, ry, rz)) * seed.quaternion   (object-frame
                     rotation vector about the palm centre, as the robust metrics perturb)
        spread     = clip(seed.spread + sigma_spread * ds, spread_range)       [rad]

so one unit of ``z`` along any axis is one standard step. Algorithm 1's "C = m + (Δpose,
Δspread)" is then literally ``z_child = z_parent + N(0, I)``, and CMA-ES and the cross-entropy
method start with an isotropic unit step. docs/search.md says why the σ values are what they are.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from grasplab.errors import SearchError
from grasplab.hands import Grasp
from grasplab.metrics import perturb_pose
from grasplab.util import check_real

__all__ = ["Perturbation"]


@dataclass(frozen=True)
class Perturbation:
    """Step sizes of the search offsets (one standard deviation of Algorithm 1's Δ).

    Attributes:
        sigma_position: [m] per axis of the palm position (default 5 mm, about a quarter of
            a BarrettHand finger's width: the contacts move, the grasp type stays).
        sigma_orientation: [rad] per component of the rotation vector (default 0.087 rad =
            5°: at the ~0.1 m reach of the fingertips that is ~9 mm, matched to the position step).
        sigma_spread: [rad] of the spread angle (default 0.1 rad ≈ 6°, 1/30 of the
            BarrettHand's 180° range).
        spread_range: (lo, hi) [rad] the spread is clipped to; None for a hand without spread
            (the space is then 6-dimensional and the spread stays at the seed's).
    """

    sigma_position: float = 0.005
    sigma_orientation: float = 0.087
    sigma_spread: float = 0.1
    spread_range: tuple[float, float] | None = (0.0, float(np.pi))

    def __post_init__(self):
        for k in ("sigma_position", "sigma_orientation", "sigma_spread"):
            check_real(getattr(self, k), f"Perturbation.{k}", low=0.0, closed="neither", error=SearchError)
        if self.spread_range is not None:
            try:
                lo, hi = (float(x) for x in self.spread_range)
            except (TypeError, ValueError):
                raise SearchError(f"Perturbation.spread_range must be (lo, hi) [rad] or None, "
                                  f"got {self.spread_range!r}") from None
            if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
                raise SearchError(f"Perturbation.spread_range must be finite with lo <= hi, got {self.spread_range!r}")
            object.__setattr__(self, "spread_range", (lo, hi))

    @classmethod
    def for_hand(cls, hand, **kw) -> "Perturbation":
        """Defaults with ``spread_range`` from ``hand`` (None where it has no spread)."""
        lo, hi = hand.spread_range
        rng = (float(lo), float(hi)) if hand.spread and hi > lo else None
        return cls(spread_range=rng, **kw)

    @property
    def dim(self) -> int:
        """d: 7 with spread, 6 without."""
        return 6 if self.spread_range is None else 7

    @property
    def scales(self) -> np.ndarray:
        """(d,) the physical size of one unit of z per axis [m, m, m, rad, rad, rad(, rad)]."""
        s = [self.sigma_position] * 3 + [self.sigma_orientation] * 3
        if self.spread_range is not None:
            s.append(self.sigma_spread)
        return np.array(s, dtype=float)

    def decode(self, seed: Grasp, z: np.ndarray, ids: list[str] | None = None) -> list[Grasp]:
        """The grasps at offsets ``z`` from ``seed``.

        Args:
            seed: the grasp at z = 0.
            z: (n, d) offsets in step units (see the module docstring).
            ids: n grasp ids (default ``<seed id>~<row>``).

        Returns:
            n grasps of ``seed.object`` with ``seed.preshape``.

        Raises:
            SearchError: ``z`` is not (n, d) finite, or ``ids`` has the wrong length.
        """
        z = np.asarray(z, dtype=float)
        if z.ndim != 2 or z.shape[1] != self.dim or not np.isfinite(z).all():
            raise SearchError(f"offsets must be a finite (n, {self.dim}) array, got shape {z.shape}")
        if ids is None:
            ids = [f"{seed.id}~{i}" for i in range(len(z))]
        if len(ids) != len(z):
            raise SearchError(f"{len(ids)} ids for {len(z)} offsets")
        d = z * self.scales
        out = []
        for row, gid in zip(d, ids):
            if not row[:6].any():
                p, q = seed.position, seed.quaternion
            else:
                p, q = perturb_pose(seed.position, seed.quaternion, row[:3], row[3:6])
            s = seed.spread
            if self.spread_range is not None:
                s = float(np.clip(seed.spread + row[6], *self.spread_range))
            out.append(replace(seed, id=gid, position=p, quaternion=q, spread=s))
        return out
