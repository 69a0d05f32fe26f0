"""Scalar checks on top of scikit-learn's ``check_scalar`` that raise the caller's layer error.

``check_scalar`` raises TypeError / ValueError; grasplab's layers raise their own subclass of
``GraspLabError`` (``error=``), with the same wording everywhere.
"""

from __future__ import annotations

import numbers

from sklearn.utils import check_scalar

from grasplab.errors import GraspLabError


def _checked(value, name, kind, error, **bounds):
    if isinstance(value, bool):  # bool is an int to Python, never a count or a size here
        raise error(f"{name} must be {kind.__name__ if isinstance(kind, type) else 'a number'}, got {value!r}")
    try:
        return check_scalar(value, name, kind, **bounds)
    except TypeError as e:  # "name must be an instance of int, not float."
        raise error(f"{str(e).rstrip('.')}: {value!r}") from None
    except ValueError as e:  # "name == 0, must be >= 1." -> "name must be >= 1, got 0"
        rule = str(e).rstrip(".").rpartition(", must be ")[2]
        raise error(f"{name} must be {rule}, got {value!r}") from None


def check_count(value, name: str, minimum: int = 0, *, error: type[GraspLabError] = GraspLabError) -> int:
    """An integer ``>= minimum``."""
    return int(_checked(value, name, numbers.Integral, error, min_val=minimum))


def check_real(value, name: str, *, low: float | None = None, high: float | None = None,
               closed: str = "both", error: type[GraspLabError] = GraspLabError) -> float:
    """A finite real number in ``[low, high]`` (``closed``: "both", "left", "right" or "neither")."""
    out = float(_checked(value, name, numbers.Real, error, min_val=low, max_val=high, include_boundaries=closed))
    if out != out or out in (float("inf"), float("-inf")):
        raise error(f"{name} must be finite, got {value!r}")
    return out


def check_fraction(value, name: str, *, error: type[GraspLabError] = GraspLabError) -> float:
    """A fraction strictly between 0 and 1."""
    return check_real(value, name, low=0.0, high=1.0, closed="neither", error=error)
