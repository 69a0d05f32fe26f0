"""Figures of the evaluation results, one PNG per function (goins-2016 Figs. 4-7 and more).

Every function builds one figure from result records of ``grasplab.evaluate.results`` (or
plain arrays), writes it as a PNG at ``style.DPI`` and returns the path written. Nothing is
shown, nothing global is changed: see ``grasplab.report.style``.
"""

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import LinearSegmentedColormap, ListedColormap, Normalize
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from grasplab.errors import ReportError
from grasplab.evaluate.results import Calibration, GroupResult, HoldoutResult, LearningCurve, MetricScreen, PcaCurve
from grasplab.metrics.names import METRICS
from grasplab.report.style import (
    BAD,
    GOOD,
    GUIDE,
    HIGHLIGHT,
    MUTED,
    model_colours,
    new_figure,
    save_figure,
    styled,
    wrap_title,
)

_METRIC_LABELS: dict[str, str] = {m.name: m.label for m in METRICS}

#: Probability colour map of the PC surface: RdYlBu without its darkest ends, so black
#: markers stay visible everywhere (red = likely bad, blue = likely good).
_PROB_CMAP = LinearSegmentedColormap.from_list(
    "grasplab_prob",
    ["#d73027", "#f46d43", "#fdae61", "#fee090", "#ffffbf", "#e0f3f8", "#abd9e9", "#74add1", "#4575b4"],
)

#: Uncertainty overlay: white whose opacity grows with the GP standard deviation.
_MAX_SHADE_ALPHA = 0.75
_SHADE_CMAP = ListedColormap(
    np.column_stack([np.ones((256, 3)), np.linspace(0.0, _MAX_SHADE_ALPHA, 256)]), name="grasplab_shade"
)


# ----------------------------------------------------------------------------- validation


def _array(name: str, a: object, ndim: int, shape: tuple[int | None, ...] | None = None) -> np.ndarray:
    """``a`` as a float array of ``ndim`` dimensions (and ``shape`` where given), else ReportError."""
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ReportError(f"{name}: expected numbers, got {type(a).__name__} ({exc})") from exc
    if arr.ndim != ndim or (shape is not None and any(w is not None and w != s for w, s in zip(shape, arr.shape))):
        want = "(" + ", ".join("?" if w is None else str(w) for w in (shape or (None,) * ndim)) + ")"
        raise ReportError(f"{name}: expected shape {want}, got {arr.shape}")
    return arr


def _nonempty(name: str, items: Sequence[object]) -> None:
    if len(items) == 0:
        raise ReportError(f"{name}: nothing to plot (empty sequence)")


def _repeats_text(counts: Sequence[int], word: str) -> str:
    """'100 splits' or '20-100 splits' for the title."""
    lo, hi = min(counts), max(counts)
    return f"{lo} {word}" if lo == hi else f"{lo}-{hi} {word}"


def _auc_floor(low_ends: np.ndarray, floor: float = 0.45, margin: float = 0.02) -> float:
    """Lower limit of an AUC axis: ``floor`` (chance stays in view), lower if the data dip below.

    Args:
        low_ends: (n,) lower ends of the error bars; NaNs ignored.
        floor: the highest the limit may be.
        margin: room left under the lowest bar.
    """
    finite = np.asarray(low_ends, dtype=float)
    finite = finite[np.isfinite(finite)]
    return max(0.0, min(floor, float(finite.min()) - margin)) if finite.size else floor


def _band(ax, x: np.ndarray, mean: np.ndarray, se: np.ndarray, colour: str, label: str, lo=None, hi=None) -> None:
    """A mean line with a translucent ± SE band (clipped to [lo, hi] where given)."""
    low, high = mean - se, mean + se
    if lo is not None or hi is not None:
        low, high = np.clip(low, lo, hi), np.clip(high, lo, hi)
    ax.fill_between(x, low, high, color=colour, alpha=0.2, linewidth=0)
    ax.plot(x, mean, color=colour, linewidth=1.8, label=label)


# ----------------------------------------------------------------------------- ROC (Fig. 5)


