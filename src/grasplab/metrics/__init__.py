"""grasplab.metrics: the twelve grasp-quality metrics of goins-2016 Table 1, pure functions over arrays.

Imports only numpy and scipy (and joblib, for worker processes); knows nothing of hands or
simulators. Definitions, units, ranges and sources: docs/metrics.md.

Front door:

* :func:`wrench_space` / :func:`wrench_space_batch` — Ferrari–Canny epsilon, wrench-space volume
  and force closure of an L1 grasp wrench space.
* :class:`GraspContacts`, :class:`ObjectGeometry`, :class:`EnergySamples` — the checked inputs.
* :func:`compute_metrics` / :func:`compute_metrics_batch` — all twelve metrics.
* :func:`robust_metrics`, :func:`robust_from_contacts` — mean and std under perturbation.
"""

from grasplab.metrics.compute import GraspMetrics, MetricsConfig, MetricsTable, compute_metrics, compute_metrics_batch
from grasplab.metrics.energy import grasp_energy
from grasplab.metrics.inputs import PALM, EnergySamples, GraspContacts, ObjectGeometry
from grasplab.metrics.kinematic import (
    equilateralness,
    finger_extension,
    finger_flexion,
    finger_limit,
    finger_spread,
    grasp_volume,
    morales_finger_limit,
    parallel_symmetry,
    perpendicular_symmetry,
    polygon_equilateralness,
    skewness,
    volume_enclosed,
)
from grasplab.metrics.names import METRIC_NAMES, METRICS, MetricInfo, metric_info
from grasplab.metrics.robust import (
    PerturbationModel,
    Perturbations,
    RobustMetrics,
    perturb_pose,
    robust_column_names,
    robust_from_contacts,
    robust_metrics,
    sample_perturbations,
    summarize,
)
from grasplab.metrics.wrench import WrenchSpace, WrenchSpaceBatch, contact_wrenches, wrench_space, wrench_space_batch

__all__ = [
    "METRIC_NAMES",
    "METRICS",
    "MetricInfo",
    "metric_info",
    "PALM",
    "GraspContacts",
    "ObjectGeometry",
    "EnergySamples",
    "MetricsConfig",
    "GraspMetrics",
    "MetricsTable",
    "compute_metrics",
    "compute_metrics_batch",
    "WrenchSpace",
    "WrenchSpaceBatch",
    "contact_wrenches",
    "wrench_space",
    "wrench_space_batch",
    "equilateralness",
    "polygon_equilateralness",
    "grasp_volume",
    "finger_flexion",
    "finger_extension",
    "finger_limit",
    "morales_finger_limit",
    "finger_spread",
    "parallel_symmetry",
    "perpendicular_symmetry",
    "volume_enclosed",
    "skewness",
    "grasp_energy",
    "PerturbationModel",
    "Perturbations",
    "RobustMetrics",
    "sample_perturbations",
    "perturb_pose",
    "summarize",
    "robust_metrics",
    "robust_from_contacts",
    "robust_column_names",
]
