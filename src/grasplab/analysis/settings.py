"""The choices and the result of an analysis run (:func:`~grasplab.analysis.run_analysis`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from grasplab.errors import EvaluateError
from grasplab.evaluate.results import GroupResult, HoldoutResult, LearningCurve, MetricScreen, PcaCurve

__all__ = ["AnalysisResult", "AnalysisSettings"]


@dataclass(frozen=True)
class AnalysisSettings:
    """Every choice of an analysis run, recorded in summary.json.

    Attributes:
        repeats: stratified 80/20 splits for Tables 3 and 4 (paper: 100).
        curve_repeats: splits per point of the PCA and learning curves (each point refits).
        learning_sizes: training sizes of the learning curve; empty → chosen from the table.
        test_size: fraction held out per split.
        seed: seed of every split.
        alpha: t-test significance level.
        welch: Welch's t-test instead of Student's pooled t-test.
        fpr_levels: FPR operating levels.
        inference: GP inference ("laplace" or "ep").
        likelihood: GP likelihood ("probit" or "logit").
        binomial: also evaluate the successes-out-of-trials GP where counts exist.
        n_jobs: worker processes for the splits (results do not depend on it).
        curve_metric: the feature whose threshold classifier the learning curve compares the GP
            with (goins-2016 Fig. 7 uses grasp energy); None → the metric of highest AUC.
    """

    repeats: int = 100
    curve_repeats: int = 20
    learning_sizes: tuple[int, ...] = ()
    test_size: float = 0.2
    seed: int = 0
    alpha: float = 0.05
    welch: bool = False
    fpr_levels: tuple[float, ...] = (0.05, 0.10, 0.15)
    inference: str = "laplace"
    likelihood: str = "probit"
    binomial: bool = True
    n_jobs: int = 1
    curve_metric: str | None = None

    def __post_init__(self) -> None:
        if self.repeats < 2 or self.curve_repeats < 2:
            raise EvaluateError(f"repeats and curve_repeats must be >= 2, got {self.repeats}, {self.curve_repeats}")


@dataclass(frozen=True)
class AnalysisResult:
    """What an analysis computed (the files in ``out_dir`` are written from it)."""

    screen: MetricScreen
    models: tuple[HoldoutResult, ...]
    best_model: str
    reference_model: str
    pca: PcaCurve | None
    learning: tuple[LearningCurve, ...]
    groups: GroupResult | None
    binomial: HoldoutResult | None
    operating_thresholds: tuple[float, ...]
    timings: dict = field(default_factory=dict)
    out_dir: Path | None = None
    curve_metric: str = ""
    """The feature of the learning curve's threshold classifier."""
