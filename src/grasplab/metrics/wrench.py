"""Grasp wrench space: Ferrari–Canny epsilon and wrench-space volume over an L1 hull.

The L1 grasp wrench space (Ferrari and Canny 1992; Miller and Allen 1999, as in GraspIt!) is the
convex hull of the union of the contact wrenches, each contact's friction cone discretised into
cone-edge wrenches as :mod:`grasplab.metrics.cones` builds them.

* epsilon = distance from the origin to the nearest hull facet when the origin lies strictly
  inside the hull, else **0** (Dex-Net's convention; GraspIt! returns -1 for a grasp that is not
  force closure, which callers comparing with GraspIt! should map to 0).
* volume = the hull's volume (6-D, or 3-D with ``forces_only``), in the units of the wrenches.
* force_closure = epsilon > 0.

Degenerate input never raises: no contacts, fewer wrenches than ``d + 1``, wrenches spanning a
flat (lower-dimensional) set, coincident contacts, or a hull qhull cannot build all give
epsilon 0, volume 0, force_closure False and say why in ``reason``.

Three frictional contacts in 6-D (a fingertip grasp) skip qhull: :mod:`grasplab.metrics.hull3`
enumerates their facets in closed form (exact to rounding, several times faster) and hands back
to qhull whenever the contacts are not certainly in general position (e.g. parallel normals).
Everything else is one qhull call whose facet offsets give epsilon and whose volume is the
volume (no second hull). One core (:func:`_qualities`) does this for any number of grasps;
:func:`wrench_space` is its call for one grasp, :func:`wrench_space_batch` for many.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from grasplab.errors import MetricsError
from grasplab.metrics._validate import float_array, unit_rows
from grasplab.metrics.cones import grasp_wrenches
from grasplab.metrics.hull3 import three_cone_quality_batch
from grasplab.util import check_count, check_real, frozen, thread_map

__all__ = [
    "WrenchSpace",
    "WrenchSpaceBatch",
    "contact_wrenches",
    "wrench_space",
    "wrench_space_batch",
]

#: Relative tolerance (to the largest wrench norm) below which a singular value counts as zero
#: (the wrenches span a flat set) and below which epsilon counts as zero (origin on the boundary).
RELATIVE_TOLERANCE = 1e-9

# Qhull on the structured wrench sets (each cone's edges lie in one plane) spends half its time
# merging coplanar facets. A fixed, tiny (1e-10 of the wrench scale) perturbation puts the points
# in general position: results move by ~1e-10 relative, runs stay deterministic, hulls build ~2x
# faster. Flat inputs are caught by the rank test before the perturbation can hide them.
_JOGGLE_RELATIVE = 1e-10
_JOGGLE = np.random.default_rng(0x6A6F67).standard_normal((4096, 6))


@dataclass(frozen=True)
class WrenchSpace:
    """Quality of one grasp's wrench space.

    Attributes:
        epsilon: Ferrari–Canny epsilon, >= 0, in wrench units (force part: newtons per newton of
            total normal force, i.e. dimensionless; torque part divided by ``torque_scale``);
            0 where the grasp is not force closure or the input is degenerate.
        volume: hull volume, >= 0 (units of the wrenches to the power ``dimension``).
        force_closure: whether the origin lies strictly inside the hull (epsilon > 0).
        dimension: 6 for the wrench space, 3 with ``forces_only``.
        n_wrenches: number of primitive wrenches the hull was built from.
        reason: "" for a regular hull, else why the result is the degenerate one.
    """

    epsilon: float
    volume: float
    force_closure: bool
    dimension: int
    n_wrenches: int
    reason: str = ""

    def __post_init__(self) -> None:
        check_real(self.epsilon, "WrenchSpace.epsilon", low=0.0, error=MetricsError)
        check_real(self.volume, "WrenchSpace.volume", low=0.0, error=MetricsError)
        if self.dimension not in (3, 6):
            raise MetricsError(f"WrenchSpace.dimension must be 3 or 6, got {self.dimension}")
        if self.force_closure != (self.epsilon > 0):
            raise MetricsError("WrenchSpace.force_closure must equal epsilon > 0")


@dataclass(frozen=True)
class WrenchSpaceBatch:
    """Quality of b grasps' wrench spaces (see :class:`WrenchSpace` for each field).

    Attributes:
        epsilon: (b,) float, >= 0.
        volume: (b,) float, >= 0.
        force_closure: (b,) bool.
        reason: b strings, "" where the hull was regular.
    """

    epsilon: np.ndarray
    volume: np.ndarray
    force_closure: np.ndarray
    reason: tuple[str, ...]

    def __post_init__(self) -> None:
        b = self.epsilon.shape[0]
        if self.volume.shape != (b,) or self.force_closure.shape != (b,) or len(self.reason) != b:
            raise MetricsError("WrenchSpaceBatch: epsilon, volume, force_closure and reason must all have length b")

    def __len__(self) -> int:
        return int(self.epsilon.shape[0])

    def __getitem__(self, i: int) -> WrenchSpace:
        """The i-th grasp's result as a :class:`WrenchSpace` (dimension/n_wrenches not kept: 0)."""
        eps = float(self.epsilon[i])
        return WrenchSpace(eps, float(self.volume[i]), eps > 0, 6, 0, self.reason[i])