def plot_roc(
    results: Sequence[HoldoutResult],
    path: str | Path,
    title: str | None = None,
    *,
    colours: Mapping[str, str] | None = None,
) -> Path:
    """Vertically averaged test ROC curves with ± SE bands (goins-2016 Fig. 5).

    Draws, per result, ``roc.tpr_mean`` over ``roc.fpr_grid`` with a ± ``roc.tpr_se`` band and
    the TPR ± SE at each operating FPR level; the chance diagonal; dotted guides at the FPR
    levels; a legend with AUC ± SE.

    Args:
        results: (n,) evaluated models, drawn in this order.
        path: PNG to write.
        title: figure title; default says what was averaged over how many splits.
        colours: optional model name -> colour, to match other figures.

    Returns:
        The path written.

    Raises:
        ReportError: if ``results`` is empty or the file cannot be written.
    """
    _nonempty("results", results)
    levels = np.unique(np.concatenate([np.asarray(r.roc.fpr_levels, dtype=float) for r in results]))
    if title is None:
        split = _repeats_text([r.roc.n_repeats for r in results], "random splits")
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
            _band(ax, roc.fpr_grid, roc.tpr_mean, roc.tpr_se, colour, label, 0.0, 1.0)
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


def plot_learning_curves(
    curves: Sequence[LearningCurve],
    path: str | Path,
    title: str | None = None,
    *,
    colours: Mapping[str, str] | None = None,
) -> Path:
    """Test AUC against training-set size, mean ± SE bands (goins-2016 Fig. 7).

    Args:
        curves: (n,) learning curves, one per model.
        path: PNG to write.
        title: figure title; default names the number of repeats.
        colours: optional model name -> colour, to match other figures.

    Returns:
        The path written.

    Raises:
        ReportError: if ``curves`` is empty or the file cannot be written.
    """
    _nonempty("curves", curves)
    if title is None:
        repeats = _repeats_text([c.n_repeats for c in curves], "repeats")
        title = f"Test AUC vs training-set size, mean ± SE over {repeats}"
    with styled():
        fig = new_figure((7.0, 4.8))
        ax = fig.add_subplot()
        ax.axhline(0.5, color=GUIDE, linestyle="--", linewidth=1, label="chance (AUC 0.5)")
        for c, colour in zip(curves, model_colours([c.name for c in curves], colours)):
            _band(ax, c.sizes, c.auc_mean, c.auc_se, colour, c.name, 0.0, 1.0)
            ax.plot(c.sizes, c.auc_mean, "o", color=colour, markersize=4)
        ax.set(xlabel="training-set size [grasps]", ylabel="test AUC", title=wrap_title(title, fig.get_figwidth()))
        ax.set_ylim(_auc_floor(np.concatenate([c.auc_mean - c.auc_se for c in curves])), 1.0)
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

    Returns:
        The path written.

    Raises:
        ReportError: if the file cannot be written.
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

    Returns:
        The path written.

    Raises:
        ReportError: if the record has no components or the file cannot be written.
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
            _band(right, n, pca.auc_mean, pca.auc_se, HIGHLIGHT, "GP test AUC", 0.0, 1.0)
            right.plot(n, pca.auc_mean, "o", color=HIGHLIGHT, markersize=4)
            if np.isfinite(pca.auc_mean).any():
                best = int(np.nanargmax(pca.auc_mean))
                right.plot(n[best], pca.auc_mean[best], "*", color=BAD, markersize=14, label=(
                    f"best: {int(n[best])} PCs, AUC {pca.auc_mean[best]:.3f} ± {pca.auc_se[best]:.3f}"))
            right.set_xticks(n.astype(int))
        right.axhline(0.5, color=GUIDE, linestyle="--", linewidth=1, label="chance")
        right.set(xlabel="principal components used", ylabel="test AUC",
                  ylim=(_auc_floor(np.asarray(pca.auc_mean) - np.asarray(pca.auc_se)), 1.0),
                  title="GP on the first n components")
        right.legend(loc="best", frameon=True, framealpha=0.9)
        fig.suptitle(wrap_title(title, fig.get_figwidth()))
        return save_figure(fig, path)


# ----------------------------------------------------------------------------- PC surface (Figs. 4, 6)


