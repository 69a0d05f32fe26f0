"""Summaries of a table and its screening: success-rate histogram, AUC per held-out group, metric screen (Table 3).

Each function writes one PNG and returns its path; ``grasplab.report.figures`` states the contract.
"""

from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from grasplab.errors import ReportError
from grasplab.evaluate.results import GroupResult, MetricScreen
from grasplab.report.figures.parts import METRIC_LABELS, as_array, auc_floor
from grasplab.report.style import BAD, GOOD, GUIDE, HIGHLIGHT, MUTED, new_figure, save_figure, styled, wrap_title


# ----------------------------------------------------------------------------- success rates


def plot_success_histogram(
    rates: np.ndarray, path: str | Path, threshold: float = 0.8, title: str | None = None
) -> Path:
    """Histogram of per-grasp success rates, good/bad threshold marked.

    Bins are centred on 0, 0.1, ..., 1 (the rates of a 10-trial shake test); a grasp is good
    when its rate is >= ``threshold`` (within 1e-9, so 8/10 counts at 0.8).

    Args:
        rates: (n,) success rate of each grasp, in [0, 1].
        path: PNG to write.
        threshold: the rate from which a grasp counts as good, in (0, 1].
        title: figure title; default gives the share of good grasps.

    Raises:
        ReportError: if ``rates`` is empty, not finite or outside [0, 1].
    """
    rates = as_array("rates", rates, 1)
    if rates.size == 0 or not np.isfinite(rates).all() or rates.min() < 0 or rates.max() > 1:
        raise ReportError("rates: expected a non-empty array of finite success rates in [0, 1]")
    if not 0.0 < threshold <= 1.0:
        raise ReportError(f"threshold: expected a rate in (0, 1], got {threshold}")
    good = rates >= threshold - 1e-9
    edges = np.linspace(-0.05, 1.05, 12)
    centres = 0.5 * (edges[:-1] + edges[1:])
    counts, _ = np.histogram(rates, bins=edges)
    is_good = centres >= threshold - 1e-9
    if title is None:
        title = (f"Per-grasp success rate: {100 * good.mean():.0f} % of {rates.size} grasps good "
                 f"(rate ≥ {threshold:g})")
    with styled():
        fig = new_figure((7.0, 4.4))
        ax = fig.add_subplot()
        ax.bar(centres, counts, width=0.09, color=np.where(is_good, GOOD, BAD), edgecolor="white")
        cut = edges[np.argmax(edges[1:] > threshold - 1e-9)] if is_good.any() else threshold
        ax.axvline(cut, color="black", linestyle="--", linewidth=1.2)
        ax.legend(handles=[Patch(color=GOOD, label=f"good: {int(good.sum())}"),
                           Patch(color=BAD, label=f"bad: {int((~good).sum())}"),
                           Line2D([], [], color="black", linestyle="--", label=f"threshold {threshold:g}")],
                  loc="upper left", frameon=True, framealpha=0.9)
        ax.set(xlim=(-0.08, 1.08), xticks=np.round(centres, 2), xlabel="success rate (fraction of trials held)",
               ylabel="grasps", title=wrap_title(title, fig.get_figwidth()))
        return save_figure(fig, path)


# ----------------------------------------------------------------------------- per-group AUC


