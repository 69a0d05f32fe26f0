"""GraspIt!-style contact energy (Ciocarlie et al. 2007): how well the hand's surface meets the object.

For each hand sample point i (GraspIt!'s "virtual contact") with outward hand normal n_i, let
d_i be the distance to its nearest object point and u_i the unit direction from the sample to
that point. GraspIt!'s contact energy (``ContactEnergy::energy``) is the mean over samples of

    |d_i| / length_unit  +  alignment_weight * (1 - n_i . u_i)

with distances in millimetres (``length_unit`` = 1e-3 m) and ``alignment_weight`` = 100 / 2 =
50: 0 when every sample touches the object while facing it, growing with the gaps and with the
misalignment. Smaller is better.
"""

from __future__ import annotations

import numpy as np

__all__ = ["grasp_energy", "grasp_energy_many", "GRASPIT_LENGTH_UNIT", "GRASPIT_ALIGNMENT_WEIGHT"]

#: GraspIt! measures distances in millimetres.
GRASPIT_LENGTH_UNIT = 1e-3
#: GraspIt!'s weight of the normal-misalignment term (100 / 2).
GRASPIT_ALIGNMENT_WEIGHT = 50.0


def grasp_energy(
    points: np.ndarray,
    normals: np.ndarray,
    closest: np.ndarray,
    object_normals: np.ndarray | None = None,
    length_unit: float = GRASPIT_LENGTH_UNIT,
    alignment_weight: float = GRASPIT_ALIGNMENT_WEIGHT,
) -> float:
    """Contact energy of a hand pose (GraspIt!'s formula), dimensionless.

    Args:
        points: (k, 3) float, metres: hand surface sample points, k >= 1.
        normals: (k, 3) unit vectors: hand surface normals, pointing out of the hand.
        closest: (k, 3) float, metres: nearest object surface point of each sample.
        object_normals: (k, 3) unit vectors or None: outward object normals at ``closest``; a
            sample that touches the object (distance below 1e-9 m) then takes u_i = -normal; without
            them its alignment term is 0.
        length_unit: metres per distance unit of the energy (default 1 mm, as GraspIt!).
        alignment_weight: weight of the misalignment term (default 50, as GraspIt!).

    Returns:
        Energy >= 0 (the mean per sample); smaller is better.
    """
    on = None if object_normals is None else object_normals[None]
    return float(grasp_energy_many(points[None], normals[None], closest[None], on, length_unit, alignment_weight)[0])


def grasp_energy_many(
    points: np.ndarray,
    normals: np.ndarray,
    closest: np.ndarray,
    object_normals: np.ndarray | None = None,
    length_unit: float = GRASPIT_LENGTH_UNIT,
    alignment_weight: float = GRASPIT_ALIGNMENT_WEIGHT,
) -> np.ndarray:
    """:func:`grasp_energy` of b hand poses with k samples each, the same operations batched.

    Args:
        points, normals, closest: (b, k, 3) float (as :func:`grasp_energy`'s (k, 3)).
        object_normals: (b, k, 3) or None.
        length_unit, alignment_weight: as :func:`grasp_energy`.

    Returns:
        (b,) energies (the mean over a row of k contiguous values adds in the same order as over
        k values alone, so a row's energy does not depend on the others).
    """
    gap = closest - points
    d = np.linalg.norm(gap, axis=-1)
    touching = d <= 1e-9
    u = gap / np.where(touching, 1.0, d)[..., None]
    align = 1.0 - np.sum(normals * u, axis=-1)
    if object_normals is not None:
        align = np.where(touching, 1.0 + np.sum(normals * object_normals, axis=-1), align)
    else:
        align = np.where(touching, 0.0, align)
    return np.mean(d / length_unit + alignment_weight * align, axis=-1)
