"""Model curves: ROC (goins-2016 Fig. 5), learning curves (Fig. 7), calibration, PCA (§4.2).

Each function writes one PNG and returns its path; ``grasplab.report.figures`` states the contract.
"""

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from grasplab.errors import ReportError
from grasplab.evaluate.results import Calibration, HoldoutResult, LearningCurve, PcaCurve
from grasplab.report.figures.parts import auc_floor, mean_band, repeats_text, require_nonempty
from grasplab.report.style import BAD, GUIDE, HIGHLIGHT, MUTED, model_colours, new_figure, save_figure, styled, wrap_title


# ----------------------------------------------------------------------------- ROC (Fig. 5)


def plot_roc(results: Sequence[HoldoutResult], path: str | Path, title: str | None = None, *,
             colours: Mapping[str, str] | None = None) -> Path:
    """Vertically averaged test ROC curves with ± SE bands (goins-2016 Fig. 5).

    Draws, per result, ``roc.tpr_mean`` over ``roc.fpr_grid`` with a ± ``roc.tpr_se`` band and
    the TPR ± SE at each operating FPR level; the chance diagonal; dotted guides at the FPR
    levels; a legend with AUC ± SE.

    Args:
        results: (n,) evaluated models, drawn in this order.
        path: PNG to write.
        title: figure title; default says what was averaged over how many splits.
        colours: optional model name -> colour, to match other figures.

    Raises:
        ReportError: if ``results`` is empty.
    """
    require_nonempty("results", results)
    levels = np.unique(np.concatenate([np.asarray(r.roc.fpr_levels, dtype=float) for r in results]))
    if title is None:
        split = repeats_text([r.roc.n_repeats for r in results], "random splits")
        test = {r.test_size for r in results}
        held = f"{100 * test.pop():.0f} % held-out test sets" if len(test) == 1 else "held-out test sets"
        title = f"ROC on {held}, mean ± SE over {split}"
    with styled():
        fig = new_figure((6.4, 5.6))
        ax = fig.add_subplot()
        ax.plot([0, 1], [0, 1], linestyle="--", color=GUIDE, linewidth=1, label="chance (AUC 0.5)")
        for i, level in enumerate(levels):
            label = "FPR levels " + ", ".join(f"{100 * v:g}" for v in levels) + " %" if i == 0 else None
            ax.axvline(level, color=GUIDE, linestyle=":", linewidth=1, label=label)
        for r, colour in zip(results, model_colours([r.name for r in results], colours)):
            roc = r.roc
            label = f"{r.name}  (AUC {roc.auc_mean:.3f} ± {roc.auc_se:.3f})"
            mean_band(ax, roc.fpr_grid, roc.tpr_mean, roc.tpr_se, colour, label, 0.0, 1.0)
            ax.errorbar(
                roc.fpr_levels, roc.tpr_at_mean, yerr=roc.tpr_at_se, fmt="o", color=colour,
                markersize=4, capsize=3, linewidth=1,
            )
        ax.set(xlim=(0, 1), ylim=(0, 1.02), xlabel="false positive rate (bad grasps accepted)",
               ylabel="true positive rate (good grasps accepted)", title=wrap_title(title, fig.get_figwidth()))
        ax.set_aspect("equal")
        ax.legend(loc="lower right", frameon=True, framealpha=0.9)
        return save_figure(fig, path)


# ----------------------------------------------------------------------------- learning curve (Fig. 7)


def plot_learning_curves(curves: Sequence[LearningCurve], path: str | Path, title: str | None = None, *,
                         colours: Mapping[str, str] | None = None) -> Path:
    """Test AUC against training-set size, mean ± SE bands (goins-2016 Fig. 7).

    Args:
        curves: (n,) learning curves, one per model.
        path: PNG to write.
        title: figure title; default names the number of repeats.
        colours: optional model name -> colour, to match other figures.

    Raises:
        ReportError: if ``curves`` is empty.
    """
    require_nonempty("curves", curves)
    if title is None:
        repeats = repeats_text([c.n_repeats for c in curves], "repeats")
        title = f"Test AUC vs training-set size, mean ± SE over {repeats}"
    with styled():
        fig = new_figure((7.0, 4.8))
        ax = fig.add_subplot()
        ax.axhline(0.5, color=GUIDE, linestyle="--", linewidth=1, label="chance (AUC 0.5)")
        for c, colour in zip(curves, model_colours([c.name for c in curves], colours)):
            mean_band(ax, c.sizes, c.auc_mean, c.auc_se, colour, c.name, 0.0, 1.0)
            ax.plot(c.sizes, c.auc_mean, "o", color=colour, markersize=4)
        ax.set(xlabel="training-set size [grasps]", ylabel="test AUC", title=wrap_title(title, fig.get_figwidth()))
        ax.set_ylim(auc_floor(np.concatenate([c.auc_mean - c.auc_se for c in curves])), 1.0)
        ax.legend(loc="lower right", frameon=True, framealpha=0.9)
        return save_figure(fig, path)