def plot_pc_surface(
    points: np.ndarray,
    y: np.ndarray,
    grid_x: np.ndarray,
    grid_y: np.ndarray,
    prob: np.ndarray,
    std: np.ndarray,
    path: str | Path,
    *,
    good_threshold: float | None = None,
    path_xy: np.ndarray | None = None,
    title: str | None = None,
    axis_labels: tuple[str, str] = ("PC1", "PC2"),
) -> Path:
    """Grasps over the GP's predicted probability in the PC1-PC2 plane (goins-2016 Figs. 4, 6).

    The colour map is the GP's probability of a good grasp; a white veil whose opacity grows
    with the GP's standard deviation marks where the GP is unsure; good grasps are "x", bad
    ones "o". The "good" region ``prob >= good_threshold`` is outlined and hatched (Fig. 6);
    a search path is drawn as a line with markers, its last point a diamond (Fig. 4).

    Args:
        points: (n, 2) grasps in the plane [PC units].
        y: (n,) 1 for a good grasp, 0 for a bad one.
        grid_x: (gx,) increasing grid coordinates along the first axis.
        grid_y: (gy,) increasing grid coordinates along the second axis.
        prob: (gy, gx) predicted probability of a good grasp, in [0, 1].
        std: (gy, gx) the GP's predictive standard deviation, >= 0 (any unit; the veil scales
            with ``std / max(std)``).
        path: PNG to write.
        good_threshold: probability that bounds the "good" region; None draws no region.
        path_xy: (m, 2) optional search path in the plane, in visiting order.
        title: figure title; default counts the grasps.
        axis_labels: names of the two axes.

    Returns:
        The path written.

    Raises:
        ReportError: on mismatched shapes, labels other than 0/1, a threshold outside (0, 1),
            or if the file cannot be written.
    """
    points = _array("points", points, 2, (None, 2))
    y = _array("y", y, 1, (points.shape[0],))
    if not np.isin(y, (0.0, 1.0)).all():
        raise ReportError("y: labels must be 0 (bad) or 1 (good)")
    gx = _array("grid_x", grid_x, 1)
    gy = _array("grid_y", grid_y, 1)
    prob = _array("prob", prob, 2, (gy.size, gx.size))
    std = _array("std", std, 2, (gy.size, gx.size))
    if path_xy is not None:
        path_xy = _array("path_xy", path_xy, 2, (None, 2))
    if good_threshold is not None and not 0.0 < good_threshold < 1.0:
        raise ReportError(f"good_threshold: expected a probability in (0, 1), got {good_threshold}")
    good = y == 1.0
    if title is None:
        title = f"GP probability of a good grasp over {axis_labels[0]}-{axis_labels[1]}: " \
                f"{int(good.sum())} good (x), {int((~good).sum())} bad (o)"
    with styled():
        fig = new_figure((7.6, 6.6))
        ax = fig.add_subplot()
        ax.grid(False)
        smax = float(np.nanmax(std)) if np.isfinite(std).any() else 0.0
        _draw_surface(ax, gx, gy, prob, std, smax)
        handles = [
            Line2D([], [], marker="x", linestyle="none", color="black", markersize=7, label="good grasp"),
            Line2D([], [], marker="o", linestyle="none", markerfacecolor="white", markeredgecolor="black",
                   markersize=6, label="bad grasp"),
        ]
        if good_threshold is not None:
            handles += _good_region(ax, gx, gy, prob, good_threshold)
        ax.scatter(points[~good, 0], points[~good, 1], marker="o", s=22, facecolors="white", edgecolors="black",
                   linewidths=0.8, zorder=3)
        ax.scatter(points[good, 0], points[good, 1], marker="x", s=26, color="black", linewidths=1.1, zorder=4)
        if path_xy is not None and path_xy.shape[0]:
            handles += _search_path(ax, path_xy)
        ax.set(xlim=(gx.min(), gx.max()), ylim=(gy.min(), gy.max()), xlabel=axis_labels[0], ylabel=axis_labels[1],
               title=wrap_title(title, fig.get_figwidth()))
        # The veil's bar first: constrained layout puts the last bar next to the axes.
        veil = ScalarMappable(Normalize(0.0, smax if smax > 0 else 1.0), _SHADE_CMAP)
        bar = fig.colorbar(veil, ax=ax, label="GP std (white veil: less certain)", fraction=0.05, pad=0.02)
        bar.ax.set_facecolor("#6f6f6f")
        fig.colorbar(ScalarMappable(Normalize(0.0, 1.0), _PROB_CMAP), ax=ax, label="GP P(good grasp)",
                     fraction=0.05, pad=0.02)
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=min(len(handles), 3),
                  frameon=False)
        return save_figure(fig, path)


