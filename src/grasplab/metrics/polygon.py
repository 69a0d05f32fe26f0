"""The metrics of goins-2016 Table 1 on the shape the hand makes: contact point equilateralness,
grasp volume and object volume enclosed.

Each metric is written once, over b grasps of one hand (``*_many``, contacts padded to n per
grasp with a mask or an out-of-range finger index for the padding); the scalar function is
that of one grasp. Degenerate geometry (too few contacts, coincident points, flat regions)
gives a defined value, never an exception; the functions here do not re-validate their arrays
(:mod:`grasplab.metrics.inputs` does that once). docs/metrics.md gives each definition with its
range, direction and source.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from grasplab.metrics._ops import TINY, cross, dot
from grasplab.metrics.solid import inside_hull

__all__ = [
    "fingertip_contact_points",
    "polygon_equilateralness",
    "equilateralness",
    "equilateralness_many",
    "grasp_volume",
    "grasp_volume_many",
    "grasp_region_points",
    "volume_enclosed",
    "volume_enclosed_many",
]

_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])


# --------------------------------------------------------------------------------------------
# contact point equilateralness


def _fingertip_contacts_many(points: np.ndarray, finger: np.ndarray,
                             fingertips: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each finger's contact nearest to its fingertip, for b grasps (arguments as
    :func:`equilateralness_many`).

    Returns:
        vertices (b, f, 3), metres, in finger order (the first nearest contact, as argmin picks
        it), and touched (b, f) bool: whether the finger has a contact (its vertex is
        meaningless otherwise).
    """
    b, f = fingertips.shape[:2]
    if points.shape[1] == 0:  # no contacts: no finger touches
        return np.zeros((b, f, 3)), np.zeros((b, f), dtype=bool)
    mine = finger[:, None, :] == np.arange(f)[None, :, None]  # (b, f, n)
    d2 = np.sum((points[:, None, :, :] - fingertips[:, :, None, :]) ** 2, axis=-1)
    nearest = np.argmin(np.where(mine, d2, np.inf), axis=2)
    return np.take_along_axis(points, nearest[..., None], axis=1), mine.any(axis=2)


def fingertip_contact_points(points: np.ndarray, finger: np.ndarray, fingertips: np.ndarray) -> np.ndarray:
    """One contact per finger that touches the object: the one nearest to its fingertip.

    Args:
        points: (n, 3) float, metres: contact points.
        finger: (n,) int: finger index per contact (-1 = palm, ignored).
        fingertips: (f, 3) float, metres.

    Returns:
        (k, 3) float, metres, k <= f: in finger order, fingers without a contact left out.
    """
    verts, touched = _fingertip_contacts_many(points[None], finger[None], fingertips[None])
    return verts[0][touched[0]]


def polygon_equilateralness(vertices: np.ndarray) -> float:
    """How close the polygon of k >= 3 points is to a regular polygon, in [0, 1].

    ``1 - sum_i |theta_i - theta_bar| / theta_max`` with theta_i the interior angles,
    theta_bar = (k - 2) pi / k and theta_max = (k - 2)(pi - theta_bar) + 2 theta_bar, the
    "shape of the grasp polygon" measure (Roa and Suárez 2015, after Kim et al. 2004 and
    Chinellato et al. 2005) turned so that larger is better: 1 for an equilateral triangle, 0
    for a degenerate one. Points are projected onto their best-fit plane and ordered by angle
    around their centroid.

    Args:
        vertices: (k, 3) float, metres.

    Returns:
        Equilateralness in [0, 1]; 0 when k < 3 or the polygon is degenerate (coincident or
        collinear points).
    """
    k = vertices.shape[0]
    if k < 3:
        return 0.0
    if k == 3:
        return float(_triangle_equilateralness_many(vertices[None])[0])
    centred = vertices - vertices.mean(axis=0)
    size = float(np.max(np.linalg.norm(centred, axis=1)))
    if size == 0.0:
        return 0.0
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    if sv[1] <= TINY * sv[0]:
        return 0.0  # collinear: the polygon has no area
    uv = centred @ vt[:2].T
    order = np.argsort(np.arctan2(uv[:, 1], uv[:, 0]))
    poly = uv[order]
    prev = np.roll(poly, 1, axis=0) - poly
    nxt = np.roll(poly, -1, axis=0) - poly
    lp = np.linalg.norm(prev, axis=1)
    ln = np.linalg.norm(nxt, axis=1)
    if min(lp.min(), ln.min()) <= TINY * size:
        return 0.0  # coincident vertices
    cosang = np.clip(np.sum(prev * nxt, axis=1) / (lp * ln), -1.0, 1.0)
    theta = np.arccos(cosang)
    # Reflex vertices (a non-convex ordering for k > 3) have interior angle 2 pi - theta.
    turn = prev[:, 0] * nxt[:, 1] - prev[:, 1] * nxt[:, 0]
    theta = np.where(turn > 0, 2 * np.pi - theta, theta)
    tbar = (k - 2) * np.pi / k
    tmax = (k - 2) * (np.pi - tbar) + 2 * tbar
    return float(np.clip(1.0 - np.sum(np.abs(theta - tbar)) / tmax, 0.0, 1.0))


