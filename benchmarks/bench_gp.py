"""Learning-core benchmarks of the GP classifier (grasplab.learn.GPClassifier).

Figure A: the 100 x 80/20 repeated hold-out of goins-2016 §3.5 on the 522-row synthetic table
with its 9 most significant metrics (Student t-test on the whole table), hyperparameters
refitted on every split, Pipeline(ZScore(), model). Ours is GPClassifier(inference="laplace",
likelihood="logit") (like-for-like with scikit-learn's Laplace/logit GaussianProcessClassifier),
plus the default EP-probit; scikit-learn's is GaussianProcessClassifier(ConstantKernel(1.0) *
RBF(np.ones(9)), n_restarts_optimizer=0). All models use the SAME splits (split i is split i),
timed side by side in one process run, with n_jobs = 1 and 2. Runs with n_jobs = 1 execute
under threadpool_limits(--blas-threads) (default 1: multithreaded OpenBLAS under load is
pathological on shared cores); with n_jobs = 2 joblib's loky limits each worker to
cpu_count // n_jobs BLAS threads by itself. A warm-up call starts the loky workers before
timing. --sklearn-repeats times scikit-learn on the first k of the same splits and
extrapolates its wall time per split to the full count (marked "extrapolated").

Figure B: fit time of one GPClassifier at n = 500, 1000, 2000, 4000 (9 features, a nonlinear
truth: 1.5 sin(x0) + x1 x2 - 0.5 x3^2 + 0.8 x4 + 0.3, four irrelevant features, labels drawn
from a logistic of it), Laplace and EP, probit, hyperparameters optimised; seconds, likelihood
evaluations (_n_evaluations) and seconds per evaluation, with default BLAS threads and with
threadpool_limits(1). When a probe (one cold evaluation) says a full fit (~60 evaluations)
would exceed --budget seconds, the fit is capped at max_iter L-BFGS-B iterations so that it
fits the budget; such rows are marked "capped" and their per-evaluation time is the figure.

Where the time of one fit goes: benchmarks/bench_gp_profile.py.

    .venv/bin/python benchmarks/bench_gp.py --quick     # 4 splits, sizes 300 and 500
    .venv/bin/python benchmarks/bench_gp.py --figure a --repeats 100 --sklearn-repeats 20 --paired 20
    .venv/bin/python benchmarks/bench_gp.py --figure b --budget 60 --out b.json

Prints a summary and BENCHMARKS.md rows (figure | value | ratio | command | date | machine).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import sys
import time
import warnings

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

# loky workers start fresh interpreters: silence scikit-learn's ConvergenceWarning (a
# UserWarning: "length_scale close to the upper bound") there too, or it floods the output.
os.environ.setdefault("PYTHONWARNINGS", "ignore::UserWarning")
warnings.simplefilter("ignore", UserWarning)

from sklearn.gaussian_process import GaussianProcessClassifier  # noqa: E402
from sklearn.gaussian_process.kernels import RBF, ConstantKernel  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402

from grasplab.data import make_synthetic_experience  # noqa: E402
from grasplab.evaluate import repeated_holdout, stratified_splits  # noqa: E402
from grasplab.learn.gp import GPClassifier  # noqa: E402
from grasplab.learn.preprocess import ZScore  # noqa: E402
from grasplab.learn.screening import t_tests  # noqa: E402
from grasplab.metrics.names import METRIC_NAMES  # noqa: E402

from _timing import cpu_model, machine, today  # noqa: E402
from _timing import load_average as load  # noqa: E402

GOOD_RATE = 0.8
N_FEATURES = 9
FIG_B_SIZES = (500, 1000, 2000, 4000)
EXPECTED_EVALS = 60  # a full fit at n = 418 takes 50-55 evaluations
QUICK = {"repeats": 4, "sizes": [300, 500]}


# ----------------------------------------------------------------------------- environment


def environment() -> dict:
    import scipy
    import sklearn

    pools = [
        {k: info.get(k) for k in ("user_api", "internal_api", "num_threads", "version", "threading_layer", "filepath")}
        for info in threadpool_info()
    ]
    return {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "sklearn": sklearn.__version__,
        "threadpools": pools,
        "load_at_start": load(),
    }


def machine_at(load_avg: list[float]) -> str:
    return f"{machine()}, load {load_avg[0]:.1f}/{load_avg[1]:.1f}/{load_avg[2]:.1f}"


# ----------------------------------------------------------------------------- data


def grasp_table() -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The 522-row synthetic table's 9 most significant metrics (t-test) and labels."""
    df = make_synthetic_experience(seed=0)
    X = df[list(METRIC_NAMES)].to_numpy(dtype=float)
    y = (df["success_rate"].to_numpy() >= GOOD_RATE).astype(int)
    _, p = t_tests(X, y)
    order = np.argsort(p, kind="stable")[:N_FEATURES]
    return X[:, order], y, [METRIC_NAMES[i] for i in order]


