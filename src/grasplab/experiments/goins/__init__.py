"""grasplab.experiments.goins: the goins-2016 study reproduced in simulation.

* :mod:`~grasplab.experiments.goins.paper` — the paper's numbers (Tables 1–5, Figs. 2, 5, 7).
* :mod:`~grasplab.experiments.goins.study` — :func:`reproduce_goins`, the study end to end
  (``grasplab reproduce goins``), and :func:`load_design` for grasps designed elsewhere.
* :mod:`~grasplab.experiments.goins.improvement` — :func:`improvement_study`, the Table 5 analog.
* :mod:`~grasplab.experiments.goins.verdicts` — the paper's findings decided from a run.
* :mod:`~grasplab.experiments.goins.report` — the run's numbers beside the paper's, as CSVs and HTML.
"""

from grasplab.experiments.goins.improvement import improvement_study
from grasplab.experiments.goins.study import QUICK, load_design, reproduce_goins
from grasplab.experiments.goins.verdicts import improvement_verdicts, verdicts

__all__ = ["QUICK", "improvement_study", "improvement_verdicts", "load_design", "reproduce_goins", "verdicts"]
