"""The kinematic metrics of goins-2016 Table 1, as pure functions over arrays.

Each function takes plain arrays (object frame, SI units) and returns a float; docs/metrics.md
gives each definition with its range, direction and source. Degenerate geometry (too few
contacts, coincident points, flat regions) gives a defined value, never an exception; the
functions here do not re-validate their arrays (:mod:`grasplab.metrics.inputs` does that once).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from grasplab.metrics._validate import cross
from grasplab.metrics.solid import inside_hull

__all__ = [
    "fingertip_contact_points",
    "polygon_equilateralness",
    "equilateralness",
    "grasp_volume",
    "finger_flexion",
    "finger_extension",
    "finger_limit",
    "morales_finger_limit",
    "finger_spread",
    "parallel_symmetry",
    "perpendicular_symmetry",
    "grasp_region_points",
    "volume_enclosed",
    "skewness",
    "equilateralness_many",
    "grasp_volume_many",
    "finger_extension_many",
    "finger_limit_many",
    "finger_spread_many",
    "parallel_symmetry_many",
    "perpendicular_symmetry_many",
    "volume_enclosed_many",
    "skewness_many",
]

#: Relative length below which two points coincide (a triangle side, a prism height).
_TINY = 1e-9
_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])


# --------------------------------------------------------------------------------------------
# contact point equilateralness


def fingertip_contact_points(points: np.ndarray, finger: np.ndarray, fingertips: np.ndarray) -> np.ndarray:
    """One contact per finger that touches the object: the one nearest to its fingertip.

    Args:
        points: (n, 3) float, metres: contact points.
        finger: (n,) int: finger index per contact (-1 = palm, ignored).
        fingertips: (f, 3) float, metres.

    Returns:
        (k, 3) float, metres, k <= f: in finger order, fingers without a contact left out.
    """
    out = []
    for i in range(fingertips.shape[0]):
        mine = points[finger == i]
        if mine.shape[0]:
            out.append(mine[np.argmin(np.sum((mine - fingertips[i]) ** 2, axis=1))])
    return np.array(out).reshape(-1, 3)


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
        return _triangle_equilateralness(vertices)
    centred = vertices - vertices.mean(axis=0)
    size = float(np.max(np.linalg.norm(centred, axis=1)))
    if size == 0.0:
        return 0.0
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    if sv[1] <= _TINY * sv[0]:
        return 0.0  # collinear: the polygon has no area
    uv = centred @ vt[:2].T
    order = np.argsort(np.arctan2(uv[:, 1], uv[:, 0]))
    poly = uv[order]
    prev = np.roll(poly, 1, axis=0) - poly
    nxt = np.roll(poly, -1, axis=0) - poly
    lp = np.linalg.norm(prev, axis=1)
    ln = np.linalg.norm(nxt, axis=1)
    if min(lp.min(), ln.min()) <= _TINY * size:
        return 0.0  # coincident vertices
    cosang = np.clip(np.sum(prev * nxt, axis=1) / (lp * ln), -1.0, 1.0)
    theta = np.arccos(cosang)
    # Reflex vertices (a non-convex ordering for k > 3) have interior angle 2 pi - theta.
    cross = prev[:, 0] * nxt[:, 1] - prev[:, 1] * nxt[:, 0]
    theta = np.where(cross > 0, 2 * np.pi - theta, theta)
    tbar = (k - 2) * np.pi / k
    tmax = (k - 2) * (np.pi - tbar) + 2 * tbar
    return float(np.clip(1.0 - np.sum(np.abs(theta - tbar)) / tmax, 0.0, 1.0))


def _triangle_equilateralness(tri: np.ndarray) -> float:
    """:func:`polygon_equilateralness` for k = 3, from the angles between the sides directly."""
    e = tri[_NEXT] - tri  # sides: 0->1, 1->2, 2->0
    ln = np.sqrt(np.einsum("ij,ij->i", e, e))
    if ln.max() == 0.0 or ln.min() <= _TINY * ln.max():
        return 0.0
    # interior angle at vertex i between -e[i-1] and e[i]
    cosang = -np.einsum("ij,ij->i", e[_PREV], e) / (ln[_PREV] * ln)
    theta = np.arccos(np.clip(cosang, -1.0, 1.0))
    return float(np.clip(1.0 - np.sum(np.abs(theta - np.pi / 3)) / (4 * np.pi / 3), 0.0, 1.0))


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
    return polygon_equilateralness(fingertip_contact_points(points, finger, fingertips))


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
    f = fingertips.shape[0]
    if f < 3:
        return 0.0
    rel = fingertips - palm_position
    h = np.maximum(rel @ approach, 0.0)
    proj = rel - np.outer(rel @ approach, approach)
    if f == 3:
        area = 0.5 * float(np.linalg.norm(cross(proj[1] - proj[0], proj[2] - proj[0])))
        return area * float(h.mean()) * 1e6
    pts = np.vstack([proj + np.outer(h, approach), proj])
    try:
        return float(ConvexHull(pts).volume) * 1e6
    except (QhullError, ValueError):
        return 0.0


# --------------------------------------------------------------------------------------------
# finger joints


def finger_flexion(
    joint_values: np.ndarray, joint_limits: np.ndarray, joint_finger: np.ndarray, n_fingers: int
) -> np.ndarray:
    """Normalised flexion of each finger, in [0, 1].

    Each joint's value is mapped to (q - open) / (closed - open), clipped to [0, 1]; a finger's
    flexion is the mean over its joints.

    Args:
        joint_values: (j,) float, radians.
        joint_limits: (j, 2) float, radians, (open, closed).
        joint_finger: (j,) int finger index per joint.
        n_fingers: f.

    Returns:
        (f,) float in [0, 1]; NaN for a finger with no joint.
    """
    u = np.clip((joint_values - joint_limits[:, 0]) / (joint_limits[:, 1] - joint_limits[:, 0]), 0.0, 1.0)
    total = np.bincount(joint_finger, weights=u, minlength=n_fingers)
    count = np.bincount(joint_finger, minlength=n_fingers)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def finger_extension(flexion: np.ndarray) -> float:
    """Finger extension, goins-2016's "average finger flexion": the mean normalised flexion.

    Args:
        flexion: (f,) float in [0, 1] from :func:`finger_flexion` (NaN = finger without joints).

    Returns:
        Mean over fingers with joints, in [0, 1]; NaN when no finger has a joint.
    """
    ok = flexion[np.isfinite(flexion)]
    return float(ok.mean()) if ok.size else float("nan")


def morales_finger_limit(extensions: np.ndarray, eta: float, lam: float) -> float:
    """Morales et al.'s finger limit criterion q_FG, unnormalised.

    ``q_FG = sum_i eps_i`` with ``eps_i = (e_i - eta) / lam`` if ``e_i > eta`` else 0: e_i is
    finger i's extension (the hand's finger DOF), eta the largest extension still giving a
    fingertip grip, lam an estimate of the positioning error.

    Args:
        extensions: (f,) float, finger extensions in the units of eta and lam.
        eta: threshold.
        lam: scale, > 0.

    Returns:
        q_FG >= 0 (0 is best in Morales et al.).
    """
    e = extensions[np.isfinite(extensions)]
    return float(np.sum(np.maximum(e - eta, 0.0)) / lam)


def finger_limit(flexion: np.ndarray, eta: float = 0.5, lam: float = 0.5) -> float:
    """Finger limit: Morales's q_FG on normalised flexion, each finger's term capped at 1, averaged.

    ``(1/f) sum_i min(1, max(0, (phi_i - eta) / lam))`` with phi_i the normalised flexion, so
    the value lies in [0, 1] as in goins-2016 Table 1 ("total flexion of all the fingers",
    mid-range better): 0 while every finger stays below eta, 1 when every finger is at least
    eta + lam closed.

    Args:
        flexion: (f,) float in [0, 1] (NaN = finger without joints, left out).
        eta: flexion threshold in [0, 1) (default 0.5, grasplab's choice).
        lam: ramp width > 0 (default 0.5: the ramp reaches 1 at full closure).

    Returns:
        Value in [0, 1]; NaN when no finger has a joint.
    """
    ok = flexion[np.isfinite(flexion)]
    if not ok.size:
        return float("nan")
    return float(np.mean(np.clip((ok - eta) / lam, 0.0, 1.0)))


def finger_spread(spread: float | None, limits: tuple[float, float] | None) -> float:
    """Finger spread: the spread joint normalised to its range, in [0, 1].

    Args:
        spread: radians, or None for a hand without a spread joint.
        limits: (min, max) radians.

    Returns:
        (spread - min) / (max - min) clipped to [0, 1]; NaN without a spread joint.
    """
    if spread is None or limits is None:
        return float("nan")
    lo, hi = limits
    return float(np.clip((spread - lo) / (hi - lo), 0.0, 1.0))


# --------------------------------------------------------------------------------------------
# symmetry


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
    s = (points - center) @ axis
    along = (hull_vertices - center) @ axis
    length = np.where(s >= 0, max(float(along.max()), 0.0), max(float(-along.min()), 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(length > 0, np.abs(s) / (2.0 * length), np.where(np.abs(s) > 0, 0.5, 0.0))
    return float(np.mean(np.minimum(ratio, 0.5)))


def perpendicular_symmetry(
    points: np.ndarray, center: np.ndarray, axis: np.ndarray, hull_vertices: np.ndarray
) -> float:
    """Perpendicular symmetry: contacts' distance from the principal axis through the centre of mass.

    For contact i, d_i is its distance from the line through c along a, u_i the direction of
    that offset and l_i = max over hull vertices of (v - c) . u_i the object's extent from the
    line in that direction; the value is ``0.5 + 0.5 mean_i min(1, d_i / l_i)``: 0.5 for
    contacts on the axis, 1 for contacts on the object's outline, matching Table 1's [0.5, 1].

    Args:
        points: (n, 3) float, metres, n >= 1.
        center: (3,) float, metres.
        axis: (3,) unit principal axis.
        hull_vertices: (h, 3) float, metres.

    Returns:
        Value in [0.5, 1] (smaller is better).
    """
    rel = points - center
    perp = rel - np.outer(rel @ axis, axis)
    d = np.linalg.norm(perp, axis=1)
    scale = max(float(np.max(np.linalg.norm(hull_vertices - center, axis=1))), 1e-300)
    on_axis = d <= _TINY * scale
    u = perp / np.where(on_axis, 1.0, d)[:, None]
    reach = np.max((hull_vertices - center) @ u.T, axis=0)  # (n,)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(on_axis, 0.0, np.where(reach > 0, np.minimum(d / reach, 1.0), 1.0))
    return float(0.5 + 0.5 * np.mean(ratio))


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


# --------------------------------------------------------------------------------------------
# skewness


def skewness(hand_axis: np.ndarray, object_axis: np.ndarray) -> float:
    """Skewness: angle between the hand's and the object's principal axes, degrees in [0, 180].

    Args:
        hand_axis: (3,) unit vector (by default the hand frame's y axis, thumb-finger opposition).
        object_axis: (3,) unit vector (the object's principal axis, signed).

    Returns:
        arccos(hand_axis . object_axis) in degrees; 90 is hand perpendicular to the object.
    """
    return float(np.degrees(np.arccos(np.clip(float(hand_axis @ object_axis), -1.0, 1.0))))


# --------------------------------------------------------------------------------------------
# many grasps at once (compute_metrics_batch)
#
# The same definitions as above over b grasps, with contacts padded to n per grasp and a mask
# of the real ones. Dot products are written out elementwise instead of calling BLAS, and row
# means add left to right, so a grasp's value never depends on which or how many grasps share
# its call (BLAS and np.sum's pairwise order both do); it equals the single-grasp function's to
# rounding (bitwise where the single-grasp function does not call BLAS either).


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis of broadcastable (..., 3) arrays, in the order np.linalg.norm sums."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _row_mean(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(b,) mean of each row's masked entries of x (b, n); NaN for a row without any.

    Summed column by column, i.e. left to right: np.mean's order for rows of fewer than eight
    entries, and the padding (zeros) cannot change a row's sum.
    """
    total = np.zeros(x.shape[0])
    for j in range(x.shape[1]):
        total += np.where(mask[:, j], x[:, j], 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return total / np.count_nonzero(mask, axis=1)


def _triangle_equilateralness_many(tri: np.ndarray) -> np.ndarray:
    """:func:`_triangle_equilateralness` of b triangles (b, 3, 3), the same operations batched."""
    e = tri[:, _NEXT] - tri
    ln = np.sqrt(np.einsum("bij,bij->bi", e, e))
    longest = ln.max(axis=1)
    degenerate = (longest == 0.0) | (ln.min(axis=1) <= _TINY * longest)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosang = -np.einsum("bij,bij->bi", e[:, _PREV], e) / (ln[:, _PREV] * ln)
    theta = np.arccos(np.clip(cosang, -1.0, 1.0))
    value = np.clip(1.0 - np.sum(np.abs(theta - np.pi / 3), axis=1) / (4 * np.pi / 3), 0.0, 1.0)
    return np.where(degenerate, 0.0, value)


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
    b, f = fingertips.shape[:2]
    mine = finger[:, None, :] == np.arange(f)[None, :, None]  # (b, f, n)
    d2 = np.sum((points[:, None, :, :] - fingertips[:, :, None, :]) ** 2, axis=-1)
    # the first nearest contact of each finger, as argmin over that finger's contacts picks it
    nearest = np.argmin(np.where(mine, d2, np.inf), axis=2)
    touched = mine.any(axis=2)
    verts = np.take_along_axis(points, nearest[..., None], axis=1)  # (b, f, 3), finger order
    k = np.count_nonzero(touched, axis=1)
    out = np.zeros(b)
    three = np.flatnonzero(k == 3)
    if three.size:
        first3 = np.argsort(~touched[three], axis=1, kind="stable")[:, :3]  # touched fingers, in order
        out[three] = _triangle_equilateralness_many(np.take_along_axis(verts[three], first3[..., None], axis=1))
    for i in np.flatnonzero(k > 3):  # hands of four or more fingers: the general polygon, per grasp
        out[i] = polygon_equilateralness(verts[i][touched[i]])
    return out


def grasp_volume_many(fingertips: np.ndarray, palm_position: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """:func:`grasp_volume` of b three-finger grasps, cm^3.

    Args:
        fingertips: (b, 3, 3) float, metres.
        palm_position: (b, 3) float, metres.
        approach: (b, 3) unit palm normals.

    Returns:
        (b,) float, cm^3.
    """
    rel = fingertips - palm_position[:, None]
    along = _dot(rel, approach[:, None])
    proj = rel - along[..., None] * approach[:, None]
    c = cross(proj[:, 1] - proj[:, 0], proj[:, 2] - proj[:, 0])
    area = 0.5 * np.sqrt(_dot(c, c))
    return area * np.maximum(along, 0.0).mean(axis=1) * 1e6


def finger_extension_many(flexion: np.ndarray) -> np.ndarray:
    """:func:`finger_extension` of each row of flexion (b, f) (NaN = finger without joints)."""
    return _row_mean(flexion, np.isfinite(flexion))


def finger_limit_many(flexion: np.ndarray, eta: float = 0.5, lam: float = 0.5) -> np.ndarray:
    """:func:`finger_limit` of each row of flexion (b, f) (NaN = finger without joints)."""
    with np.errstate(invalid="ignore"):
        terms = np.clip((flexion - eta) / lam, 0.0, 1.0)
    return _row_mean(terms, np.isfinite(flexion))


def finger_spread_many(spread: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """:func:`finger_spread` of b grasps: spread (b,) radians, limits (b, 2); NaN rows = no spread joint."""
    return np.clip((spread - limits[:, 0]) / (limits[:, 1] - limits[:, 0]), 0.0, 1.0)


def parallel_symmetry_many(
    points: np.ndarray, mask: np.ndarray, center: np.ndarray, axis: np.ndarray, hull_vertices: np.ndarray
) -> np.ndarray:
    """:func:`parallel_symmetry` of b grasps on one object: points (b, n, 3) padded, mask (b, n)."""
    s = _dot(points - center, axis)
    along = (hull_vertices - center) @ axis
    length = np.where(s >= 0, max(float(along.max()), 0.0), max(float(-along.min()), 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(length > 0, np.abs(s) / (2.0 * length), np.where(np.abs(s) > 0, 0.5, 0.0))
    return _row_mean(np.minimum(ratio, 0.5), mask)


def perpendicular_symmetry_many(
    points: np.ndarray, mask: np.ndarray, center: np.ndarray, axis: np.ndarray, hull_vertices: np.ndarray
) -> np.ndarray:
    """:func:`perpendicular_symmetry` of b grasps on one object: points (b, n, 3) padded, mask (b, n)."""
    rel = points - center
    perp = rel - _dot(rel, axis)[..., None] * axis
    d = np.sqrt(_dot(perp, perp))
    hull = hull_vertices - center
    scale = max(float(np.max(np.linalg.norm(hull, axis=1))), 1e-300)
    on_axis = d <= _TINY * scale
    u = perp / np.where(on_axis, 1.0, d)[..., None]
    reach = np.max(_dot(u[..., None, :], hull), axis=-1)  # (b, n): over the hull vertices
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(on_axis, 0.0, np.where(reach > 0, np.minimum(d / reach, 1.0), 1.0))
    return 0.5 + 0.5 * _row_mean(ratio, mask)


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


def skewness_many(hand_axis: np.ndarray, object_axis: np.ndarray) -> np.ndarray:
    """:func:`skewness` of b hand axes (b, 3) against one object axis (3,), degrees."""
    return np.degrees(np.arccos(np.clip(_dot(hand_axis, object_axis), -1.0, 1.0)))