def _triangle_equilateralness_many(tri: np.ndarray) -> np.ndarray:
    """:func:`polygon_equilateralness` of b triangles (b, 3, 3), from the angles between the
    sides directly; (b,)."""
    e = tri[:, _NEXT] - tri  # sides: 0->1, 1->2, 2->0
    ln = np.sqrt(np.einsum("bij,bij->bi", e, e))
    longest = ln.max(axis=1)
    degenerate = (longest == 0.0) | (ln.min(axis=1) <= TINY * longest)
    with np.errstate(invalid="ignore", divide="ignore"):
        # interior angle at vertex i between -e[i-1] and e[i]
        cosang = -np.einsum("bij,bij->bi", e[:, _PREV], e) / (ln[:, _PREV] * ln)
    theta = np.arccos(np.clip(cosang, -1.0, 1.0))
    value = np.clip(1.0 - np.sum(np.abs(theta - np.pi / 3), axis=1) / (4 * np.pi / 3), 0.0, 1.0)
    return np.where(degenerate, 0.0, value)


def equilateralness(points: np.ndarray, finger: np.ndarray, fingertips: np.ndarray) -> float:
    """Contact point equilateralness: the polygon of the fingertip contacts, in [0, 1].

    Args:
        points: (n, 3) float, metres: contact points.
        finger: (n,) int: finger index per contact (-1 = palm).
        fingertips: (f, 3) float, metres.

    Returns:
        :func:`polygon_equilateralness` of :func:`fingertip_contact_points`; 0 when fewer than
        three fingers touch the object.
    """
    return float(equilateralness_many(points[None], finger[None], fingertips[None])[0])


def equilateralness_many(points: np.ndarray, finger: np.ndarray, fingertips: np.ndarray) -> np.ndarray:
    """:func:`equilateralness` of b grasps of one hand.

    Args:
        points: (b, n, 3) float, metres, padded.
        finger: (b, n) int finger index per contact; -1 (palm) and padding (any value outside
            [0, f)) belong to no finger.
        fingertips: (b, f, 3) float, metres.

    Returns:
        (b,) float in [0, 1].
    """
    verts, touched = _fingertip_contacts_many(points, finger, fingertips)
    k = np.count_nonzero(touched, axis=1)
    out = np.zeros(points.shape[0])
    three = np.flatnonzero(k == 3)
    if three.size:
        first3 = np.argsort(~touched[three], axis=1, kind="stable")[:, :3]  # touched fingers, in order
        out[three] = _triangle_equilateralness_many(np.take_along_axis(verts[three], first3[..., None], axis=1))
    for i in np.flatnonzero(k > 3):  # hands of four or more fingers: the general polygon, per grasp
        out[i] = polygon_equilateralness(verts[i][touched[i]])
    return out


# --------------------------------------------------------------------------------------------
# grasp volume


def grasp_volume(fingertips: np.ndarray, palm_position: np.ndarray, approach: np.ndarray) -> float:
    """Volume of the prism between the fingertips and the palm plane, cm^3.

    The prism is the convex hull of the fingertips and their orthogonal projections onto the
    palm plane (through ``palm_position``, normal ``approach``). For three fingers this is the
    truncated triangular prism of goins-2016 Table 1, volume = A * (h1 + h2 + h3) / 3 with A the
    projected triangle's area and h_i the fingertip heights above the palm (heights below the
    palm count as 0).

    Args:
        fingertips: (f, 3) float, metres.
        palm_position: (3,) float, metres.
        approach: (3,) unit vector, the palm normal toward the fingers.

    Returns:
        Volume in cm^3 (>= 0; at most 669 cm^3 for the BarrettHand); 0 for f < 3 or a flat prism.
    """
    return float(grasp_volume_many(fingertips[None], palm_position[None], approach[None])[0])


