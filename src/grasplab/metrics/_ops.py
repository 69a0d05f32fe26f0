"""Small array operations the metric modules share.

They are written out elementwise instead of calling BLAS, and row means add left to right, so
that a grasp's value never depends on which or how many grasps share its call (BLAS and
``np.sum``'s pairwise order both would): a scalar metric is its batched form applied to one
grasp, with the same bits as that grasp's row of any batch.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TINY", "cross", "dot", "row_mean"]

#: Relative length below which two points coincide (a triangle side, a prism height).
TINY = 1e-9


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis of broadcastable (..., 3) arrays.

    The same result as ``np.cross`` without its axis juggling, which dominates for the small
    arrays of one grasp.
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis of broadcastable (..., 3) arrays, in the order np.linalg.norm sums."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def row_mean(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(b,) mean of each row's masked entries of x (b, n); NaN for a row without any.

    Summed column by column, i.e. left to right: np.mean's order for rows of fewer than eight
    entries, and the padding (zeros) cannot change a row's sum.
    """
    total = np.zeros(x.shape[0])
    for j in range(x.shape[1]):
        total += np.where(mask[:, j], x[:, j], 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return total / np.count_nonzero(mask, axis=1)
