"""The metrics of goins-2016 Table 1 that place the grasp against the object's principal axis:
parallel symmetry, perpendicular symmetry and skewness.

Each metric is written once, over b grasps on one object (``*_many``, contacts padded to n per
grasp with a mask of the real ones); the scalar function is that of one grasp. docs/metrics.md
gives each definition with its range, direction and source.
"""

from __future__ import annotations

import numpy as np

from grasplab.metrics._ops import TINY, dot, row_mean

__all__ = [
    "parallel_symmetry",
    "parallel_symmetry_many",
    "perpendicular_symmetry",
    "perpendicular_symmetry_many",
    "skewness",
    "skewness_many",
]


def _all_real(points: np.ndarray) -> np.ndarray:
    """(1, n) mask: every contact of one grasp is real."""
    return np.ones((1, points.shape[0]), dtype=bool)


def parallel_symmetry(points: np.ndarray, center: np.ndarray, axis: np.ndarray, hull_vertices: np.ndarray) -> float:
    """Parallel symmetry: contacts' offset from the centre of mass along the principal axis.

    For contact i, s_i = (p_i - c) . a and l_i the object's extent from c along sign(s_i) a;
    the value is ``mean_i min(0.5, |s_i| / (2 l_i))``: 0 when the contacts sit level with the
    centre of mass, 0.5 when they are at an end of the object (Saxena et al. 2008).

    Args:
        points: (n, 3) float, metres, n >= 1.
        center: (3,) float, metres: centre of mass.
        axis: (3,) unit principal axis.
        hull_vertices: (h, 3) float, metres: the object's convex hull vertices.

    Returns:
        Value in [0, 0.5] (smaller is better).
    """
    return float(parallel_symmetry_many(points[None], _all_real(points), center, axis, hull_vertices)[0])


def parallel_symmetry_many(
    points: np.ndarray, mask: np.ndarray, center: np.ndarray, axis: np.ndarray, hull_vertices: np.ndarray
) -> np.ndarray:
    """:func:`parallel_symmetry` of b grasps on one object.

    Args:
        points: (b, n, 3) float, metres, padded; mask (b, n) marks the real contacts.
        center, axis, hull_vertices: as :func:`parallel_symmetry`.

    Returns:
        (b,) float in [0, 0.5].
    """
    s = dot(points - center, axis)
    along = (hull_vertices - center) @ axis
    length = np.where(s >= 0, max(float(along.max()), 0.0), max(float(-along.min()), 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(length > 0, np.abs(s) / (2.0 * length), np.where(np.abs(s) > 0, 0.5, 0.0))
    return row_mean(np.minimum(ratio, 0.5), mask)


def perpendicular_symmetry(
    points: np.ndarray, center: np.ndarray, axis: np.ndarray, hull_vertices: np.ndarray
) -> float:
    """Perpendicular symmetry: contacts' distance from the principal axis through the centre of mass.

    For contact i, d_i is its distance from the line through c along a, u_i the direction of
    that offset and l_i = max over hull vertices of (v - c) . u_i the object's extent from the
    line in that direction; the value is ``0.5 + 0.5 mean_i min(1, d_i / l_i)``: 0.5 for
    contacts on the axis, 1 for contacts on the object's outline, matching Table 1's [0.5, 1].

    Args:
        points, center, axis, hull_vertices: as :func:`parallel_symmetry`.

    Returns:
        Value in [0.5, 1] (smaller is better).
    """
    return float(perpendicular_symmetry_many(points[None], _all_real(points), center, axis, hull_vertices)[0])


def perpendicular_symmetry_many(
    points: np.ndarray, mask: np.ndarray, center: np.ndarray, axis: np.ndarray, hull_vertices: np.ndarray
) -> np.ndarray:
    """:func:`perpendicular_symmetry` of b grasps on one object.

    Args:
        points, mask, center, axis, hull_vertices: as :func:`parallel_symmetry_many`.

    Returns:
        (b,) float in [0.5, 1].
    """
    rel = points - center
    perp = rel - dot(rel, axis)[..., None] * axis
    d = np.sqrt(dot(perp, perp))
    hull = hull_vertices - center
    scale = max(float(np.max(np.linalg.norm(hull, axis=1))), 1e-300)
    on_axis = d <= TINY * scale
    u = perp / np.where(on_axis, 1.0, d)[..., None]
    reach = np.max(dot(u[..., None, :], hull), axis=-1)  # (b, n): over the hull vertices
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(on_axis, 0.0, np.where(reach > 0, np.minimum(d / reach, 1.0), 1.0))
    return 0.5 + 0.5 * row_mean(ratio, mask)


def skewness(hand_axis: np.ndarray, object_axis: np.ndarray) -> float:
    """Skewness: angle between the hand's and the object's principal axes, degrees in [0, 180].

    Args:
        hand_axis: (3,) unit vector (by default the hand frame's y axis, thumb-finger opposition).
        object_axis: (3,) unit vector (the object's principal axis, signed).

    Returns:
        arccos(hand_axis . object_axis) in degrees; 90 is hand perpendicular to the object.
    """
    return float(skewness_many(hand_axis[None], object_axis)[0])


def skewness_many(hand_axis: np.ndarray, object_axis: np.ndarray) -> np.ndarray:
    """:func:`skewness` of b hand axes (b, 3) against one object axis (3,); (b,) degrees."""
    return np.degrees(np.arccos(np.clip(dot(hand_axis, object_axis), -1.0, 1.0)))
