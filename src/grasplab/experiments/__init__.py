"""grasplab.experiments: paper reproductions, one sub-package per paper (:mod:`~grasplab.experiments.goins`).

Each composes the library layers (grasps, sim, analysis, search, report) into the paper's study;
no library module imports this package.
"""
