"""`grasplab analyze`: the learning half of goins-2016 on any experience table.

screen every metric (t-test, threshold classifier; Table 3) → PCA of the significant metrics
and AUC against the number of components (§4.2) → the GP on metric subsets (Table 4) →
ROC (Fig. 5), PC1–PC2 probability surface (Fig. 6), learning curve (Fig. 7) → beyond the
paper: leave-one-group-out, calibration, the binomial-likelihood GP, operating thresholds.

Everything is computed on the same seeded stratified splits, and written to a folder:
metrics.csv, gp.csv, summary.json, PNG figures and a self-contained report.html.
"""

import json
import platform
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import scipy
import sklearn
from sklearn.decomposition import PCA

from grasplab import __version__
from grasplab.data import ExperienceTable, write_frame
from grasplab.errors import EvaluateError
from grasplab.evaluate import (
    calibration_from_holdout,
    learning_curve,
    leave_one_group_out,
    operating_threshold_from_holdout,
    pca_curve,
    repeated_holdout,
    screen_metrics,
    stratified_splits,
)
from grasplab.evaluate.holdout import run_jobs, summarize_holdout
from grasplab.evaluate.results import GroupResult, HoldoutResult, LearningCurve, MetricScreen, PcaCurve
from grasplab.learn.gp import BinomialGPClassifier, GPClassifier
from grasplab.learn.pipeline import PipelineSpec, make_pipeline
from grasplab.learn.preprocess import ZScore
from grasplab.learn.threshold import ThresholdClassifier
from grasplab.report import figures
from grasplab.report.html import HtmlReport
from grasplab.report.tables import group_table, holdout_table, learning_curve_table, screen_table, with_se

#: ``progress(stage, done, total)``; the CLI draws it as a bar.
Progress = Callable[[str, int, int], None]


@dataclass(frozen=True)
class AnalysisSettings:
    """Every choice of an analysis run, recorded in summary.json.

    Attributes:
        repeats: stratified 80/20 splits for Tables 3 and 4 (paper: 100).
        curve_repeats: splits per point of the PCA and learning curves (each point refits).
        test_size: fraction held out per split.
        seed: seed of every split.
        alpha: t-test significance level.
        welch: Welch's t-test instead of Student's pooled t-test.
        inference: GP inference ("laplace" or "ep").
        likelihood: GP likelihood ("probit" or "logit").
        fpr_levels: FPR operating levels.
        binomial: also evaluate the successes-out-of-trials GP where counts exist.
        n_jobs: worker processes for the splits (results do not depend on it).
        learning_sizes: training sizes of the learning curve; empty → chosen from the table.
        curve_metric: the feature whose threshold classifier the learning curve compares the GP
            with (goins-2016 Fig. 7 uses grasp energy); None → the metric of highest AUC.
    """

    repeats: int = 100
    curve_repeats: int = 20
    test_size: float = 0.2
    seed: int = 0
    alpha: float = 0.05
    welch: bool = False
    inference: str = "laplace"
    likelihood: str = "probit"
    fpr_levels: tuple[float, ...] = (0.05, 0.10, 0.15)
    binomial: bool = True
    n_jobs: int = 1
    learning_sizes: tuple[int, ...] = ()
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


def _spec(settings: AnalysisSettings, **kw) -> PipelineSpec:
    return PipelineSpec(alpha=settings.alpha, welch=settings.welch, inference=settings.inference,
                        likelihood=settings.likelihood, **kw)


def _learning_sizes(n_train: int, settings: AnalysisSettings) -> list[int]:
    if settings.learning_sizes:
        return sorted(s for s in settings.learning_sizes if 10 <= s <= n_train)
    sizes = [s for s in (25, 50, 100, 150, 200, 300, 400, 600, 800, 1200) if s < n_train]
    return sizes + [n_train]


