"""Points on the inner surfaces of the closed hand: the contact-energy samples.

Per geom of the palm and of the links the closing joints move: 5 points along a capsule's (or
a side-on cylinder's) axis, a 3 x 3 grid on a box face, a disc of 7 on a face-on cylinder, one
point on a sphere; each with the outward hand normal there. The inner side is the closing
direction of the joint that moves the link most directly (``HandIndex.own_joint``), and the
approach direction (+z of the hand) for the palm.
"""

from __future__ import annotations

import mujoco
import numpy as np

from grasplab.sim.autograsp.index import HandIndex

__all__ = ["hand_surface_samples"]

_CAPSULE = int(mujoco.mjtGeom.mjGEOM_CAPSULE)
_CYLINDER = int(mujoco.mjtGeom.mjGEOM_CYLINDER)
_BOX = int(mujoco.mjtGeom.mjGEOM_BOX)
_SPHERE = int(mujoco.mjtGeom.mjGEOM_SPHERE)


def _inner_direction(d: mujoco.MjData, ix: HandIndex, gi: int, centre: np.ndarray, approach: np.ndarray):
    """(B, 3) direction the inner side of geom ``gi`` faces (not unit): its own joint's motion
    at the geom centre (hinge: axis x lever; slide: the axis), the approach for the palm."""
    j = ix.own_joint[gi]
    if j < 0:
        return approach.copy()
    jid = ix.joint_ids[:, j]
    ax = d.xaxis[jid]
    return np.cross(ax, centre - d.xanchor[jid]) if ix.hinge[j] else ax.copy()


def hand_surface_samples(d: mujoco.MjData, ix: HandIndex) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Inner-surface points of every hand copy at the current kinematics.

    Returns:
        (B, k, 3) points [m] and (B, k, 3) unit outward normals, object frame; (None, None)
        for a hand with no sampled geom.
    """
    B = ix.batch
    approach = d.xmat[ix.root_body].reshape(B, 3, 3)[:, :, 2]  # (B, 3)
    P, N = [], []
    for gi in range(ix.n_geoms):
        if ix.own_joint[gi] < 0 and not ix.geom_is_root[gi]:
            continue  # e.g. the BarrettHand's knuckles: no closing joint moves them
        gid = ix.hand_geoms[:, gi]
        c = d.geom_xpos[gid]  # (B, 3)
        rot = d.geom_xmat[gid].reshape(B, 3, 3)
        n = _inner_direction(d, ix, gi, c, approach)
        t = int(ix.geom_type[gi])
        size = ix.geom_size[gi]
        z = rot[:, :, 2]
        nz = np.einsum("bi,bi->b", n, z)
        nn0 = np.linalg.norm(n, axis=1)
        if t == _CAPSULE or (t == _CYLINDER and np.all(np.abs(nz) <= 0.7 * nn0)):
            n = n - nz[:, None] * z
            n = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
            s = np.linspace(-0.8, 0.8, 5)[None, :, None] * size[1] * z[:, None, :]
            P.append(c[:, None, :] + s + size[0] * n[:, None, :])
            N.append(np.repeat(n[:, None, :], 5, axis=1))
        elif t == _CYLINDER:
            n = z * np.where(nz >= 0, 1.0, -1.0)[:, None]
            x, y = rot[:, :, 0], rot[:, :, 1]
            ang = np.concatenate([[0.0], np.linspace(0, 2 * np.pi, 7)[:-1]])
            rad = np.concatenate([[0.0], np.full(6, 0.6 * size[0])])
            ring = (rad * np.cos(ang))[None, :, None] * x[:, None, :] + (rad * np.sin(ang))[None, :, None] * y[:, None, :]
            P.append(c[:, None, :] + size[1] * n[:, None, :] + ring)
            N.append(np.repeat(n[:, None, :], 7, axis=1))
        elif t == _BOX:
            loc = np.einsum("bij,bi->bj", rot, n)
            kk = int(np.argmax(np.abs(loc[0])))
            nf = rot[:, :, kk] * np.sign(loc[:, kk])[:, None]
            a, bb = [i for i in range(3) if i != kk]
            u = np.linspace(-0.7, 0.7, 3)
            grid = (u[:, None, None, None] * size[a] * rot[None, :, :, a]
                    + u[None, :, None, None] * size[bb] * rot[None, :, :, bb])  # (3, 3, B, 3)
            grid = grid.reshape(9, B, 3).transpose(1, 0, 2)
            P.append(c[:, None, :] + size[kk] * nf[:, None, :] + grid)
            N.append(np.repeat(nf[:, None, :], 9, axis=1))
        elif t == _SPHERE:
            n = n / np.maximum(nn0[:, None], 1e-12)
            P.append((c + size[0] * n)[:, None, :])
            N.append(n[:, None, :])
    if not P:
        return None, None
    return np.concatenate(P, axis=1), np.concatenate(N, axis=1)
