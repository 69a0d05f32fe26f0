"""What the figure modules share: input checks, axis limits and the mean ± SE band."""

from collections.abc import Sequence

import numpy as np

from grasplab.errors import ReportError
from grasplab.metrics.names import METRICS

#: Display labels of the metrics (``grasp_energy`` -> its label in goins-2016 Table 1).
METRIC_LABELS: dict[str, str] = {m.name: m.label for m in METRICS}


def as_array(name: str, a: object, ndim: int, shape: tuple[int | None, ...] | None = None) -> np.ndarray:
    """``a`` as a float array of ``ndim`` dimensions (and ``shape`` where given), else ReportError."""
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ReportError(f"{name}: expected numbers, got {type(a).__name__} ({exc})") from exc
    if arr.ndim != ndim or (shape is not None and any(w is not None and w != s for w, s in zip(shape, arr.shape))):
        want = "(" + ", ".join("?" if w is None else str(w) for w in (shape or (None,) * ndim)) + ")"
        raise ReportError(f"{name}: expected shape {want}, got {arr.shape}")
    return arr


def require_nonempty(name: str, items: Sequence[object]) -> None:
    if len(items) == 0:
        raise ReportError(f"{name}: nothing to plot (empty sequence)")


def repeats_text(counts: Sequence[int], word: str) -> str:
    """'100 splits' or '20-100 splits' for the title."""
    lo, hi = min(counts), max(counts)
    return f"{lo} {word}" if lo == hi else f"{lo}-{hi} {word}"


def auc_floor(low_ends: np.ndarray, floor: float = 0.45, margin: float = 0.02) -> float:
    """Lower limit of an AUC axis: ``floor`` (chance stays in view), lower if the data dip below.

    Args:
        low_ends: (n,) lower ends of the error bars; NaNs ignored.
        floor: the highest the limit may be.
        margin: room left under the lowest bar.
    """
    finite = np.asarray(low_ends, dtype=float)
    finite = finite[np.isfinite(finite)]
    return max(0.0, min(floor, float(finite.min()) - margin)) if finite.size else floor


def mean_band(ax, x: np.ndarray, mean: np.ndarray, se: np.ndarray, colour: str, label: str, lo=None, hi=None) -> None:
    """A mean line with a translucent ± SE band (clipped to [lo, hi] where given)."""
    low, high = mean - se, mean + se
    if lo is not None or hi is not None:
        low, high = np.clip(low, lo, hi), np.clip(high, lo, hi)
    ax.fill_between(x, low, high, color=colour, alpha=0.2, linewidth=0)
    ax.plot(x, mean, color=colour, linewidth=1.8, label=label)
