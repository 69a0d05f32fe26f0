"""Read-only arrays: the frozen dataclasses at layer boundaries hold arrays nobody can edit."""

import numpy as np


def frozen(a: np.ndarray) -> np.ndarray:
    """Flag ``a`` read-only and return it (no copy: the caller gives up write access)."""
    a.setflags(write=False)
    return a


def readonly(value, dtype=float) -> np.ndarray:
    """A read-only copy of ``value`` as an array of ``dtype`` (the caller's array stays writable)."""
    return frozen(np.array(value, dtype=dtype))
