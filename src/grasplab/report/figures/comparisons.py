"""Comparisons: paper against run (grouped bars, series known at a few points) and grasps before and
after improvement (goins-2016 Table 5, Fig. 8).

Each function writes one PNG and returns its path; ``grasplab.report.figures`` states the contract.
"""

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.image import imread

from grasplab.errors import ReportError
from grasplab.report.figures.parts import as_array, require_nonempty
from grasplab.report.style import GUIDE, model_colours, new_figure, save_figure, styled, wrap_title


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

    Raises:
        ReportError: no labels or series, or a series of the wrong length.
    """
    require_nonempty("labels", list(labels))
    if not series:
        raise ReportError("series: nothing to plot (no series)")
    n = len(labels)
    values = {k: as_array(f"series[{k!r}]", v, 1, (n,)) for k, v in series.items()}
    errs = {k: as_array(f"errors[{k!r}]", v, 1, (n,)) for k, v in (errors or {}).items()}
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

    Raises:
        ReportError: no pairs, a label count that does not match, or an image that cannot be read.
    """
    require_nonempty("pairs", pairs)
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

    Raises:
        ReportError: no series, mismatched lengths or non-numeric input.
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
        x = as_array(f"series[{name!r}] x", triple[0], 1)
        y = as_array(f"series[{name!r}] y", triple[1], 1, (x.shape[0],))
        se = None if triple[2] is None else as_array(f"series[{name!r}] se", triple[2], 1, (x.shape[0],))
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