def _binomial_fit_score(spec, X, y, k, m, train, test):
    pre = make_pipeline(spec)[:-1].fit(X[train], y[train])
    model = BinomialGPClassifier(likelihood=spec.likelihood).fit(pre.transform(X[train]), k[train], m[train])
    return model.predict_proba(pre.transform(X[test]))[:, 1]


def _binomial_holdout(table, settings, splits, spec, tick) -> HoldoutResult:
    """The binomial GP on the same splits: fitted on successes/trials, scored on good/bad."""
    X, y = table.X, table.y
    k, m = table.successes.astype(float), table.trials.astype(float)
    jobs = [(spec, X, y, k, m, tr, te) for tr, te in splits]
    scores = run_jobs(_binomial_fit_score, jobs, settings.n_jobs, tick)
    return summarize_holdout("GP binomial (significant)", y, splits, scores, True,
                             fpr_levels=np.asarray(settings.fpr_levels), test_size=settings.test_size, seed=settings.seed)


def _surface(table: ExperienceTable, screen: MetricScreen, settings: AnalysisSettings, path: Path) -> Path:
    """Fig. 6: a GP on PC1–PC2 of the significant metrics, its probability and uncertainty."""
    keep = np.asarray(screen.significant, dtype=bool)
    if keep.sum() < 2:
        keep = np.argsort(screen.p_value)[:2]
    pcs = PCA(n_components=2).fit_transform(ZScore().fit_transform(table.X[:, keep]))
    gp = GPClassifier(inference=settings.inference, likelihood=settings.likelihood)
    # The good region at 10 % FPR: a probability threshold from out-of-fold predictions.
    held = repeated_holdout(gp, pcs, table.y, name="GP (PC1-PC2)", repeats=5, seed=settings.seed,
                            n_jobs=settings.n_jobs)
    cut = operating_threshold_from_holdout(held, 0.10)
    gp = gp.fit(pcs, table.y)
    lo, hi = pcs.min(0), pcs.max(0)
    pad = 0.05 * (hi - lo)
    gx = np.linspace(lo[0] - pad[0], hi[0] + pad[0], 70)
    gy = np.linspace(lo[1] - pad[1], hi[1] + pad[1], 70)
    mesh_x, mesh_y = np.meshgrid(gx, gy)
    grid = np.column_stack([mesh_x.ravel(), mesh_y.ravel()])
    prob = gp.predict_proba(grid)[:, 1].reshape(gy.size, gx.size)
    std = np.sqrt(gp.predict_latent(grid)[1]).reshape(gy.size, gx.size)
    return figures.plot_pc_surface(pcs, table.y, gx, gy, prob, std, path,
                                   good_threshold=cut if np.isfinite(cut) else None,
                                   title="GP success probability on PC1–PC2 of the significant metrics")


