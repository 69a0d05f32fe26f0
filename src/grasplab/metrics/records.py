"""The records of the metrics layer: its parameters and its results.

* :class:`MetricsConfig` — the metric parameters (friction, cone edges, torque scale, ...).
* :class:`GraspMetrics` — the twelve Table 1 metrics of one grasp, one field per column of
  ``METRIC_NAMES`` (in that order), a reason for every NaN, and the volume-fallback flag.
* :class:`MetricsTable` — the same for g grasps, row-aligned with the input.

:mod:`grasplab.metrics.compute` fills them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from grasplab.errors import MetricsError
from grasplab.metrics.energy import GRASPIT_ALIGNMENT_WEIGHT, GRASPIT_LENGTH_UNIT
from grasplab.metrics.names import METRIC_NAMES
from grasplab.util import check_count, check_real

__all__ = ["MetricsConfig", "GraspMetrics", "MetricsTable"]

NAN = float("nan")


@dataclass(frozen=True)
class MetricsConfig:
    """Parameters of the metrics (defaults are grasplab's documented choices).

    Attributes:
        friction: Coulomb friction coefficient of the contacts, >= 0 (default 0.5, Dex-Net's).
        edges: friction-cone edges (default 8).
        torque_scale: metres, > 0, or None for the object's ``max_radius`` (GraspIt!).
        hand_axis: which palm-frame column is the hand's principal axis for skewness (default 1,
            the thumb-finger opposition axis y of grasplab's hand frame).
        eta: finger-limit flexion threshold in [0, 1) (default 0.5).
        lam: finger-limit ramp width > 0 (default 0.5).
        energy_length_unit: metres per energy distance unit (default 1e-3, GraspIt!'s mm).
        energy_alignment_weight: weight of the energy's misalignment term (default 50).
    """

    friction: float = 0.5
    edges: int = 8
    torque_scale: float | None = None
    hand_axis: int = 1
    eta: float = 0.5
    lam: float = 0.5
    energy_length_unit: float = GRASPIT_LENGTH_UNIT
    energy_alignment_weight: float = GRASPIT_ALIGNMENT_WEIGHT

    def __post_init__(self) -> None:
        check_real(self.friction, "MetricsConfig.friction", low=0.0, error=MetricsError)
        check_count(self.edges, "MetricsConfig.edges", 3, error=MetricsError)
        if self.torque_scale is not None:
            check_real(self.torque_scale, "MetricsConfig.torque_scale", low=0.0, closed="neither", error=MetricsError)
        if self.hand_axis not in (0, 1, 2) or isinstance(self.hand_axis, bool):
            raise MetricsError(f"MetricsConfig.hand_axis: expected 0, 1 or 2 (a palm-frame column), got {self.hand_axis!r}")
        check_real(self.eta, "MetricsConfig.eta", low=0.0, high=1.0, closed="left", error=MetricsError)
        check_real(self.lam, "MetricsConfig.lam", low=0.0, closed="neither", error=MetricsError)
        check_real(self.energy_length_unit, "MetricsConfig.energy_length_unit", low=0.0, closed="neither",
                   error=MetricsError)
        check_real(self.energy_alignment_weight, "MetricsConfig.energy_alignment_weight", low=0.0, error=MetricsError)


@dataclass(frozen=True)
class GraspMetrics:
    """The twelve Table 1 metrics of one grasp (units and ranges in docs/metrics.md).

    Fields follow ``METRIC_NAMES`` in order; NaN means "not computable for this grasp" and is
    explained in ``reason``.

    Attributes:
        equilateralness: [0, 1].
        grasp_volume: cm^3, [0, 669] for the BarrettHand.
        finger_extension: [0, 1].
        finger_spread: [0, 1].
        finger_limit: [0, 1].
        parallel_symmetry: [0, 0.5].
        perpendicular_symmetry: [0.5, 1].
        volume_enclosed: [0, 1].
        skewness: degrees, [0, 180].
        epsilon: >= 0 (wrench units).
        wrench_volume: >= 0 (wrench units^6).
        grasp_energy: >= 0.
        reason: "" when every value is defined, else "; "-joined "metric: why" items (or one
            grasp-level reason such as "no contacts").
        volume_fallback: True when the volume-based metrics used the object's convex hull.
        force_closure: whether the wrench space contains the origin strictly (epsilon > 0).
    """

    equilateralness: float
    grasp_volume: float
    finger_extension: float
    finger_spread: float
    finger_limit: float
    parallel_symmetry: float
    perpendicular_symmetry: float
    volume_enclosed: float
    skewness: float
    epsilon: float
    wrench_volume: float
    grasp_energy: float
    reason: str = ""
    volume_fallback: bool = False
    force_closure: bool = False

    def __post_init__(self) -> None:
        for name in METRIC_NAMES:
            v = getattr(self, name)
            if not isinstance(v, float):
                object.__setattr__(self, name, float(v))
        vals = self.values
        if np.isinf(vals).any():
            raise MetricsError(f"GraspMetrics: infinite value in {METRIC_NAMES[int(np.argmax(np.isinf(vals)))]}")
        if np.isnan(vals).any() and not self.reason:
            raise MetricsError("GraspMetrics: a NaN metric needs a reason")

    @property
    def values(self) -> np.ndarray:
        """(12,) float array aligned with ``METRIC_NAMES``."""
        return np.array([getattr(self, n) for n in METRIC_NAMES], dtype=np.float64)

    @classmethod
    def nan(cls, reason: str, volume_fallback: bool = False) -> "GraspMetrics":
        """All twelve metrics NaN, e.g. for a grasp without contacts or an infeasible pose.

        Args:
            reason: why (non-empty), e.g. "no contacts" or "infeasible: palm inside the object".
        """
        if not reason:
            raise MetricsError("GraspMetrics.nan: reason must not be empty")
        return cls(*([NAN] * len(METRIC_NAMES)), reason=reason, volume_fallback=volume_fallback)

    @classmethod
    def from_values(cls, values: np.ndarray, reason: str = "", volume_fallback: bool = False) -> "GraspMetrics":
        """Build from a (12,) array aligned with ``METRIC_NAMES``."""
        v = np.asarray(values, dtype=np.float64)
        if v.shape != (len(METRIC_NAMES),):
            raise MetricsError(f"GraspMetrics.from_values: expected shape ({len(METRIC_NAMES)},), got {v.shape}")
        return cls(*[float(x) for x in v], reason=reason, volume_fallback=volume_fallback, force_closure=bool(v[9] > 0))


# The dataclass fields must mirror METRIC_NAMES: a renamed column fails at import, not in a table.
if tuple(f.name for f in fields(GraspMetrics))[: len(METRIC_NAMES)] != METRIC_NAMES:  # pragma: no cover
    raise ImportError("GraspMetrics fields no longer match METRIC_NAMES; update both together")


@dataclass(frozen=True)
class MetricsTable:
    """The metrics of g grasps, row-aligned with the input sequence.

    Attributes:
        values: (g, 12) float, columns ``METRIC_NAMES``; NaN where not computable.
        reason: g strings, "" for a fully defined row.
        volume_fallback: (g,) bool.
        force_closure: (g,) bool.
        n_failed: rows that are all NaN (no contacts, invalid input, infeasible).
    """

    values: np.ndarray
    reason: tuple[str, ...]
    volume_fallback: np.ndarray
    force_closure: np.ndarray
    n_failed: int

    def __post_init__(self) -> None:
        g = self.values.shape[0]
        if self.values.shape != (g, len(METRIC_NAMES)) or len(self.reason) != g:
            raise MetricsError(f"MetricsTable: values must be (g, {len(METRIC_NAMES)}) with g reasons")
        if self.volume_fallback.shape != (g,) or self.force_closure.shape != (g,):
            raise MetricsError("MetricsTable: volume_fallback and force_closure must have shape (g,)")

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def column(self, name: str) -> np.ndarray:
        """(g,) values of one metric column.

        Raises:
            KeyError: naming the valid metric names.
        """
        if name not in METRIC_NAMES:
            raise KeyError(f"unknown metric {name!r}; valid: {', '.join(METRIC_NAMES)}")
        return self.values[:, METRIC_NAMES.index(name)]

    def row(self, i: int) -> GraspMetrics:
        """Row i as a :class:`GraspMetrics`."""
        return GraspMetrics(*(float(x) for x in self.values[i]), reason=self.reason[i],
                            volume_fallback=bool(self.volume_fallback[i]), force_closure=bool(self.force_closure[i]))
