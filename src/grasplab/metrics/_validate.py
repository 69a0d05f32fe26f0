"""Array checks shared by the metric modules: shapes, finiteness, unit vectors, rotations.

Every check raises :class:`grasplab.errors.MetricsError` with the argument's name, what was
wrong and what is valid. Checks return float64 copies flagged read-only, so that the frozen
dataclasses built from them cannot be changed behind their back. Scalar checks are
:mod:`grasplab.util`'s (``check_real``, ``check_count``) with ``error=MetricsError``.
"""

from __future__ import annotations

import numpy as np

from grasplab.errors import MetricsError
from grasplab.util import frozen


def float_array(name: str, value: object, shape: tuple[int | None, ...]) -> np.ndarray:
    """``value`` as a finite float64 array of the given shape (``None`` = any length).

    Args:
        name: argument name used in the error message.
        value: anything ``np.asarray`` accepts.
        shape: expected shape; ``None`` entries match any length.

    Returns:
        A read-only float64 copy.

    Raises:
        MetricsError: wrong number of dimensions, wrong length, or a NaN/inf entry.
    """
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MetricsError(f"{name}: not a numeric array ({exc})") from None
    if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise MetricsError(f"{name}: expected shape {want}, got {a.shape}")
    if a.size and not np.isfinite(a).all():
        bad = np.argwhere(~np.isfinite(a))[0]
        raise MetricsError(f"{name}: entry {tuple(int(i) for i in bad)} is {a[tuple(bad)]}; all entries must be finite")
    return frozen(a)


def int_array(name: str, value: object, n: int, low: int, high: int) -> np.ndarray:
    """``value`` as an (n,) int64 array with entries in [low, high).

    Raises:
        MetricsError: wrong shape, non-integer entries, or entries out of range.
    """
    try:
        raw = np.asarray(value)
        a = raw.astype(np.int64)
    except (TypeError, ValueError) as exc:
        raise MetricsError(f"{name}: not an integer array ({exc})") from None
    if a.shape != (n,):
        raise MetricsError(f"{name}: expected shape ({n},), got {a.shape}")
    if raw.dtype.kind == "f" and not np.array_equal(raw, a):
        raise MetricsError(f"{name}: entries must be integers")
    if n and (a.min() < low or a.max() >= high):
        raise MetricsError(f"{name}: entries must lie in [{low}, {high - 1}], got range [{a.min()}, {a.max()}]")
    return frozen(a.copy())


def unit_rows(name: str, a: np.ndarray) -> np.ndarray:
    """Rows of an (n, 3) array scaled to unit length.

    Raises:
        MetricsError: a row of (near) zero length, which has no direction.
    """
    norms = np.linalg.norm(a, axis=-1, keepdims=True)
    if a.size and norms.min() < 1e-12:
        i = int(np.argmin(norms.reshape(-1)))
        raise MetricsError(f"{name}: row {i} has zero length; a normal must be a direction")
    return frozen(a / norms)


def rotation(name: str, value: object) -> np.ndarray:
    """A (3, 3) rotation matrix (orthonormal columns, determinant +1).

    Raises:
        MetricsError: wrong shape, not orthonormal within 1e-6, or a reflection.
    """
    r = float_array(name, value, (3, 3))
    if np.abs(r.T @ r - np.eye(3)).max() > 1e-6 or np.linalg.det(r) < 0:
        raise MetricsError(f"{name}: columns must be orthonormal and right-handed (a rotation matrix)")
    return r
