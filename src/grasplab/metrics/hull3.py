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

__all__ = ["three_cone_quality", "MAX_CONDITION", "MAX_EDGES", "TIE"]

#: Largest condition number of B (columns normalised) accepted, bounded through the Hadamard
#: ratio; the relative error of the result is about cond * 1e-16.
MAX_CONDITION = 1e6
#: Most cone edges handled (e^3 edge triples are enumerated; beyond this qhull is cheaper).
MAX_EDGES = 24
#: Relative margin below which an inequality counts as a tie (general position not certain).
TIE = 1e-9

_PERMS = np.array([(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)])
_PAIRS = np.array([(1, 2, 0), (0, 2, 1), (0, 1, 2)])  # (i, j) whole polygons, k the third


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (np.cross without its axis handling)."""
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


@lru_cache(maxsize=16)
def _polygon(e: int) -> tuple[np.ndarray, ...]:
    """Constants of the unit regular e-gon (read-only): vertices r (e, 2), edge normals nu
    (e, 2), r_m - r_(m-1) and r_m - r_(m+1) (e, 2), the EEE edge triples (3, e^3), cos and sin
    of the edge angles (e,)."""
    theta = 2.0 * np.pi * np.arange(e) / e
    r = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    nu = np.stack([np.cos(theta + np.pi / e), np.sin(theta + np.pi / e)], axis=1)
    out = (r, nu, r - np.roll(r, 1, axis=0), r - np.roll(r, -1, axis=0), np.indices((e, e, e)).reshape(3, -1),
           np.cos(theta), np.sin(theta))
    for a in out:
        a.setflags(write=False)
    return out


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
    e = cones.shape[1]
    if e > MAX_EDGES:
        return None
    r, nu, back, ahead, jj, cos_t, sin_t = _polygon(e)
    # Fourier coefficients recover a_i, b_i, c_i exactly (the ring sums to zero for e >= 3).
    a = cones.mean(axis=1)  # (3, 6)
    b = (2.0 / e) * np.einsum("j,ijd->id", cos_t, cones)
    c = (2.0 / e) * np.einsum("j,ijd->id", sin_t, cones)
    basis = np.stack([b, c], axis=1).reshape(6, 6).T  # columns b_0 c_0 b_1 c_1 b_2 c_2
    g = a.mean(axis=0)
    # Hadamard ratio |det B| / prod |b_k|: with unit columns every singular value is <= sqrt 6,
    # so sigma_min >= ratio / 6^2.5 and cond(B, columns normalised) <= 216 / ratio.
    det_basis = abs(float(np.linalg.det(basis)))
    norms = float(np.prod(np.sqrt(np.einsum("dk,dk->k", basis, basis))))
    if not (np.isfinite(det_basis) and norms > 0 and det_basis >= (216.0 / MAX_CONDITION) * norms):
        return None
    sol = np.linalg.solve(basis, np.column_stack([(a - g).T, g]))  # (6, 4)
    alpha = np.ascontiguousarray(sol[:, :3].T).reshape(3, 3, 2)  # alpha[i, k]: polygon i's offset in block k
    gamma = sol[:, 3]  # B^-1 g: the origin sits at -gamma in x coordinates

    apothem = np.cos(np.pi / e)
    side = 2.0 * np.sin(np.pi / e)
    area2 = e * np.sin(2.0 * np.pi / e)  # twice the unit e-gon's area
    q = np.einsum("jc,ikc->ikj", nu, alpha)  # q[i, k, j] = nu_j . alpha_i^(k)
    reach = 1.0 + float(np.max(np.linalg.norm(alpha.reshape(3, 6), axis=1)))

    # EEE: edges (j0, j1, j2); G[i, k] = q[i, k, j_k] + apothem * delta_ik, G lambda = 1. Entry
    # (i, k) varies with j_k only, so each is an (e,) vector broadcast along axis k of (e, e, e).
    shape = [(e, 1, 1), (1, e, 1), (1, 1, e)]
    gm = [[(q[i, k] + (apothem if i == k else 0.0)).reshape(shape[k]) for k in range(3)] for i in range(3)]
    c0 = [gm[1][(k + 1) % 3] * gm[2][(k + 2) % 3] - gm[1][(k + 2) % 3] * gm[2][(k + 1) % 3] for k in range(3)]
    c1 = [gm[2][(k + 1) % 3] * gm[0][(k + 2) % 3] - gm[2][(k + 2) % 3] * gm[0][(k + 1) % 3] for k in range(3)]
    c2 = [gm[0][(k + 1) % 3] * gm[1][(k + 2) % 3] - gm[0][(k + 2) % 3] * gm[1][(k + 1) % 3] for k in range(3)]
    det = (gm[0][0] * c0[0] + gm[0][1] * c0[1] + gm[0][2] * c0[2]).ravel()
    lam_num = np.stack([np.broadcast_to(c0[k] + c1[k] + c2[k], (e, e, e)).ravel() for k in range(3)], axis=1)  # det * lambda
    scale = np.max(np.abs(lam_num), axis=1)
    rel = lam_num / np.where(scale > 0, scale, 1.0)[:, None]
    # A (near-)singular G whose adj(G) 1 is not of mixed sign might be a facet whose plane is
    # undetermined: not general position. Mixed signs exclude a facet whatever det's sign.
    singular = np.abs(det) <= TIE * np.max(np.abs(det))
    mixed = np.any(rel > TIE, axis=1) & np.any(rel < -TIE, axis=1)
    if np.any(singular & ~mixed):
        return None
    rel = rel * np.sign(det)[:, None]
    strict = np.all(rel > TIE, axis=1)
    if np.any(np.all(rel > -TIE, axis=1) & ~strict):
        return None
    lam = lam_num[strict] / det[strict, None]  # (F1, 3), facet planes y . x = 1
    y_eee = np.einsum("fk,kfc->fkc", lam, nu[jj[:, strict]]).reshape(-1, 6)
    h_eee = np.ones(y_eee.shape[0])
    pyramid = side**3 * float(np.sum(np.abs(det[strict])))

    # PEV: polygon i whole, edge t of polygon j, vertex m of polygon k; unknowns z = (lambda_j, y_k)
    pi, pj, pk = _PERMS.T  # (6,)
    col_i = np.concatenate([q[pi, pj][:, :, None], np.broadcast_to(alpha[pi, pk][:, None, :], (6, e, 2))], axis=2)
    col_j = np.concatenate([(q[pj, pj] + apothem)[:, :, None], np.broadcast_to(alpha[pj, pk][:, None, :], (6, e, 2))], axis=2)
    col_k = np.concatenate(
        [np.broadcast_to(q[pk, pj][:, :, None, None], (6, e, e, 1)),
         np.broadcast_to((alpha[pk, pk][:, None, :] + r)[:, None, :, :], (6, e, e, 2))],
        axis=3,
    )  # (6, e_t, e_m, 3)
    z = _cross((col_i - col_j)[:, :, None, :], col_i[:, :, None, :] - col_k)  # (6, e_t, e_m, 3)
    h = np.einsum("ptmc,ptc->ptm", z, col_i)  # = det[col_i, col_j, col_k]
    sgn = np.where(h < 0, -1.0, 1.0)
    z = z * sgn[..., None]
    h = h * sgn
    zn = np.sqrt(np.einsum("ptmc,ptmc->ptm", z, z))
    ok = zn > 0
    zn = np.where(ok, zn, 1.0)
    v = z[..., 1:]
    marg = np.stack(
        [
            z[..., 0] / zn,
            np.einsum("ptmc,mc->ptm", v, back) / (zn * side),
            np.einsum("ptmc,mc->ptm", v, ahead) / (zn * side),
            h / (zn * reach),
        ],
        axis=-1,
    )
    strict = ok & np.all(marg > TIE, axis=-1)
    if np.any(np.all(marg > -TIE, axis=-1) & ~strict):
        return None
    ps, ts, _ = np.nonzero(strict)
    zs = z[strict]
    y_pev = np.zeros((zs.shape[0], 3, 2))
    rows = np.arange(zs.shape[0])
    y_pev[rows, pj[ps]] = zs[:, :1] * nu[ts]
    y_pev[rows, pk[ps]] = zs[:, 1:]
    h_pev = h[strict]
    pyramid += area2 * side * float(np.sum(h_pev))

    # PP: polygons i and j whole, polygon k strictly below the plane
    y_pp, h_pp = [], []
    for i, j, k in _PAIRS:
        d = alpha[i, k] - alpha[j, k]
        v2 = np.array([-d[1], d[0]])
        hh = float(v2 @ alpha[i, k])  # = det[alpha_i^(k), alpha_j^(k)]
        if hh < 0:
            v2, hh = -v2, -hh
        vn = float(np.hypot(v2[0], v2[1]))
        gap = hh - (float(v2 @ alpha[k, k]) + float(np.max(r @ v2)))
        if vn == 0.0 or abs(gap) <= TIE * vn * reach or hh <= TIE * vn * reach:
            return None
        if gap > 0:
            y = np.zeros((3, 2))
            y[k] = v2
            y_pp.append(y.reshape(6))
            h_pp.append(hh)
            pyramid += area2**2 * hh

    ys = np.concatenate([y_eee, y_pev.reshape(-1, 6), np.array(y_pp).reshape(-1, 6)])
    hs = np.concatenate([h_eee, h_pev, np.array(h_pp)])
    if ys.shape[0] == 0:
        return None  # cannot happen for a full-dimensional hull: be safe, use qhull
    u = np.linalg.solve(basis.T, ys.T)  # (6, F) wrench-space normals
    dist = (hs + ys @ gamma) / np.sqrt(np.einsum("df,df->f", u, u))  # the origin's signed distance inside
    eps = float(np.min(dist))
    volume = det_basis * pyramid / 720.0
    return (eps if eps > tolerance else 0.0), volume
