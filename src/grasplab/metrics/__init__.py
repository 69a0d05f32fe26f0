"""grasplab.metrics: the twelve grasp-quality metrics of goins-2016 Table 1, pure functions over arrays.

Imports numpy, scipy and the leaf layer :mod:`grasplab.util` (scalar checks, read-only arrays,
thread and worker-process maps); knows nothing of hands or simulators. Definitions, units, ranges and sources: docs/metrics.md.
Each formula is written once, over many grasps; the function of one grasp applies it to one.

Front door:

* :func:`compute_metrics_batch` / :func:`compute_metrics` — all twelve metrics of many grasps
  or of one, as a :class:`MetricsTable` / :class:`GraspMetrics`, with :class:`MetricsConfig`.
* :class:`GraspContacts`, :class:`ObjectGeometry`, :class:`EnergySamples` — the checked inputs.
* :func:`wrench_space` / :func:`wrench_space_batch` — Ferrari–Canny epsilon, wrench-space volume
  and force closure of an L1 grasp wrench space.
* the single metrics of one grasp: :func:`equilateralness`, :func:`grasp_volume`,
  :func:`finger_extension`, ... (modules :mod:`~grasplab.metrics.fingers`,
  :mod:`~grasplab.metrics.polygon`, :mod:`~grasplab.metrics.symmetry`,
  :mod:`~grasplab.metrics.energy`, where their ``*_many`` forms live).
* :func:`robust_metrics`, :func:`robust_from_contacts` — mean and std under perturbation.
"""

from grasplab.metrics.compute import compute_metrics, compute_metrics_batch
from grasplab.metrics.energy import grasp_energy
from grasplab.metrics.fingers import finger_extension, finger_flexion, finger_limit, finger_spread, morales_finger_limit
from grasplab.metrics.inputs import PALM, EnergySamples, GraspContacts, ObjectGeometry
from grasplab.metrics.names import METRIC_NAMES, METRICS, MetricInfo, metric_info
from grasplab.metrics.polygon import equilateralness, grasp_volume, polygon_equilateralness, volume_enclosed
from grasplab.metrics.records import GraspMetrics, MetricsConfig, MetricsTable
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
from grasplab.metrics.symmetry import parallel_symmetry, perpendicular_symmetry, skewness
from grasplab.metrics.wrench import WrenchSpace, WrenchSpaceBatch, contact_wrenches, wrench_space, wrench_space_batch

__all__ = [
    "METRICS", "METRIC_NAMES", "PALM", "EnergySamples", "GraspContacts", "GraspMetrics", "MetricInfo", "MetricsConfig",
    "MetricsTable", "ObjectGeometry", "PerturbationModel", "Perturbations", "RobustMetrics", "WrenchSpace",
    "WrenchSpaceBatch", "compute_metrics", "compute_metrics_batch", "contact_wrenches", "equilateralness",
    "finger_extension", "finger_flexion", "finger_limit", "finger_spread", "grasp_energy", "grasp_volume",
    "metric_info", "morales_finger_limit", "parallel_symmetry", "perpendicular_symmetry", "perturb_pose",
    "polygon_equilateralness", "robust_column_names", "robust_from_contacts", "robust_metrics",
    "sample_perturbations", "skewness", "summarize", "volume_enclosed", "wrench_space", "wrench_space_batch",
]
