"""grasplab.grasps: where candidate grasps come from and how a candidate is scored.

* :mod:`~grasplab.grasps.sampler` — :func:`sample_grasps`, varied collision-free grasps of an
  object (``grasplab sample``).
* :mod:`~grasplab.grasps.grasp_metrics` — :func:`compute_grasp_metrics`: autograsp, then the
  twelve Table 1 metrics of every grasp (``grasplab metrics``, :func:`run_metrics`).
* :mod:`~grasplab.grasps.scorer` — :class:`GraspScorer`, the evaluator a search calls, and
  :func:`experience_model`, the pipeline fitted on an experience table.
* :mod:`~grasplab.grasps.improve` — :func:`run_improve`, GP-guided search from every grasp of a
  table (``grasplab improve``).
"""

from grasplab.grasps.grasp_metrics import (
    MetricsSummary,
    ObjectSurface,
    compute_grasp_metrics,
    energy_samples,
    grasp_contacts,
    metrics_of_closed,
    metrics_of_closed_many,
    metrics_summary,
    object_geometry,
    run_metrics,
)
from grasplab.grasps.improve import path_table, pc_map, plot_search_map, run_improve
from grasplab.grasps.sampler import SAMPLER_SETTINGS, sample_grasps
from grasplab.grasps.scorer import GraspScorer, experience_model

__all__ = [
    "SAMPLER_SETTINGS", "GraspScorer", "MetricsSummary", "ObjectSurface", "compute_grasp_metrics", "energy_samples",
    "experience_model", "grasp_contacts", "metrics_of_closed", "metrics_of_closed_many", "metrics_summary",
    "object_geometry", "path_table", "pc_map", "plot_search_map", "run_improve", "run_metrics", "sample_grasps",
]