def _draw_surface(ax, gx: np.ndarray, gy: np.ndarray, prob: np.ndarray, std: np.ndarray, smax: float) -> None:
    """Paint ``prob`` as colour with a white veil of opacity ``std / smax`` composited in.

    One opaque RGB image, so no seams where translucent cells meet: smooth (bilinear) on a
    uniform grid, cell by cell on any other.
    """
    rgb = _PROB_CMAP(np.clip(np.nan_to_num(prob, nan=0.5), 0.0, 1.0))[..., :3]
    alpha = _MAX_SHADE_ALPHA * (np.nan_to_num(std, nan=smax) / smax if smax > 0 else np.zeros_like(std))
    rgb = (1.0 - alpha[..., None]) * rgb + alpha[..., None]
    uniform = all(a.size < 3 or np.allclose(np.diff(a), np.diff(a)[0]) for a in (gx, gy))
    if uniform and gx.size > 1 and gy.size > 1:
        hx, hy = 0.5 * (gx[1] - gx[0]), 0.5 * (gy[1] - gy[0])
        ax.imshow(rgb, origin="lower", extent=(gx[0] - hx, gx[-1] + hx, gy[0] - hy, gy[-1] + hy),
                  aspect="auto", interpolation="bilinear")
    else:
        ax.pcolormesh(gx, gy, rgb, shading="nearest")


def _good_region(ax, gx: np.ndarray, gy: np.ndarray, prob: np.ndarray, threshold: float) -> list:
    """Outline and hatch ``prob >= threshold``; the legend handles (a note if it is empty)."""
    label = f"good region: P(good) ≥ {threshold:.2f}"
    if not (np.nanmax(prob) >= threshold > np.nanmin(prob)):
        where = "everywhere" if np.nanmin(prob) >= threshold else "nowhere"
        ax.annotate(f"P(good) ≥ {threshold:.2f} {where} on this grid", (0.01, 0.99), xycoords="axes fraction",
                    ha="left", va="top", fontsize=8, bbox={"facecolor": "white", "alpha": 0.8, "linewidth": 0})
        return []
    ax.contourf(gx, gy, prob, levels=[threshold, 1.0 + 1e-9], colors="none", hatches=["//"])
    ax.contour(gx, gy, prob, levels=[threshold], colors="black", linewidths=1.8)
    return [Patch(facecolor="none", edgecolor="black", hatch="//", linewidth=1.8, label=label)]