def nonlinear_data(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(n, 9) standard-normal inputs, labels from a logistic of a nonlinear truth."""
    rng = np.random.default_rng(seed)
    X = rng.standard_normal((n, N_FEATURES))
    f = 1.5 * np.sin(X[:, 0]) + X[:, 1] * X[:, 2] - 0.5 * X[:, 3] ** 2 + 0.8 * X[:, 4] + 0.3
    y = (rng.random(n) < 1.0 / (1.0 + np.exp(-2.0 * f))).astype(int)
    return X, y


def ours_laplace():
    return make_pipeline(ZScore(), GPClassifier(inference="laplace", likelihood="logit"))


def ours_ep():
    return make_pipeline(ZScore(), GPClassifier())


def sklearn_gpc():
    kernel = ConstantKernel(1.0) * RBF(np.ones(N_FEATURES))
    return make_pipeline(ZScore(), GaussianProcessClassifier(kernel=kernel, n_restarts_optimizer=0))


# ----------------------------------------------------------------------------- figure A


def _holdout(label, factory, X, y, splits, n_jobs, blas_threads, total_splits):
    before = load()
    limit = threadpool_limits(blas_threads) if n_jobs == 1 and blas_threads else threadpool_limits(None)
    with limit:
        t0 = time.perf_counter()
        res = repeated_holdout(factory(), X, y, name=label, splits=splits, n_jobs=n_jobs)
        wall = time.perf_counter() - t0
    r = len(splits)
    row = {
        "model": label,
        "n_jobs": n_jobs,
        "blas_threads": (blas_threads or "default") if n_jobs == 1 else "loky (cpu_count // n_jobs)",
        "splits_run": r,
        "wall_s": wall,
        "per_split_s": wall / r,
        "wall_s_for_all_splits": wall / r * total_splits,
        "extrapolated": r < total_splits,
        "auc": res.auc.tolist(),
        "auc_mean": float(res.auc.mean()),
        "auc_se": float(res.auc.std(ddof=1) / np.sqrt(r)) if r > 1 else float("nan"),
        "load_before": before,
        "load_after": load(),
    }
    tag = f" (extrapolated from {r} splits)" if row["extrapolated"] else ""
    print(
        f"  {label:34s} n_jobs={n_jobs}  {wall:8.1f} s for {r} splits = {wall / r:6.2f} s/split"
        f" -> {row['wall_s_for_all_splits']:7.1f} s for {total_splits}{tag}   AUC {row['auc_mean']:.4f} ± {row['auc_se']:.4f}"
        f"   load {before[0]:.1f}",
        flush=True,
    )
    return row


def figure_a(args) -> dict:
    X, y, names = grasp_table()
    repeats = args.repeats
    sk_repeats = min(repeats, args.sklearn_repeats or repeats)
    ep_repeats = min(repeats, args.ep_repeats or repeats)
    splits = stratified_splits(y, repeats, 0.2, 0)
    print(f"Figure A: {X.shape[0]} rows, {X.shape[1]} features {names}, {y.mean():.3f} good, {repeats} splits"
          f" (scikit-learn on the first {sk_repeats})", flush=True)
    # Start the loky workers (and their imports) before anything is timed.
    repeated_holdout(ours_laplace(), X, y, name="warm-up", splits=splits[:2], n_jobs=2)
    rows = []
    plan = [
        ("ours Laplace-logit", ours_laplace, splits, 2),
        ("sklearn GPC (Laplace-logit)", sklearn_gpc, splits[:sk_repeats], 2),
        ("ours Laplace-logit", ours_laplace, splits, 1),
        ("sklearn GPC (Laplace-logit)", sklearn_gpc, splits[:sk_repeats], 1),
        ("ours EP-probit (default)", ours_ep, splits[:ep_repeats], 2),
    ]
    if not args.skip_ep_serial:
        plan.append(("ours EP-probit (default)", ours_ep, splits[:ep_repeats], 1))
    for label, factory, use, n_jobs in plan:
        rows.append(_holdout(label, factory, X, y, use, n_jobs, args.blas_threads, repeats))

    def pick(model, n_jobs):
        return next(r for r in rows if r["model"] == model and r["n_jobs"] == n_jobs)

    ratios = {}
    for nj in (1, 2):
        ours, sk = pick("ours Laplace-logit", nj), pick("sklearn GPC (Laplace-logit)", nj)
        ratios[f"n_jobs={nj} vs n_jobs={nj}"] = sk["per_split_s"] / ours["per_split_s"]
    ratios["ours n_jobs=2 vs sklearn n_jobs=1"] = (
        pick("sklearn GPC (Laplace-logit)", 1)["per_split_s"] / pick("ours Laplace-logit", 2)["per_split_s"]
    )
    # AUC on the splits both ran: paired difference, split by split.
    ours_auc = np.array(pick("ours Laplace-logit", 1)["auc"][:sk_repeats])
    sk_auc = np.array(pick("sklearn GPC (Laplace-logit)", 1)["auc"])
    diff = ours_auc - sk_auc
    paired = {
        "splits": sk_repeats,
        "ours_mean": float(ours_auc.mean()),
        "sklearn_mean": float(sk_auc.mean()),
        "diff_mean": float(diff.mean()),
        "diff_se": float(diff.std(ddof=1) / np.sqrt(diff.size)) if diff.size > 1 else float("nan"),
    }
    paired_time = _interleaved(X, y, splits[: args.paired], args.blas_threads) if args.paired else None
    if paired_time:
        ratios["interleaved, n_jobs=1"] = paired_time["ratio_of_sums"]
    print("  speed-up (sklearn time / ours, per split): " + ", ".join(f"{k}: {v:.2f}x" for k, v in ratios.items()))
    print(f"  AUC ours - sklearn on the {sk_repeats} common splits: {paired['diff_mean']:+.4f} ± {paired['diff_se']:.4f}")
    return {"features": names, "repeats": repeats, "sklearn_repeats": sk_repeats, "runs": rows,
            "speedup": ratios, "auc_paired": paired, "interleaved": paired_time}


def _interleaved(X, y, splits, blas_threads) -> dict:
    """Ours and scikit-learn timed split by split, one right after the other (the order
    alternating), in one process: both see the same machine load, so their ratio is robust on
    shared cores even when the absolute times are not."""
    times = {"ours": [], "sklearn": []}
    factories = {"ours": ours_laplace, "sklearn": sklearn_gpc}
    before = load()
    with threadpool_limits(blas_threads):
        for i, split in enumerate(splits):
            for name in (("ours", "sklearn") if i % 2 == 0 else ("sklearn", "ours")):
                t0 = time.perf_counter()
                repeated_holdout(factories[name](), X, y, name=name, splits=[split], n_jobs=1)
                times[name].append(time.perf_counter() - t0)
    ours, sk = np.array(times["ours"]), np.array(times["sklearn"])
    out = {"splits": len(splits), "ours_s": ours.tolist(), "sklearn_s": sk.tolist(),
           "ratio_of_sums": float(sk.sum() / ours.sum()), "median_ratio": float(np.median(sk / ours)),
           "load_before": before, "load_after": load()}
    print(f"  interleaved on {len(splits)} splits, n_jobs=1: ours {ours.sum():.1f} s, sklearn {sk.sum():.1f} s,"
          f" ratio of sums {out['ratio_of_sums']:.2f}x, median per-split ratio {out['median_ratio']:.2f}x"
          f"   load {before[0]:.1f}-{out['load_after'][0]:.1f}", flush=True)
    return out


# ----------------------------------------------------------------------------- figure B


def _fit_once(n, inference, threads, budget):
    X, y = nonlinear_data(n)
    limit = threadpool_limits(1) if threads == 1 else threadpool_limits(None)
    with limit:
        before = load()
        t0 = time.perf_counter()
        GPClassifier(inference=inference, likelihood="probit", optimize=False).fit(X, y)
        probe = time.perf_counter() - t0
        max_iter, capped = 200, False
        if probe * EXPECTED_EVALS > budget:
            # About 1.3 evaluations per L-BFGS-B iteration; keep the whole fit within budget.
            max_iter, capped = max(1, int(budget / probe / 1.3)), True
        model = GPClassifier(inference=inference, likelihood="probit", max_iter=max_iter)
        t0 = time.perf_counter()
        model.fit(X, y)
        wall = time.perf_counter() - t0
    row = {
        "n": n, "inference": inference, "likelihood": "probit", "blas_threads": threads or "default",
        "probe_eval_s": probe, "fit_s": wall, "n_evaluations": int(model._n_evaluations), "n_iter": int(model.n_iter_),
        "s_per_eval": wall / max(model._n_evaluations, 1), "capped": capped, "max_iter": max_iter,
        "train_accuracy": float((model.predict(X) == y).mean()), "load_before": before, "load_after": load(),
    }
    cap = f" CAPPED at max_iter={max_iter}" if capped else ""
    print(f"  n={n:5d} {inference:8s} threads={str(threads or 'default'):7s} fit {wall:8.2f} s  "
          f"{row['n_evaluations']:3d} evals ({row['n_iter']} it)  {row['s_per_eval']:.3f} s/eval"
          f"  (probe {probe:.3f} s){cap}  load {before[0]:.1f}", flush=True)
    return row


def figure_b(args) -> dict:
    sizes = tuple(args.sizes)
    print(f"Figure B: single fits, sizes {sizes}, budget {args.budget:.0f} s per fit (1 BLAS thread), "
          f"{args.budget_default:.0f} s (default threads, sizes {args.default_threads_sizes})", flush=True)
    rows = []
    for n in sizes:
        for inference in ("laplace", "ep"):
            rows.append(_fit_once(n, inference, 1, args.budget))
    for n in [n for n in sizes if n in args.default_threads_sizes]:
        for inference in ("laplace", "ep"):
            rows.append(_fit_once(n, inference, None, args.budget_default))
    return {"sizes": list(sizes), "budget_s": args.budget, "runs": rows}


# ----------------------------------------------------------------------------- rows


def bench_rows(result: dict, cmd: str) -> list[str]:
    """BENCHMARKS.md rows: figure | value | ratio | command | date | machine."""
    date = today()

    def line(figure, value, ratio, load_avg):
        return f"| {figure} | {value} | {ratio} | `{cmd}` | {date} | {machine_at(load_avg)} |"

    def target(ok):
        return "met" if ok else "NOT met"

    rows = []
    inter = result.get("paired") or (result.get("a") or {}).get("interleaved")
    if inter:
        rows.append(line(
            f"GP hold-out fit + predict, 522 rows x 9 metrics, ours Laplace-logit interleaved split by split with "
            f"sklearn GPC (1 start) on {inter['splits']} splits, 1 process, 1 BLAS thread",
            f"ours {sum(inter['ours_s']):.1f} s",
            f"**{inter['ratio_of_sums']:.2f}x** vs sklearn {sum(inter['sklearn_s']):.1f} s (median per split "
            f"{inter['median_ratio']:.2f}x; target >= 10x {target(inter['ratio_of_sums'] >= 10)})",
            inter["load_before"]))
    if "a" in result:
        a = result["a"]
        runs = a["runs"]

        def get(model, nj):
            return next(r for r in runs if r["model"] == model and r["n_jobs"] == nj)

        for nj in (2, 1):
            o, s = get("ours Laplace-logit", nj), get("sklearn GPC (Laplace-logit)", nj)
            ext = f", extrapolated from {s['splits_run']} of the same splits" if s["extrapolated"] else ""
            speed = s["per_split_s"] / o["per_split_s"]
            rows.append(line(
                f"GP {a['repeats']}x 80/20 hold-out, 522 rows x 9 metrics, refit per split, n_jobs={nj} each: ours "
                f"Laplace-logit",
                f"**{o['wall_s']:.1f} s** (target <= 30 s {target(o['wall_s'] <= 30)}); AUC {o['auc_mean']:.4f} ± "
                f"{o['auc_se']:.4f}",
                f"**{speed:.2f}x** vs sklearn GPC {s['wall_s_for_all_splits']:.1f} s{ext} (target >= 10x "
                f"{target(speed >= 10)}); its AUC {s['auc_mean']:.4f} ± {s['auc_se']:.4f}",
                o["load_before"]))
        p = a["auc_paired"]
        rows.append(line(
            f"GP hold-out AUC, ours Laplace-logit − sklearn GPC, paired on the {p['splits']} common splits",
            f"{p['diff_mean']:+.4f} ± {p['diff_se']:.4f} (target >= −0.01 {target(p['diff_mean'] >= -0.01)})", "",
            runs[0]["load_before"]))
        for r in runs:
            if r["model"].startswith("ours EP"):
                ext = f" (extrapolated from {r['splits_run']} of the same splits)" if r["extrapolated"] else ""
                rows.append(line(
                    f"GP {a['repeats']}x 80/20 hold-out, ours EP-probit (default model), n_jobs={r['n_jobs']}",
                    f"{r['wall_s_for_all_splits']:.1f} s{ext}; AUC {r['auc_mean']:.4f} ± {r['auc_se']:.4f}", "",
                    r["load_before"]))
    if "b" in result:
        for r in result["b"]["runs"]:
            cap = f", CAPPED at max_iter={r['max_iter']} (full fit would exceed the budget)" if r["capped"] else ""
            rows.append(line(
                f"GP single fit, n={r['n']}, 9 features, {r['inference']}-probit, BLAS threads {r['blas_threads']}",
                f"{r['fit_s']:.2f} s, {r['n_evaluations']} evaluations, {r['s_per_eval']:.3f} s/evaluation{cap}", "",
                r["load_before"]))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figure", choices=("a", "b", "paired", "all"), default="all")
    ap.add_argument("--repeats", type=int, default=100, help="hold-out splits for Figure A")
    ap.add_argument("--sklearn-repeats", type=int, default=None,
                    help="time scikit-learn on the first k of the same splits and extrapolate per split")
    ap.add_argument("--quick", action="store_true", help=f"small sizes to check the script runs: {QUICK}")
    ap.add_argument("--blas-threads", type=int, default=1,
                    help="BLAS threads for the n_jobs=1 runs of Figure A (0 = library default)")
    ap.add_argument("--paired", type=int, default=0,
                    help="Figure A: also time ours and sklearn interleaved split by split on this many splits")
    ap.add_argument("--skip-ep-serial", action="store_true", help="Figure A: skip the EP n_jobs=1 run")
    ap.add_argument("--ep-repeats", type=int, default=None,
                    help="time EP on the first k of the same splits and extrapolate per split")
    ap.add_argument("--default-threads-sizes", type=int, nargs="*", default=[500, 1000],
                    help="Figure B: sizes also timed with the library-default BLAS threads")
    ap.add_argument("--budget-default", type=float, default=30.0,
                    help="Figure B: seconds per fit before capping, default BLAS threads")
    ap.add_argument("--sizes", type=int, nargs="+", default=list(FIG_B_SIZES))
    ap.add_argument("--budget", type=float, default=180.0, help="Figure B: seconds allowed per fit before capping")
    ap.add_argument("--out", default=None, help="write all results as JSON here")
    args = ap.parse_args()
    cmd = ".venv/bin/python " + " ".join(["benchmarks/bench_gp.py"] + sys.argv[1:])
    if args.quick:
        args.repeats, args.sizes, args.default_threads_sizes = QUICK["repeats"], QUICK["sizes"], QUICK["sizes"][:1]
        args.paired = min(args.paired, QUICK["repeats"])

    result = {"format_version": 1, "command": cmd, "date": dt.datetime.now().isoformat(timespec="seconds"),
              "environment": environment()}
    print(f"threadpools: {[(p['internal_api'], p['num_threads']) for p in result['environment']['threadpools']]}; "
          f"load {result['environment']['load_at_start']}", flush=True)
    if args.figure in ("a", "all"):
        result["a"] = figure_a(args)
    if args.figure == "paired":
        X, y, _ = grasp_table()
        result["paired"] = _interleaved(X, y, stratified_splits(y, args.paired or 20, 0.2, 0), args.blas_threads)
    if args.figure in ("b", "all"):
        result["b"] = figure_b(args)
    result["load_at_end"] = load()
    print("\nBENCHMARKS.md rows:")
    for row in bench_rows(result, cmd):
        print(row)
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(result, fh, indent=1, default=float)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