def grasp_volume_many(fingertips: np.ndarray, palm_position: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """:func:`grasp_volume` of b grasps of one hand, cm^3.

    Three fingers: the truncated prism's closed form, batched; more: one qhull hull per grasp.

    Args:
        fingertips: (b, f, 3) float, metres.
        palm_position: (b, 3) float, metres.
        approach: (b, 3) unit palm normals.

    Returns:
        (b,) float, cm^3.
    """
    b, f = fingertips.shape[:2]
    if f < 3:
        return np.zeros(b)
    if f > 3:
        return np.array([_prism_hull_volume(fingertips[g], palm_position[g], approach[g]) for g in range(b)],
                        dtype=np.float64).reshape(-1)
    rel = fingertips - palm_position[:, None]
    along = dot(rel, approach[:, None])
    proj = rel - along[..., None] * approach[:, None]
    c = cross(proj[:, 1] - proj[:, 0], proj[:, 2] - proj[:, 0])
    area = 0.5 * np.sqrt(dot(c, c))
    return area * np.maximum(along, 0.0).mean(axis=1) * 1e6


def _prism_hull_volume(fingertips: np.ndarray, palm_position: np.ndarray, approach: np.ndarray) -> float:
    """:func:`grasp_volume` of f > 3 fingertips (f, 3): the hull of the tips and their palm
    projections, cm^3 (0 for a flat prism)."""
    rel = fingertips - palm_position
    h = np.maximum(rel @ approach, 0.0)
    proj = rel - np.outer(rel @ approach, approach)
    pts = np.vstack([proj + np.outer(h, approach), proj])
    try:
        return float(ConvexHull(pts).volume) * 1e6
    except (QhullError, ValueError):
        return 0.0


# --------------------------------------------------------------------------------------------
# object volume enclosed


def grasp_region_points(
    fingertips: np.ndarray, contact_points: np.ndarray, palm_position: np.ndarray, approach: np.ndarray
) -> np.ndarray:
    """The points whose convex hull is the region the hand encloses.

    The fingertips and the contact points (both on the hand), together with their orthogonal
    projections onto the palm plane: the grasp-volume prism widened to the contacts, so a
    wrapping power grasp encloses what lies between its links and the palm.

    Args:
        fingertips: (f, 3) float, metres.
        contact_points: (n, 3) float, metres.
        palm_position: (3,) float, metres.
        approach: (3,) unit palm normal.

    Returns:
        (2 (f + n), 3) float, metres.
    """
    pts = np.vstack([fingertips, contact_points])
    h = (pts - palm_position) @ approach
    return np.vstack([pts, pts - np.outer(h, approach)])


def volume_enclosed(interior_points: np.ndarray, region_points: np.ndarray, x_sorted: bool = False) -> float:
    """Fraction of the object's volume inside the convex hull of ``region_points``, in [0, 1].

    Args:
        interior_points: (s, 3) float, metres: samples uniform over the object's volume.
        region_points: (m, 3) float, metres, e.g. from :func:`grasp_region_points`.
        x_sorted: the samples are sorted by x (as :class:`ObjectGeometry` stores them), which
            lets a bisection skip most of them.

    Returns:
        Fraction of samples inside the region (the normalised enclosed volume, resolution
        1/s); 0 for a flat region or an object without interior samples.
    """
    if interior_points.shape[0] == 0 or region_points.shape[0] < 4:
        return 0.0
    try:
        hull = ConvexHull(region_points)
    except (QhullError, ValueError):
        return 0.0  # flat region (qhull: initial simplex is flat)
    if hull.volume <= 0.0:
        return 0.0
    if x_sorted:
        # samples sorted by x: only the slab lo_x <= x <= hi_x can be inside (bisection)
        xs = interior_points[:, 0]
        lo, hi = region_points[:, 0].min(), region_points[:, 0].max()
        cand = interior_points[np.searchsorted(xs, lo, side="left"):np.searchsorted(xs, hi, side="right")]
    else:
        cand = interior_points
    inside = inside_hull(cand, hull.equations, tol=1e-12)
    return float(np.count_nonzero(inside)) / interior_points.shape[0]


def volume_enclosed_many(
    interior_points: np.ndarray,
    fingertips: np.ndarray,
    points: np.ndarray,
    mask: np.ndarray,
    palm_position: np.ndarray,
    approach: np.ndarray,
) -> np.ndarray:
    """:func:`volume_enclosed` (``x_sorted=True``) of the :func:`grasp_region_points` of b grasps
    (one qhull hull per region).

    Args:
        interior_points: (s, 3) float, metres, sorted by x.
        fingertips: (b, f, 3) float, metres.
        points: (b, n, 3) float, metres, padded; mask (b, n) marks the real contacts.
        palm_position: (b, 3) float, metres.
        approach: (b, 3) unit palm normals.

    Returns:
        (b,) fractions in [0, 1].
    """
    return np.array([
        volume_enclosed(interior_points, grasp_region_points(fingertips[g], points[g][mask[g]], palm_position[g],
                                                             approach[g]), x_sorted=True)
        for g in range(points.shape[0])
    ], dtype=np.float64).reshape(-1)
