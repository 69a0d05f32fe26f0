"""``grasplab improve``: GP-guided search from every grasp of a table, and its files.

:func:`run_improve` runs one search per grasp (:func:`grasplab.search.improve_grasp`, scored by
:class:`~grasplab.grasps.scorer.GraspScorer`) and writes improved.csv, paths.csv
(:func:`path_table`) and report.html with the Fig. 4 maps (:func:`pc_map`,
:func:`plot_search_map`) of the first grasps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from grasplab.errors import SearchError
from grasplab.geometry import ObjectModel
from grasplab.grasps.scorer import GraspScorer
from grasplab.hands import Grasp, Hand, write_grasps
from grasplab.learn.model_io import FittedModel
from grasplab.report import HtmlReport, figures
from grasplab.search import Objective, Perturbation, SearchResult, SearchSettings, improve_grasp
from grasplab.util import Progress

__all__ = ["path_table", "pc_map", "plot_search_map", "run_improve"]

_POSE_COLUMNS = ("x", "y", "z", "qw", "qx", "qy", "qz", "spread")


def path_table(results: Sequence[SearchResult], labels: Sequence[str] | None = None) -> pd.DataFrame:
    """One row per round of every search: the path CSV of ``grasplab improve``.

    ``labels`` (one per result) replace the method column (e.g. "cmaes+lcb"); default the
    result's method.

    Columns: seed_id, method, round, evaluations, n_candidates, n_valid, score, latent_std,
    objective, round_best, and the best-so-far grasp (x, y, z [m], qw, qx, qy, qz, spread [rad]).
    """
    rows = []
    labels = list(labels) if labels is not None else [r.method for r in results]
    for r, label in zip(results, labels):
        for s in r.path:
            g = s.best
            row = {"seed_id": r.seed.id, "method": label, "round": s.round, "evaluations": s.evaluations,
                   "n_candidates": s.n_candidates, "n_valid": s.n_valid, "score": s.score, "latent_std": s.std,
                   "objective": s.objective, "round_best": s.round_best}
            for c in _POSE_COLUMNS:
                row[c] = g.to_row()[c] if g is not None else np.nan
            rows.append(row)
    return pd.DataFrame(rows)


def pc_map(model: FittedModel, result: SearchResult, n: int = 60) -> dict | None:
    """The Fig. 4 map of one search: the GP over PC1–PC2, other components at the best grasp's.

    Args:
        model: the fitted pipeline the search used.
        result: the search (its path must carry embeddings).
        n: grid points per axis.

    Returns:
        A dict of ``plot_pc_surface`` arguments (points (m, 2) and labels y (m,) of the
        training grasps, grid_x (n,), grid_y (n,), prob (n, n), std (n, n) latent std,
        path_xy (k, 2)), or None when the model's inner space has fewer than 2 dimensions or
        the search found nothing valid.
    """
    emb = [s.embedding for s in result.path if s.embedding is not None]
    if not emb or emb[0].shape[0] < 2:
        return None
    gp = model.pipeline.named_steps["gp"]
    xy = np.array(emb)
    keep = np.r_[True, np.any(np.diff(xy, axis=0) != 0, axis=1)]  # drop rounds where the best stayed
    xy = xy[keep]
    train = np.asarray(gp.X_train_)
    labels = (np.asarray(gp.y_train_) == gp.classes_[1]).astype(float)
    both = np.vstack([train[:, :2], xy[:, :2]])
    lo, hi = both.min(0), both.max(0)
    pad = 0.08 * np.maximum(hi - lo, 1e-9)
    gx = np.linspace(lo[0] - pad[0], hi[0] + pad[0], n)
    gy = np.linspace(lo[1] - pad[1], hi[1] + pad[1], n)
    mx, my = np.meshgrid(gx, gy)
    grid = np.repeat(xy[-1][None, :], n * n, axis=0)
    grid[:, 0], grid[:, 1] = mx.ravel(), my.ravel()
    prob = gp.predict_proba(grid)[:, 1].reshape(n, n)
    std = np.sqrt(np.maximum(gp.predict_latent(grid)[1], 0.0)).reshape(n, n)
    return {"points": train[:, :2], "y": labels, "grid_x": gx, "grid_y": gy, "prob": prob, "std": std,
            "path_xy": xy[:, :2]}


def plot_search_map(model: FittedModel, result: SearchResult, path: Path, target: float) -> Path | None:
    """The Fig. 4 figure of one search (:func:`pc_map` drawn by ``plot_pc_surface``).

    Args:
        model: the fitted pipeline the search used.
        result: the search.
        path: PNG file to write.
        target: the search's P(good) target, drawn as a contour when inside (0, 1).

    Returns:
        ``path``, or None when :func:`pc_map` has no map for this search.
    """
    m = pc_map(model, result)
    if m is None:
        return None
    title = (f"{result.method}: grasp {result.seed.id} from P(good) {result.seed_score:.2f} to {result.score:.2f} "
             f"in {result.evaluations} evaluations (other components held at the final grasp's)")
    return figures.plot_pc_surface(m["points"], m["y"], m["grid_x"], m["grid_y"], m["prob"], m["std"], path,
                                   good_threshold=target if 0 < target < 1 else None, path_xy=m["path_xy"],
                                   title=title)


def run_improve(model: FittedModel, grasps: Sequence[Grasp], hand: Hand, obj: ObjectModel, out_dir: str | Path, *,
                method: str = "alg1", target: float = 0.8, budget: int = 500, seed: int = 0,
                objective: Objective = Objective(), perturbation: Perturbation | None = None,
                max_figures: int = 4, progress: Progress | None = None) -> list[SearchResult]:
    """``grasplab improve``: search from every grasp, write improved.csv, paths.csv, report.html.

    Args:
        model: the fitted pipeline.
        grasps: the grasps to improve (all of ``obj``).
        hand, obj: the hand and the object.
        out_dir: output folder (created).
        method: "alg1", "cmaes" or "cem".
        target: P(good) at which a search stops.
        budget: candidate evaluations per grasp.
        seed: seed of the searches (grasp k uses ``default_rng([seed, k])``).
        objective: P(good) or the LCB.
        perturbation: step sizes (default ``Perturbation.for_hand(hand)``).
        max_figures: Fig. 4 maps drawn (the first grasps).
        progress: ``progress("improve", done, total)`` after each grasp.

    Returns:
        One :class:`SearchResult` per grasp, in order. improved.csv holds each grasp's best
        (its own id; the grasp itself where nothing scored higher), paths.csv every round.

    Raises:
        SearchError: no grasps, an unknown method, or grasps of another object.
    """
    gl = list(grasps)
    if not gl:
        raise SearchError("grasplab improve: the grasp table is empty")
    wrong = sorted({g.object for g in gl} - {obj.name})
    if wrong:
        raise SearchError(f"grasplab improve: grasps name objects {wrong} but the object is {obj.name!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pert = perturbation if perturbation is not None else Perturbation.for_hand(hand)
    settings = SearchSettings(target=target, budget=budget, objective=objective)
    scorer = GraspScorer(model, hand, obj)
    results = []
    for k, g in enumerate(gl):
        results.append(improve_grasp(g, scorer, method, settings=settings, perturbation=pert,
                                     rng=np.random.default_rng([seed, k])))
        if progress is not None:
            progress("improve", k + 1, len(gl))
    write_grasps([replace(r.best if r.best is not None else r.seed, id=r.seed.id) for r in results],
                 out / "improved.csv")
    path_table(results).to_csv(out / "paths.csv", index=False, float_format="%.10g")
    _improve_report(model, results, out, target, max_figures)
    return results


def _improve_report(model, results, out: Path, target: float, max_figures: int) -> Path:
    r0 = results[0]
    rep = HtmlReport(f"grasplab improve: {len(results)} grasps of {r0.seed.object}",
                     f"method {r0.method}, target P(good) {target}")
    rows = [{"grasp": r.seed.id, "P(good) before": r.seed_score, "P(good) after": r.score,
             "latent std after": r.std, "evaluations": r.evaluations, "rounds": r.rounds, "stopped": r.stop_reason,
             "discarded": r.n_invalid} for r in results]
    rep.add_table(rows, caption="Each grasp before and after the search", float_format="{:.3f}")
    for r in results[:max_figures]:
        p = plot_search_map(model, r, out / f"fig4-{r.seed.id}.png", target)
        if p is not None:
            rep.add_figure(p, f"Grasp {r.seed.id}: GP P(good) over PC1–PC2 (white veil: uncertainty) and the path.")
    return rep.write(out / "report.html")
