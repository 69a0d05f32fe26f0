"""Fitting a model file from an experience table, and scoring a table with one.

:func:`fit_model` fits the pipeline of a :class:`~grasplab.learn.pipeline.PipelineSpec` on every
row of a table, with the decision threshold that gave the target false-positive rate on the
pooled out-of-fold predictions of a repeated stratified hold-out (the operating point of
goins-2016 §3.5, set without looking at the rows it is later used on). :func:`score_frame`
appends the model's P(good), latent mean and variance and the good/bad decision to a table;
:func:`score_file` does the same from file to file. These are the work of ``grasplab fit`` and
``grasplab predict``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from grasplab.data import ExperienceTable, model_inputs, read_frame, write_frame
from grasplab.errors import EvaluateError
from grasplab.evaluate import operating_threshold_from_holdout, repeated_holdout
from grasplab.evaluate.results import HoldoutResult
from grasplab.learn.model_io import FittedModel, load_model
from grasplab.learn.pipeline import PipelineSpec, make_pipeline
from grasplab.util import Progress, check_count, check_real

__all__ = ["FIT_STAGE", "SCORE_COLUMNS", "FitResult", "Scored", "fit_model", "score_file", "score_frame"]

#: The progress stage of the hold-out splits that set the decision threshold.
FIT_STAGE = "threshold at FPR"

#: The columns :func:`score_frame` appends, in order.
SCORE_COLUMNS = ("p_good", "latent_mean", "latent_var", "good")


@dataclass(frozen=True)
class FitResult:
    """A fitted model and the hold-out that set its decision threshold.

    Attributes:
        model: the pipeline fitted on every row, with its decision threshold.
        holdout: the repeated hold-out of the same pipeline (its ROC gives the cross-validated
            AUC the threshold was chosen on).
    """

    model: FittedModel
    holdout: HoldoutResult


@dataclass(frozen=True)
class Scored:
    """A table scored by a model file.

    Attributes:
        model: the model that scored it.
        table: the input rows with :data:`SCORE_COLUMNS` appended.
        path: where the scored table was written.
    """

    model: FittedModel
    table: pd.DataFrame
    path: Path

    @property
    def n_good(self) -> int:
        """Rows called good (P(good) at or above the model's decision threshold)."""
        return int(self.table["good"].sum())


def fit_model(table: ExperienceTable, spec: PipelineSpec = PipelineSpec(), *, fpr: float = 0.05, repeats: int = 20,
              seed: int = 0, n_jobs: int = 1, progress: Progress | None = None) -> FitResult:
    """Fit ``spec``'s pipeline on ``table`` with the P(good) threshold of false-positive rate ``fpr``.

    Args:
        table: the training rows (``table.X``: (n, d) features, ``table.y``: (n,) 0/1 labels).
        spec: what the pipeline keeps and how its GP is set up.
        fpr: target false-positive rate of the decision threshold, in (0, 1).
        repeats: stratified 80/20 splits whose pooled out-of-fold predictions set the threshold.
        seed: seed of the splits (the final fit on every row draws nothing).
        n_jobs: worker processes for the splits (the result does not depend on it).
        progress: optional ``progress(stage, done, total)``, stage :data:`FIT_STAGE`, after each split.

    Returns:
        The fitted model (``training_source`` is ``table.source``) and the hold-out.

    Raises:
        EvaluateError: ``fpr`` outside (0, 1), ``repeats`` < 1, or too few rows of a class to split.
        LearnError: the pipeline cannot be fitted on the table.
    """
    fpr = check_real(fpr, "fpr", low=0.0, high=1.0, closed="neither", error=EvaluateError)
    repeats = check_count(repeats, "repeats", 1, error=EvaluateError)
    tick = None if progress is None else (lambda _stage, done, total: progress(FIT_STAGE, done, total))
    held = repeated_holdout(make_pipeline(spec), table.X, table.y, name="model", repeats=repeats, seed=seed,
                            n_jobs=n_jobs, progress=tick)
    cut = operating_threshold_from_holdout(held, fpr)
    pipeline = make_pipeline(spec).fit(table.X, table.y)
    model = FittedModel(pipeline=pipeline, feature_names=table.feature_names, decision_threshold=cut, target_fpr=fpr,
                        label_threshold=table.threshold, training_source=table.source, n_train=table.n_rows)
    return FitResult(model=model, holdout=held)


def score_frame(model: FittedModel, frame: pd.DataFrame, source: str = "<frame>") -> pd.DataFrame:
    """``frame`` with the model's :data:`SCORE_COLUMNS` appended (the input is not changed).

    Args:
        model: a fitted model.
        frame: (m rows) a table holding every column of ``model.feature_names``.
        source: where the frame came from, for messages.

    Returns:
        A copy of ``frame`` with ``p_good`` (m,) P(good) in [0, 1], ``latent_mean`` and
        ``latent_var`` (m,) the GP's latent mean and variance (>= 0), and ``good`` (m,) bool,
        ``p_good >= model.decision_threshold``.

    Raises:
        DataError: a feature column is missing or not numeric (names source, column and row).
    """
    X = model_inputs(frame, model.feature_names, source)
    prob, mean, var, good = model.predict(X)
    scored = frame.copy()
    for name, values in zip(SCORE_COLUMNS, (prob, mean, var, good)):
        scored[name] = values
    return scored


def score_file(model_path: str | Path, data: str | Path, out: str | Path) -> Scored:
    """Score the table in file ``data`` with the model file ``model_path`` and write it to ``out``.

    Args:
        model_path: a model file written by ``save_model``.
        data: a CSV or Parquet table holding the model's feature columns.
        out: the scored table to write (CSV or Parquet, by suffix).

    Raises:
        ModelFormatError: an unreadable model file.
        DataError: an unreadable table, or a feature column missing or not numeric.
    """
    model = load_model(model_path)
    scored = score_frame(model, read_frame(data), str(data))
    return Scored(model=model, table=scored, path=write_frame(scored, out))
