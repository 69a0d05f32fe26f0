"""Rigid transforms with unit quaternions in MuJoCo's order (w, x, y, z).

The one convention of grasplab: a quaternion is ``(w, x, y, z)``, scalar first, as MuJoCo
stores ``body_quat``, ``xquat`` and ``mocap_quat``; a pose is a position (3,) [m] and such a
unit quaternion; ``quat_mul(a, b)`` applies ``b`` first, then ``a`` (Hamilton product), and a
rotation matrix's columns are the rotated frame's axes.

The quaternion maths is scipy's :class:`scipy.spatial.transform.Rotation`, which stores
quaternions scalar-last (x, y, z, w) by default; every conversion here passes
``scalar_first=True`` explicitly, so no quaternion in scalar-last order leaves this module.
Rotation normalises what it is given, so the functions take any nonzero quaternion and return
unit ones. No MuJoCo here, so that every layer (metrics included) can use it.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from grasplab.errors import GeometryError

__all__ = [
    "quat_normalize",
    "quat_mul",
    "quat_conj",
    "quat_to_mat",
    "mat_to_quat",
    "quat_from_axis_angle",
    "quat_rotate",
    "compose",
    "invert",
    "quat_angle",
]


def quat_normalize(q: np.ndarray) -> np.ndarray:
    """Return ``q / |q|``.

    Args:
        q: (4,) or (n, 4) float, w-x-y-z.

    Raises:
        GeometryError: a quaternion has zero or non-finite norm.
    """
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if not np.all(np.isfinite(n)) or np.any(n < 1e-12):
        raise GeometryError(f"quaternion {q.tolist()} has zero or non-finite norm; expected w, x, y, z")
    return q / n


def _rotation(q: np.ndarray) -> Rotation:
    """scipy's rotation of w-x-y-z quaternion(s) (..., 4)."""
    return Rotation.from_quat(quat_normalize(q), scalar_first=True)


def _wxyz(r: Rotation) -> np.ndarray:
    """The w-x-y-z quaternion(s) of a rotation, sign as composed (not made canonical)."""
    return r.as_quat(canonical=False, scalar_first=True)


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product ``a * b`` of unit quaternions (apply ``b`` first, then ``a``).

    Args:
        a, b: (..., 4) float, w-x-y-z (broadcast against each other).

    Returns:
        (..., 4) float, unit.
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    return _wxyz(_rotation(a) * _rotation(b))


def quat_conj(q: np.ndarray) -> np.ndarray:
    """Inverse rotation (the conjugate of a unit quaternion). q: (..., 4) w-x-y-z; unit out."""
    return _wxyz(_rotation(q).inv())


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion.

    Args:
        q: (4,) float, w-x-y-z.

    Returns:
        (3, 3) float; columns are the rotated frame's axes.
    """
    return _rotation(q).as_matrix()


def mat_to_quat(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (w >= 0) of a rotation matrix.

    Args:
        r: (3, 3) float, a proper rotation.

    Returns:
        (4,) float, w-x-y-z.
    """
    q = _wxyz(Rotation.from_matrix(np.array(r, dtype=float)))
    return q if q[0] >= 0 else -q


def quat_from_axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Quaternion (4,) w-x-y-z rotating by ``angle`` [rad] about ``axis`` (3,), any length > 0."""
    axis = np.asarray(axis, dtype=float)
    n = np.linalg.norm(axis)
    if n < 1e-12:
        raise GeometryError("rotation axis has zero length")
    return _wxyz(Rotation.from_rotvec(axis / n * float(angle)))


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` (3,) or (n, 3) by the unit quaternion ``q`` (4,)."""
    return _rotation(q).apply(np.array(v, dtype=float))  # a copy: scipy refuses read-only arrays


def compose(p1, q1, p2, q2):
    """Pose product ``T1 * T2``: ``T2`` expressed in frame 1, then frame 1 in the world.

    Args:
        p1, p2: (3,) float, metres.
        q1, q2: (4,) float, w-x-y-z.

    Returns:
        (p, q): (3,) metres and (4,) w-x-y-z.
    """
    r1 = _rotation(q1)
    p = np.asarray(p1, dtype=float) + r1.apply(np.array(p2, dtype=float))
    return p, _wxyz(r1 * _rotation(q2))


def invert(p, q):
    """Inverse pose: returns (p', q') with ``T * T' = I``. p: (3,) m, q: (4,) w-x-y-z."""
    ri = _rotation(q).inv()
    return -ri.apply(np.array(p, dtype=float)), _wxyz(ri)


def quat_angle(q1, q2) -> float:
    """Rotation angle [rad, 0..pi] between two orientations (4,) w-x-y-z."""
    return float((_rotation(q1).inv() * _rotation(q2)).magnitude())
