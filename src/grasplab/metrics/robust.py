"""Robust metrics: mean and standard deviation under Gaussian pose and friction perturbation.

In the manner of Dex-Net's robust quality (Mahler et al. 2016), a grasp's metrics are
re-evaluated under random perturbations of the hand pose (translation and rotation) and of the
friction coefficient; the mean and standard deviation of each metric over those samples are
the robust metrics, the Gaussian inputs of the uncertainty-aware selection of Baek and Pohl.

The metrics layer cannot re-close a hand, so the machinery is split:

* :func:`sample_perturbations` draws the perturbations (explicit ``rng``);
* :func:`robust_metrics` takes a callable ``evaluate(translation, rotation, friction)`` that
  closes the perturbed grasp and returns its metrics — the simulator layer supplies it, e.g.
  ``lambda t, r, mu: compute_metrics(autograsp(*perturb_pose(p, q, t, r)), obj,
  config=replace(cfg, friction=mu))``;
* :func:`robust_from_contacts` takes grasps already closed at the perturbed poses;
* :func:`summarize` turns any (s, 12) stack of metric samples into :class:`RobustMetrics`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from grasplab.errors import GraspLabError, MetricsError
from grasplab.metrics._validate import float_array
from grasplab.metrics.compute import compute_metrics
from grasplab.metrics.inputs import EnergySamples, GraspContacts, ObjectGeometry
from grasplab.metrics.names import METRIC_NAMES
from grasplab.metrics.records import GraspMetrics, MetricsConfig
from grasplab.util import check_count, check_real, frozen

__all__ = [
    "PerturbationModel",
    "Perturbations",
    "RobustMetrics",
    "sample_perturbations",
    "perturb_pose",
    "summarize",
    "robust_metrics",
    "robust_from_contacts",
    "robust_column_names",
]


@dataclass(frozen=True)
class PerturbationModel:
    """Gaussian perturbation of a grasp (grasplab's defaults, in Dex-Net's spirit).

    Attributes:
        sigma_translation: metres, >= 0: standard deviation of each hand-position coordinate
            (default 0.005).
        sigma_rotation: radians, >= 0: standard deviation of each component of the rotation
            vector applied to the hand orientation (default 0.05, about 3 degrees).
        sigma_friction: >= 0: standard deviation of the friction coefficient (default 0.1);
            draws below 0 are clipped to 0.
        n_samples: perturbations per grasp, >= 1 (default 25).
    """

    sigma_translation: float = 0.005
    sigma_rotation: float = 0.05
    sigma_friction: float = 0.1
    n_samples: int = 25

    def __post_init__(self) -> None:
        for name in ("sigma_translation", "sigma_rotation", "sigma_friction"):
            check_real(getattr(self, name), f"PerturbationModel.{name}", low=0.0, error=MetricsError)
        check_count(self.n_samples, "PerturbationModel.n_samples", 1, error=MetricsError)


@dataclass(frozen=True)
class Perturbations:
    """s perturbation draws.

    Attributes:
        translations: (s, 3) float, metres, added to the hand position (object frame).
        rotations: (s, 3) float, radians: rotation vectors, applied to the hand orientation
            about the hand's own origin, axes in the object frame.
        frictions: (s,) float >= 0: friction coefficient of each draw.
    """

    translations: np.ndarray
    rotations: np.ndarray
    frictions: np.ndarray

    def __post_init__(self) -> None:
        t = float_array("Perturbations.translations", self.translations, (None, 3))
        s = t.shape[0]
        object.__setattr__(self, "translations", t)
        object.__setattr__(self, "rotations", float_array("Perturbations.rotations", self.rotations, (s, 3)))
        mu = float_array("Perturbations.frictions", self.frictions, (s,))
        if (mu < 0).any():
            raise MetricsError("Perturbations.frictions: friction coefficients must be >= 0")
        object.__setattr__(self, "frictions", mu)

    def __len__(self) -> int:
        return int(self.translations.shape[0])


@dataclass(frozen=True)
class RobustMetrics:
    """Mean and standard deviation of each metric over perturbation samples.

    Attributes:
        mean: (12,) float, aligned with ``METRIC_NAMES``; NaN where no sample was defined.
        std: (12,) float, sample standard deviation (ddof = 1); NaN with fewer than 2 defined
            samples.
        n_valid: (12,) int, samples in which the metric was defined (not NaN).
        n_samples: samples drawn.
    """

    mean: np.ndarray
    std: np.ndarray
    n_valid: np.ndarray
    n_samples: int

    def __post_init__(self) -> None:
        k = len(METRIC_NAMES)
        if self.mean.shape != (k,) or self.std.shape != (k,) or self.n_valid.shape != (k,):
            raise MetricsError(f"RobustMetrics: mean, std and n_valid must have shape ({k},)")

    def row(self) -> np.ndarray:
        """(24,) float: mean and std interleaved, in :func:`robust_column_names` order."""
        return np.column_stack([self.mean, self.std]).reshape(-1)


def robust_column_names() -> tuple[str, ...]:
    """Column names of the robust metrics: ``<metric>_mean``, ``<metric>_std`` per metric."""
    return tuple(f"{n}_{s}" for n in METRIC_NAMES for s in ("mean", "std"))


def sample_perturbations(model: PerturbationModel, friction: float, rng: np.random.Generator) -> Perturbations:
    """Draw ``model.n_samples`` perturbations around a nominal friction coefficient.

    Args:
        model: the Gaussian model.
        friction: nominal friction coefficient >= 0.
        rng: the random generator (the only source of randomness).

    Returns:
        :class:`Perturbations` of ``model.n_samples`` draws.
    """
    mu0 = check_real(friction, "friction", low=0.0, error=MetricsError)
    s = int(model.n_samples)
    t = rng.normal(0.0, 1.0, (s, 3)) * model.sigma_translation
    r = rng.normal(0.0, 1.0, (s, 3)) * model.sigma_rotation
    mu = np.maximum(mu0 + rng.normal(0.0, 1.0, s) * model.sigma_friction, 0.0)
    return Perturbations(t, r, mu)


def perturb_pose(
    position: object, quaternion: object, translation: object, rotation: object
) -> tuple[np.ndarray, np.ndarray]:
    """Apply one perturbation to a hand pose.

    Args:
        position: (3,) float, metres: hand position in the object frame.
        quaternion: (4,) float: unit quaternion (w, x, y, z), MuJoCo's order.
        translation: (3,) float, metres: added to the position.
        rotation: (3,) float, radians: rotation vector, pre-multiplied (object-frame axes) onto
            the orientation, i.e. the hand turns about its own origin.

    Returns:
        position: (3,) float, metres; quaternion: (4,) float (w, x, y, z), unit, w >= 0.
    """
    p = float_array("position", position, (3,))
    q = float_array("quaternion", quaternion, (4,))
    if abs(np.linalg.norm(q) - 1.0) > 1e-6:
        raise MetricsError(f"quaternion: expected unit length, got norm {np.linalg.norm(q)}")
    t = float_array("translation", translation, (3,))
    rv = float_array("rotation", rotation, (3,))
    # scipy wants writable buffers; the checked arrays are read-only
    r = Rotation.from_rotvec(rv.copy()) * Rotation.from_quat([q[1], q[2], q[3], q[0]])
    x, y, z, w = r.as_quat()
    out = np.array([w, x, y, z])
    return p + t, out if w >= 0 else -out


def summarize(values: object) -> RobustMetrics:
    """Mean and standard deviation per metric of s metric samples, ignoring NaN.

    Args:
        values: (s, 12) float, columns ``METRIC_NAMES`` (NaN = undefined in that sample).

    Returns:
        :class:`RobustMetrics`.
    """
    v = np.asarray(values, dtype=np.float64)
    k = len(METRIC_NAMES)
    if v.ndim != 2 or v.shape[1] != k or v.shape[0] < 1:
        raise MetricsError(f"values: expected shape (s, {k}) with s >= 1, got {v.shape}")
    if np.isinf(v).any():
        raise MetricsError("values: infinite metric sample")
    ok = ~np.isnan(v)
    n = ok.sum(axis=0)
    filled = np.where(ok, v, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, filled.sum(axis=0) / np.maximum(n, 1), np.nan)
        dev = np.where(ok, v - mean, 0.0)
        std = np.where(n > 1, np.sqrt((dev**2).sum(axis=0) / np.maximum(n - 1, 1)), np.nan)
    return RobustMetrics(frozen(mean), frozen(std), frozen(n.astype(np.int64)), int(v.shape[0]))


def _as_values(result: GraspMetrics | np.ndarray) -> np.ndarray:
    if isinstance(result, GraspMetrics):
        return result.values
    v = np.asarray(result, dtype=np.float64)
    if v.shape != (len(METRIC_NAMES),):
        raise MetricsError(f"evaluate: expected GraspMetrics or a ({len(METRIC_NAMES)},) array, got shape {v.shape}")
    return v


def robust_metrics(
    evaluate: Callable[[np.ndarray, np.ndarray, float], GraspMetrics | np.ndarray],
    model: PerturbationModel,
    friction: float,
    rng: np.random.Generator,
) -> RobustMetrics:
    """Robust metrics of one grasp through a caller-supplied re-evaluation.

    Args:
        evaluate: ``evaluate(translation (3,) m, rotation (3,) rad, friction) -> GraspMetrics``
            or a (12,) array: the metrics of the grasp perturbed by one draw. A draw whose
            evaluation raises a ``GraspLabError`` counts as all-NaN (e.g. an infeasible pose).
        model: the perturbation model.
        friction: nominal friction coefficient.
        rng: random generator.

    Returns:
        :class:`RobustMetrics` over ``model.n_samples`` draws.
    """
    draws = sample_perturbations(model, friction, rng)
    rows = np.full((len(draws), len(METRIC_NAMES)), np.nan)
    for i in range(len(draws)):
        try:
            rows[i] = _as_values(evaluate(draws.translations[i], draws.rotations[i], float(draws.frictions[i])))
        except GraspLabError:
            continue
    return summarize(rows)


def robust_from_contacts(
    contacts: Sequence[GraspContacts],
    obj: ObjectGeometry,
    frictions: object,
    energy: Sequence[EnergySamples | None] | None = None,
    config: MetricsConfig = MetricsConfig(),
) -> RobustMetrics:
    """Robust metrics from grasps already closed at perturbed poses.

    Args:
        contacts: s closed grasps, one per perturbation draw.
        obj: the object.
        frictions: (s,) friction coefficient of each draw (e.g. ``draws.frictions``).
        energy: s energy inputs or None.
        config: metric parameters (its friction is replaced per draw).

    Returns:
        :class:`RobustMetrics` over the s grasps.
    """
    s = len(contacts)
    mu = float_array("frictions", frictions, (s,))
    if energy is not None and len(energy) != s:
        raise MetricsError(f"energy: expected {s} entries, got {len(energy)}")
    rows = np.empty((s, len(METRIC_NAMES)))
    for i, c in enumerate(contacts):
        cfg = replace(config, friction=float(mu[i]))
        rows[i] = compute_metrics(c, obj, None if energy is None else energy[i], cfg).values
    return summarize(rows)
