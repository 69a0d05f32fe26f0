"""The GP's probability surface over the PC1-PC2 plane, with grasps and a search path (goins-2016 Figs. 4, 6).

Each function writes one PNG and returns its path; ``grasplab.report.figures`` states the contract.
"""

from pathlib import Path

import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import LinearSegmentedColormap, ListedColormap, Normalize
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from grasplab.errors import ReportError
from grasplab.report.figures.parts import as_array
from grasplab.report.style import HIGHLIGHT, new_figure, save_figure, styled, wrap_title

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

    Raises:
        ReportError: on mismatched shapes, labels other than 0/1, a threshold outside (0, 1).
    """
    points = as_array("points", points, 2, (None, 2))
    y = as_array("y", y, 1, (points.shape[0],))
    if not np.isin(y, (0.0, 1.0)).all():
        raise ReportError("y: labels must be 0 (bad) or 1 (good)")
    gx = as_array("grid_x", grid_x, 1)
    gy = as_array("grid_y", grid_y, 1)
    prob = as_array("prob", prob, 2, (gy.size, gx.size))
    std = as_array("std", std, 2, (gy.size, gx.size))
    if path_xy is not None:
        path_xy = as_array("path_xy", path_xy, 2, (None, 2))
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
