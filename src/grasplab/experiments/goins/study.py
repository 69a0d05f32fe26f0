"""`grasplab reproduce goins`: the goins-2016 study end to end in simulation.

Stages, each cached in ``out_dir`` so that a rerun skips what is finished:

1. sample   → ``grasps.parquet``: :func:`~grasplab.grasps.sample_grasps` per object
   (BarrettHand, the nine built-in objects, counts of Fig. 2 scaled to ``grasps``);
2. metrics  → ``metrics.parquet``: the twelve Table 1 metrics of every grasp;
3. simulate → ``sim/<object>/``: ``trials`` Goins shake trials per grasp (resumable shards);
4. table    → ``experience.csv``: one row per grasp (object, the 12 metrics, successes, trials);
   grasps whose trials were all infeasible or sim_error, or whose metrics are NaN, are left
   out and counted in ``summary.json``;
5. analysis → ``analysis/``: :func:`~grasplab.analysis.run_analysis`;
6. improve  → ``improvement/``: the Table 5 analog
   (:func:`~grasplab.experiments.goins.improvement.improvement_study`): the default pipeline fitted
   on the experience table, low-scoring grasps improved by every search method under one
   budget, shake-tested before and after (``improve=False`` skips it);
7. report   → ``report.html`` and ``paper_*.csv``, ``verdicts.csv``: every number beside the
   paper's (:mod:`~grasplab.experiments.goins.report`), the findings decided by
   :func:`~grasplab.experiments.goins.verdicts.verdicts`.

Instead of sampling, ``grasps_file`` imports grasps designed elsewhere (a grasp table,
docs/reproduce.md "Importing grasps"). Every stage file is written whole or not at all (a
temporary file renamed), so a run killed at any point resumes with ``resume=True``.

``summary.json`` holds ``settings``, ``timings`` (seconds per stage run now; a skipped stage
shows its time of now, near 0, and is listed in ``skipped``), ``sample``, ``verdicts`` (claims
of the paper, each ``{claim, holds, evidence}``) and ``improvement`` (one entry per search
method, from ``improvement/improvement.json``; where the study could not run, e.g. no grasp
scores below the target, ``improvement_error`` says why). Nothing is tuned to make a claim hold.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_all_start_methods, get_context
from pathlib import Path

import pandas as pd

from grasplab.analysis import AnalysisSettings, run_analysis
from grasplab.data import PAPER_COUNTS, experience_from_frame, write_frame
from grasplab.errors import GraspLabError, SearchError
from grasplab.experiments.goins.improvement import improvement_study
from grasplab.experiments.goins.report import PAPER_OBJECT, write_goins_report
from grasplab.experiments.goins.verdicts import improvement_verdicts, verdicts
from grasplab.geometry import BUILTIN_OBJECTS, builtin_object
from grasplab.hands import GRASP_COLUMNS, Grasp, barrett_hand, read_grasps
from grasplab.grasps import SAMPLER_SETTINGS, compute_grasp_metrics, experience_model, sample_grasps
from grasplab.hands.grasp import _parse_preshape
from grasplab.metrics import METRIC_NAMES
from grasplab.sim import read_results, simulate

__all__ = ["QUICK", "load_design", "reproduce_goins", "verdicts"]

SUMMARY_VERSION = 1
QUICK = {"grasps": 180, "trials": 5, "repeats": 20, "curve_repeats": 5, "improve_seeds": 9, "improve_budget": 200}
"""What ``--quick`` reduces (full: Fig. 2's 522 grasps, 10 trials, 100 repeats, 20 curve repeats,
32 improvement seeds with a budget of 500 candidate evaluations each); the grasps keep Fig. 2's
proportions."""
FULL_IMPROVE = {"improve_seeds": 32, "improve_budget": 500}
"""Table 5's size: 32 seed grasps (goins-2016 §4.4); the budget is docs/search.md's default."""


Progress = Callable[[str, int, int], None]

_MP = get_context("fork" if "fork" in get_all_start_methods() else "spawn")
"""Start method of the sampling pool: fork where there is one, as the trial runner does."""


def _counts(objects, grasps: int | None, quick: bool) -> dict[str, int]:
    """Grasps per object: Fig. 2's counts, scaled so they sum to ``grasps`` (quick: QUICK's)."""
    if quick and grasps is None:
        grasps = QUICK["grasps"]
    base = {o: PAPER_COUNTS.get(PAPER_OBJECT.get(o, o), 58) for o in objects}
    if grasps is None:
        return base
    total = sum(base.values())
    return {o: max(2, round(c * grasps / total)) for o, c in base.items()}


def _frame_to_grasps(df: pd.DataFrame) -> list[Grasp]:
    return [Grasp(id=str(r["grasp_id"]), object=str(r["object"]), position=[r["x"], r["y"], r["z"]],
                  quaternion=[r["qw"], r["qx"], r["qy"], r["qz"]], spread=float(r["spread"]),
                  preshape=_parse_preshape(r.get("preshape"), f"grasp {r['grasp_id']}"))
            for r in df.to_dict("records")]


def _sample_object(job: tuple[str, int, int]) -> list[dict]:
    """Rows of ``n`` sampled grasps of one built-in object (a process-pool job)."""
    name, n, seed = job
    return [g.to_row() for g in sample_grasps(builtin_object(name), barrett_hand(), n, seed=seed)]


def _sample_all(objects: tuple[str, ...], counts: dict[str, int], seed: int, workers: int,
                progress: Progress | None) -> list[dict]:
    """Every object's grasps (object i drawn with seed ``seed + 1000 i``), ``workers`` objects at a
    time; the rows do not depend on ``workers``."""
    jobs = [(o, counts[o], seed + 1000 * i) for i, o in enumerate(objects)]
    done: dict[str, list[dict]] = {}
    if workers <= 1 or len(jobs) == 1:
        for k, job in enumerate(jobs):
            done[job[0]] = _sample_object(job)
            if progress is not None:
                progress("sample", k + 1, len(jobs))
    else:
        with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=_MP) as pool:
            futures = {pool.submit(_sample_object, job): job[0] for job in jobs}
            for k, fut in enumerate(as_completed(futures)):
                done[futures[fut]] = fut.result()
                if progress is not None:
                    progress("sample", k + 1, len(jobs))
    return [row for o in objects for row in done[o]]


def _atomic_write(path: Path, write: Callable[[Path], object]) -> None:
    """``write(tmp)`` then rename onto ``path``: a killed run leaves the old file or none."""
    tmp = path.with_name(f".partial-{path.name}")
    write(tmp)
    os.replace(tmp, path)


def _load() -> list[float] | None:
    """The 1-, 5- and 15-minute load averages (None where the platform has none): timings on a
    shared machine mean little without them."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_design(path: str | Path, objects: tuple[str, ...] | None = None, units: str = "m") -> list[Grasp]:
    """Grasps designed elsewhere, checked for a reproduction (docs/reproduce.md, "Importing grasps").

    Args:
        path: a grasp table (.csv or .parquet, columns ``GRASP_COLUMNS``): the hand frame (palm-face
            centre, +z the approach) in the built-in object's frame (centre of the resting face, z up).
        objects: the objects the run may use (default: every built-in object).
        units: unit of x, y, z ("m", "cm", "mm").

    Returns:
        The grasps, in file order.

    Raises:
        GraspLabError: an unreadable table or bad row (file, row, column named), no grasps, or an
            object that is not a built-in (or not among ``objects``), listing the valid names.
    """
    path = Path(path)
    grasps = read_grasps(path, units=units)
    if not grasps:
        raise GraspLabError(f"grasps file {str(path)!r} holds no grasps")
    valid = tuple(objects) if objects is not None else tuple(BUILTIN_OBJECTS)
    rows: dict[str, list[int]] = {}
    for i, g in enumerate(grasps):
        if g.object not in valid:
            rows.setdefault(g.object, []).append(i + 1)
    if rows:
        listed = "; ".join(f"{o!r} in rows {r[:5]}{' ...' if len(r) > 5 else ''}" for o, r in rows.items())
        raise GraspLabError(f"grasps file {str(path)!r}: unknown object {listed}; valid objects: {', '.join(valid)}")
    return grasps


