"""One round of Algorithm 1 (80 candidates): feasibility + closing + metrics + one GP prediction call.

    .venv/bin/python benchmarks/bench_search.py --quick
    .venv/bin/python benchmarks/bench_search.py [--objects a,b,...] [--rounds R]
    .venv/bin/python benchmarks/bench_search.py --study [RUN] [--quick]

Per object: 4 parent grasps from ``sample_grasps`` (seed 0), 20 children each drawn as in
Algorithm 1 (offsets N(0, I) in the default ``Perturbation`` of the BarrettHand); the round is
scored by :class:`grasplab.grasps.GraspScorer` exactly as a search scores it (one prebuilt
AutoGrasper per object, reused). The model is the default pipeline (z-score -> t-test selection
-> PCA -> Laplace GP) fitted on grasplab's synthetic 522-row table, so the prediction cost is
that of a paper-sized GP (522 training rows); its scores are not the point. Each round is timed
whole (wall clock and this process's CPU time: on shared cores the CPU time is what a round
costs on a free core), then its parts are timed again separately. The machine's load is printed
with every figure (the cores are shared).

``--study RUN`` instead runs the Table 5 analog (``improvement_study``, all three methods) on a
finished ``grasplab reproduce goins`` folder RUN: the default pipeline fitted on RUN/experience.csv
(good: success rate >= 0.8), seeds drawn from RUN/grasps.parquet, output in ``--out`` (default a
temporary folder); it prints the ``improvement`` entry and the wall time. ``--study`` without
RUN first makes that folder with ``reproduce_goins(quick=True, improve=False)`` (seed 0) in a
temporary folder, not timed (with ``--quick``: 60 grasps x 3 trials, 5 and 3 splits).
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from grasplab.data import make_synthetic_experience
from grasplab.experiments.goins.improvement import improvement_study
from grasplab.experiments.goins.study import reproduce_goins
from grasplab.geometry import builtin_object
from grasplab.grasps import GraspScorer, experience_model, metrics_of_closed_many, sample_grasps
from grasplab.hands import barrett_hand, read_grasps
from grasplab.learn.model_io import FittedModel
from grasplab.learn.pipeline import make_pipeline
from grasplab.metrics import METRIC_NAMES
from grasplab.search import Perturbation, model_evaluation

from _timing import load

QUICK = {"objects": "soda_can,cracker_box", "rounds": 2, "seeds": 3, "budget": 40, "trials": 2}


def paper_sized_model() -> FittedModel:
    df = make_synthetic_experience(seed=0)
    X = df[list(METRIC_NAMES)].to_numpy(dtype=float)
    y = (df["successes"] / df["trials"] >= 0.8).astype(int).to_numpy()
    return FittedModel(make_pipeline().fit(X, y), tuple(METRIC_NAMES), 0.5, 0.05, 0.8, "synthetic", len(y))


def round_of_80(parents, pert: Perturbation, rng: np.random.Generator):
    out = []
    for p in parents:
        out += pert.decode(p, rng.standard_normal((20, pert.dim)), ids=[f"{p.id}~{k}" for k in range(20)])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", default="soda_can,water_bottle,cracker_box,pitcher")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--study", nargs="?", const="", default=None, metavar="RUN",
                    help="run the Table 5 analog on a reproduce-goins folder (none given: make a quick one)")
    ap.add_argument("--out", type=Path, default=None, help="(--study) output folder; default a temporary one")
    ap.add_argument("--seeds", type=int, default=32)
    ap.add_argument("--budget", type=int, default=500)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--methods", default="alg1,cmaes,cem", help="study methods, e.g. alg1,cmaes+lcb")
    ap.add_argument("--quick", action="store_true", help=f"small sizes to check the script runs: {QUICK}")
    a = ap.parse_args()
    if a.quick:
        a.objects, a.rounds = QUICK["objects"], QUICK["rounds"]
        a.seeds, a.budget, a.trials = QUICK["seeds"], QUICK["budget"], QUICK["trials"]
    if a.study is not None:
        with tempfile.TemporaryDirectory(prefix="bench-search-study-") as tmp:
            study(a, Path(tmp))
        return
    hand = barrett_hand()
    t0 = time.perf_counter()
    model = paper_sized_model()
    print(f"model: {model.n_train} training rows, fitted in {time.perf_counter() - t0:.2f} s; {load()}")
    pert = Perturbation.for_hand(hand)
    totals, cpus, parts_all = [], [], []
    for name in a.objects.split(","):
        obj = builtin_object(name)
        scorer = GraspScorer(model, hand, obj)
        parents = sample_grasps(obj, hand, 4, seed=a.seed, grasper=scorer.grasper)
        rng = np.random.default_rng(a.seed)
        scorer(round_of_80(parents, pert, rng))  # warm-up (first-call allocations)
        for _ in range(a.rounds):
            cands = round_of_80(parents, pert, rng)
            t, c = time.perf_counter(), time.process_time()
            ev = scorer(cands)
            total, cpu = time.perf_counter() - t, time.process_time() - c
            # the same round, part by part
            t = time.perf_counter()
            clear = scorer.grasper.clearance(cands)
            t_clear = time.perf_counter() - t
            keep = [g for g, c in zip(cands, clear) if c >= scorer.min_clearance]
            t = time.perf_counter()
            closed = scorer.grasper.close_many(keep, samples=True)
            t_close = time.perf_counter() - t
            t = time.perf_counter()
            X, why = metrics_of_closed_many(closed, hand, scorer._geometry, scorer._surface, scorer.config,
                                            scorer.merge_radius)
            t_metrics = time.perf_counter() - t
            t = time.perf_counter()
            model_evaluation(model, X, why)
            t_pred = time.perf_counter() - t
            totals.append(total)
            cpus.append(cpu)
            parts_all.append((t_clear, t_close, t_metrics, t_pred))
            print(f"{name:14s} 80 candidates: {total:.3f} s wall, {cpu:.3f} s CPU (clearance {t_clear:.3f}; of "
                  f"{len(keep)} clear: closing {t_close:.3f}, metrics {t_metrics:.3f}; prediction {t_pred:.4f}); "
                  f"{int(ev.valid.sum())} scored; {load()}")
    parts = np.median(np.array(parts_all), axis=0)
    print(f"median round {np.median(totals):.3f} s wall, max {np.max(totals):.3f} s over {len(totals)} rounds "
          f"(target <= 0.5 s {'met' if np.median(totals) <= 0.5 else 'NOT met'} at the median); CPU time of this "
          f"process per round: median {np.median(cpus):.3f} s, max {np.max(cpus):.3f} s (what a round costs on a "
          f"free core); median parts (wall): "
          f"clearance {parts[0]:.3f}, closing {parts[1]:.3f}, metrics {parts[2]:.3f}, prediction {parts[3]:.4f} s; "
          f"{load()}")


def study(a, tmp: Path) -> None:
    """The Table 5 analog on ``a.study`` (or on a quick reproduction made in ``tmp``)."""
    run = Path(a.study) if a.study else tmp / "run"
    if not a.study:
        t = time.perf_counter()
        small = {"grasps": 60, "trials": 3, "repeats": 5, "curve_repeats": 3} if a.quick else {}
        reproduce_goins(run, quick=True, seed=0, improve=False, **small)
        print(f"quick reproduction (not timed below) in {time.perf_counter() - t:.1f} s; {load()}", flush=True)
    out = a.out if a.out is not None else tmp / "study"
    model = experience_model(pd.read_csv(run / "experience.csv"), source=str(run))
    grasps = read_grasps(run / "grasps.parquet")
    objects = {o: builtin_object(o) for o in sorted({g.object for g in grasps})}
    print(f"model on {model.n_train} rows; {len(grasps)} candidate seeds; {load()}", flush=True)
    t = time.perf_counter()
    res = improvement_study(model, grasps, objects, barrett_hand(), out, methods=tuple(a.methods.split(",")),
                            n_seeds=a.seeds, budget=a.budget, trials=a.trials, seed=a.seed, workers=2)
    print(json.dumps({m: {k: v for k, v in e.to_dict().items() if k != "per_object"} for m, e in res.items()}, indent=1,
                     default=str))
    kept = f"; report {out / 'report.html'}" if a.out is not None else ""
    print(f"study wall time {time.perf_counter() - t:.1f} s; {load()}{kept}")


if __name__ == "__main__":
    main()
