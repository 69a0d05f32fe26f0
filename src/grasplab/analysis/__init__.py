"""grasplab.analysis: the ``analyze`` study of any experience table.

:func:`run_analysis` screens every metric (t-test, threshold classifier), fits the GP on metric
subsets, draws the PCA and learning curves, runs leave-one-group-out and the binomial GP, and
writes the tables, figures, ``summary.json`` and ``report.html`` into a folder; the choices are
an :class:`AnalysisSettings`, what it computed an :class:`AnalysisResult`. docs/analysis.md.
"""

from grasplab.analysis.output import analysis_summary, write_analysis
from grasplab.analysis.settings import AnalysisResult, AnalysisSettings
from grasplab.analysis.study import run_analysis

__all__ = ["AnalysisResult", "AnalysisSettings", "analysis_summary", "run_analysis", "write_analysis"]
