"""Exact L1 wrench hull of three frictional contacts, without a general hull algorithm.

Three point contacts with friction, each cone discretised into e edges, give 3e wrenches. The
wrenches of contact i are a regular e-gon in an affine 2-plane of R^6:

    w_ij = a_i + cos(theta_j) b_i + sin(theta_j) c_i,   theta_j = 2 pi j / e,

with a_i the normal wrench and b_i, c_i the (friction-scaled) tangent wrenches. When the six
vectors B = [b_0 c_0 b_1 c_1 b_2 c_2] are linearly independent, the linear change of variables
x = B^-1 (w - g) (g = the centroid of the wrenches) sends every polygon to the unit regular e-gon
of its own coordinate pair (2i, 2i+1), shifted by alpha_i = B^-1 (a_i - g). A linear map keeps
the face lattice of a hull and scales its volume by |det B|; distances are taken back to wrench
space through the facet normals u = B^-T y.

A hyperplane meets a convex polygon in a vertex, an edge or the whole polygon. A facet of a
6-D hull is 5-dimensional, so it touches the three polygons in faces whose point counts
(vertex 1, edge 2, polygon 3 affinely independent points) add up to at least six. In general
position exactly six, i.e. one of three kinds, each found by solving a tiny linear system per
choice of edges and vertices (facet normal y = (y_0, y_1, y_2), one 2-vector per polygon):

* EEE: an edge of every polygon, y_k = lambda_k nu_{j_k} (nu_j the outward normal of edge j);
  the facet condition is ``G lambda = 1`` with all lambda_k > 0 (G is 3 x 3).
* PEV: a whole polygon i (y_i = 0), an edge of polygon j and a vertex of polygon k, with y_k in
  the vertex's open normal cone.
* PP: two whole polygons (y_i = y_j = 0), the third strictly below the plane.

Every candidate that satisfies its strict inequalities is a facet and every facet is such a
candidate. A configuration that is not in general position shows up as a tie (a lambda, a
normal-cone margin or a PP gap that is zero to within ``TIE``) or as an ill-conditioned B; then
the caller falls back to qhull. The volume of the pyramid over each facet (apex g) has a closed
form from the same determinants (the blocks of x are orthogonal coordinate pairs), so neither
hull nor triangulation is built: about half of qhull's time for 8 cone edges (numpy call
overhead, ~100 small vectorised operations, is most of what is left), and exact to rounding
where the joggled qhull hull is exact to its joggle (~1e-8 relative).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from grasplab.metrics._ops import cross
from grasplab.util import frozen

__all__ = ["three_cone_quality", "three_cone_quality_batch", "MAX_CONDITION", "MAX_EDGES", "TIE"]

#: Largest condition number of B (columns normalised) accepted, bounded through the Hadamard
#: ratio; the relative error of the result is about cond * 1e-16.
MAX_CONDITION = 1e6
#: Most cone edges handled (e^3 edge triples are enumerated; beyond this qhull is cheaper).
MAX_EDGES = 24
#: Relative margin below which an inequality counts as a tie (general position not certain).
TIE = 1e-9

_PERMS = np.array([(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)])
_PAIRS = np.array([(1, 2, 0), (0, 2, 1), (0, 1, 2)])  # (i, j) whole polygons, k the third


@lru_cache(maxsize=16)
def _polygon(e: int) -> tuple[np.ndarray, ...]:
    """Constants of the unit regular e-gon (read-only): vertices r (e, 2), edge normals nu
    (e, 2), r_m - r_(m-1) and r_m - r_(m+1) (e, 2), the EEE edge triples (3, e^3), cos and sin
    of the edge angles (e,)."""
    theta = 2.0 * np.pi * np.arange(e) / e
    r = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    nu = np.stack([np.cos(theta + np.pi / e), np.sin(theta + np.pi / e)], axis=1)
    return tuple(frozen(a) for a in (r, nu, r - np.roll(r, 1, axis=0), r - np.roll(r, -1, axis=0),
                                      np.indices((e, e, e)).reshape(3, -1), np.cos(theta), np.sin(theta)))


@lru_cache(maxsize=16)
def _edge_normals(e: int) -> np.ndarray:
    """(e^3, 3, 2) read-only: the outward normals of the edges of each EEE edge triple."""
    return frozen(np.ascontiguousarray(_polygon(e)[1][_polygon(e)[4]].transpose(1, 0, 2)))


def three_cone_quality(cones: np.ndarray, tolerance: float) -> tuple[float, float] | None:
    """Epsilon and volume of the convex hull of three regular cone polygons in wrench space.

    Args:
        cones: (3, e, 6) float: contact i's cone-edge wrenches, edge j at angle 2 pi j / e
            around the contact normal (the layout of :func:`grasplab.metrics.wrench.contact_wrenches`
            for three frictional contacts), e >= 3.
        tolerance: epsilon below this (wrench units) counts as 0, the origin on the boundary.

    Returns:
        (epsilon, volume): epsilon >= 0 (0 unless the origin is strictly inside), volume > 0 in
        wrench units^6; or None when the configuration is not certainly in general position
        (ill-conditioned B or a tie) or e > ``MAX_EDGES``, in which case the caller must use a
        general hull.
    """
    eps, vol, ok = three_cone_quality_batch(cones[None], np.array([tolerance], dtype=np.float64))
    return (float(eps[0]), float(vol[0])) if ok[0] else None


def three_cone_quality_batch(cones: np.ndarray, tolerance: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`three_cone_quality` of G grasps at once: the same enumeration as array operations
    over grasps, so numpy's per-call overhead is paid once per batch instead of once per grasp.

    Args:
        cones: (G, 3, e, 6) float, each grasp laid out as for :func:`three_cone_quality`.
        tolerance: (G,) float, each grasp's epsilon tolerance.

    Returns:
        epsilon (G,), volume (G,) and ok (G,) bool; where ok is False (not certainly in general
        position, or e > ``MAX_EDGES``) epsilon and volume are NaN and the caller must use a
        general hull.
    """
    n_g, _, e, _ = cones.shape
    nan = np.full(n_g, np.nan)
    if e > MAX_EDGES or n_g == 0:
        return nan, nan.copy(), np.zeros(n_g, dtype=bool)
    r, nu, back, ahead, jj, cos_t, sin_t = _polygon(e)
    # Fourier coefficients recover a_i, b_i, c_i exactly (the ring sums to zero for e >= 3).
    a = cones.mean(axis=2)  # (G, 3, 6)
    b = (2.0 / e) * np.einsum("j,gijd->gid", cos_t, cones)
    c = (2.0 / e) * np.einsum("j,gijd->gid", sin_t, cones)
    basis = np.stack([b, c], axis=2).reshape(n_g, 6, 6).transpose(0, 2, 1)  # columns b_0 c_0 b_1 c_1 b_2 c_2
    g = a.mean(axis=1)  # (G, 6)
    # Hadamard ratio |det B| / prod |b_k|: with unit columns every singular value is <= sqrt 6,
    # so sigma_min >= ratio / 6^2.5 and cond(B, columns normalised) <= 216 / ratio.
    det_basis = np.abs(np.linalg.det(basis))
    norms = np.prod(np.sqrt(np.einsum("gdk,gdk->gk", basis, basis)), axis=1)
    ok = np.isfinite(det_basis) & (norms > 0) & (det_basis >= (216.0 / MAX_CONDITION) * norms)
    if not ok.all():  # enumerate only where B is well conditioned (parallel normals are common)
        eps, vol = nan, nan.copy()
        if ok.any():
            eps[ok], vol[ok], ok[ok] = three_cone_quality_batch(cones[ok], tolerance[ok])
        return eps, vol, ok
    inv_basis = np.linalg.inv(basis)
    alpha = np.einsum("gkd,gid->gik", inv_basis, a - g[:, None, :]).reshape(n_g, 3, 3, 2)  # alpha[g, i, k]
    gamma = np.einsum("gkd,gd->gk", inv_basis, g)  # B^-1 g: the origin sits at -gamma in x coordinates

    apothem = np.cos(np.pi / e)
    side = 2.0 * np.sin(np.pi / e)
    area2 = e * np.sin(2.0 * np.pi / e)  # twice the unit e-gon's area
    q = np.einsum("jc,gikc->gikj", nu, alpha)  # q[g, i, k, j] = nu_j . alpha_i^(k)
    reach = 1.0 + np.max(np.linalg.norm(alpha.reshape(n_g, 3, 6), axis=2), axis=1)  # (G,)

    # EEE: edges (j0, j1, j2); G[i, k] = q[i, k, j_k] + apothem * delta_ik, G lambda = 1. Entry
    # (i, k) varies with j_k only, so each is an (e,) vector broadcast along axis k of (e, e, e).
    shape = [(n_g, e, 1, 1), (n_g, 1, e, 1), (n_g, 1, 1, e)]
    gm = [[(q[:, i, k] + (apothem if i == k else 0.0)).reshape(shape[k]) for k in range(3)] for i in range(3)]
    c0 = [gm[1][(k + 1) % 3] * gm[2][(k + 2) % 3] - gm[1][(k + 2) % 3] * gm[2][(k + 1) % 3] for k in range(3)]
    c1 = [gm[2][(k + 1) % 3] * gm[0][(k + 2) % 3] - gm[2][(k + 2) % 3] * gm[0][(k + 1) % 3] for k in range(3)]
    c2 = [gm[0][(k + 1) % 3] * gm[1][(k + 2) % 3] - gm[0][(k + 2) % 3] * gm[1][(k + 1) % 3] for k in range(3)]
    det = (gm[0][0] * c0[0] + gm[0][1] * c0[1] + gm[0][2] * c0[2]).reshape(n_g, -1)  # (G, e^3)
    lam_num = np.stack([np.broadcast_to(c0[k] + c1[k] + c2[k], (n_g, e, e, e)).reshape(n_g, -1) for k in range(3)],
                       axis=2)  # det * lambda, (G, e^3, 3)
    scale = np.max(np.abs(lam_num), axis=2)
    rel = lam_num / np.where(scale > 0, scale, 1.0)[..., None]
    # A (near-)singular G whose adj(G) 1 is not of mixed sign might be a facet whose plane is
    # undetermined: not general position. Mixed signs exclude a facet whatever det's sign.
    singular = np.abs(det) <= TIE * np.max(np.abs(det), axis=1, keepdims=True)
    mixed = np.any(rel > TIE, axis=2) & np.any(rel < -TIE, axis=2)
    ok &= ~np.any(singular & ~mixed, axis=1)
    rel = rel * np.sign(det)[..., None]
    strict_eee = np.all(rel > TIE, axis=2)
    ok &= ~np.any(np.all(rel > -TIE, axis=2) & ~strict_eee, axis=1)
    lam = lam_num / np.where(strict_eee, det, 1.0)[..., None]  # facet planes y . x = 1
    y_eee = (lam[..., None] * _edge_normals(e)).reshape(n_g, -1, 6)
    h_eee = np.ones(det.shape)
    pyramid = side**3 * np.sum(np.abs(det) * strict_eee, axis=1)

    # PEV: polygon i whole, edge t of polygon j, vertex m of polygon k; unknowns z = (lambda_j, y_k)
    pi, pj, pk = _PERMS.T  # (6,)
    col_i = np.concatenate([q[:, pi, pj][..., None], np.broadcast_to(alpha[:, pi, pk][:, :, None, :], (n_g, 6, e, 2))],
                           axis=3)  # (G, 6, e_t, 3)
    col_j = np.concatenate([(q[:, pj, pj] + apothem)[..., None],
                            np.broadcast_to(alpha[:, pj, pk][:, :, None, :], (n_g, 6, e, 2))], axis=3)
    col_k = np.concatenate(
        [np.broadcast_to(q[:, pk, pj][..., None, None], (n_g, 6, e, e, 1)),
         np.broadcast_to((alpha[:, pk, pk][:, :, None, :] + r)[:, :, None, :, :], (n_g, 6, e, e, 2))],
        axis=4,
    )  # (G, 6, e_t, e_m, 3)
    z = cross((col_i - col_j)[:, :, :, None, :], col_i[:, :, :, None, :] - col_k)  # (G, 6, e_t, e_m, 3)
    h = np.einsum("gptmc,gptc->gptm", z, col_i)  # = det[col_i, col_j, col_k]
    sgn = np.where(h < 0, -1.0, 1.0)
    z = z * sgn[..., None]
    h = h * sgn
    zn = np.sqrt(np.einsum("gptmc,gptmc->gptm", z, z))
    nonzero = zn > 0
    zn = np.where(nonzero, zn, 1.0)
    v = z[..., 1:]
    marg = np.stack(
        [
            z[..., 0] / zn,
            np.einsum("gptmc,mc->gptm", v, back) / (zn * side),
            np.einsum("gptmc,mc->gptm", v, ahead) / (zn * side),
            h / (zn * reach[:, None, None, None]),
        ],
        axis=-1,
    )
    strict_pev = nonzero & np.all(marg > TIE, axis=-1)  # (G, 6, e_t, e_m)
    ok &= ~np.any((np.all(marg > -TIE, axis=-1) & ~strict_pev).reshape(n_g, -1), axis=1)
    y_pev = np.zeros((n_g, 6, e, e, 3, 2))  # y_j = lambda_j nu_t, y_k = the vertex part of z
    perm = np.arange(6)
    y_pev[:, perm, :, :, pj] = np.moveaxis(z[..., :1] * nu[None, None, :, None, :], 1, 0)
    y_pev[:, perm, :, :, pk] = np.moveaxis(z[..., 1:], 1, 0)
    pyramid += area2 * side * np.sum((h * strict_pev).reshape(n_g, -1), axis=1)

    # PP: polygons i and j whole, polygon k strictly below the plane (the three pairs at once)
    pi, pj, pk = _PAIRS.T
    a_ik, a_kk = alpha[:, pi, pk], alpha[:, pk, pk]  # (G, 3, 2)
    d = a_ik - alpha[:, pj, pk]
    v2 = np.stack([-d[..., 1], d[..., 0]], axis=-1)
    hh = np.einsum("gpc,gpc->gp", v2, a_ik)  # = det[alpha_i^(k), alpha_j^(k)]
    v2 = np.where((hh < 0)[..., None], -v2, v2)
    h_pp = np.abs(hh)
    vn = np.hypot(v2[..., 0], v2[..., 1])
    gap = h_pp - (np.einsum("gpc,gpc->gp", v2, a_kk) + np.max(v2 @ r.T, axis=-1))
    tie = TIE * vn * reach[:, None]
    ok &= ~np.any((vn == 0.0) | (np.abs(gap) <= tie) | (h_pp <= tie), axis=1)
    strict_pp = gap > 0
    y_pp = np.zeros((n_g, 3, 3, 2))
    y_pp[:, np.arange(3), pk] = v2
    pyramid += area2**2 * np.sum(h_pp * strict_pp, axis=1)

    ys = np.concatenate([y_eee, y_pev.reshape(n_g, -1, 6), y_pp.reshape(n_g, -1, 6)], axis=1)
    hs = np.concatenate([h_eee, h.reshape(n_g, -1), h_pp], axis=1)
    facet = np.concatenate([strict_eee, strict_pev.reshape(n_g, -1), strict_pp], axis=1)
    ok &= facet.any(axis=1)  # cannot fail for a full-dimensional hull: be safe, use qhull
    gi, fi = np.nonzero(facet)  # only the facets (a fraction of the candidates)
    y_f = ys[gi, fi]
    u = np.einsum("fi,fid->fd", y_f, inv_basis[gi])  # B^-T y: the facets' wrench-space normals
    dist = (hs[gi, fi] + np.einsum("fd,fd->f", y_f, gamma[gi])) / np.sqrt(np.einsum("fd,fd->f", u, u))
    eps = np.full(n_g, np.inf)
    np.minimum.at(eps, gi, dist)  # the origin's distance inside: the nearest facet
    eps = np.where(eps > tolerance, eps, 0.0)
    volume = det_basis * pyramid / 720.0
    return np.where(ok, eps, np.nan), np.where(ok, volume, np.nan), ok