def run_analysis(table: ExperienceTable, settings: AnalysisSettings, out_dir, progress: Progress | None = None) -> AnalysisResult:
    """Run the whole analysis on ``table`` and write its files into ``out_dir``.

    Args:
        table: the experience table (features, good/bad labels, optional counts and groups).
        settings: the run's choices.
        out_dir: folder to write (created).
        progress: optional ``progress(stage, done, total)``.

    Returns:
        The ``AnalysisResult``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def stage(name):
        def tick(done, total):
            if progress is not None:
                progress(name, done, total)
        return tick

    def lap(name):
        nonlocal clock
        now = time.perf_counter()
        timings[name] = round(now - clock, 3)
        clock = now

    X, y, names = table.X, table.y, list(table.feature_names)
    if settings.curve_metric is not None and settings.curve_metric not in names:
        raise EvaluateError(f"curve_metric {settings.curve_metric!r} is not a feature of {table.source}; "
                            f"features: {names}")
    splits = stratified_splits(y, settings.repeats, settings.test_size, settings.seed)
    levels = settings.fpr_levels

    screen = screen_metrics(X, y, names, splits=splits, alpha=settings.alpha, welch=settings.welch,
                            fpr_levels=levels, n_jobs=1)
    lap("screen")
    n_sig = int(np.sum(screen.significant))

    candidates = [(f"GP top {k}", _spec(settings, select="top", top_k=k)) for k in (1, 2, 3) if k < len(names)]
    reference = f"GP significant ({n_sig})"  # the paper's best model; curves and thresholds use it
    candidates.append((reference, _spec(settings, select="significant")))
    candidates.append((f"GP all {len(names)}", _spec(settings, select="all")))
    models = []
    for label, spec in candidates:
        models.append(repeated_holdout(make_pipeline(spec), X, y, name=label, splits=splits, fpr_levels=levels,
                                       n_jobs=settings.n_jobs, progress=stage(label)))
    models = tuple(models)
    lap("gp_models")
    best = max(models, key=lambda r: r.roc.auc_mean)
    significant = next(m for m in models if m.name == reference)

    pca = None
    if n_sig >= 2:
        pca_splits = splits[: settings.curve_repeats]
        keep = np.flatnonzero(screen.significant)
        pca = pca_curve(lambda k: make_pipeline(_spec(settings, select="all", n_components=k)), X[:, keep], y,
                        n_components_list=list(range(1, keep.size + 1)), splits=pca_splits,
                        n_jobs=settings.n_jobs, progress=stage("PCA curve"))
    lap("pca_curve")

    if settings.curve_metric is None:
        best_metric = int(np.argmax([r.roc.auc_mean for r in screen.results]))
    else:
        best_metric = names.index(settings.curve_metric)
    n_train = min(len(tr) for tr, _ in splits)
    sizes = _learning_sizes(n_train, settings)
    learning = (
        learning_curve(make_pipeline(_spec(settings, select="significant")), X, y, sizes=sizes,
                       repeats=settings.curve_repeats, test_size=settings.test_size, seed=settings.seed,
                       n_jobs=settings.n_jobs, progress=stage("learning curve"), name="GP (significant)"),
        learning_curve(ThresholdClassifier(feature=best_metric), X, y, sizes=sizes, repeats=settings.curve_repeats,
                       test_size=settings.test_size, seed=settings.seed, name=f"{names[best_metric]} threshold"),
    )
    lap("learning_curve")

    groups = None
    if table.groups is not None and np.unique(table.groups).size >= 2:
        groups = leave_one_group_out(make_pipeline(_spec(settings, select="significant")), X, y, table.groups,
                                     name="GP (significant)", n_jobs=settings.n_jobs, progress=stage("leave one group out"))
    lap("leave_one_group_out")

    binomial = None
    if settings.binomial and table.successes is not None:
        binomial = _binomial_holdout(table, settings, splits, _spec(settings, select="significant"),
                                     stage("binomial GP"))
    lap("binomial")

    thresholds = tuple(operating_threshold_from_holdout(significant, f) for f in levels)
    result = AnalysisResult(screen=screen, models=models, best_model=best.name, reference_model=reference, pca=pca,
                            learning=learning, groups=groups, binomial=binomial, operating_thresholds=thresholds, timings=timings, out_dir=out,
                            curve_metric=names[best_metric])
    _write(table, settings, result, out)
    lap("report")
    (out / "summary.json").write_text(json.dumps(_summary(table, settings, result), indent=1, default=_json_default))
    return result


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _holdout_summary(r: HoldoutResult) -> dict:
    return {
        "name": r.name,
        "auc": r.roc.auc_mean, "auc_se": r.roc.auc_se,
        "tpr_at": {f"{lv:g}": [float(m), float(s)] for lv, m, s in zip(r.roc.fpr_levels, r.roc.tpr_at_mean, r.roc.tpr_at_se)},
        "success_at": {f"{lv:g}": float(v) for lv, v in zip(r.roc.fpr_levels, r.roc.success_at_mean)},
        "brier": _finite(float(np.nanmean(r.brier))) if np.any(np.isfinite(r.brier)) else None,
        "repeats": r.roc.n_repeats,
    }


def _summary(table: ExperienceTable, settings: AnalysisSettings, result: AnalysisResult) -> dict:
    s = result.screen
    doc = {
        "grasplab_version": __version__,
        "versions": {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
                     "scikit-learn": sklearn.__version__, "pandas": pd.__version__},
        "settings": asdict(settings),
        "seed": settings.seed,
        "table": {"source": table.source, "rows": table.n_rows, "good": table.n_good,
                  "fraction_good": table.n_good / table.n_rows, "label_threshold": table.threshold,
                  "features": list(table.feature_names), "notices": list(table.notices)},
        "screen": [
            {"metric": str(n), "t": float(t), "p_value": float(p), "significant": bool(sg), "direction": str(d),
             **{k: v for k, v in _holdout_summary(r).items() if k != "name"}}
            for n, t, p, sg, d, r in zip(s.names, s.t_statistic, s.p_value, s.significant, s.direction, s.results)
        ],
        "models": [_holdout_summary(r) for r in result.models],
        "best_model": result.best_model,
        "operating_thresholds": {f"{lv:g}": _finite(t) for lv, t in zip(settings.fpr_levels, result.operating_thresholds)},
        "timings": result.timings,
    }
    if result.pca is not None:
        doc["pca"] = {"explained_variance_ratio": result.pca.explained_variance_ratio, "n_components": result.pca.n_components,
                      "auc_mean": result.pca.auc_mean, "auc_se": result.pca.auc_se}
    gp_curve, th_curve = result.learning
    doc["learning_curves"] = [{"name": c.name, "kind": kind, "sizes": c.sizes, "auc_mean": c.auc_mean,
                               "auc_se": c.auc_se, **extra}
                              for c, kind, extra in ((gp_curve, "gp", {}),
                                                     (th_curve, "threshold", {"metric": result.curve_metric}))]
    if result.groups is not None:
        g = result.groups
        doc["leave_one_group_out"] = [{"group": str(a), "auc": _finite(b), "n": int(c), "good": int(d)}
                                      for a, b, c, d in zip(g.groups, g.auc, g.n, g.n_good)]
    if result.binomial is not None:
        doc["binomial"] = _holdout_summary(result.binomial)
    return doc


def _write(table: ExperienceTable, settings: AnalysisSettings, result: AnalysisResult, out: Path) -> None:
    s = result.screen
    write_frame(screen_table(s), out / "metrics.csv")
    rows = list(result.models) + ([result.binomial] if result.binomial is not None else [])
    write_frame(holdout_table(rows), out / "gp.csv")
    if result.groups is not None:
        write_frame(group_table(result.groups), out / "leave_one_group_out.csv")
    significant = next(m for m in result.models if m.name == result.reference_model)
    thresholds = sorted(s.results, key=lambda r: -r.roc.auc_mean)[:3]
    figs = {
        "success": figures.plot_success_histogram(table.rate, out / "success_rates.png", threshold=table.threshold),
        "screen": figures.plot_metric_screen(s, out / "metric_screen.png"),
        "roc": figures.plot_roc(list(thresholds) + [significant], out / "roc.png",
                                title="ROC: best single-metric thresholds and the GP (mean ± SE)"),
        "learning": figures.plot_learning_curves(result.learning, out / "learning_curve.png"),
        "calibration": figures.plot_calibration(calibration_from_holdout(significant), out / "calibration.png",
                                                name=significant.name),
        "surface": _surface(table, s, settings, out / "pc_surface.png"),
    }
    if result.pca is not None:
        figs["pca"] = figures.plot_pca_curve(result.pca, out / "pca.png")
    if result.groups is not None:
        figs["groups"] = figures.plot_group_auc(result.groups, out / "leave_one_group_out.png")

    rep = HtmlReport("grasplab analysis", subtitle=f"{table.source}: {table.n_rows} grasps, {table.n_good} good "
                     f"({100 * table.n_good / table.n_rows:.0f} %) at success rate ≥ {table.threshold:g}")
    rep.add_heading("Data")
    rep.add_key_values({"rows": table.n_rows, "good": table.n_good, "bad": table.n_rows - table.n_good,
                        "features": ", ".join(table.feature_names), "splits": f"{settings.repeats} × "
                        f"{100 * (1 - settings.test_size):.0f}/{100 * settings.test_size:.0f} stratified, seed {settings.seed}",
                        "GP": f"SE-ARD, {settings.inference}, {settings.likelihood}, constant mean, hyperparameters refitted per split"})
    for notice in table.notices:
        rep.add_note(notice)
    rep.add_figure(figs["success"], "Per-grasp success rates; the dashed line is the good/bad threshold.")
    rep.add_heading("Metric screening (Table 3)")
    rep.add_paragraph(f"Two-tailed {'Welch' if settings.welch else 'Student'} t-test between good and bad grasps on the "
                      f"whole table (significant at p ≤ {settings.alpha:g}), and a single-metric threshold classifier whose "
                      "direction is learned on each training split; AUC and TPR on the test splits.")
    rep.add_table(with_se(screen_table(s)), caption="Per-metric screening, sorted by p-value.")
    rep.add_figure(figs["screen"], "Per-metric AUC (± SE); significant metrics highlighted.")
    rep.add_heading("GP on metric subsets (Table 4)")
    rep.add_paragraph("Each pipeline (z-score → t-test selection → PCA → GP) is fitted on the training rows of every split: "
                      "the metric selection is part of the model, so no test row informs it.")
    rep.add_table(with_se(holdout_table(rows)), caption="TPR at fixed FPR and AUC, mean ± SE over the splits.")
    rep.add_figure(figs["roc"], "Vertically averaged ROC curves (Fig. 5).")
    if "pca" in figs:
        rep.add_heading("Principal components (§4.2)")
        rep.add_figure(figs["pca"], f"Variance explained and GP AUC against the number of components kept "
                       f"({settings.curve_repeats} splits per point).")
    rep.add_heading("GP surface (Fig. 6)")
    rep.add_figure(figs["surface"], "A GP fitted on the first two principal components of the significant metrics, for "
                   "display; shading marks where the GP is uncertain, the contour the good region at 10 % FPR.")
    rep.add_heading("Learning curve (Fig. 7)")
    rep.add_figure(figs["learning"], f"Test AUC against training-set size ({settings.curve_repeats} repeats per size).")
    rep.add_table(with_se(learning_curve_table(result.learning)), caption="Learning-curve values.")
    rep.add_heading("Beyond the paper")
    rep.add_figure(figs["calibration"], "Reliability of the GP's probabilities, pooled over the test splits.")
    ops = {f"P(good) threshold for {100 * lv:g} % FPR": ("none reaches it" if not np.isfinite(t) else f"{t:.3f}")
           for lv, t in zip(settings.fpr_levels, result.operating_thresholds)}
    rep.add_key_values(ops, caption=f"Operating points of {significant.name}, from out-of-fold predictions.")
    if "groups" in figs:
        rep.add_figure(figs["groups"], "Leave-one-group-out: AUC on each group when it was never trained on.")
        rep.add_table(group_table(result.groups), caption="Leave-one-group-out AUC.")
    if result.binomial is not None:
        rep.add_paragraph(f"Binomial-likelihood GP (all trials of a grasp): AUC {result.binomial.roc.auc_mean:.3f} ± "
                          f"{result.binomial.roc.auc_se:.3f}, against {significant.roc.auc_mean:.3f} ± "
                          f"{significant.roc.auc_se:.3f} for the binary-label GP on the same splits.")
    rep.write(out / "report.html")
