"""The goins-2016 Table 5 analog: GP-guided improvement of low-scoring grasps, shake-tested.

:func:`improvement_study` scores candidate seed grasps with
:class:`~grasplab.grasps.scorer.GraspScorer`, picks low-scoring ones (:func:`select_seeds`),
improves each with every search method under one budget and shake-tests the seeds and the
improved grasps (docs/search.md, "The Table 5 protocol").
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from grasplab.errors import ReportError, SearchError, SimError
from grasplab.geometry import ObjectModel
from grasplab.grasps.improve import path_table, plot_search_map
from grasplab.grasps.scorer import GraspScorer
from grasplab.hands import Grasp, Hand, write_grasps
from grasplab.learn.model_io import FittedModel
from grasplab.report import HtmlReport, figures
from grasplab.search import METHODS, Objective, Perturbation, SearchResult, SearchSettings, improve_grasp
from grasplab.sim import read_results, render_grasp, simulate

__all__ = ["improvement_study", "select_seeds", "success_rates"]

Progress = Callable[[str, int, int], None]


def _render_pair(scorer: GraspScorer, before: Grasp, after: Grasp, folder: Path) -> tuple | str:
    """(before.png, after.png) with the hand closed as autograsp closes it (the closing the
    metrics were computed from), or the reason rendering was skipped."""
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    try:
        for g, tag in ((before, "before"), (after, "after")):
            closed = scorer.grasper.close_grasp(g)
            joints = dict(zip(closed.joint_names, closed.joint_values.tolist())) if closed.feasible else None
            out.append(render_grasp(scorer.hand, scorer.obj, g, folder / f"{before.id}-{tag}.png", width=480,
                                    height=360, joint_values=joints))
    except SimError as exc:
        return str(exc)
    return tuple(out)


def _parse_method(key: str, objective: Objective) -> tuple[str, Objective]:
    """"cmaes" → (cmaes, ``objective``); "cmaes+lcb" → (cmaes, the LCB: ``objective`` if it is
    one, else k = 1); "cmaes+mean" → (cmaes, the mean)."""
    name, _, kind = str(key).partition("+")
    if name not in METHODS or kind not in ("", "lcb", "mean"):
        raise SearchError(f"unknown search method {key!r}; valid: {', '.join(METHODS)}, each optionally with "
                          "'+lcb' or '+mean' (e.g. 'cmaes+lcb')")
    if kind == "lcb":
        return name, objective if objective.kind == "lcb" else Objective("lcb", 1.0)
    if kind == "mean":
        return name, Objective("mean")
    return name, objective


def select_seeds(scores: pd.DataFrame, n: int, target: float, rng: np.random.Generator) -> pd.DataFrame:
    """Pick ``n`` low-scoring seed grasps, spread over the objects.

    Args:
        scores: one row per candidate seed with columns grasp_id, object, score (P(good), NaN
            where the grasp could not be scored).
        n: how many seeds.
        target: only grasps scored below this qualify (goins-2016: 0.8).
        rng: the draw within each object.

    Returns:
        The chosen rows (at most ``n``; fewer when fewer qualify): objects take turns in name
        order, each giving a random qualifying grasp of its own, so no object dominates.
    """
    ok = scores[np.isfinite(scores["score"]) & (scores["score"] < target)]
    pools = {o: list(rng.permutation(g.index.to_numpy())) for o, g in sorted(ok.groupby("object"), key=lambda t: t[0])}
    chosen = []
    while len(chosen) < n and any(pools.values()):
        for o in list(pools):
            if pools[o] and len(chosen) < n:
                chosen.append(pools[o].pop(0))
    return scores.loc[chosen].reset_index(drop=True)


def success_rates(results_dir: Path, ids: Sequence[str]) -> np.ndarray:
    """(n,) success rate of each grasp over its executed trials (infeasible or failed-to-run
    trials count as failures: a grasp that cannot be executed does not hold)."""
    df = read_results(results_dir)
    out = np.zeros(len(ids))
    for k, gid in enumerate(ids):
        sub = df[df["grasp_id"].astype(str) == str(gid)]
        out[k] = float((sub["outcome"] == "success").mean()) if len(sub) else np.nan
    return out


def _pose_id(g: Grasp) -> str:
    """``<id>@<8 hex digits of the pose>``: the id a grasp is shake-tested under, so that a
    resumed study whose searches found other grasps (another model, budget, ...) never reuses
    the trials of a grasp that merely had the same id."""
    h = hashlib.sha1(np.concatenate([g.position, g.quaternion, [g.spread], g.preshape or ()]).tobytes())
    return f"{g.id}@{h.hexdigest()[:8]}"


def _ci95(x: np.ndarray) -> list[float]:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) < 2:
        return [float("nan"), float("nan")]
    h = stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x))
    return [float(max(0.0, x.mean() - h)), float(min(1.0, x.mean() + h))]


def _entry(before_s, after_s, before_r, after_r, objects, results) -> dict:
    def block(mask):
        return {"n": int(mask.sum()), "score_before": float(np.mean(before_s[mask])),
                "score_after": float(np.mean(after_s[mask])), "success_before": float(np.mean(before_r[mask])),
                "success_after": float(np.mean(after_r[mask])), "improved": int((after_r[mask] > before_r[mask]).sum())}

    allm = np.ones(len(before_s), bool)
    e = block(allm)
    e["success_before_ci95"] = _ci95(before_r)
    e["success_after_ci95"] = _ci95(after_r)
    e["score_improved"] = int(sum(r.improved for r in results))
    e["reached_target"] = int(sum(r.stop_reason == "target" for r in results))
    e["mean_evaluations"] = float(np.mean([r.evaluations for r in results]))
    e["per_object"] = {o: block(np.asarray(objects) == o) for o in sorted(set(objects))}
    return e


def improvement_study(
    model: FittedModel,
    grasps: Sequence[Grasp],
    objects: Mapping[str, ObjectModel],
    hand: Hand,
    out_dir: str | Path,
    *,
    methods: Sequence[str] = METHODS,
    n_seeds: int = 32,
    target: float = 0.8,
    budget: int = 500,
    trials: int = 10,
    seed: int = 0,
    workers: int = 2,
    objective: Objective = Objective(),
    perturbation: Perturbation | None = None,
    render: bool = True,
    progress: Progress | None = None,
) -> dict:
    """The Table 5 analog: improve low-scoring grasps with each method, shake-test before and after.

    Scores every grasp in ``grasps``, picks ``n_seeds`` of those below ``target``
    (:func:`select_seeds`), runs every method from every seed under the same budget, and runs
    ``trials`` Goins shake trials of each seed and of each method's final grasp
    (``grasplab.sim.simulate``, resumable per folder; each grasp runs under the id
    ``<id>@<pose digest>``, so a rerun that found other grasps never reuses stale trials). Writes
    into ``out_dir``: seeds.csv,
    improved-<method>.csv, paths.csv, sim/<original|method>/<object>/, fig4-<method>.png (the
    path of the search whose P(good) rose most), fig8.png (the two seeds the first method
    raised most, rendered before/after; skipped with a notice where no GL works),
    improvement.json (settings, per-seed rows, the returned dict) and report.html.

    Args:
        model: the fitted pipeline (``grasplab fit``'s model.json, via ``load_model``).
        grasps: candidate seed grasps (any objects in ``objects``).
        objects: object name -> model.
        hand: the hand.
        out_dir: folder of the study (created).
        methods: search methods, each run on the same seeds with the same budget: "alg1",
            "cmaes", "cem", each optionally with "+lcb" (the LCB objective: ``objective`` if it
            is an LCB, else k = 1) or "+mean"; the keys of the returned dict.
        n_seeds: seed grasps (paper: 32).
        target: P(good) target of the searches, and the bound under which seeds are chosen.
        budget: candidate evaluations per search (the seed's included).
        trials: shake trials per grasp, before and after (paper: 10).
        seed: seed of the seed choice, of every search (the same per seed grasp for every
            method) and of the trials.
        workers: processes for the trials.
        objective: the searches' objective (P(good), or the LCB).
        perturbation: search step sizes (default ``Perturbation.for_hand(hand)``).
        render: render Fig. 8 (skipped with a notice where no GL is available).
        progress: ``progress(stage, done, total)``.

    Returns:
        ``{method: entry}`` for summary.json's ``improvement``; each entry has ``n``,
        ``score_before``, ``score_after`` (mean P(good)), ``success_before``,
        ``success_after`` (mean shake success rate), ``success_before_ci95``,
        ``success_after_ci95`` (Student-t 95 % intervals over the seeds), ``improved``
        (seeds whose success rate rose), ``score_improved`` (seeds whose P(good) rose),
        ``reached_target``, ``mean_evaluations``, ``search_seconds`` (all of the method's
        searches) and ``per_object`` (n, scores, success rates, improved per object).

    Raises:
        SearchError: an unknown method, a grasp of an object not in ``objects``, or no seed
            below the target.
    """
    t_start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = {m: _parse_method(m, objective) for m in methods}
    missing = sorted({g.object for g in grasps} - set(objects))
    if missing:
        raise SearchError(f"improvement_study: grasps of objects {missing} but no model of them; "
                          f"objects given: {sorted(objects)}")
    pert = perturbation if perturbation is not None else Perturbation.for_hand(hand)
    settings = SearchSettings(target=target, budget=budget, objective=objective)
    names = sorted({g.object for g in grasps})
    if not names:
        raise SearchError("improvement_study: no grasps given")
    scorers = {o: GraspScorer(model, hand, objects[o]) for o in names}
    by_id = {g.id: g for g in grasps}
    rows = []
    for i, o in enumerate(names):
        gl = [g for g in grasps if g.object == o]
        ev = scorers[o](gl)
        rows += [{"grasp_id": g.id, "object": o, "score": ev.prob[k]} for k, g in enumerate(gl)]
        if progress is not None:
            progress("improvement: score seeds", i + 1, len(names))
    chosen = select_seeds(pd.DataFrame(rows), n_seeds, target, np.random.default_rng([seed, 6]))
    if chosen.empty:
        raise SearchError(f"improvement_study: no grasp scores below the target {target} (of {len(rows)} scored)")
    seeds = [by_id[g] for g in chosen["grasp_id"]]
    write_grasps(seeds, out / "seeds.csv")
    results: dict[str, list[SearchResult]] = {m: [] for m in methods}
    total = len(seeds) * len(methods)
    seconds: dict[str, float] = {}
    for mi, m in enumerate(methods):
        t0 = time.perf_counter()
        name, obj_m = plan[m]
        settings_m = replace(settings, objective=obj_m)
        for k, s in enumerate(seeds):
            results[m].append(improve_grasp(s, scorers[s.object], name, settings=settings_m, perturbation=pert,
                                            rng=np.random.default_rng([seed, k])))
            if progress is not None:
                progress("improvement: search", mi * len(seeds) + k + 1, total)
        seconds[m] = time.perf_counter() - t0
    path_table([r for m in methods for r in results[m]], [m for m in methods for _ in results[m]]).to_csv(out / "paths.csv", index=False, float_format="%.10g")
    improved = {m: [replace(r.best if r.best is not None else r.seed, id=r.seed.id) for r in results[m]]
                for m in methods}
    for m in methods:
        write_grasps(improved[m], out / f"improved-{m}.csv")

    def shake(label: str, gl: list[Grasp]) -> np.ndarray:
        rate = np.full(len(gl), np.nan)
        for o in names:
            idx = [i for i, g in enumerate(gl) if g.object == o]
            if not idx:
                continue
            folder = out / "sim" / label / o
            run = [replace(gl[i], id=_pose_id(gl[i])) for i in idx]
            simulate(run, hand, objects[o], folder, protocol="goins", trials=trials, seed=seed, workers=workers,
                     resume=True)
            rate[idx] = success_rates(folder, [g.id for g in run])
        if progress is not None:
            progress("improvement: shake trials", 1, 1)
        return np.nan_to_num(rate, nan=0.0)

    before_r = shake("original", seeds)
    before_s = np.array([r.seed_score for r in results[methods[0]]]) if methods else np.array([])
    summary, per_seed = {}, []
    for m in methods:
        after_r = shake(m, improved[m])
        after_s = np.array([r.score if r.best is not None else r.seed_score for r in results[m]])
        summary[m] = _entry(before_s, after_s, before_r, after_r, [s.object for s in seeds], results[m])
        summary[m]["search_seconds"] = round(seconds[m], 3)
        for k, r in enumerate(results[m]):
            per_seed.append({"method": m, "grasp_id": r.seed.id, "object": r.seed.object,
                             "score_before": float(before_s[k]), "score_after": float(after_s[k]),
                             "success_before": float(before_r[k]), "success_after": float(after_r[k]),
                             "evaluations": r.evaluations, "stop_reason": r.stop_reason})
    figs = {}
    for m in methods:  # Fig. 4: the search whose P(good) rose most
        k = int(np.argmax([r.score - r.seed_score if r.best is not None else -np.inf for r in results[m]]))
        figs[m] = plot_search_map(model, results[m][k], out / f"fig4-{m}.png", target)
    notice = ""
    pairs = []
    if render and methods:  # Fig. 8: the two seeds whose P(good) the first method raised most
        first = results[methods[0]]
        for k in np.argsort([-(r.score - r.seed_score) if r.best is not None else np.inf for r in first])[:2]:
            got = _render_pair(scorers[first[k].seed.object], first[k].seed, improved[methods[0]][k], out / "fig8")
            if isinstance(got, str):
                notice = f"Fig. 8 skipped: {got}"
                pairs = []
                break
            pairs.append((got, f"{first[k].seed.id}: P(good) {first[k].seed_score:.2f} → {first[k].score:.2f}"))
    doc = {"settings": {"methods": list(methods), "n_seeds": n_seeds, "n_chosen": len(seeds), "target": target,
                        "budget": budget, "trials": trials, "seed": seed, "objective": objective.kind,
                        "lcb_k": objective.k, "perturbation": {"sigma_position_m": pert.sigma_position,
                                                                "sigma_orientation_rad": pert.sigma_orientation,
                                                                "sigma_spread_rad": pert.sigma_spread},
                        "patience": settings.patience},
           "improvement": summary, "per_seed": per_seed, "notices": [notice] if notice else [],
           "seconds": round(time.perf_counter() - t_start, 3)}
    (out / "improvement.json").write_text(json.dumps(doc, indent=1, default=float))
    _study_report(doc, figs, pairs, out / "report.html")
    return summary


def _study_report(doc: dict, figs: dict, pairs: list, path: Path) -> Path:
    s = doc["settings"]
    rep = HtmlReport("GP-guided grasp improvement (goins-2016 Table 5)",
                     f"{s['n_chosen']} seed grasps below P(good) {s['target']}, budget {s['budget']} candidate "
                     f"evaluations per search, {s['trials']} shake trials before and after")
    rows = []
    for m, e in doc["improvement"].items():
        rows.append({"method": m, "n": e["n"], "GP score before": e["score_before"], "GP score after": e["score_after"],
                     "success before": e["success_before"],
                     "95 % CI before": "{:.2f}–{:.2f}".format(*e["success_before_ci95"]),
                     "success after": e["success_after"],
                     "95 % CI after": "{:.2f}–{:.2f}".format(*e["success_after_ci95"]),
                     "improved (success)": e["improved"], "improved (score)": e["score_improved"],
                     "reached target": e["reached_target"], "mean evaluations": e["mean_evaluations"]})
    rep.add_heading("Table 5 analog")
    rep.add_paragraph("Paper (32 grasps, Algorithm 1): GP score 0.39 → 0.68, success rate 0.61 → 0.83, "
                      "one grasp in three improved.")
    rep.add_table(rows, caption="Mean over the seed grasps; success rates from shake trials", float_format="{:.3f}")
    per = [{"method": m, "object": o, **v} for m, e in doc["improvement"].items() for o, v in e["per_object"].items()]
    rep.add_table(per, caption="Per object", float_format="{:.3f}")
    for m, p in figs.items():
        if p is not None:
            rep.add_figure(p, f"Fig. 4 analog ({m}): GP P(good) over PC1–PC2 with its uncertainty as a white veil; "
                              "the path of the search whose P(good) rose most (square: seed, diamond: final grasp).")
    if pairs:
        try:
            fig8 = figures.plot_before_after([p for p, _ in pairs], path.parent / "fig8.png", labels=[t for _, t in pairs])
            rep.add_figure(fig8, f"Fig. 8 analog: seed grasps before (left) and after (right) {next(iter(figs))}'s "
                                 "search, the two whose P(good) rose most.")
        except ReportError as exc:
            rep.add_note(f"Fig. 8 skipped: {exc}", kind="warn")
    for n in doc["notices"]:
        rep.add_note(n, kind="warn")
    rep.add_key_values({k: str(v) for k, v in s.items()}, caption="Settings")
    return rep.write(path)