def plot_group_auc(result: GroupResult, path: str | Path, title: str | None = None) -> Path:
    """Bar chart of the test AUC per held-out group (e.g. leave-one-object-out).

    Groups without an AUC (a single class) are gaps marked "no AUC"; each tick says the
    group's rows and good rows.

    Args:
        result: the leave-one-group-out record (``g`` groups).
        path: PNG to write.
        title: figure title; default names the model.

    Raises:
        ReportError: if there are no groups.
    """
    g = result.groups.shape[0]
    if g == 0:
        raise ReportError(f"{result.name}: no groups to plot")
    auc = np.asarray(result.auc, dtype=float)
    ok = np.isfinite(auc)
    x = np.arange(g)
    if title is None:
        title = f"Leave-one-group-out test AUC, {result.name}, {g} groups"
    if not ok.all():
        k = int((~ok).sum())
        title += f"\n{k} group{'s hold' if k > 1 else ' holds'} one class only: AUC undefined, shown as a gap"
    with styled():
        fig = new_figure((max(6.0, 0.55 * g + 2.5), 4.8))
        ax = fig.add_subplot()
        ax.bar(x[ok], auc[ok], color=HIGHLIGHT, width=0.7)
        for i in x[~ok]:
            ax.text(i, 0.03, "no AUC\n(one class)", ha="center", va="bottom", fontsize=7, color=BAD, rotation=90)
        ax.axhline(0.5, color=GUIDE, linestyle="--", linewidth=1, label="chance")
        if ok.any():
            ax.axhline(float(auc[ok].mean()), color=BAD, linestyle=":", linewidth=1.4,
                       label=f"mean over {int(ok.sum())} groups: {auc[ok].mean():.3f}")
        labels = [f"{name}\nn={int(n)}, {int(k)} good" for name, n, k in zip(result.groups, result.n, result.n_good)]
        ax.set_xticks(x, labels, rotation=0 if g <= 6 else 60, ha="center" if g <= 6 else "right", fontsize=8)
        ax.set(ylim=(0, 1.14), yticks=np.linspace(0, 1, 6), ylabel="test AUC", xlim=(-0.6, g - 0.4),
               title=wrap_title(title, fig.get_figwidth()))
        ax.legend(loc="upper center", ncol=2, frameon=False)
        return save_figure(fig, path)


# ----------------------------------------------------------------------------- metric screen (Table 3)


def plot_metric_screen(screen: MetricScreen, path: str | Path, title: str | None = None) -> Path:
    """Per-metric threshold-classifier AUC ± SE, sorted by t-test p-value (goins-2016 Table 3).

    The most significant metric is on top; metrics with ``p <= alpha`` are highlighted.

    Args:
        screen: the screening record (``m`` metrics).
        path: PNG to write.
        title: figure title; default states the test and alpha.

    Raises:
        ReportError: if there are no metrics.
    """
    m = screen.names.shape[0]
    if m == 0:
        raise ReportError("screen: no metrics to plot")
    order = np.argsort(np.asarray(screen.p_value, dtype=float), kind="stable")
    auc = np.array([screen.results[i].roc.auc_mean for i in order], dtype=float)
    se = np.array([screen.results[i].roc.auc_se for i in order], dtype=float)
    sig = np.asarray(screen.significant, dtype=bool)[order]
    labels = [f"{METRIC_LABELS.get(str(screen.names[i]), str(screen.names[i]))}  (p = {screen.p_value[i]:.2g})"
              for i in order]
    ypos = np.arange(m)[::-1]
    if title is None:
        test = "Welch" if screen.welch else "Student"
        title = (f"Thresholding each metric: test AUC (mean ± SE)\n"
                 f"sorted by {test} t-test p-value, most significant on top")
    with styled():
        fig = new_figure((7.6, 0.38 * m + 1.8))
        ax = fig.add_subplot()
        ax.barh(ypos, auc, xerr=se, color=np.where(sig, HIGHLIGHT, MUTED), height=0.7, capsize=2,
                error_kw={"linewidth": 1})
        for yy, a, s in zip(ypos, auc, se):
            ax.text(min(a + s + 0.01, 0.93), yy, f"{a:.2f}", va="center", fontsize=8)
        ax.axvline(0.5, color=GUIDE, linestyle="--", linewidth=1)
        ax.set_yticks(ypos, labels)
        ax.set(xlim=(auc_floor(auc - se, 0.4, 0.05), 1.0), xlabel="test AUC of thresholding on the metric",
               title=wrap_title(title, fig.get_figwidth()))
        ax.grid(axis="y", visible=False)
        ax.legend(handles=[Patch(color=HIGHLIGHT, label=f"significant (p ≤ {screen.alpha:g})"),
                           Patch(color=MUTED, label="not significant"),
                           Line2D([], [], color=GUIDE, linestyle="--", label="chance")],
                  loc="lower right", frameon=True, framealpha=0.9)
        return save_figure(fig, path)