# ----------------------------------------------------------------------------- calibration


def plot_calibration(cal: Calibration, path: str | Path, name: str = "model", title: str | None = None) -> Path:
    """Reliability diagram over a histogram of predictions per bin.

    Top: observed fraction of good grasps against mean predicted probability per bin (empty
    bins left out) and the diagonal of perfect calibration. Bottom: pooled test predictions
    per probability bin.

    Args:
        cal: the calibration record (``b`` bins).
        path: PNG to write.
        name: the model, for the title.
        title: figure title; default names the model and its Brier score.

    """
    edges = np.asarray(cal.bin_edges, dtype=float)
    counts = np.asarray(cal.counts, dtype=float)
    keep = np.isfinite(cal.predicted) & np.isfinite(cal.observed) & (counts > 0)
    if title is None:
        title = f"Calibration of {name} on pooled test predictions (Brier {cal.brier:.3f})"
    with styled():
        fig = new_figure((6.0, 6.4))
        top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
        top.plot([0, 1], [0, 1], linestyle="--", color=GUIDE, linewidth=1, label="perfectly calibrated")
        top.plot(cal.predicted[keep], cal.observed[keep], "o-", color=HIGHLIGHT, linewidth=1.8, markersize=5,
                 label=name)
        top.set(xlim=(0, 1), ylim=(0, 1), ylabel="observed fraction of good grasps",
                title=wrap_title(title, fig.get_figwidth()))
        top.legend(loc="upper left", frameon=True, framealpha=0.9)
        bottom.bar(edges[:-1], counts, width=np.diff(edges), align="edge", color=MUTED, edgecolor="white")
        bottom.set(xlabel="predicted probability of a good grasp", ylabel=f"predictions\n(n = {int(counts.sum())})")
        return save_figure(fig, path)


# ----------------------------------------------------------------------------- PCA (§4.2)


def plot_pca_curve(pca: PcaCurve, path: str | Path, title: str | None = None) -> Path:
    """Variance explained per principal component and GP AUC against components kept (§4.2).

    Left: bars of variance explained per component, the cumulative line, and the cumulative
    line of equal variance per component for reference. Right: test AUC ± SE of the GP on the
    first ``n`` components, best marked.

    Args:
        pca: the PCA record (``c`` components, ``p`` counts evaluated).
        path: PNG to write.
        title: figure title.

    Raises:
        ReportError: if the record has no components.
    """
    evr = np.asarray(pca.explained_variance_ratio, dtype=float)
    if evr.ndim != 1 or evr.size == 0:
        raise ReportError(f"explained_variance_ratio: expected a non-empty 1-D array, got shape {evr.shape}")
    k = np.arange(1, evr.size + 1)
    if title is None:
        title = "PCA of the selected metrics: variance explained and GP test AUC (mean ± SE)"
    with styled():
        fig = new_figure((10.0, 4.4))
        left, right = fig.subplots(1, 2)
        left.bar(k, evr, color=MUTED, edgecolor="white", label="per component")
        left.plot(k, np.cumsum(evr), "o-", color=HIGHLIGHT, linewidth=1.8, markersize=4, label="cumulative")
        left.plot(k, k / evr.size, linestyle="--", color=GUIDE, linewidth=1, label="equal share (45° line)")
        left.set(xlabel="principal component", ylabel="fraction of variance explained", ylim=(0, 1.02),
                 xticks=k, xlim=(0.4, evr.size + 0.6), title="variance explained")
        left.legend(loc="upper left", frameon=True, framealpha=0.9)

        n = np.asarray(pca.n_components, dtype=float)
        if n.size:
            mean_band(right, n, pca.auc_mean, pca.auc_se, HIGHLIGHT, "GP test AUC", 0.0, 1.0)
            right.plot(n, pca.auc_mean, "o", color=HIGHLIGHT, markersize=4)
            if np.isfinite(pca.auc_mean).any():
                best = int(np.nanargmax(pca.auc_mean))
                right.plot(n[best], pca.auc_mean[best], "*", color=BAD, markersize=14, label=(
                    f"best: {int(n[best])} PCs, AUC {pca.auc_mean[best]:.3f} ± {pca.auc_se[best]:.3f}"))
            right.set_xticks(n.astype(int))
        right.axhline(0.5, color=GUIDE, linestyle="--", linewidth=1, label="chance")
        right.set(xlabel="principal components used", ylabel="test AUC",
                  ylim=(auc_floor(np.asarray(pca.auc_mean) - np.asarray(pca.auc_se)), 1.0),
                  title="GP on the first n components")
        right.legend(loc="best", frameon=True, framealpha=0.9)
        fig.suptitle(wrap_title(title, fig.get_figwidth()))
        return save_figure(fig, path)