def _check_common(friction: object, edges: object, torque_scale: object) -> int:
    edges = check_count(edges, "edges", 3, error=MetricsError)
    mu = np.asarray(friction, dtype=np.float64)
    if not np.isfinite(mu).all() or (mu < 0).any():
        raise MetricsError(f"friction: expected finite coefficients >= 0, got {friction!r}")
    ts = np.asarray(torque_scale, dtype=np.float64)
    if not np.isfinite(ts).all() or (ts <= 0).any():
        raise MetricsError(f"torque_scale: expected finite values > 0 (metres), got {torque_scale!r}")
    return edges


def _one_grasp(
    points: object,
    normals: object,
    friction: object,
    edges: object,
    torque_scale: object,
    forces_only: bool,
    center: object,
) -> tuple[np.ndarray, np.ndarray]:
    """Check one grasp's public arguments and build its (k, e, d) wrenches and (k, e) keep mask."""
    p = float_array("points", points, (None, 3))
    n = unit_rows("normals", float_array("normals", normals, (p.shape[0], 3)))
    c = float_array("center", center, (3,))
    e = _check_common(friction, edges, torque_scale)
    k = p.shape[0]
    mu = np.broadcast_to(np.asarray(friction, dtype=np.float64), (k,)) if np.ndim(friction) == 0 else float_array(
        "friction", friction, (k,)
    )
    return grasp_wrenches(p, n, mu, np.broadcast_to(c, (k, 3)), np.full(k, float(torque_scale)), np.array([k]), e,
                           forces_only)


def contact_wrenches(
    points: object,
    normals: object,
    friction: object,
    edges: int = 8,
    torque_scale: float = 1.0,
    forces_only: bool = False,
    *,
    center: object = (0.0, 0.0, 0.0),
) -> np.ndarray:
    """The primitive wrenches whose convex hull is the L1 grasp wrench space of one grasp.

    Args:
        points, normals, friction, edges, torque_scale, forces_only, center: as
            :func:`wrench_space` (n contacts).

    Returns:
        (m, d) float, d = 6 (force N per unit normal force, torque / torque_scale) or 3; m = n *
        edges for frictional contacts plus one row per frictionless contact.

    Raises:
        MetricsError: wrong shapes, NaN/inf, a zero normal, negative friction, edges < 3.
    """
    w, keep = _one_grasp(points, normals, friction, edges, torque_scale, forces_only, center)
    return frozen(w[keep])


# --------------------------------------------------------------------------------------------
# hull