def _search_path(ax, xy: np.ndarray) -> list:
    """Draw a search path (start square, steps, last point diamond); the legend handles."""
    ax.plot(xy[:, 0], xy[:, 1], "-o", color="black", markerfacecolor="white", markersize=4, linewidth=1.4, zorder=5)
    ax.plot(xy[0, 0], xy[0, 1], "s", color="black", markerfacecolor="white", markersize=8, zorder=6)
    ax.plot(xy[-1, 0], xy[-1, 1], "D", markerfacecolor=HIGHLIGHT, markeredgecolor="white", markersize=10, zorder=6)
    return [
        Line2D([], [], marker="o", color="black", markerfacecolor="white", markersize=4, label="search path"),
        Line2D([], [], marker="s", linestyle="none", color="black", markerfacecolor="white", markersize=8,
               label="seed grasp"),
        Line2D([], [], marker="D", linestyle="none", markerfacecolor=HIGHLIGHT, markeredgecolor="white",
               markersize=10, label="current grasp"),
    ]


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

    Returns:
        The path written.

    Raises:
        ReportError: if ``rates`` is empty, not finite, outside [0, 1], or the file cannot
            be written.
    """
    rates = _array("rates", rates, 1)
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

    Returns:
        The path written.

    Raises:
        ReportError: if there are no groups or the file cannot be written.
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

    Returns:
        The path written.

    Raises:
        ReportError: if there are no metrics or the file cannot be written.
    """
    m = screen.names.shape[0]
    if m == 0:
        raise ReportError("screen: no metrics to plot")
    order = np.argsort(np.asarray(screen.p_value, dtype=float), kind="stable")
    auc = np.array([screen.results[i].roc.auc_mean for i in order], dtype=float)
    se = np.array([screen.results[i].roc.auc_se for i in order], dtype=float)
    sig = np.asarray(screen.significant, dtype=bool)[order]
    labels = [f"{_METRIC_LABELS.get(str(screen.names[i]), str(screen.names[i]))}  (p = {screen.p_value[i]:.2g})"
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
        ax.set(xlim=(_auc_floor(auc - se, 0.4, 0.05), 1.0), xlabel="test AUC of thresholding on the metric",
               title=wrap_title(title, fig.get_figwidth()))
        ax.grid(axis="y", visible=False)
        ax.legend(handles=[Patch(color=HIGHLIGHT, label=f"significant (p ≤ {screen.alpha:g})"),
                           Patch(color=MUTED, label="not significant"),
                           Line2D([], [], color=GUIDE, linestyle="--", label="chance")],
                  loc="lower right", frameon=True, framealpha=0.9)
        return save_figure(fig, path)


# ----------------------------------------------------------------------------- paper vs run


def plot_paired_bars(
    labels: Sequence[str],
    series: Mapping[str, Sequence[float]],
    path: str | Path,
    xlabel: str,
    title: str,
    errors: Mapping[str, Sequence[float]] | None = None,
) -> Path:
    """Horizontal grouped bars, one group per label, one bar per series (e.g. paper vs simulation).

    A NaN value draws no bar and prints "n/a" (a number the paper does not give).

    Args:
        labels: (n,) group labels, drawn top to bottom.
        series: name -> (n,) values; two or three series read best.
        path: PNG to write.
        xlabel: label of the value axis.
        title: figure title.
        errors: optional name -> (n,) standard errors drawn as error bars.

    Returns:
        The path written.

    Raises:
        ReportError: no labels or series, a series of the wrong length, or an unwritable file.
    """
    _nonempty("labels", list(labels))
    if not series:
        raise ReportError("series: nothing to plot (no series)")
    n = len(labels)
    values = {k: _array(f"series[{k!r}]", v, 1, (n,)) for k, v in series.items()}
    errs = {k: _array(f"errors[{k!r}]", v, 1, (n,)) for k, v in (errors or {}).items()}
    unknown = sorted(set(errs) - set(values))
    if unknown:
        raise ReportError(f"errors: no series named {unknown}; series: {list(values)}")
    k = len(values)
    height = 0.8 / k
    ypos = np.arange(n)[::-1].astype(float)
    colours = model_colours(list(values))
    finite = np.concatenate([v[np.isfinite(v)] for v in values.values()] + [np.zeros(1)])
    top = float(finite.max()) if finite.size else 1.0
    with styled():
        fig = new_figure((7.6, 0.32 * n * k + 1.9))
        ax = fig.add_subplot()
        for j, (name, v) in enumerate(values.items()):
            y = ypos + (k - 1 - 2 * j) * height / 2
            e = errs.get(name)
            ax.barh(y, np.nan_to_num(v), height=height * 0.95, color=colours[j], label=name,
                    xerr=None if e is None else np.nan_to_num(e), capsize=2, error_kw={"linewidth": 1})
            reach = np.nan_to_num(v) + (0.0 if e is None else np.nan_to_num(e))
            for yy, val, end in zip(y, v, reach):
                ax.text(end + 0.01 * max(top, 1e-9), yy,
                        f"{val:.3g}" if np.isfinite(val) else "n/a", va="center", fontsize=7)
        ax.set_yticks(ypos, [str(s) for s in labels])
        ax.set(xlim=(0.0, 1.25 * max(top, 1e-9)), xlabel=xlabel, title=wrap_title(title, fig.get_figwidth()))
        ax.grid(axis="y", visible=False)
        ax.legend(loc="best", frameon=True, framealpha=0.9)
        return save_figure(fig, path)


# ----------------------------------------------------------------------------- grasp improvement (Table 5, Fig. 8)


def plot_before_after(pairs: Sequence[tuple[str | Path, str | Path]], path: str | Path,
                      labels: Sequence[str] | None = None, title: str | None = None) -> Path:
    """Rendered grasps before and after improvement side by side, one row per grasp (goins-2016 Fig. 8).

    Args:
        pairs: (before PNG, after PNG) per grasp, e.g. from ``grasplab.sim.render_grasp``.
        path: PNG to write.
        labels: one row label per pair (default "grasp 1", ...).
        title: figure title.

    Returns:
        The path written.

    Raises:
        ReportError: no pairs, a label count that does not match, or an image that cannot be read.
    """
    from matplotlib.image import imread

    _nonempty("pairs", pairs)
    labels = list(labels) if labels is not None else [f"grasp {i + 1}" for i in range(len(pairs))]
    if len(labels) != len(pairs):
        raise ReportError(f"labels: {len(labels)} labels for {len(pairs)} pairs")
    images = []
    for before, after in pairs:
        row = []
        for p in (before, after):
            try:
                row.append(imread(str(p)))
            except (OSError, ValueError, SyntaxError) as exc:
                raise ReportError(f"cannot read image {str(p)!r}: {exc}") from exc
        images.append(row)
    with styled():
        fig = new_figure((7.6, 2.9 * len(pairs) + 0.6))
        axes = fig.subplots(len(pairs), 2, squeeze=False)
        for i, (row, label) in enumerate(zip(images, labels)):
            for j, (img, when) in enumerate(zip(row, ("before", "after"))):
                ax = axes[i, j]
                ax.imshow(img)
                ax.set_axis_off()
                ax.set_title(f"{label}: {when}", fontsize=9)
        if title:
            fig.suptitle(wrap_title(title, fig.get_figwidth()))
        return save_figure(fig, path)


def plot_xy_series(
    series: Mapping[str, tuple[Sequence[float], Sequence[float], Sequence[float] | None]],
    path: str | Path,
    xlabel: str,
    ylabel: str,
    title: str,
    *,
    dashed: Sequence[str] = (),
    marks: Mapping[str, float] | None = None,
    ylim: tuple[float, float] | None = None,
    colours: Mapping[str, str] | None = None,
) -> Path:
    """Lines of (x, y ± SE) per series, for numbers known only at a few points (e.g. the paper's).

    Args:
        series: name -> (x (k,), y (k,), se (k,) or None); each drawn with markers, SEs as error bars.
        path: PNG to write.
        xlabel: label of the x axis.
        ylabel: label of the y axis.
        title: figure title.
        dashed: names of series drawn dashed with hollow markers (e.g. the paper's values).
        marks: label -> x of vertical guide lines (e.g. the paper's crossover).
        ylim: y-axis limits; default from the data.
        colours: optional series name -> colour (e.g. one colour for a model, paper and run).

    Returns:
        The path written.

    Raises:
        ReportError: no series, mismatched lengths, non-numeric input, or an unwritable file.
    """
    if not series:
        raise ReportError("series: nothing to plot (no series)")
    unknown = sorted(set(dashed) - set(series))
    if unknown:
        raise ReportError(f"dashed: no series named {unknown}; series: {list(series)}")
    data = {}
    for name, triple in series.items():
        if len(triple) != 3:
            raise ReportError(f"series[{name!r}]: expected (x, y, se or None)")
        x = _array(f"series[{name!r}] x", triple[0], 1)
        y = _array(f"series[{name!r}] y", triple[1], 1, (x.shape[0],))
        se = None if triple[2] is None else _array(f"series[{name!r}] se", triple[2], 1, (x.shape[0],))
        data[name] = (x, y, se)
    colours = model_colours(list(data), colours)
    with styled():
        fig = new_figure((7.0, 4.8))
        ax = fig.add_subplot()
        for (name, (x, y, se)), colour in zip(data.items(), colours):
            hollow = name in dashed
            ax.errorbar(x, y, yerr=se, color=colour, linestyle="--" if hollow else "-", marker="o", markersize=5,
                        markerfacecolor="white" if hollow else colour, capsize=3, linewidth=1.5, label=name)
        for label, xv in (marks or {}).items():
            ax.axvline(xv, color=GUIDE, linestyle=":", linewidth=1.2, label=label)
        ax.set(xlabel=xlabel, ylabel=ylabel, title=wrap_title(title, fig.get_figwidth()))
        if ylim is not None:
            ax.set_ylim(*ylim)
        ax.legend(loc="best", frameon=True, framealpha=0.9)
        return save_figure(fig, path)
