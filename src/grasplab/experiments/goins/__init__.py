"""grasplab.experiments.goins: the goins-2016 study reproduced in simulation.

* :mod:`~grasplab.experiments.goins.paper` — the paper's numbers (Tables 1–5, Figs. 2, 5, 7).
* :mod:`~grasplab.experiments.goins.plan` — what a run will do (:func:`plan_study`), and
  :func:`load_design` for grasps designed elsewhere.
* :mod:`~grasplab.experiments.goins.study` — :func:`reproduce_goins`, the study end to end
  (``grasplab reproduce goins``) as a sequence of named stages.
* :mod:`~grasplab.experiments.goins.improvement` — :func:`improvement_study`, the Table 5 analog.
* :mod:`~grasplab.experiments.goins.verdicts` — the paper's findings decided from a run.
* :mod:`~grasplab.experiments.goins.report` — the run's numbers beside the paper's, as CSVs and HTML.
* :mod:`~grasplab.experiments.goins.records` — :class:`StudySummary`, :class:`ImprovementEntry`,
  :class:`SampleSummary`: what the stages pass on and write.
"""

from grasplab.experiments.goins.improvement import improvement_study
from grasplab.experiments.goins.plan import QUICK, load_design, plan_study
from grasplab.experiments.goins.records import ImprovementEntry, ObjectImprovement, SampleSummary, StudySummary
from grasplab.experiments.goins.study import reproduce_goins
from grasplab.experiments.goins.verdicts import improvement_verdicts, verdicts

__all__ = ["QUICK", "ImprovementEntry", "ObjectImprovement", "SampleSummary", "StudySummary", "improvement_study",
           "improvement_verdicts", "load_design", "plan_study", "reproduce_goins", "verdicts"]