def _hull_quality(w: np.ndarray) -> tuple[float, float, str]:
    """Epsilon, volume and degeneracy reason of the convex hull of the rows of ``w`` (m, d)."""
    m, d = w.shape
    if m == 0:
        return 0.0, 0.0, "no contacts"
    if m < d + 1:
        return 0.0, 0.0, f"{m} wrench{'es' if m != 1 else ''}, fewer than the {d + 1} a {d}-D hull needs"
    scale = float(np.sqrt(np.max(np.einsum("ij,ij->i", w, w))))
    if scale == 0.0:
        return 0.0, 0.0, "all wrenches are zero"
    sv = np.linalg.svd(w - w.mean(axis=0), compute_uv=False)
    rank = int(np.sum(sv > RELATIVE_TOLERANCE * max(sv[0], scale)))
    if rank < d:
        return 0.0, 0.0, f"flat hull: wrenches span {rank} of {d} dimensions"
    # Exact duplicates (a contact reported twice) would become distinct points under the joggle
    # and add slivers of facets; dropping them leaves the hull unchanged.
    w = w[np.lexsort(w.T[::-1])]  # rows in np.unique(w, axis=0)'s order, at a fifth of its cost
    distinct = np.concatenate([[True], np.any(w[1:] != w[:-1], axis=1)])
    if not distinct.all():
        w = w[distinct]
    m = w.shape[0]
    if m < d + 1:
        return 0.0, 0.0, f"{m} distinct wrenches, fewer than the {d + 1} a {d}-D hull needs"
    jog = _JOGGLE[:m, :d] if m <= _JOGGLE.shape[0] else np.random.default_rng(m).standard_normal((m, d))
    try:
        hull = ConvexHull(w + (_JOGGLE_RELATIVE * scale) * jog, qhull_options="Qt")
    except (QhullError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return 0.0, 0.0, f"qhull failed: {first}"
    volume = float(hull.volume)
    offset = float(np.max(hull.equations[:, -1]))  # facet: normal . x + offset <= 0 inside
    eps = -offset if -offset > RELATIVE_TOLERANCE * scale else 0.0
    return eps, max(volume, 0.0), ""


def _qualities(
    w: np.ndarray, keep: np.ndarray, counts: np.ndarray, threads: int
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Epsilon, volume and reason of each of b grasps from their wrenches (the one hull core).

    Grasps of three frictional contacts in 6-D go to the exact closed form of
    :mod:`grasplab.metrics.hull3`, all at once (same result as qhull, several times faster);
    the rest, and any the closed form cannot certify in general position, to one qhull hull
    each (:func:`_hull_quality`), in ``threads`` threads.

    Args:
        w: (k, e, d) wrenches of the b grasps' contacts end to end; keep (k, e) the real ones.
        counts: (b,) int contacts per grasp.
        threads: >= 1.

    Returns:
        epsilon (b,), volume (b,), b reasons.
    """
    starts = np.concatenate([[0], np.cumsum(counts)])
    eps = np.zeros(counts.shape[0])
    vol = np.zeros(counts.shape[0])
    reasons = [""] * counts.shape[0]
    done = _three_cone_batch(w, keep, starts, eps, vol)

    def general(grasps: np.ndarray) -> None:  # each grasp writes only its own slots
        for g in grasps:
            lo, hi = starts[g], starts[g + 1]
            eps[g], vol[g], reasons[g] = _hull_quality(w[lo:hi][keep[lo:hi]])

    rest = np.flatnonzero(~done)
    thread_map(general, [rest[i::threads] for i in range(threads)] if rest.size > 1 else [rest], threads)
    return eps, vol, reasons


def wrench_space(
    points: object,
    normals: object,
    friction: object,
    edges: int = 8,
    torque_scale: float = 1.0,
    forces_only: bool = False,
    *,
    center: object = (0.0, 0.0, 0.0),
) -> WrenchSpace:
    """Ferrari–Canny epsilon, volume and force closure of one grasp's L1 wrench space.

    Args:
        points: (n, 3) float, metres: contact points (n may be 0).
        normals: (n, 3) float: contact normals pointing into the object (rescaled to unit length).
        friction: Coulomb friction coefficient >= 0, scalar or (n,) per contact; 0 is
            frictionless (the normal force only).
        edges: friction-cone edges per frictional contact (>= 3, default 8).
        torque_scale: metres, > 0 (default 1.0): torques are divided by it (GraspIt! uses the
            object's largest distance from its centre of mass).
        forces_only: use the 3-D force space instead of the 6-D wrench space.
        center: (3,) float, metres: centre of mass, the point torques are taken about.

    Returns:
        A :class:`WrenchSpace`; degenerate input gives epsilon 0, volume 0, force_closure False.

    Raises:
        MetricsError: invalid input (shapes, NaN, zero normals, negative friction, edges < 3).
    """
    w, keep = _one_grasp(points, normals, friction, edges, torque_scale, forces_only, center)
    eps, vol, reasons = _qualities(w, keep, np.array([w.shape[0]]), 1)
    return WrenchSpace(float(eps[0]), float(vol[0]), bool(eps[0] > 0), 3 if forces_only else 6,
                       int(np.count_nonzero(keep)), reasons[0])


def wrench_space_batch(
    points: object,
    normals: object,
    friction: object,
    edges: int = 8,
    torque_scale: object = 1.0,
    forces_only: bool = False,
    *,
    center: object = (0.0, 0.0, 0.0),
    counts: object | None = None,
    threads: int = 1,
) -> WrenchSpaceBatch:
    """:func:`wrench_space` for b grasps at once: wrenches built in one vectorised pass.

    Args:
        points: (b, n, 3) float, metres: contact points, padded to n per grasp.
        normals: (b, n, 3) float: contact normals into the object.
        friction: scalar or (b,) friction coefficients >= 0.
        edges: friction-cone edges (>= 3).
        torque_scale: scalar or (b,) metres, > 0.
        forces_only: 3-D force space instead of the 6-D wrench space.
        center: (3,) or (b, 3) float, metres: centres of mass.
        counts: (b,) int, the number of real contacts of each grasp (the first ``counts[g]``
            rows; padding rows are ignored and may hold anything). Default: all n.
        threads: threads for the grasps that need a general hull (qhull releases the GIL, so
            two threads on two cores take about 0.6 of the time, with no process start-up).

    Returns:
        A :class:`WrenchSpaceBatch` of b results, equal to calling :func:`wrench_space` per grasp.

    Raises:
        MetricsError: invalid shapes or values in the real (unpadded) rows.
    """
    p_all = np.asarray(points, dtype=np.float64)
    n_all = np.asarray(normals, dtype=np.float64)
    if p_all.ndim != 3 or p_all.shape[2] != 3:
        raise MetricsError(f"points: expected shape (b, n, 3), got {p_all.shape}")
    if n_all.shape != p_all.shape:
        raise MetricsError(f"normals: expected shape {p_all.shape}, got {n_all.shape}")
    b, nmax, _ = p_all.shape
    if counts is None:
        cnt = np.full(b, nmax, dtype=np.int64)
    else:
        cnt = np.asarray(counts)
        if cnt.shape != (b,) or cnt.dtype.kind not in "iu" or (cnt < 0).any() or (cnt > nmax).any():
            raise MetricsError(f"counts: expected (b,) = ({b},) integers in [0, {nmax}]")
        cnt = cnt.astype(np.int64)
    e = _check_common(friction, edges, torque_scale)
    threads = check_count(threads, "threads", 1, error=MetricsError)
    mu_g = np.broadcast_to(np.asarray(friction, dtype=np.float64), (b,)) if np.ndim(friction) in (0, 1) else None
    ts_g = np.broadcast_to(np.asarray(torque_scale, dtype=np.float64), (b,)) if np.ndim(torque_scale) in (0, 1) else None
    if mu_g is None or mu_g.shape != (b,):
        raise MetricsError(f"friction: expected a scalar or shape ({b},)")
    if ts_g is None or ts_g.shape != (b,):
        raise MetricsError(f"torque_scale: expected a scalar or shape ({b},)")
    c = np.asarray(center, dtype=np.float64)
    c_g = np.broadcast_to(c, (b, 3)) if c.shape in ((3,), (b, 3)) else None
    if c_g is None or not np.isfinite(c_g).all():
        raise MetricsError(f"center: expected finite (3,) or ({b}, 3), got shape {c.shape}")

    mask = np.arange(nmax)[None, :] < cnt[:, None]
    p = p_all[mask]
    nn = n_all[mask]
    if not (np.isfinite(p).all() and np.isfinite(nn).all()):
        raise MetricsError("points/normals: real (unpadded) rows must be finite")
    nn = unit_rows("normals", nn)
    gid = np.repeat(np.arange(b), cnt)
    w, keep = grasp_wrenches(p, nn, mu_g[gid], c_g[gid], ts_g[gid], cnt, e, forces_only)
    eps, vol, reasons = _qualities(w, keep, cnt, threads)
    return WrenchSpaceBatch(frozen(eps), frozen(vol), frozen(eps > 0), tuple(reasons))


def _three_cone_batch(w: np.ndarray, keep: np.ndarray, starts: np.ndarray, eps: np.ndarray, vol: np.ndarray) -> np.ndarray:
    """The closed form for every grasp of a batch that has three frictional contacts in 6-D,
    all at once (see :func:`_qualities`); fills ``eps`` and ``vol`` of those it solves.

    Returns:
        (b,) bool: the grasps solved here; the rest need :func:`_hull_quality`.
    """
    b = starts.shape[0] - 1
    done = np.zeros(b, dtype=bool)
    if w.ndim != 3 or w.shape[2] != 6 or w.shape[1] < 3:
        return done
    counts = np.diff(starts)
    frictionless = np.bincount(np.repeat(np.arange(b), counts)[~keep.all(axis=1)], minlength=b)
    three = np.flatnonzero((counts == 3) & (frictionless == 0))
    if three.size == 0:
        return done
    cones = w[starts[three, None] + np.arange(3)]  # (G, 3, e, 6)
    scale = np.sqrt(np.max(np.einsum("gijd,gijd->gij", cones, cones).reshape(three.size, -1), axis=1))
    live = scale > 0.0
    e3, v3, ok = three_cone_quality_batch(cones[live], RELATIVE_TOLERANCE * scale[live])
    solved = three[live][ok]
    eps[solved], vol[solved] = e3[ok], np.maximum(v3[ok], 0.0)
    done[solved] = True
    return done
