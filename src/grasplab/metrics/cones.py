"""Friction cones to primitive wrenches: the points of the L1 grasp wrench space.

Each point contact with friction coefficient ``mu`` is a friction cone discretised into
``edges`` forces

    f_ij = n_i + mu * (cos(2 pi j / edges) t1_i + sin(2 pi j / edges) t2_i),   j = 0 .. edges-1

(unit normal component, so the sum of the normal force magnitudes is bounded by 1), a
frictionless contact (``mu = 0``) is its normal force alone, and each force f acting at point p
gives the wrench ``w = (f, (p - c) x f / torque_scale)`` about the object's centre of mass c.

The tangent directions t1, t2 of each cone are built from the scene itself (the component of
``p - c`` perpendicular to the normal; failing that, of ``p`` minus the contacts' centroid;
failing that, a world axis), so a rigid motion of the whole scene (points, normals and centre
moved together) moves the discretised cones with it and leaves epsilon and volume unchanged.

Inputs are checked arrays (:mod:`grasplab.metrics.wrench` checks the public arguments).
"""

from __future__ import annotations

import numpy as np

from grasplab.metrics._ops import cross

__all__ = ["tangent_basis", "primitive_wrenches", "grasp_wrenches"]


def tangent_basis(normals: np.ndarray, arm: np.ndarray, alt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scene-equivariant tangent directions of each contact.

    Args:
        normals: (k, 3) unit normals.
        arm: (k, 3) first reference direction (contact point minus centre of mass).
        alt: (k, 3) second reference (contact point minus the contacts' centroid).

    Returns:
        t1, t2: (k, 3) unit vectors with (t1, t2, n) right-handed and orthonormal.
    """
    scale = np.maximum(np.maximum(np.linalg.norm(arm, axis=1), np.linalg.norm(alt, axis=1)), 1e-300)
    t = arm - np.sum(arm * normals, axis=1, keepdims=True) * normals
    bad = np.linalg.norm(t, axis=1) <= 1e-6 * scale
    if bad.any():
        t_alt = alt - np.sum(alt * normals, axis=1, keepdims=True) * normals
        t[bad] = t_alt[bad]
        bad = np.linalg.norm(t, axis=1) <= 1e-6 * scale
        if bad.any():
            # No scene direction off the normal (e.g. two antipodal contacts through the centre):
            # fall back to the world axis least aligned with the normal.
            nb = normals[bad]
            axis = np.eye(3)[np.argmin(np.abs(nb), axis=1)]
            t[bad] = axis - np.sum(axis * nb, axis=1, keepdims=True) * nb
    t1 = t / np.linalg.norm(t, axis=1, keepdims=True)
    t2 = cross(normals, t1)
    return t1, t2


def primitive_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    mu: np.ndarray,
    centers: np.ndarray,
    scales: np.ndarray,
    centroids: np.ndarray,
    edges: int,
    forces_only: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """All contacts' cone-edge wrenches, vectorised over contacts (of one or many grasps).

    Args:
        points, normals, centers, centroids: (k, 3); normals unit, into the object.
        mu: (k,) friction coefficients >= 0.
        scales: (k,) torque scales > 0.
        edges: cone edges per frictional contact.
        forces_only: return forces only (d = 3) instead of wrenches (d = 6).

    Returns:
        wrenches: (k, e, d) with e = edges if any mu > 0 else 1.
        keep: (k, e) bool, False for the duplicate edges of frictionless contacts.
    """
    k = points.shape[0]
    if k == 0 or not np.any(mu > 0):
        forces = normals[:, None, :]
        keep = np.ones((k, 1), dtype=bool)
    else:
        t1, t2 = tangent_basis(normals, points - centers, points - centroids)
        theta = 2.0 * np.pi * np.arange(edges) / edges
        ring = np.cos(theta)[None, :, None] * t1[:, None, :] + np.sin(theta)[None, :, None] * t2[:, None, :]
        forces = normals[:, None, :] + mu[:, None, None] * ring
        keep = np.ones((k, edges), dtype=bool)
        keep[mu <= 0, 1:] = False
    if forces_only:
        return forces, keep
    arm = (points - centers)[:, None, :]
    torques = cross(arm, forces) / scales[:, None, None]
    return np.concatenate([forces, torques], axis=2), keep


def grasp_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    mu: np.ndarray,
    centers: np.ndarray,
    scales: np.ndarray,
    counts: np.ndarray,
    edges: int,
    forces_only: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """The cone-edge wrenches of b grasps whose k contacts lie end to end.

    Args:
        points, normals, centers: (k, 3) per contact; normals unit, into the object.
        mu, scales: (k,) per contact.
        counts: (b,) int, the contacts of each grasp in order (summing to k).
        edges, forces_only: as :func:`primitive_wrenches`.

    Returns:
        wrenches (k, e, d) and keep (k, e), as :func:`primitive_wrenches`.
    """
    b = counts.shape[0]
    gid = np.repeat(np.arange(b), counts)
    sums = np.zeros((b, 3))
    np.add.at(sums, gid, points)
    centroids = (sums / np.maximum(counts, 1)[:, None])[gid]
    return primitive_wrenches(points, normals, mu, centers, scales, centroids, edges, forces_only)