def reproduce_goins(
    out_dir: str | Path,
    *,
    quick: bool = False,
    seed: int = 0,
    grasps: int | None = None,
    trials: int | None = None,
    repeats: int | None = None,
    curve_repeats: int | None = None,
    workers: int = 2,
    resume: bool = False,
    objects: tuple[str, ...] | None = None,
    grasps_file: str | Path | None = None,
    grasps_units: str = "m",
    improve: bool = True,
    improve_seeds: int | None = None,
    improve_budget: int | None = None,
    progress: Progress | None = None,
) -> dict:
    """Run (or continue) the reproduction in ``out_dir`` and return its summary.

    Args:
        out_dir: folder of every stage's output (created).
        quick: QUICK's reductions (180 grasps, 5 trials, 20 and 5 splits) where not given.
        seed: seed of the sampler, the trials and the splits.
        grasps: total grasps (Fig. 2's proportions), or None for Fig. 2's 522 (quick: 180).
        trials: shake trials per grasp (default 10, quick 5).
        repeats: 80/20 splits of Tables 3 and 4 (default 100, quick 20).
        curve_repeats: splits per point of the PCA and learning curves (default 20, quick 5).
        workers: processes for the trials and the splits.
        resume: continue a run in ``out_dir``: finished stages are skipped, the trials resume
            shard by shard (False: a folder that holds a run is an error). A folder without a
            run's ``settings.json`` is started afresh, whatever else it holds.
        objects: built-in object names (default: the nine of the paper; with ``grasps_file``,
            the built-ins it names, in the order they first appear there).
        grasps_file: a grasp table to run instead of sampling (:func:`load_design`); ``grasps``
            must then be None.
        grasps_units: length unit of ``grasps_file``'s x, y, z ("m", "cm", "mm").
        improve: run the Table 5 improvement study (stage 6).
        improve_seeds: its seed grasps (default 32, quick 9).
        improve_budget: its candidate evaluations per search (default 500, quick 200).
        progress: ``progress(stage, done, total)``.

    Returns:
        The summary dict, also written to ``out_dir/summary.json``.

    Raises:
        GraspLabError: a folder holding a run (without ``resume``) or another run's settings, a
            bad grasps file, ``grasps`` given with ``grasps_file``, or an unknown object.
    """
    out = Path(out_dir)
    load_start = _load()
    trials = trials if trials is not None else (QUICK["trials"] if quick else 10)
    repeats = repeats if repeats is not None else (QUICK["repeats"] if quick else 100)
    curve_repeats = curve_repeats if curve_repeats is not None else (QUICK["curve_repeats"] if quick else 20)
    design = None
    if grasps_file is not None:
        if grasps is not None:
            raise GraspLabError("give either grasps (a number to sample) or grasps_file (grasps to import), not both")
        design = load_design(grasps_file, objects, grasps_units)
        named = tuple(dict.fromkeys(g.object for g in design))  # in file order
        objects = named if objects is None else tuple(o for o in objects if o in named)
        counts = {o: sum(g.object == o for g in design) for o in objects}
    else:
        objects = tuple(objects) if objects is not None else tuple(BUILTIN_OBJECTS)
        unknown = [o for o in objects if o not in BUILTIN_OBJECTS]
        if unknown:
            raise GraspLabError(f"unknown objects {unknown}; valid: {', '.join(BUILTIN_OBJECTS)}")
        counts = _counts(objects, grasps, quick)
    hand = barrett_hand()
    models = {o: builtin_object(o) for o in objects}
    timings: dict[str, float] = {}
    skipped: list[str] = []

    settings = {"quick": quick, "seed": seed, "objects": list(objects), "grasps_per_object": counts,
                "trials": trials, "repeats": repeats, "curve_repeats": curve_repeats, "workers": workers,
                "hand": hand.name, "protocol": "goins", "label_threshold": 0.8, "curve_metric": "grasp_energy"}
    if improve:
        size = QUICK if quick else FULL_IMPROVE
        settings["improvement"] = {"seeds": improve_seeds or size["improve_seeds"],
                                   "budget": improve_budget or size["improve_budget"],
                                   "methods": ["alg1", "cmaes", "cem"], "target": 0.8, "trials": trials}
    if design is not None:
        settings.update(grasps_file=str(Path(grasps_file).resolve()), grasps_file_sha256=_sha256(Path(grasps_file)),
                        grasps_units=grasps_units)
    else:
        settings["sampler"] = SAMPLER_SETTINGS
    if quick:
        settings["quick_reduced"] = (f"grasps {sum(counts.values())} instead of 522 (Fig. 2), trials {trials} "
                                     f"instead of 10, repeats {repeats} instead of 100, curve repeats "
                                     f"{curve_repeats} instead of 20"
                                     + (f", improvement seeds {QUICK['improve_seeds']} instead of 32 with a budget "
                                        f"of {QUICK['improve_budget']} instead of 500" if improve else ""))
    out.mkdir(parents=True, exist_ok=True)
    settings_file = out / "settings.json"
    if settings_file.exists() and not resume:
        raise GraspLabError(f"{str(out)!r} already holds a reproduction; pass resume (--resume) to continue it, "
                            "or use a new folder")
    resume = resume and settings_file.exists()  # resuming a folder with no run in it starts afresh
    if resume:
        old = json.loads(settings_file.read_text())
        new = json.loads(json.dumps(settings))
        if {k: v for k, v in old.items() if k != "workers"} != {k: v for k, v in new.items() if k != "workers"}:
            diff = sorted(k for k in set(old) | set(new) if k != "workers" and old.get(k) != new.get(k))
            raise GraspLabError(f"{str(out)!r} holds a run with other settings ({settings_file}: {diff} differ); "
                                "use a new folder")
    _atomic_write(settings_file, lambda t: t.write_text(json.dumps(settings, indent=1)))

    # 1. sample (or import)
    t0 = time.perf_counter()
    gpath = out / "grasps.parquet"
    if resume and gpath.exists():
        gdf = pd.read_parquet(gpath)
        skipped.append("sample")
    else:
        if design is not None:
            rows = [g.to_row() for g in design if g.object in counts]
        else:
            rows = _sample_all(objects, counts, seed, workers, progress)
        gdf = pd.DataFrame(rows, columns=list(GRASP_COLUMNS))
        _atomic_write(gpath, lambda t: gdf.to_parquet(t, index=False))
    timings["sample"] = round(time.perf_counter() - t0, 3)

    # 2. metrics
    t0 = time.perf_counter()
    mpath = out / "metrics.parquet"
    if resume and mpath.exists():
        mdf = pd.read_parquet(mpath)
        skipped.append("metrics")
    else:
        parts = []
        done = 0
        for o in objects:
            sub = gdf[gdf["object"] == o].reset_index(drop=True)
            parts.append(compute_grasp_metrics(_frame_to_grasps(sub), hand, models[o]))
            done += len(sub)
            if progress is not None:
                progress("metrics", done, len(gdf))
        mdf = pd.concat(parts, ignore_index=True)
        _atomic_write(mpath, lambda t: mdf.to_parquet(t, index=False))
    timings["metrics"] = round(time.perf_counter() - t0, 3)

    # 3. simulate (the runner resumes shard by shard)
    t0 = time.perf_counter()
    sim_dir = out / "sim"
    done_file = sim_dir / "done.json"
    if resume and done_file.exists():
        skipped.append("simulate")
    else:
        total = len(gdf) * trials
        before = 0
        for o in objects:
            sub = gdf[gdf["object"] == o].reset_index(drop=True)
            n_o = len(sub) * trials

            def cb(d, n, before=before):
                if progress is not None:
                    progress("trials", before + d, total)

            simulate(_frame_to_grasps(sub), hand, models[o], sim_dir / o, protocol="goins", trials=trials, seed=seed,
                     workers=workers, resume=resume, progress=cb)
            before += n_o
        _atomic_write(done_file, lambda t: t.write_text(json.dumps({"trials": total})))
    timings["simulate"] = round(time.perf_counter() - t0, 3)

    # 4. experience table
    t0 = time.perf_counter()
    epath = out / "experience.csv"
    trials_df = pd.concat([read_results(sim_dir / o) for o in objects], ignore_index=True)
    ran = trials_df[trials_df["outcome"].isin(["success", "failure"])]
    counts_df = ran.groupby("grasp_id")["outcome"].agg(successes=lambda s: int((s == "success").sum()),
                                                       trials="size").reset_index()
    exp = mdf[["grasp_id", "object", *METRIC_NAMES]].merge(counts_df, on="grasp_id", how="left")
    no_trials = exp["trials"].isna()
    nan_metrics = exp[list(METRIC_NAMES)].isna().any(axis=1)
    keep = ~no_trials & ~nan_metrics
    exp = exp[keep].reset_index(drop=True)
    exp["successes"] = exp["successes"].astype(int)
    exp["trials"] = exp["trials"].astype(int)
    if not (resume and epath.exists()):
        _atomic_write(epath, lambda t: write_frame(exp, t))
    else:
        skipped.append("table")
    timings["table"] = round(time.perf_counter() - t0, 3)

    rate = exp["successes"] / exp["trials"]
    good = rate >= 0.8
    sample = {
        "grasps_sampled": int(len(gdf)),
        "grasps_per_object": {o: int((gdf["object"] == o).sum()) for o in objects},
        "grasps_in_table": int(len(exp)),
        "grasps_in_table_per_object": {o: int((exp["object"] == o).sum()) for o in objects},
        "excluded_no_trials": int(no_trials.sum()),
        "excluded_nan_metrics": int((nan_metrics & ~no_trials).sum()),
        "trial_outcomes": {k: int(v) for k, v in trials_df["outcome"].value_counts().items()},
        "good": int(good.sum()),
        "percent_good": float(100.0 * good.mean()) if len(exp) else float("nan"),
        "percent_good_per_object": {o: float(100.0 * good[exp["object"] == o].mean())
                                    for o in objects if (exp["object"] == o).any()},
        "paper_percent_good": 72.0,
    }

    # 5. analysis
    t0 = time.perf_counter()
    adir = out / "analysis"
    asum = adir / "summary.json"
    if resume and asum.exists():
        skipped.append("analysis")
    else:
        table = experience_from_frame(exp, source=str(epath), group="object", successes="successes",
                                      n_trials="trials", features=tuple(METRIC_NAMES))
        aset = AnalysisSettings(repeats=repeats, curve_repeats=curve_repeats, seed=seed, n_jobs=workers,
                                curve_metric=settings["curve_metric"])
        run_analysis(table, aset, adir, progress=progress)  # writes summary.json last
    timings["analysis"] = round(time.perf_counter() - t0, 3)
    analysis = json.loads(asum.read_text())

    # 6. improvement study (Table 5): its own folder resumes its trials; a finished one is kept.
    t0 = time.perf_counter()
    ipath = out / "improvement" / "improvement.json"
    improvement_error = None
    if improve and resume and ipath.exists():
        skipped.append("improvement")
    elif improve:
        imp = settings["improvement"]
        kept = gdf[gdf["grasp_id"].isin(exp["grasp_id"])].reset_index(drop=True)
        try:
            improvement_study(experience_model(exp, source=str(epath)), _frame_to_grasps(kept), models, hand,
                              out / "improvement", methods=imp["methods"], n_seeds=imp["seeds"], target=imp["target"],
                              budget=imp["budget"], trials=trials, seed=seed, workers=workers, progress=progress)
        except SearchError as exc:  # e.g. every grasp already scores above the target
            improvement_error = str(exc)
    timings["improvement"] = round(time.perf_counter() - t0, 3)

    # 7. report (always rebuilt: cheap, and it picks up an improvement.json written since)
    t0 = time.perf_counter()
    summary = {"format_version": SUMMARY_VERSION, "settings": settings, "timings": timings, "skipped": skipped,
               "machine": {"cpus": os.cpu_count(), "load_at_start": load_start, "load_at_report": _load()},
               "sample": sample, "verdicts": verdicts(analysis),
               "files": {"grasps": gpath.name, "metrics": mpath.name, "trials": "sim/", "experience": epath.name,
                         "analysis": "analysis/", "report": "report.html"}}
    # Table 5: the study's improvement.json is carried into the summary and the report
    # (goins.report.improvement_table).
    if ipath.exists():
        summary["improvement"] = json.loads(ipath.read_text())["improvement"]
        summary["verdicts"] += improvement_verdicts(summary["improvement"])
    if improvement_error is not None:
        summary["improvement_error"] = improvement_error
    write_goins_report(out, summary, analysis, rates=rate.to_numpy())
    timings["report"] = round(time.perf_counter() - t0, 3)
    _atomic_write(out / "summary.json", lambda t: t.write_text(json.dumps(summary, indent=1, default=float)))
    return summary
